#pragma once
/// \file
/// Route 1 to the sensitivity matrix: the paper's closed-form matrices W_3x3, W_3x5 (eqs. 10-12),
/// F_3x3, G_3x3 (eqs. 15-19) and A = (-F^-1 G)(-W_3x3^-1 W_3x5) (eq. 20). Holds only for the
/// paper's circular design with joint angles 0, +120, -120 deg.

#include <cmath>

#include <Eigen/Core>
#include <Eigen/LU>

#include "tricept/kinematics/rods.hpp"
#include "tricept/model/geometry.hpp"
#include "tricept/model/pose.hpp"
#include "tricept/uncertainty/sensitivity.hpp"

namespace tricept {

/// W_3x3 = dL/d(alpha, beta, z) of the left sides L_1..L_3 of eqs. (7)-(9), as printed.
inline Eigen::Matrix3d paper_W3x3(double R, double r, const PoseTrig<double>& t, double z) noexcept {
  const double sa = t.sin_alpha, ca = t.cos_alpha, sb = t.sin_beta, cb = t.cos_beta;
  Eigen::Matrix3d W;
  W << r * R * sa, r * R * sb, 2.0 * z,                                   //
      R * ca * (2.0 * z + r * sb), r * R * sa * cb, 2.0 * R * sa,          //
      R * sa * (r - 2.0 * z * sb), R * (2.0 * z * ca * cb - r * sb), 2.0 * R * ca * sb;
  return W;
}

/// W_3x5 = dL/d(A_0, A_1, A_-1, r, R) of eqs. (7)-(9), as printed (third column d/dA_-1).
inline Eigen::Matrix<double, 3, 5> paper_W3x5(double R, double r, const PoseTrig<double>& t, double z,
                                              const Eigen::Vector3d& rods) noexcept {
  const double sa = t.sin_alpha, ca = t.cos_alpha, sb = t.sin_beta, cb = t.cos_beta;
  const double s3 = std::sqrt(3.0);
  const double A0 = rods[0], A1 = rods[1], Am1 = rods[2];
  Eigen::Matrix<double, 3, 5> W;
  W << -2.0 * A0 / 3.0, -2.0 * A1 / 3.0, -2.0 * Am1 / 3.0, 2.0 * r - R * (ca + cb), 2.0 * R - r * (ca + cb),  //
      0.0, 2.0 * A1 / s3, -2.0 * Am1 / s3, R * sa * sb, sa * (2.0 * z + r * sb),                           //
      4.0 * A0 / 3.0, -2.0 * A1 / 3.0, -2.0 * Am1 / 3.0, R * (-ca + cb), r * cb + ca * (-r + 2.0 * z * sb);
  return W;
}

/// F_3x3 = dH/dQ of eqs. (15)-(17) (eq. 18).
inline Eigen::Matrix3d paper_F(const PoseTrig<double>& t) noexcept {
  Eigen::Matrix3d F;
  F << t.cos_beta, 0.0, -t.sin_beta,  //
      0.0, -1.0, 0.0,                 //
      t.sin_beta, 0.0, t.cos_beta;
  return F;
}

/// G_3x3 = dH/d(alpha, beta, z) of eqs. (15)-(17) (eq. 19), at the end point Q [mm].
inline Eigen::Matrix3d paper_G(const PoseTrig<double>& t, double z, const Eigen::Vector3d& tool,
                               const Eigen::Vector3d& Q) noexcept {
  const double sa = t.sin_alpha, ca = t.cos_alpha, sb = t.sin_beta, cb = t.cos_beta;
  const double w = tool[2] + z;
  Eigen::Matrix3d G;
  G << 0.0, -Q[0] * sb - Q[2] * cb, 0.0,                     //
      w * ca - tool[1] * sa, 0.0, sa,                        //
      tool[1] * ca + w * sa, Q[0] * cb - Q[2] * sb, -ca;
  return G;
}

/// Eq. (20): A = M_3x3 M_3x5 with M_3x3 = -F^-1 G and M_3x5 = -W_3x3^-1 W_3x5, at the pose of a
/// circular design with the paper's joint angles (else `Status::invalid_input`). `rods` are the
/// pose's lengths A_0, A_1, A_-1 [mm]. `Status::singular` when W_3x3 is singular (Hadamard
/// ratio below `singular_ratio`, as in the forward kinematics).
inline Sensitivity sensitivity_paper(const CircularDesign& design, const Pose<double>& pose,
                                     const Eigen::Vector3d& rods, double singular_ratio = 1e-12) noexcept {
  Sensitivity out;
  if (!has_paper_joint_angles(design)) return out;
  const PoseTrig<double> t = trig_of(pose);
  const double R = design.base_radius, r = design.platform_radius;
  const Eigen::Matrix3d W33 = paper_W3x3(R, r, t, pose.z);
  const double lever = std::abs(pose.z) + r;
  if (!(jacobian_hadamard_ratio(W33, lever) > singular_ratio)) {
    out.status = Status::singular;
    return out;
  }
  const Eigen::Matrix<double, 3, 5> J_pose_x = -(W33.inverse() * paper_W3x5(R, r, t, pose.z, rods));
  const Eigen::Vector3d Q = end_point(pose, design.tool);
  const Eigen::Matrix3d J_Q_pose = -(paper_F(t).inverse() * paper_G(t, pose.z, design.tool, Q));
  out.J_Q_x = J_Q_pose * J_pose_x;
  out.status = Status::ok;
  return out;
}

}  // namespace tricept
