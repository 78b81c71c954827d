#pragma once
/// \file
/// The stiffness of the machine at a pose (the paper's second kind of error, "elasticity of joints
/// ... flexures caused by the own weights ... or by an external load"; issue 53): the virtual-joint
/// (lumped spring) model of parallel machines (Pashkevich, Chablat, Wenger; Klimchik et al.) for
/// the Tricept's architecture, linear at the commanded pose.
///
/// - The platform is rigid; its small displacement is xi = (dP0, dtheta): dP0 [mm] of its frame's
///   origin P0 = c + R z e3 on the central rod, dtheta [rad] its rotation, both in the fixed frame.
/// - A driven rod is an axial spring between its base joint b_i and its platform joint
///   P0 + R p_i, free of moments: compliance 1/k_drive + l_i/(E A) (the drive in series with the
///   tube; l_i its joint-to-joint length at the pose) [mm/N].
/// - The central rod slides in a guide held by the central universal joint (free to tilt, its
///   torsion held) and is clamped to the platform: over its free length L = |P0 - c| = z it resists
///   the platform's rotation away from the rigid orientation of its chord c -> P0, bending about the
///   platform's x and y axes with 3 E I / L (pinned at the joint, clamped at the platform), torsion
///   about its z axis with G J / L [N mm/rad]. The chord's rigid orientation is the universal
///   joint's: R = O_y(beta) O_x(alpha) of the chord's angles (model/pose.hpp).
/// - K = sum_i k_i J_i^T J_i + J_c^T diag(k_b, k_b, k_t) J_c (6x6, N/mm and N mm/rad), J_i = d l_i /
///   d xi, J_c the relative rotation's derivative: every spring at rest at the commanded pose, so
///   the elastic stiffness is the whole of it (the loads' geometric stiffness is left out).
/// - At the tool point Q = P0 + R q: dQ = G xi with G = [I, -[R q]x]; a force F there is the
///   generalized force G^T F. The translational compliance C = G K^-1 G^T [mm/N] (the platform
///   free to rotate).

#include <array>
#include <cmath>

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/Eigenvalues>

#include "tricept/kinematics/inverse.hpp"
#include "tricept/kinematics/status.hpp"
#include "tricept/model/geometry.hpp"
#include "tricept/model/pose.hpp"
#include "tricept/stiffness/parameters.hpp"

