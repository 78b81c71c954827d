#pragma once
/// \file
/// Closed-form inverse kinematics Q -> (alpha, beta, z) -> rod lengths (section 2, with the
/// corrected formulas of the reading notes, branch constants K = S = 1).

#include <array>

#include <Eigen/Core>

#include "tricept/kinematics/joints.hpp"
#include "tricept/kinematics/rods.hpp"
#include "tricept/kinematics/status.hpp"
#include "tricept/model/geometry.hpp"
#include "tricept/model/pose.hpp"
#include "tricept/support/scalar.hpp"

namespace tricept {

/// Result of the inverse kinematics. `pose`, `trig`, `rods` and `in_stroke` are valid (finite)
/// when `status` is `ok`, `out_of_stroke` or `joint_limit` (`has_pose`), and zero otherwise.
template <class Scalar>
struct InverseResult {
  Status status = Status::invalid_input;
  Pose<Scalar> pose;
  PoseTrig<Scalar> trig{Scalar(0), Scalar(1), Scalar(0), Scalar(1)};
  /// A_0, A_1, A_-1: joint-to-joint lengths [mm] (eqs. 2-4).
  Eigen::Matrix<Scalar, 3, 1> rods = Eigen::Matrix<Scalar, 3, 1>::Zero();
  /// The lengths the controller commands for them [mm] (`commanded_of_joint_lengths`: equal to
  /// `rods` unless the geometry has a rod calibration).
  Eigen::Matrix<Scalar, 3, 1> commanded = Eigen::Matrix<Scalar, 3, 1>::Zero();
  std::array<bool, kRodCount> in_stroke{false, false, false};
  /// The joint farthest beyond its limit (`Joint::none` when all are within, or the geometry's
  /// limits are open). Filled whenever there is a pose; the status is `joint_limit` only when
  /// every rod is in its stroke (`out_of_stroke` first).
  JointLimitHit joint;
};

/// The squares of the closed-form inverse kinematics, for Q measured from the central joint:
/// norm2 = |Q|^2, w2 = |Q|^2 - q_x^2 - q_y^2, h2 = Q_x^2 + Q_z^2, v2 = h2 - q_x^2, d2 = q_y^2 + w2.
/// A pose exists for w2 >= 0 and v2 >= 0 and is determined for h2 > 0 and d2 > 0.
template <class Scalar>
struct InverseSquares {
  Scalar norm2, w2, h2, v2, d2;
};

template <class Scalar>
InverseSquares<Scalar> inverse_squares(const Eigen::Matrix<Scalar, 3, 1>& q, const Eigen::Matrix<Scalar, 3, 1>& Q) noexcept {
  InverseSquares<Scalar> s;
  s.norm2 = Q[0] * Q[0] + Q[1] * Q[1] + Q[2] * Q[2];
  s.w2 = s.norm2 - q[0] * q[0] - q[1] * q[1];
  s.h2 = Q[0] * Q[0] + Q[2] * Q[2];
  s.v2 = s.h2 - q[0] * q[0];
  s.d2 = q[1] * q[1] + s.w2;
  return s;
}

/// The sines, cosines and z of the pose from the squares (no branches: the caller checks them):
///   w = sqrt(w2), v = sqrt(v2),
///   sin b = (Q_x v - q_x Q_z)/h2,  cos b = (q_x Q_x + v Q_z)/h2,
///   sin a = (Q_y w - q_y v)/d2,    cos a = (q_y Q_y + w v)/d2,   z = w - q_z.
template <class Scalar>
void inverse_trig(const Eigen::Matrix<Scalar, 3, 1>& q, const Eigen::Matrix<Scalar, 3, 1>& Q, const InverseSquares<Scalar>& s,
                  PoseTrig<Scalar>& trig, Scalar& z) noexcept {
  using std::sqrt;
  const Scalar w = sqrt(s.w2);
  const Scalar v = sqrt(s.v2);
  trig.sin_beta = (Q[0] * v - q[0] * Q[2]) / s.h2;
  trig.cos_beta = (q[0] * Q[0] + v * Q[2]) / s.h2;
  trig.sin_alpha = (Q[1] * w - q[1] * v) / s.d2;
  trig.cos_alpha = (q[1] * Q[1] + w * v) / s.d2;
  z = w - q[2];
}

namespace detail {

/// The inverse kinematics below; without `Angles`, pose.alpha and pose.beta stay 0 (their two
/// atan2 calls are much of its time where only the rods are wanted: docs/benchmarks.md) and
/// everything else is the same, to the bit.
template <bool Angles, class Scalar>
InverseResult<Scalar> inverse_kinematics_impl(const Geometry<Scalar>& geometry,
                                              const Eigen::Matrix<Scalar, 3, 1>& Q_fixed) noexcept {
  using std::atan2;
  using std::sqrt;
  InverseResult<Scalar> out;
  const Eigen::Matrix<Scalar, 3, 1>& q = geometry.tool;
  for (int k = 0; k < 3; ++k)
    if (!is_finite(Q_fixed[k]) || !is_finite(q[k]) || !is_finite(geometry.central_joint[k])) return out;
  // Eq. (1) about the central joint c: Q - c = R (q + z e3).
  const Eigen::Matrix<Scalar, 3, 1> Q = Q_fixed - geometry.central_joint;

  const InverseSquares<Scalar> sq = inverse_squares(q, Q);
  // |Q|^2 beyond the double range (|Q| above about 1e154 mm): out of any rod's reach, not a
  // singular pose (the checks below would call it one, their threshold overflowing too).
  if (sq.w2 < Scalar(0) || sq.v2 < Scalar(0) || !is_finite(sq.norm2)) {
    out.status = Status::unreachable;
    return out;
  }
  // beta is undetermined on the y axis (Q_x = Q_z = 0), alpha when q_y = w = 0.
  const double tiny = 1e-24 * value_of(sq.norm2);
  if (!(value_of(sq.norm2) > 0.0) || !(value_of(sq.h2) > tiny) || !(value_of(sq.d2) > tiny)) {
    out.status = Status::singular;
    return out;
  }
  inverse_trig(q, Q, sq, out.trig, out.pose.z);
  // The platform flipped through the base (beta = 180 deg for a point below it): no Tricept
  // takes that pose, and the closed form has no other on the workspace side.
  if (!on_workspace_side(out.trig)) {
    out = InverseResult<Scalar>{};
    out.status = Status::behind_base;
    return out;
  }
  if constexpr (Angles) {
    out.pose.alpha = atan2(out.trig.sin_alpha, out.trig.cos_alpha);
    out.pose.beta = atan2(out.trig.sin_beta, out.trig.cos_beta);
  }
  out.rods = rod_lengths(geometry, out.trig, out.pose.z);
  // Overflow of huge inputs (|Q|^2 beyond the double range) ends here, never in a NaN result.
  if (!is_finite(out.rods[0]) || !is_finite(out.rods[1]) || !is_finite(out.rods[2]) || !is_finite(out.pose.z)) {
    return InverseResult<Scalar>{};
  }
  // Without a rod calibration the commanded lengths are the joint-to-joint ones (no divisions).
  bool calibrated = false;
  for (int i = 0; i < kRodCount; ++i)
    calibrated = calibrated || value_of(geometry.rod_offset[i]) != 0.0 || value_of(geometry.rod_scale[i]) != 0.0;
  out.commanded = calibrated ? commanded_of_joint_lengths(geometry, out.rods) : out.rods;
  out.in_stroke = rods_in_stroke(geometry, out.rods);
  const bool all_in = out.in_stroke[0] && out.in_stroke[1] && out.in_stroke[2];
  if (geometry.joint_limits.any())
    out.joint = joint_limit_hit(geometry.joint_limits, joint_cosines(geometry, out.trig, out.pose.z, out.rods));
  out.status = !all_in ? Status::out_of_stroke : (out.joint.joint != Joint::none ? Status::joint_limit : Status::ok);
  return out;
}

}  // namespace detail

/// Inverse kinematics of the end point Q (fixed frame, [mm]) for the geometry's tool q, with Q
/// measured from the central joint c (zero for a nominal machine):
///   w = q_z + z = sqrt(|Q|^2 - q_x^2 - q_y^2),  v = sqrt(Q_x^2 + Q_z^2 - q_x^2),
///   sin b = (Q_x v - q_x Q_z)/(Q_x^2 + Q_z^2),  cos b = (q_x Q_x + v Q_z)/(Q_x^2 + Q_z^2),
///   sin a = (Q_y w - q_y v)/(q_y^2 + w^2),      cos a = (q_y Q_y + w v)/(q_y^2 + w^2),
/// then the rod lengths of eqs. (2)-(4). Allocation-free; never throws.
template <class Scalar>
InverseResult<Scalar> inverse_kinematics(const Geometry<Scalar>& geometry,
                                         const Eigen::Matrix<Scalar, 3, 1>& Q_fixed) noexcept {
  return detail::inverse_kinematics_impl<true>(geometry, Q_fixed);
}

/// `inverse_kinematics` without the angles alpha and beta (0 in the result; `trig` holds their
/// sines and cosines): the status, z, the rod lengths and their stroke verdicts, the same
/// doubles, for a caller that needs the lengths alone (the workspace's stroke checks).
template <class Scalar>
InverseResult<Scalar> inverse_kinematics_lengths(const Geometry<Scalar>& geometry,
                                                 const Eigen::Matrix<Scalar, 3, 1>& Q_fixed) noexcept {
  return detail::inverse_kinematics_impl<false>(geometry, Q_fixed);
}

}  // namespace tricept

#if defined(TRICEPT_COMPILED)
namespace tricept::detail {
// Compiled mode: the double inverse kinematics is compiled once, in src/lib/kinematics.cpp, and
// every other file calls that copy. Instantiated in each file, it was the copy of whichever file
// the linker met first that ran for the whole program, the library's loops included, at that
// file's flags (the suite's -O1, the application layer's; in the sanitizer stage the suite's
// uninstrumented copy or the application layer's fully instrumented one: docs/library.md,
// "Build modes").
extern template InverseResult<double> inverse_kinematics_impl<true, double>(const Geometry<double>&,
                                                                           const Eigen::Matrix<double, 3, 1>&) noexcept;
extern template InverseResult<double> inverse_kinematics_impl<false, double>(const Geometry<double>&,
                                                                            const Eigen::Matrix<double, 3, 1>&) noexcept;
}  // namespace tricept::detail
#endif
