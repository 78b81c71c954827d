#pragma once
/// \file
/// Rod lengths of a pose (eqs. 2-4, in their general vector form) and the rod equations with
/// their exact Jacobian, shared by the forward kinematics.

#include <algorithm>
#include <array>
#include <cmath>

#include <Eigen/Core>
#include <Eigen/LU>

#include "tricept/model/geometry.hpp"
#include "tricept/model/pose.hpp"
#include "tricept/support/scalar.hpp"

namespace tricept {

/// Eqs. (2)-(4): joint-to-joint lengths A_i = | c + R_fixed_platform (p_i + z e3) - b_i | [mm] of
/// rods 0, 1, 2 (A_0, A_1, A_-1). For the circular design this is exactly the paper's formulas.
template <class Scalar>
Eigen::Matrix<Scalar, 3, 1> rod_lengths(const Geometry<Scalar>& geometry, const PoseTrig<Scalar>& trig,
                                        const Scalar& z) noexcept {
  using std::sqrt;
  const Eigen::Matrix<Scalar, 3, 3> R_fixed_platform = rotation_fixed_platform(trig);
  Eigen::Matrix<Scalar, 3, 1> lengths;
  for (int i = 0; i < kRodCount; ++i) {
    Eigen::Matrix<Scalar, 3, 1> v = geometry.platform_joints[i];
    v[2] += z;
    lengths[i] = sqrt((R_fixed_platform * v + geometry.central_joint - geometry.base_joints[i]).squaredNorm());
  }
  return lengths;
}

/// Rod lengths of a pose [mm].
template <class Scalar>
Eigen::Matrix<Scalar, 3, 1> rod_lengths(const Geometry<Scalar>& geometry, const Pose<Scalar>& pose) noexcept {
  return rod_lengths(geometry, trig_of(pose), pose.z);
}

/// The joint-to-joint lengths [mm] of the rods when the controller commands `commanded` [mm]:
/// (1 + rod_scale_i) commanded_i + rod_offset_i (the geometry's rod calibration; the identity for
/// an uncalibrated machine).
template <class Scalar>
Eigen::Matrix<Scalar, 3, 1> joint_lengths_of_commanded(const Geometry<Scalar>& geometry,
                                                       const Eigen::Matrix<Scalar, 3, 1>& commanded) noexcept {
  Eigen::Matrix<Scalar, 3, 1> L;
  for (int i = 0; i < kRodCount; ++i)
    L[i] = (constant<Scalar>(1.0) + geometry.rod_scale[i]) * commanded[i] + geometry.rod_offset[i];
  return L;
}

/// The commanded lengths [mm] that give the joint-to-joint lengths `lengths` [mm]: the inverse
/// of `joint_lengths_of_commanded`, (lengths_i - rod_offset_i) / (1 + rod_scale_i).
template <class Scalar>
Eigen::Matrix<Scalar, 3, 1> commanded_of_joint_lengths(const Geometry<Scalar>& geometry,
                                                       const Eigen::Matrix<Scalar, 3, 1>& lengths) noexcept {
  Eigen::Matrix<Scalar, 3, 1> c;
  for (int i = 0; i < kRodCount; ++i)
    c[i] = (lengths[i] - geometry.rod_offset[i]) / (constant<Scalar>(1.0) + geometry.rod_scale[i]);
  return c;
}

/// Per-rod stroke check: stroke_min <= A_i <= stroke_max.
template <class Scalar>
std::array<bool, kRodCount> rods_in_stroke(const Geometry<Scalar>& geometry,
                                           const Eigen::Matrix<Scalar, 3, 1>& lengths) noexcept {
  std::array<bool, kRodCount> in;
  for (int i = 0; i < kRodCount; ++i) {
    in[i] = !(lengths[i] < geometry.stroke_min) && !(lengths[i] > geometry.stroke_max);
  }
  return in;
}

/// The rod equations f_i(alpha, beta, z) = |c + R (p_i + z e3) - b_i|^2 - A_i^2 [mm^2] (the squared
/// form of eqs. 2-4, of which eqs. 7-9 are linear combinations) and their exact Jacobian
/// J_f_pose = d f / d(alpha, beta, z) [mm^2/rad, mm^2/rad, mm].
template <class Scalar>
void rod_equations(const Geometry<Scalar>& geometry, const Pose<Scalar>& pose,
                   const Eigen::Matrix<Scalar, 3, 1>& lengths, Eigen::Matrix<Scalar, 3, 1>& f,
                   Eigen::Matrix<Scalar, 3, 3>& J_f_pose) noexcept {
  const PoseTrig<Scalar> t = trig_of(pose);
  const Eigen::Matrix<Scalar, 3, 3> R = rotation_fixed_platform(t);
  // Derivatives of O_y(beta) O_x(alpha) with respect to alpha and beta (the first columns vanish
  // for alpha and are needed for beta).
  Eigen::Matrix<Scalar, 3, 3> dR_dalpha, dR_dbeta;
  dR_dalpha << Scalar(0), -t.sin_beta * t.cos_alpha, -t.sin_beta * t.sin_alpha,  //
      Scalar(0), -t.sin_alpha, t.cos_alpha,                                      //
      Scalar(0), -t.cos_beta * t.cos_alpha, -t.cos_beta * t.sin_alpha;
  dR_dbeta << -t.sin_beta, -t.cos_beta * t.sin_alpha, t.cos_beta * t.cos_alpha,  //
      Scalar(0), Scalar(0), Scalar(0),                                           //
      -t.cos_beta, t.sin_beta * t.sin_alpha, -t.sin_beta * t.cos_alpha;
  for (int i = 0; i < kRodCount; ++i) {
    Eigen::Matrix<Scalar, 3, 1> v = geometry.platform_joints[i];
    v[2] += pose.z;
    const Eigen::Matrix<Scalar, 3, 1> u = R * v + geometry.central_joint - geometry.base_joints[i];
    f[i] = u.squaredNorm() - lengths[i] * lengths[i];
    J_f_pose(i, 0) = Scalar(2) * u.dot(dR_dalpha * v);
    J_f_pose(i, 1) = Scalar(2) * u.dot(dR_dbeta * v);
    J_f_pose(i, 2) = Scalar(2) * u.dot(R.col(2));
  }
}

/// The rod equations alone, f_i = |c + R (p_i + z e3) - b_i|^2 - A_i^2 [mm^2], for autodiff.
template <class Scalar>
Eigen::Matrix<Scalar, 3, 1> rod_residuals(const Geometry<Scalar>& geometry, const Pose<Scalar>& pose,
                                          const Eigen::Matrix<Scalar, 3, 1>& lengths) noexcept {
  const Eigen::Matrix<Scalar, 3, 3> R = rotation_fixed_platform(trig_of(pose));
  Eigen::Matrix<Scalar, 3, 1> f;
  for (int i = 0; i < kRodCount; ++i) {
    Eigen::Matrix<Scalar, 3, 1> v = geometry.platform_joints[i];
    v[2] += pose.z;
    f[i] = (R * v + geometry.central_joint - geometry.base_joints[i]).squaredNorm() - lengths[i] * lengths[i];
  }
  return f;
}

/// The lever arm [mm] that turns the angle columns of J_f_pose into mm of motion, at shift z
/// [mm]: the farthest of the tool point q + z e3 and the platform joints p_i + z e3 from the
/// rotation centre (platform frame). The one lever of every singularity test (forward
/// kinematics, and each sensitivity route).
template <class Scalar>
double singularity_lever(const Geometry<Scalar>& geometry, double z) noexcept {
  const auto distance = [z](const Eigen::Matrix<Scalar, 3, 1>& v) {
    const double x = value_of(v[0]), y = value_of(v[1]), w = value_of(v[2]) + z;
    return std::sqrt(x * x + y * y + w * w);
  };
  double lever = distance(geometry.tool);
  for (int i = 0; i < kRodCount; ++i) lever = std::max(lever, distance(geometry.platform_joints[i]));
  return lever;
}

/// `singularity_lever` of a circular design: its platform joints lie at radius r in the plane
/// z = 0 of the platform frame, so |p_i + z e3| = sqrt(r^2 + z^2).
inline double singularity_lever(const CircularDesign& design, double z) noexcept {
  const double r = design.platform_radius;
  const double x = design.tool[0], y = design.tool[1], w = design.tool[2] + z;
  return std::max(std::sqrt(x * x + y * y + w * w), std::sqrt(r * r + z * z));
}

/// Conditioning of J_f_pose = d f / d(alpha, beta, z): the Hadamard ratio
/// |det J D| / prod_i |row_i(J D)| in [0, 1] with D = diag(1, 1, lever) putting all three
/// columns in mm^2 per mm of motion (lever [mm] turns an angle into a displacement).
/// 0 at a singular pose, 1 for orthogonal rows; NaN inputs give 0.
template <class Scalar>
double jacobian_hadamard_ratio(const Eigen::Matrix<Scalar, 3, 3>& J_f_pose, double lever) noexcept {
  Eigen::Matrix3d J;
  const double s = lever > 1.0 ? lever : 1.0;
  for (int r = 0; r < 3; ++r) {
    J(r, 0) = value_of(J_f_pose(r, 0));
    J(r, 1) = value_of(J_f_pose(r, 1));
    J(r, 2) = value_of(J_f_pose(r, 2)) * s;
  }
  const double rows = J.row(0).norm() * J.row(1).norm() * J.row(2).norm();
  const double ratio = J.determinant() / rows;
  if (!(ratio - ratio == 0.0) || !(rows > 0.0)) return 0.0;
  return ratio < 0.0 ? -ratio : ratio;
}

}  // namespace tricept