namespace tricept {

/// The stiffness at one pose.
struct PoseStiffness {
  Status status = Status::invalid_input;
  Eigen::Matrix<double, 6, 6> K_xi = Eigen::Matrix<double, 6, 6>::Zero();  ///< of the platform, xi = (dP0, dtheta)
  Eigen::Matrix<double, 3, 6> G_tool_xi = Eigen::Matrix<double, 3, 6>::Zero();  ///< dQ = G xi
  Eigen::Matrix<double, 6, 6> compliance_xi = Eigen::Matrix<double, 6, 6>::Zero();  ///< K^-1 of the platform
  Eigen::Matrix3d compliance = Eigen::Matrix3d::Zero();  ///< C = G K^-1 G^T at the tool point [mm/N]
  Eigen::Vector3d rod_stiffness = Eigen::Vector3d::Zero();  ///< k_i [N/mm]
  Eigen::Vector3d rod_length = Eigen::Vector3d::Zero();     ///< l_i, joint to joint at the pose [mm]
  std::array<Eigen::Matrix<double, 1, 6>, kRodCount> J_rod_xi{};  ///< d l_i / d xi
  Eigen::Vector3d rod_direction[kRodCount];  ///< a_i, base to platform joint
  /// d phi / d xi: the platform's rotation relative to its chord's (bending x, y; torsion z), in
  /// the platform's axes [rad per mm, rad per rad]
  Eigen::Matrix<double, 3, 6> J_central_xi = Eigen::Matrix<double, 3, 6>::Zero();
  Eigen::Vector3d central_stiffness = Eigen::Vector3d::Zero();  ///< (k_b, k_b, k_t) [N mm/rad]
  double central_length = 0.0;  ///< L = |P0 - c| [mm]
  Eigen::Vector3d P0 = Eigen::Vector3d::Zero();  ///< the platform frame's origin [mm]
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
};

/// The stiffness at the pose that reaches Q (the nominal inverse kinematics); a pose the IK does
/// not give, or a central rod too short or nearly horizontal (its chord's angles undetermined),
/// is its status (no stiffness).
inline PoseStiffness pose_stiffness(const Geometry<double>& g, const StiffnessParameters& s, const Eigen::Vector3d& Q) noexcept {
  PoseStiffness out;
  const InverseResult<double> ik = inverse_kinematics(g, Q);
  if (!has_pose(ik.status)) {
    out.status = ik.status;
    return out;
  }
  const Pose<double>& pose = ik.pose;
  const PoseTrig<double>& t = ik.trig;
  const Eigen::Matrix3d R = rotation_fixed_platform(t);
  const Eigen::Vector3d P0 = g.central_joint + R.col(2) * pose.z;
  out.P0 = P0;
  out.R = R;
  const auto cross = [](const Eigen::Vector3d& v) {
    Eigen::Matrix3d m;
    m << 0, -v[2], v[1], v[2], 0, -v[0], -v[1], v[0], 0;
    return m;
  };
  Eigen::Matrix<double, 6, 6> K = Eigen::Matrix<double, 6, 6>::Zero();
  for (int i = 0; i < kRodCount; ++i) {
    const Eigen::Vector3d r_i = R * g.platform_joints[i];
    const Eigen::Vector3d d_i = P0 + r_i - g.base_joints[i];
    const double l = d_i.norm();
    const Eigen::Vector3d a = d_i / l;
    const double k = 1.0 / (1.0 / s.drive[i] + l / (s.rod_E[i] * s.rod_A[i]));
    Eigen::Matrix<double, 1, 6> J;
    J << a.transpose(), r_i.cross(a).transpose();  // a . (dtheta x r) = dtheta . (r x a)
    K += k * J.transpose() * J;
    out.rod_stiffness[i] = k;
    out.rod_length[i] = l;
    out.J_rod_xi[static_cast<std::size_t>(i)] = J;
    out.rod_direction[i] = a;
  }
  // The central rod: its chord d = (P0 - c) / L; the guide's rotation omega_g for a change of d
  // (the universal joint's angles), the platform's relative rotation phi = R^T (dtheta - omega_g).
  const double L = pose.z;
  if (!(L > 0.0) || std::abs(t.cos_alpha) < 1e-9) {
    out.status = Status::singular;
    return out;
  }
  Eigen::Matrix<double, 3, 2> D;  // [dd/dalpha, dd/dbeta]
  D.col(0) << -t.sin_beta * t.sin_alpha, t.cos_alpha, -t.sin_alpha * t.cos_beta;
  D.col(1) << t.cos_beta * t.cos_alpha, 0.0, -t.cos_alpha * t.sin_beta;
  const Eigen::Vector3d d = R.col(2);
  const Eigen::Matrix3d dd_dP0 = (Eigen::Matrix3d::Identity() - d * d.transpose()) / L;
  // (dalpha, dbeta) = D^+ dd: D's columns span the tangent plane of d.
  const Eigen::Matrix<double, 2, 3> angles_dP0 = (D.transpose() * D).ldlt().solve(D.transpose()) * dd_dP0;
  // R = Ry(beta) Rx(-alpha) as printed: omega = e_y dbeta - Ry(beta) e_x dalpha.
  const Eigen::Vector3d e_y(0, 1, 0);
  const Eigen::Vector3d Ry_ex(t.cos_beta, 0.0, -t.sin_beta);
  const Eigen::Matrix3d omega_dP0 = e_y * angles_dP0.row(1) - Ry_ex * angles_dP0.row(0);
  Eigen::Matrix<double, 3, 6> Jc;
  Jc << -R.transpose() * omega_dP0, R.transpose();
  const double kb = 3.0 * s.central_E * s.central_I / L, kt = s.central_G * s.central_J / L;
  const Eigen::Vector3d kc(kb, kb, kt);
  K += Jc.transpose() * kc.asDiagonal() * Jc;
  out.J_central_xi = Jc;
  out.central_stiffness = kc;
  out.central_length = L;
  out.K_xi = 0.5 * (K + K.transpose());
  const Eigen::Vector3d r = R * g.tool;
  out.G_tool_xi << Eigen::Matrix3d::Identity(), -cross(r);
  const Eigen::LDLT<Eigen::Matrix<double, 6, 6>> f(out.K_xi);
  if (f.info() != Eigen::Success || !f.isPositive()) {
    out.status = Status::singular;
    return out;
  }
  out.compliance_xi = f.solve(Eigen::Matrix<double, 6, 6>::Identity());
  out.compliance_xi = 0.5 * (out.compliance_xi + out.compliance_xi.transpose());
  out.compliance = out.G_tool_xi * out.compliance_xi * out.G_tool_xi.transpose();
  out.status = ik.status;
  return out;
}

/// The generalized force of a force F [N] at the point P0 + r of the platform (r in the fixed
/// frame, from P0): (F, r x F).
inline Eigen::Matrix<double, 6, 1> platform_wrench(const Eigen::Vector3d& r, const Eigen::Vector3d& F) noexcept {
  Eigen::Matrix<double, 6, 1> w;
  w << F, r.cross(F);
  return w;
}

}  // namespace tricept
