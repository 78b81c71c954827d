#pragma once
/// \file
/// The full model's sensitivity J_Q_theta = dQ/dtheta (3 x 31) with the derivatives written out
/// (layer 3): the same implicit function theorem as `full_sensitivity_at_pose` (its Jets), here
/// as the linear maps the rod equations are made of, so that any Eigen scalar runs it: a SIMD
/// batch of points (the full model's batch kernel, tricept/uncertainty/full_batch.hpp) and
/// `IntervalJet2` over a box (the certification's general route, tricept/certify/enclosure.hpp).
/// The Jet route stays the reference of the scalar analyses; the two agree to rounding
/// (tests/test_batch.cpp: 1e-12 of the largest |dQ/dtheta| on random general machines).
///
/// With u_i = R (p_i + z e3) + c - b_i and f_i = |u_i|^2 - L_i^2 (L_i = (1 + s_i) c_i + o_i, c_i
/// the commanded length), Q = R (q + z e3) + c:
///   J_f_pose(i, .) = 2 u_i^T (dR/dalpha v_i, dR/dbeta v_i, R e3),   v_i = p_i + z e3,
///   J_Q_pose       = (dR/dalpha w, dR/dbeta w, R e3),                 w   = q + z e3,
///   J_Q_theta      = dQ/dtheta|_pose - K J_f_theta,  K = J_Q_pose J_f_pose^-1,
/// where row i of J_f_theta is -2 u_i over b_i, 2 u_i over c, 2 R^T u_i over p_i, its z
/// component over e, -2 L_i over o_i and -2 L_i c_i over s_i; and dQ/dtheta|_pose is I over c,
/// R over q, R e3 over e. J_f_theta's sparsity is used: column b_i(k) of K J_f_theta is
/// K(:, i) times one number.

#include <Eigen/Core>
#include <Eigen/LU>

#include "tricept/model/geometry.hpp"
#include "tricept/model/parameters.hpp"
#include "tricept/model/pose.hpp"

