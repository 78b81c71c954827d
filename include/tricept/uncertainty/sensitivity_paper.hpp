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
template <class Scalar>
Eigen::Matrix<Scalar, 3, 3> paper_W3x3(double R, double r, const PoseTrig<Scalar>& t, const Scalar& z) noexcept {
  const Scalar &sa = t.sin_alpha, &ca = t.cos_alpha, &sb = t.sin_beta, &cb = t.cos_beta;
  const Scalar two(2);
  Eigen::Matrix<Scalar, 3, 3> W;
  W << r * R * sa, r * R * sb, two * z,                              //
      R * ca * (two * z + r * sb), r * R * sa * cb, two * R * sa,     //
      R * sa * (r - two * z * sb), R * (two * z * ca * cb - r * sb), two * R * ca * sb;
  return W;
}

/// W_3x5 = dL/d(A_0, A_1, A_-1, r, R) of eqs. (7)-(9), as printed (third column d/dA_-1).
template <class Scalar>
Eigen::Matrix<Scalar, 3, 5> paper_W3x5(double R, double r, const PoseTrig<Scalar>& t, const Scalar& z,
                                       const Eigen::Matrix<Scalar, 3, 1>& rods) noexcept {
  const Scalar &sa = t.sin_alpha, &ca = t.cos_alpha, &sb = t.sin_beta, &cb = t.cos_beta;
  const double s3 = std::sqrt(3.0);
  const Scalar &A0 = rods[0], &A1 = rods[1], &Am1 = rods[2];
  const Scalar two(2);
  Eigen::Matrix<Scalar, 3, 5> W;
  W << -2.0 * A0 / 3.0, -2.0 * A1 / 3.0, -2.0 * Am1 / 3.0, 2.0 * r - R * (ca + cb), 2.0 * R - r * (ca + cb),  //
      Scalar(0), 2.0 * A1 / s3, -2.0 * Am1 / s3, R * sa * sb, sa * (two * z + r * sb),                      //
      4.0 * A0 / 3.0, -2.0 * A1 / 3.0, -2.0 * Am1 / 3.0, R * (cb - ca), r * cb + ca * (two * z * sb - r);
  return W;
}

/// F_3x3 = dH/dQ of eqs. (15)-(17) (eq. 18).
template <class Scalar>
Eigen::Matrix<Scalar, 3, 3> paper_F(const PoseTrig<Scalar>& t) noexcept {
  Eigen::Matrix<Scalar, 3, 3> F;
  F << t.cos_beta, Scalar(0), -t.sin_beta,  //
      Scalar(0), Scalar(-1), Scalar(0),     //
      t.sin_beta, Scalar(0), t.cos_beta;
  return F;
}

/// G_3x3 = dH/d(alpha, beta, z) of eqs. (15)-(17) (eq. 19), at the end point Q [mm].
template <class Scalar>
Eigen::Matrix<Scalar, 3, 3> paper_G(const PoseTrig<Scalar>& t, const Scalar& z, const Eigen::Vector3d& tool,
                                    const Eigen::Matrix<Scalar, 3, 1>& Q) noexcept {
  const Scalar &sa = t.sin_alpha, &ca = t.cos_alpha, &sb = t.sin_beta, &cb = t.cos_beta;
  const Scalar w = z + tool[2];
  Eigen::Matrix<Scalar, 3, 3> G;
  G << Scalar(0), -Q[0] * sb - Q[2] * cb, Scalar(0),   //
      w * ca - tool[1] * sa, Scalar(0), sa,            //
      tool[1] * ca + w * sa, Q[0] * cb - Q[2] * sb, -ca;
  return G;
}

/// Eq. (20) without checks, for any scalar (a `Jet` seeded on z gives dA/dz along a ray):
/// A = (-F^-1 G)(-W_3x3^-1 W_3x5) at pose (trig, z) with rod lengths `rods` [mm].
/// `W33` is paper_W3x3 at that pose, when the caller already has it.
template <class Scalar>
Eigen::Matrix<Scalar, 3, 5> paper_sensitivity_matrix(const CircularDesign& design, const PoseTrig<Scalar>& t,
                                                     const Scalar& z, const Eigen::Matrix<Scalar, 3, 1>& rods,
                                                     const Eigen::Matrix<Scalar, 3, 3>& W33) noexcept {
  const double R = design.base_radius, r = design.platform_radius;
  const Eigen::Matrix<Scalar, 3, 5> J_pose_x = -(W33.inverse() * paper_W3x5(R, r, t, z, rods));
  Eigen::Matrix<Scalar, 3, 1> v = design.tool.template cast<Scalar>();
  v[2] += z;
  const Eigen::Matrix<Scalar, 3, 1> Q = rotation_fixed_platform(t) * v;
  const Eigen::Matrix<Scalar, 3, 3> J_Q_pose = -(paper_F(t).inverse() * paper_G(t, z, design.tool, Q));
  return J_Q_pose * J_pose_x;
}

/// Eq. (20) without checks, computing W_3x3 itself.
template <class Scalar>
Eigen::Matrix<Scalar, 3, 5> paper_sensitivity_matrix(const CircularDesign& design, const PoseTrig<Scalar>& t,
                                                     const Scalar& z, const Eigen::Matrix<Scalar, 3, 1>& rods) noexcept {
  return paper_sensitivity_matrix(design, t, z, rods, paper_W3x3(design.base_radius, design.platform_radius, t, z));
}

/// Eq. (20): A = M_3x3 M_3x5 with M_3x3 = -F^-1 G and M_3x5 = -W_3x3^-1 W_3x5, at the pose of a
/// circular design with the paper's joint angles (else `Status::invalid_input`). `rods` are the
/// pose's lengths A_0, A_1, A_-1 [mm]. `Status::singular` when W_3x3 is singular (Hadamard
/// ratio below `singular_ratio`, as in the forward kinematics). With `check_condition` (the
/// default) the condition number kappa is computed and a pose beyond kMaxCondition refused as
/// `ill_conditioned`; without, `condition` is 0 (not computed), and the call costs about half
/// (docs/benchmarks.md): for a controller that has checked the workspace already.
inline Sensitivity sensitivity_paper(const CircularDesign& design, const Pose<double>& pose,
                                     const Eigen::Vector3d& rods, double singular_ratio = 1e-12,
                                     bool check_condition = true) noexcept {
  Sensitivity out;
  if (!has_paper_joint_angles(design)) return out;
  const PoseTrig<double> t = trig_of(pose);
  const Eigen::Matrix3d W33 = paper_W3x3(design.base_radius, design.platform_radius, t, pose.z);
  const double lever = singularity_lever(design, pose.z);
  if (!(jacobian_hadamard_ratio(W33, lever) > singular_ratio)) {
    out.status = Status::singular;
    return out;
  }
  out.J_Q_x = paper_sensitivity_matrix(design, t, pose.z, rods, W33);
  if (!out.J_Q_x.allFinite()) {  // overflow of absurd magnitudes: a status, never a NaN
    out.J_Q_x.setZero();
    return out;
  }
  out.status = Status::ok;
  if (check_condition) finish_sensitivity(out);
  return out;
}

}  // namespace tricept
