#pragma once
/// \file
/// Route 2 to the sensitivity matrix: Ceres autodiff (`ceres::Jet`) of the general rod equations
/// and of eq. (1), with the implicit function theorem. This route does not use the paper's
/// matrices and holds for any joint angles; later models extend its parameter vector.

#include <Eigen/Core>
#include <Eigen/LU>

#include "tricept/autodiff/jet.hpp"
#include "tricept/kinematics/inverse.hpp"
#include "tricept/kinematics/rods.hpp"
#include "tricept/model/geometry.hpp"
#include "tricept/model/pose.hpp"
#include "tricept/uncertainty/sensitivity.hpp"

namespace tricept {

/// A = J_Q_x by the implicit function theorem on f(pose, x) = 0, the squared rod equations
/// with x = (A_0, A_1, A_-1, r, R):
///   J_pose_x = -J_f_pose^-1 J_f_x,   J_Q_x = J_Q_pose J_pose_x,
/// where J_f_pose, J_f_x come from one `ceres::Jet<double, 8>` pass over
/// (alpha, beta, z, A_0, A_1, A_-1, r, R) and J_Q_pose from a `Jet<double, 3>` pass of eq. (1).
/// `rods` are the pose's lengths [mm]. `Status::singular` as in the forward kinematics.
inline Sensitivity sensitivity_autodiff(const CircularDesign& design, const Pose<double>& pose,
                                        const Eigen::Vector3d& rods, double singular_ratio = 1e-12) noexcept {
  using Jet8 = ceres::Jet<double, 8>;
  using Jet3 = ceres::Jet<double, 3>;
  Sensitivity out;
  const Pose<Jet8> pose_j{Jet8(pose.alpha, 0), Jet8(pose.beta, 1), Jet8(pose.z, 2)};
  const Eigen::Matrix<Jet8, 3, 1> rods_j(Jet8(rods[0], 3), Jet8(rods[1], 4), Jet8(rods[2], 5));
  const Geometry<Jet8> geometry_j =
      make_geometry<Jet8>(design, Jet8(design.base_radius, 7), Jet8(design.platform_radius, 6));
  const Eigen::Matrix<Jet8, 3, 1> f = rod_residuals(geometry_j, pose_j, rods_j);
  Eigen::Matrix3d J_f_pose;
  Eigen::Matrix<double, 3, 5> J_f_x;
  for (int i = 0; i < 3; ++i) {
    J_f_pose.row(i) = f[i].v.template head<3>().transpose();
    J_f_x.row(i) = f[i].v.template tail<5>().transpose();
  }
  const double lever = (design.tool + Eigen::Vector3d(0, 0, pose.z)).norm() + design.platform_radius;
  if (!(jacobian_hadamard_ratio(J_f_pose, lever) > singular_ratio)) {
    out.status = Status::singular;
    return out;
  }
  const Eigen::Matrix<double, 3, 5> J_pose_x = -(J_f_pose.inverse() * J_f_x);

  const Pose<Jet3> pose_q{Jet3(pose.alpha, 0), Jet3(pose.beta, 1), Jet3(pose.z, 2)};
  const Eigen::Matrix<Jet3, 3, 1> Q = end_point(pose_q, design.tool.cast<Jet3>().eval());
  Eigen::Matrix3d J_Q_pose;
  for (int i = 0; i < 3; ++i) J_Q_pose.row(i) = Q[i].v.transpose();
  out.J_Q_x = J_Q_pose * J_pose_x;
  if (!out.J_Q_x.allFinite()) {  // overflow of absurd magnitudes: a status, never a NaN
    out.J_Q_x.setZero();
    out.status = Status::invalid_input;
    return out;
  }
  out.status = Status::ok;
  finish_sensitivity(out);
  return out;
}

/// Sensitivity at an end point Q [mm]: inverse kinematics, then `sensitivity_autodiff`.
/// The status is the inverse kinematics' when that fails (an out-of-stroke point still gets
/// its sensitivity, with `Status::out_of_stroke`).
inline Sensitivity sensitivity_at_point(const CircularDesign& design, const Eigen::Vector3d& Q) noexcept {
  const InverseResult<double> ik = inverse_kinematics(make_geometry(design), Q);
  if (ik.status != Status::ok && ik.status != Status::out_of_stroke) {
    Sensitivity out;
    out.status = ik.status;
    return out;
  }
  Sensitivity s = sensitivity_autodiff(design, ik.pose, ik.rods);
  if (s.status == Status::ok) s.status = ik.status;
  return s;
}

}  // namespace tricept