namespace tricept {

/// The pieces of the implicit function theorem above at one pose, over scalar S.
template <class Scalar>
struct ExplicitSensitivityParts {
  Eigen::Matrix<Scalar, 3, 3> R;         ///< O_y(beta) O_x(alpha), platform to fixed frame
  Eigen::Matrix<Scalar, 3, 3> J_f_pose;  ///< df/d(alpha, beta, z) [mm^2/rad, mm^2/rad, mm]
  Eigen::Matrix<Scalar, 3, 3> K;         ///< J_Q_pose J_f_pose^-1 = dQ/df at fixed theta [mm / mm^2]
  Eigen::Matrix<Scalar, 3, 1> g[kRodCount];  ///< df_i/du_i = 2 u_i [mm]
  Eigen::Matrix<Scalar, 3, 1> h[kRodCount];  ///< df_i/dp_i = 2 R^T u_i [mm]
  Scalar L[kRodCount];                       ///< joint-to-joint lengths L_i [mm] (-df_i/do_i = 2 L_i)
  Scalar Lc[kRodCount];                      ///< L_i c_i, c_i commanded [mm^2] (-df_i/ds_i = 2 L_i c_i)
};

/// The pieces J_Q_theta is made of (above) at the pose, with joint-to-joint lengths `rods` (L_i)
/// and commanded ones `commanded` (c_i) [mm].
template <bool RotationIdentities = false, class Scalar>
void explicit_sensitivity_parts(const Geometry<Scalar>& geometry, const PoseTrig<Scalar>& trig, const Scalar& z,
                                const Eigen::Matrix<Scalar, 3, 1>& rods, const Eigen::Matrix<Scalar, 3, 1>& commanded,
                                ExplicitSensitivityParts<Scalar>& out) noexcept {
  using V3 = Eigen::Matrix<Scalar, 3, 1>;
  const PoseTrig<Scalar>& t = trig;
  const Eigen::Matrix<Scalar, 3, 3> R = rotation_fixed_platform(t);
  // dR/dalpha and dR/dbeta of O_y(beta) O_x(alpha), as in `rod_equations`.
  Eigen::Matrix<Scalar, 3, 3> dR_dalpha, dR_dbeta;
  const Scalar zero(0.0), two(2.0);
  dR_dalpha << zero, -t.sin_beta * t.cos_alpha, -t.sin_beta * t.sin_alpha,  //
      zero, -t.sin_alpha, t.cos_alpha,                                      //
      zero, -t.cos_beta * t.cos_alpha, -t.cos_beta * t.sin_alpha;
  dR_dbeta << -t.sin_beta, -t.cos_beta * t.sin_alpha, t.cos_beta * t.cos_alpha,  //
      zero, zero, zero,                                                           //
      -t.cos_beta, t.sin_beta * t.sin_alpha, -t.sin_beta * t.cos_alpha;
  Eigen::Matrix<Scalar, 3, 3>& J_f_pose = out.J_f_pose;
  for (int i = 0; i < kRodCount; ++i) {
    V3 v = geometry.platform_joints[i];
    v[2] += z;
    if constexpr (RotationIdentities) {
      // u_i = R v_i + a_i with a_i = c - b_i: R^T R = I makes v^T R^T dR v = 0 (R^T dR is
      // skew) and (R v).(R e3) = v_2, so these terms drop out exactly.
      const V3 a = geometry.central_joint - geometry.base_joints[i];
      out.g[i] = two * (R * v + a);
      const V3 a2 = two * a;
      out.h[i] = two * v + R.transpose() * a2;
      J_f_pose(i, 0) = a2.dot(dR_dalpha * v);
      J_f_pose(i, 1) = a2.dot(dR_dbeta * v);
      J_f_pose(i, 2) = two * v[2] + a2.dot(R.col(2));
    } else {
      out.g[i] = two * (R * v + geometry.central_joint - geometry.base_joints[i]);
      out.h[i] = R.transpose() * out.g[i];
      J_f_pose(i, 0) = out.g[i].dot(dR_dalpha * v);
      J_f_pose(i, 1) = out.g[i].dot(dR_dbeta * v);
      J_f_pose(i, 2) = out.g[i].dot(R.col(2));
    }
  }
  V3 w = geometry.tool;
  w[2] += z;
  Eigen::Matrix<Scalar, 3, 3> J_Q_pose;
  J_Q_pose.col(0) = dR_dalpha * w;
  J_Q_pose.col(1) = dR_dbeta * w;
  J_Q_pose.col(2) = R.col(2);
  out.K = J_Q_pose * J_f_pose.inverse();
  out.R = R;
  for (int i = 0; i < kRodCount; ++i) {
    out.L[i] = rods[i];
    out.Lc[i] = rods[i] * commanded[i];
  }
}

/// J_Q_theta [mm per unit of theta_k] and J_f_pose = df/d(alpha, beta, z) [mm^2/rad, mm^2/rad,
/// mm] of `geometry` at the pose (its sines and cosines `trig`, shift z [mm]) where the
/// joint-to-joint lengths are `rods` and the commanded ones `commanded` [mm]. No singularity
/// test (the caller's, on J_f_pose: where it is singular J_Q_theta is not finite). Any scalar
/// with + - * / (double, a SIMD batch, intervals); allocation-free.
///
/// `RotationIdentities` (the certification's form over intervals): with a_i = c - b_i, the terms
/// that R^T R = I makes exactly zero are left out, v_i^T R^T (dR/dalpha) v_i (R^T dR is skew)
/// and the like:
///   J_f_pose(i, .) = 2 a_i^T (dR/dalpha v_i, dR/dbeta v_i, R e3) + (0, 0, 2 v_i,z),
///   h_i = 2 v_i + 2 R^T a_i.
/// The same function wherever sin^2 + cos^2 = 1 holds exactly for `trig` (the inverse
/// kinematics' sines and cosines, `inverse_trig`, do in exact arithmetic); in doubles the two
/// forms differ by rounding. Over a box, interval arithmetic cannot see that those terms cancel
/// (their enclosures are as wide as |v_i|^2 ~ (700 mm)^2 times the angles' ranges): without
/// them the general route's enclosures of U_y over boxes of 1 to 20 mm of the paper's cube were
/// within 1.3 (values) and 1.44 (Taylor remainders) times the closed form's, instead of up to
/// 180 and 3.4 to 2400 times (docs/methods.md, "Certified bounds").
template <bool RotationIdentities = false, class Scalar>
void full_sensitivity_explicit(const Geometry<Scalar>& geometry, const PoseTrig<Scalar>& trig, const Scalar& z,
                               const Eigen::Matrix<Scalar, 3, 1>& rods, const Eigen::Matrix<Scalar, 3, 1>& commanded,
                               Eigen::Matrix<Scalar, 3, kParameterCount>& J_Q_theta,
                               Eigen::Matrix<Scalar, 3, 3>& J_f_pose) noexcept {
  using V3 = Eigen::Matrix<Scalar, 3, 1>;
  ExplicitSensitivityParts<Scalar> parts;
  explicit_sensitivity_parts<RotationIdentities>(geometry, trig, z, rods, commanded, parts);
  const Eigen::Matrix<Scalar, 3, 3>& K = parts.K;
  const Eigen::Matrix<Scalar, 3, 3>& R = parts.R;
  const V3* g = parts.g;
  const V3* h = parts.h;
  const Scalar two(2.0);
  J_f_pose = parts.J_f_pose;
  for (int k = 0; k < 3; ++k) {
    V3 central = V3::Zero();
    central[k] = Scalar(1.0);
    for (int i = 0; i < kRodCount; ++i) {
      J_Q_theta.col(parameter::base_joint(i, k)) = K.col(i) * g[i][k];
      J_Q_theta.col(parameter::platform_joint(i, k)) = -(K.col(i) * h[i][k]);
      central -= K.col(i) * g[i][k];
    }
    J_Q_theta.col(parameter::central_joint(k)) = central;
    J_Q_theta.col(parameter::tool(k)) = R.col(k);
  }
  V3 offset = R.col(2);
  for (int i = 0; i < kRodCount; ++i) {
    offset -= K.col(i) * h[i][2];
    const Scalar L2 = two * rods[i];
    J_Q_theta.col(parameter::rod_offset(i)) = K.col(i) * L2;
    J_Q_theta.col(parameter::rod_scale(i)) = K.col(i) * (L2 * commanded[i]);
  }
  J_Q_theta.col(parameter::platform_offset) = offset;
}

/// J_Q_theta f for a constant direction f in theta given by its nonzeros (pairs of a parameter
/// index and a value), without J_Q_theta: dQ/dtheta|_pose f - K (J_f_theta f), with row i of
/// J_f_theta f the 12 nonzeros of J_f_theta's row i against f, so that K multiplies the sum once
/// (over intervals the product of K by each column and their sum would count K's width once a
/// term). The same function as `full_sensitivity_explicit`'s J_Q_theta times f; in doubles equal
/// to rounding.
template <class Scalar, class Nonzeros>
Eigen::Matrix<Scalar, 3, 1> explicit_sensitivity_times(const ExplicitSensitivityParts<Scalar>& parts, const Nonzeros& f) noexcept {
  using V3 = Eigen::Matrix<Scalar, 3, 1>;
  V3 direct = V3::Zero();
  Scalar s[kRodCount] = {Scalar(0.0), Scalar(0.0), Scalar(0.0)};
  for (const auto& [p, x] : f) {
    if (p < parameter::platform_joint(0, 0)) {
      const int i = p / 3, k = p % 3;
      s[i] += parts.g[i][k] * x;
    } else if (p < parameter::central_joint(0)) {
      const int i = (p - parameter::platform_joint(0, 0)) / 3, k = (p - parameter::platform_joint(0, 0)) % 3;
      s[i] -= parts.h[i][k] * x;
    } else if (p < parameter::platform_offset) {
      const int k = p - parameter::central_joint(0);
      direct[k] += Scalar(x);
      for (int i = 0; i < kRodCount; ++i) s[i] -= parts.g[i][k] * x;
    } else if (p == parameter::platform_offset) {
      // Exactly zero: e moves p_i and q along e3 as z does, so df/de = J_f_pose's z column and
      // dQ/de|_pose = J_Q_pose's, and K cancels them (the forward kinematics absorbs e into z).
      continue;
    } else if (p < parameter::rod_offset(0)) {
      for (int r = 0; r < 3; ++r) direct[r] += parts.R(r, p - parameter::tool(0)) * x;
    } else if (p < parameter::rod_scale(0)) {
      s[p - parameter::rod_offset(0)] += parts.L[p - parameter::rod_offset(0)] * (2.0 * x);
    } else {
      s[p - parameter::rod_scale(0)] += parts.Lc[p - parameter::rod_scale(0)] * (2.0 * x);
    }
  }
  return direct + parts.K.col(0) * s[0] + parts.K.col(1) * s[1] + parts.K.col(2) * s[2];
}

}  // namespace tricept
