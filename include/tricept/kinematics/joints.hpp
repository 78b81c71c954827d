#pragma once
/// \file
/// The joints' tilts of a pose, checked against the machine's joint limits (`JointLimits`,
/// `machine.joint_limits`), and the physical branch of the platform (on the workspace side of
/// the base). Layer 2: Eigen only, allocation-free, never throws.

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include <Eigen/Core>

#include "tricept/model/geometry.hpp"
#include "tricept/model/pose.hpp"
#include "tricept/support/scalar.hpp"

namespace tricept {

/// The cosines of the joints' tilts of a pose: for rod i with u_i = c + R (p_i + z e3) - b_i
/// (base joint to platform joint, length A_i = |u_i| [mm]),
///   base joint i:     cos = u_i . e3 / A_i        (the fixed frame's z),
///   platform joint i: cos = u_i . R e3 / A_i      (the platform frame's z),
///   central joint:    cos = (R e3) . e3 = cos alpha cos beta (the central rod's direction),
/// or with the config's own axes (`JointLimits::custom_axes`) u_i . a_i / A_i, u_i . R a'_i / A_i
/// and (R e3) . a_c.
/// Value parts only (the limits are thresholds, not differentiated).
struct JointCosines {
  std::array<double, kRodCount> base{1.0, 1.0, 1.0}, platform{1.0, 1.0, 1.0};
  double central = 1.0;
};

/// Which joint is beyond its limit, by how much: `joint` is `none` when every joint is within.
struct JointLimitHit {
  Joint joint = Joint::none;
  int rod = -1;         ///< the rod (0, 1, 2 for A, B, C) of a base or platform joint; -1 for the central joint
  double tilt = 0.0;    ///< the joint's tilt [rad]
  double limit = 0.0;   ///< its limit [rad]
};

/// The tilt cosines of the pose (trig, z) with joint-to-joint lengths `rods` [mm].
template <class Scalar>
JointCosines joint_cosines(const Geometry<Scalar>& geometry, const PoseTrig<Scalar>& trig, const Scalar& z,
                           const Eigen::Matrix<Scalar, 3, 1>& rods) noexcept {
  JointCosines out;
  const double sa = value_of(trig.sin_alpha), ca = value_of(trig.cos_alpha);
  const double sb = value_of(trig.sin_beta), cb = value_of(trig.cos_beta);
  const PoseTrig<double> t{sa, ca, sb, cb};
  const Eigen::Matrix3d R = rotation_fixed_platform(t);
  const Eigen::Vector3d d = R.col(2);
  const Eigen::Vector3d c(value_of(geometry.central_joint[0]), value_of(geometry.central_joint[1]),
                          value_of(geometry.central_joint[2]));
  for (int i = 0; i < kRodCount; ++i) {
    Eigen::Vector3d p(value_of(geometry.platform_joints[i][0]), value_of(geometry.platform_joints[i][1]),
                      value_of(geometry.platform_joints[i][2]) + value_of(z));
    const Eigen::Vector3d b(value_of(geometry.base_joints[i][0]), value_of(geometry.base_joints[i][1]),
                            value_of(geometry.base_joints[i][2]));
    const Eigen::Vector3d u = R * p + c - b;
    const double A = value_of(rods[i]) > 0.0 ? value_of(rods[i]) : u.norm();
    const std::size_t k = static_cast<std::size_t>(i);
    if (geometry.joint_limits.custom_axes) {
      out.base[k] = u.dot(geometry.joint_limits.base_axis[k]) / A;
      out.platform[k] = u.dot(R * geometry.joint_limits.platform_axis[k]) / A;
    } else {
      out.base[k] = u[2] / A;
      out.platform[k] = u.dot(d) / A;
    }
  }
  out.central = geometry.joint_limits.custom_axes ? d.dot(geometry.joint_limits.central_axis) : d[2];
  return out;
}

/// The tilt [rad] of a joint from its cosine (clamped to [-1, 1] against rounding).
inline double tilt_of_cosine(double c) noexcept { return std::acos(c > 1.0 ? 1.0 : (c < -1.0 ? -1.0 : c)); }

/// The joint farthest beyond its limit (by cosine: the smallest cos(tilt) - cos(limit) below
/// zero), or `Joint::none` when every joint is within its limit or the limits are open.
inline JointLimitHit joint_limit_hit(const JointLimits& limits, const JointCosines& c) noexcept {
  JointLimitHit hit;
  double worst = 0.0;
  const auto consider = [&](Joint j, int rod, double cosine) {
    const double excess = cosine - limits.cos_limit(j);
    if (excess < worst) {
      worst = excess;
      hit.joint = j;
      hit.rod = rod;
      hit.tilt = tilt_of_cosine(cosine);
      hit.limit = limits.limit(j);
    }
  };
  for (int i = 0; i < kRodCount; ++i) consider(Joint::base, i, c.base[static_cast<std::size_t>(i)]);
  for (int i = 0; i < kRodCount; ++i) consider(Joint::platform, i, c.platform[static_cast<std::size_t>(i)]);
  consider(Joint::central, -1, c.central);
  return hit;
}

/// The largest tilt of each joint kind at a pose [rad]: base (of the three rods), platform,
/// central, in the order of `JointLimits::max_tilt`.
inline std::array<double, 3> largest_tilts(const JointCosines& c) noexcept {
  double base = 1.0, platform = 1.0;
  for (int i = 0; i < kRodCount; ++i) {
    base = std::min(base, c.base[static_cast<std::size_t>(i)]);
    platform = std::min(platform, c.platform[static_cast<std::size_t>(i)]);
  }
  return {tilt_of_cosine(base), tilt_of_cosine(platform), tilt_of_cosine(c.central)};
}

/// The physical branch: the platform on the workspace side of the base, the central rod
/// pointing into the workspace with both cos alpha and cos beta positive (|alpha|, |beta| below
/// 90 deg, the forward kinematics' branch). The inverse kinematics' other solution of the same
/// point (beta = 180 deg for a point below the base) is the platform flipped through the base.
template <class Scalar>
bool on_workspace_side(const PoseTrig<Scalar>& trig) noexcept {
  return value_of(trig.cos_alpha) > 0.0 && value_of(trig.cos_beta) > 0.0;
}

}  // namespace tricept
