#pragma once
/// \file
/// Forward kinematics: rod lengths -> pose -> end point, by Newton's method on the rod
/// equations with their exact Jacobian (the squared eqs. 2-4; eqs. 7-9 are linear combinations).

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <type_traits>

#include <Eigen/Core>
#include <Eigen/LU>  // 3x3 inverse

#include "tricept/kinematics/joints.hpp"
#include "tricept/kinematics/rods.hpp"
#include "tricept/kinematics/status.hpp"
#include "tricept/model/geometry.hpp"
#include "tricept/model/pose.hpp"
#include "tricept/support/scalar.hpp"

namespace tricept {

/// Settings of the forward kinematics' Newton iteration.
struct ForwardOptions {
  /// Converged when the last Newton step moves the end point and the joints by at most this
  /// [mm] (bound |dz| + lever (|d alpha| + |d beta|)), or by 4 machine epsilons of the machine's
  /// largest length when that is larger (7.6e-13 mm for the paper's 858 mm rods).
  double tolerance_mm = 1e-12;
  /// Iterations before giving up with `Status::not_converged`.
  int max_iterations = 50;
  /// Hadamard ratio |det J| / prod |row_i| of the column-scaled rod-equation Jacobian below
  /// which the pose is reported `Status::singular`.
  double singular_ratio = 1e-12;
};

/// Result of the forward kinematics. `pose` and `point` are valid (finite) when `status` is `ok`
/// or `out_of_stroke`.
template <class Scalar>
struct ForwardResult {
  Status status = Status::invalid_input;
  Pose<Scalar> pose;
  /// End point Q in the fixed frame [mm] (eq. 1).
  Eigen::Matrix<Scalar, 3, 1> point = Eigen::Matrix<Scalar, 3, 1>::Zero();
  std::array<bool, kRodCount> in_stroke{false, false, false};
  /// The joint farthest beyond its limit, as `InverseResult::joint` (status `joint_limit` when
  /// every rod is in its stroke).
  JointLimitHit joint;
  int iterations = 0;
  /// Bound on the end point's move in the last Newton step [mm].
  double last_step_mm = 0.0;
};

/// A start for Newton's iteration: zero tilt, and z from the mean of the squared rod equations
/// at zero tilt, z^2 + 2 m z + c = mean(A_i^2) with m = mean(p_iz - b_iz), c = mean|p_i - b_i|^2.
template <class Scalar>
Pose<Scalar> forward_initial_guess(const Geometry<Scalar>& geometry,
                                   const Eigen::Matrix<Scalar, 3, 1>& lengths) noexcept {
  using std::sqrt;
  Scalar m(0), c(0), l2(0);
  for (int i = 0; i < kRodCount; ++i) {
    const Eigen::Matrix<Scalar, 3, 1> d = geometry.platform_joints[i] + geometry.central_joint - geometry.base_joints[i];
    m += d[2];
    c += d.squaredNorm();
    l2 += lengths[i] * lengths[i];
  }
  m /= Scalar(kRodCount);
  c /= Scalar(kRodCount);
  l2 /= Scalar(kRodCount);
  Scalar disc = m * m - c + l2;
  if (disc < Scalar(0)) disc = Scalar(0);
  Pose<Scalar> pose;
  pose.z = -m + sqrt(disc);
  return pose;
}

/// Forward kinematics from a given start pose (warm start, e.g. the previous servo cycle's
/// pose). Allocation-free; never throws; failure is a status.
template <class Scalar>
ForwardResult<Scalar> forward_kinematics(const Geometry<Scalar>& geometry,
                                         const Eigen::Matrix<Scalar, 3, 1>& lengths,
                                         const Pose<Scalar>& start,
                                         const ForwardOptions& options = {}) noexcept {
  using std::abs;
  using std::max;
  ForwardResult<Scalar> out;
  double scale = 0.0;
  for (int i = 0; i < kRodCount; ++i) {
    if (!is_finite(lengths[i]) || !(value_of(lengths[i]) > 0.0)) return out;
    scale = max(scale, value_of(lengths[i]));
    for (int k = 0; k < 3; ++k) {
      if (!is_finite(geometry.base_joints[i][k]) || !is_finite(geometry.platform_joints[i][k]) ||
          !is_finite(geometry.central_joint[k]))
        return out;
    }
    scale = max({scale, value_of(geometry.base_joints[i].norm()), value_of(geometry.platform_joints[i].norm())});
  }
  if (!is_finite(start.alpha) || !is_finite(start.beta) || !is_finite(start.z)) return out;
  const double tolerance = max(options.tolerance_mm, 4.0 * std::numeric_limits<double>::epsilon() * scale);

  Pose<Scalar> pose = start;
  Eigen::Matrix<Scalar, 3, 1> f;
  Eigen::Matrix<Scalar, 3, 3> J_f_pose;
  bool converged = false;
  // At the rounding floor a step no longer shrinks: converged when it is within 1000 times the
  // tolerance (1e-9 mm by default) and at least half the step before (Newton's steps shrink
  // quadratically until rounding stops them; where the floor lies above the tolerance, as
  // for some of the full model's machines at a cube's corner, the iteration stalled there
  // until max_iterations: issue 51).
  double previous_step = std::numeric_limits<double>::infinity();
  // Jets need one more step after the values converge, for their derivative parts to converge.
  int extra_steps = std::is_same_v<Scalar, double> ? 0 : 1;
  for (int it = 1; it <= options.max_iterations; ++it) {
    out.iterations = it;
    rod_equations(geometry, pose, lengths, f, J_f_pose);
    const double lever = singularity_lever(geometry, value_of(pose.z));
    if (!(jacobian_hadamard_ratio(J_f_pose, lever) > options.singular_ratio)) {
      out.status = Status::singular;
      return out;
    }
    Eigen::Matrix<Scalar, 3, 1> step = -(J_f_pose.inverse() * f);
    // Keep the iteration in the basin of the K = S = 1 branch: at most 0.5 rad and 0.5 scale a step.
    const double shrink = max({1.0, abs(value_of(step[0])) / 0.5, abs(value_of(step[1])) / 0.5,
                               abs(value_of(step[2])) / (0.5 * scale)});
    if (shrink > 1.0) step /= Scalar(shrink);
    pose.alpha += step[0];
    pose.beta += step[1];
    pose.z += step[2];
    out.last_step_mm = abs(value_of(step[2])) + lever * (abs(value_of(step[0])) + abs(value_of(step[1])));
    if (!(out.last_step_mm - out.last_step_mm == 0.0)) return out;
    const bool stalled = out.last_step_mm <= 1e3 * tolerance && out.last_step_mm >= 0.5 * previous_step;
    previous_step = out.last_step_mm;
    if (shrink == 1.0 && (out.last_step_mm <= tolerance || stalled)) {
      if (extra_steps-- > 0) continue;
      converged = true;
      break;
    }
  }
  if (!converged) {
    out.status = Status::not_converged;
    return out;
  }
  // Wrap the angles into (-pi, pi] and check the branch of the inverse kinematics (K = S = 1).
  const double a = std::remainder(value_of(pose.alpha), 2.0 * std::numbers::pi);
  const double b = std::remainder(value_of(pose.beta), 2.0 * std::numbers::pi);
  pose.alpha += Scalar(a - value_of(pose.alpha));
  pose.beta += Scalar(b - value_of(pose.beta));
  const double half_pi = 0.5 * std::numbers::pi;
  if (!(abs(a) < half_pi) || !(abs(b) < half_pi) || !(value_of(pose.z + geometry.tool[2]) > 0.0)) {
    out.status = Status::not_converged;
    return out;
  }
  out.pose = pose;
  out.point = end_point(pose, geometry.tool) + geometry.central_joint;
  if (!is_finite(out.point[0]) || !is_finite(out.point[1]) || !is_finite(out.point[2])) return ForwardResult<Scalar>{};
  out.in_stroke = rods_in_stroke(geometry, lengths);
  const bool all_in = out.in_stroke[0] && out.in_stroke[1] && out.in_stroke[2];
  if (geometry.joint_limits.any())
    out.joint = joint_limit_hit(geometry.joint_limits, joint_cosines(geometry, trig_of(pose), pose.z, lengths));
  out.status = !all_in ? Status::out_of_stroke : (out.joint.joint != Joint::none ? Status::joint_limit : Status::ok);
  return out;
}

/// Forward kinematics from the zero-tilt start of `forward_initial_guess`.
template <class Scalar>
ForwardResult<Scalar> forward_kinematics(const Geometry<Scalar>& geometry,
                                         const Eigen::Matrix<Scalar, 3, 1>& lengths,
                                         const ForwardOptions& options = {}) noexcept {
  return forward_kinematics(geometry, lengths, forward_initial_guess(geometry, lengths), options);
}

}  // namespace tricept

namespace tricept {

/// Forward kinematics of the lengths the controller commands [mm] (what its measuring system
/// reads): the joint-to-joint lengths `joint_lengths_of_commanded` of the geometry's rod
/// calibration, then `forward_kinematics`. The same as `forward_kinematics` for a machine
/// without rod calibration.
template <class Scalar>
ForwardResult<Scalar> forward_kinematics_commanded(const Geometry<Scalar>& geometry,
                                                   const Eigen::Matrix<Scalar, 3, 1>& commanded,
                                                   const ForwardOptions& options = {}) noexcept {
  return forward_kinematics(geometry, joint_lengths_of_commanded(geometry, commanded), options);
}

}  // namespace tricept

#if defined(TRICEPT_COMPILED)
namespace tricept {
// Compiled mode: the double forward kinematics is compiled once, in src/lib/kinematics.cpp (as
// the inverse kinematics, inverse.hpp, for the same reason).
extern template ForwardResult<double> forward_kinematics<double>(const Geometry<double>&, const Eigen::Matrix<double, 3, 1>&,
                                                                 const Pose<double>&, const ForwardOptions&) noexcept;
}  // namespace tricept
#endif
