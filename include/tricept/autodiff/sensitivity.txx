#pragma once
/// \file
/// Definitions of `tricept/autodiff/sensitivity.hpp` (the Jet code): included by that header in
/// header-only mode, compiled once by src/lib/sensitivity.cpp in compiled mode.

#include <Eigen/LU>

#include "tricept/autodiff/jet.hpp"
#include "tricept/autodiff/seed.hpp"
#include "tricept/autodiff/sensitivity.hpp"
#include "tricept/kinematics/inverse.hpp"
#include "tricept/kinematics/rods.hpp"

namespace tricept {

TRICEPT_INLINE Sensitivity sensitivity_autodiff(const CircularDesign& design, const Pose<double>& pose,
                                                const Eigen::Vector3d& rods, double singular_ratio) noexcept {
  using Jet8 = ceres::Jet<double, 8>;
  using Jet3 = ceres::Jet<double, 3>;
  Sensitivity out;
  // Variables: 0-2 the pose (alpha, beta, z), 3-5 the rods, 6 r, 7 R.
  const Pose<Jet8> pose_j{seed<Jet8>(pose.alpha, 0), seed<Jet8>(pose.beta, 1), seed<Jet8>(pose.z, 2)};
  const Eigen::Matrix<Jet8, 3, 1> rods_j(seed<Jet8>(rods[0], 3), seed<Jet8>(rods[1], 4), seed<Jet8>(rods[2], 5));
  const Geometry<Jet8> geometry_j =
      make_geometry<Jet8>(design, seed<Jet8>(design.base_radius, 7), seed<Jet8>(design.platform_radius, 6));
  const Eigen::Matrix<Jet8, 3, 1> f = rod_residuals(geometry_j, pose_j, rods_j);
  const Eigen::Matrix3d J_f_pose = jacobian_of<3>(f, 0);
  const Eigen::Matrix<double, 3, 5> J_f_x = jacobian_of<5>(f, 3);
  const double lever = singularity_lever(design, pose.z);
  if (!(jacobian_hadamard_ratio(J_f_pose, lever) > singular_ratio)) {
    out.status = Status::singular;
    return out;
  }
  const Eigen::Matrix<double, 3, 5> J_pose_x = -(J_f_pose.inverse() * J_f_x);

  const Pose<Jet3> pose_q{seed<Jet3>(pose.alpha, 0), seed<Jet3>(pose.beta, 1), seed<Jet3>(pose.z, 2)};
  const Eigen::Matrix<Jet3, 3, 1> Q = end_point(pose_q, design.tool.cast<Jet3>().eval());
  const Eigen::Matrix3d J_Q_pose = jacobian_of<3>(Q);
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

TRICEPT_INLINE Sensitivity sensitivity_at_point(const CircularDesign& design, const Eigen::Vector3d& Q) noexcept {
  const InverseResult<double> ik = inverse_kinematics(make_geometry(design), Q);
  if (!has_pose(ik.status)) {
    Sensitivity out;
    out.status = ik.status;
    return out;
  }
  Sensitivity s = sensitivity_autodiff(design, ik.pose, ik.rods);
  if (s.status == Status::ok) s.status = ik.status;
  return s;
}

}  // namespace tricept
