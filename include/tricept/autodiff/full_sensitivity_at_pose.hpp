#pragma once
/// \file
/// The full model's sensitivity over any scalar (double, Jets, intervals): the template that
/// `tricept/autodiff/full_sensitivity.hpp` (double), the sweep (d/dz) and the certification
/// (boxes) instantiate. Sensitivity of the end point to every deviation of the full geometric
/// error model (`tricept/model/parameters.hpp`), by Ceres autodiff of the general rod equations
/// and of eq. (1) with the implicit function theorem: one `Jet<T, 3>` pass over the pose, and over
/// theta a `Jet<T, 4>` per rod in (u, L), whose linear maps from theta the chain rule applies,
/// and a `Jet<T, 7>` for Q. T is double, or a Jet itself (the sweep takes
/// d/dz of the whole matrix with T = Jet<double, 1>).

#include <array>
#include <cmath>
#include <type_traits>

#include <Eigen/Core>
#include <Eigen/LU>
#include <Eigen/Eigenvalues>

#include "tricept/autodiff/jet.hpp"
#include "tricept/autodiff/seed.hpp"
#include "tricept/kinematics/inverse.hpp"
#include "tricept/kinematics/rods.hpp"
#include "tricept/kinematics/status.hpp"
#include "tricept/model/geometry.hpp"
#include "tricept/model/parameters.hpp"
#include "tricept/model/pose.hpp"

namespace tricept {

namespace detail {

/// A double matrix as constants of scalar S (also nested Jets, which `cast` cannot build).
template <class S, class Derived>
auto constants(const Eigen::MatrixBase<Derived>& m) {
  return m.unaryExpr([](double x) { return constant<S>(x); }).eval();
}

/// The machine's vectors with scalar S: b_i, p_i, c, q (not a `Geometry`, whose defaults nested
/// Jets cannot build).
template <class S>
struct MachineVectors {
  std::array<Eigen::Matrix<S, 3, 1>, kRodCount> base, platform;
  Eigen::Matrix<S, 3, 1> central, tool;
};

/// f_i = |c + R (p_i + z e3) - b_i|^2 - L_i^2 [mm^2] and Q = c + R (q + z e3) [mm], for a rotation
/// R whose scalar may be simpler than S (a constant R in the theta pass).
template <class S, class Rot>
void residuals_and_end_point(const MachineVectors<S>& m, const Rot& R, const S& z, const Eigen::Matrix<S, 3, 1>& L,
                             Eigen::Matrix<S, 3, 1>& f, Eigen::Matrix<S, 3, 1>& Q) noexcept {
  // Written out: Eigen's reductions need Scalar(0), which nested Jets cannot build.
  const auto rotate = [&](const Eigen::Matrix<S, 3, 1>& v, int r) { return R(r, 0) * v[0] + R(r, 1) * v[1] + R(r, 2) * v[2]; };
  for (int i = 0; i < kRodCount; ++i) {
    Eigen::Matrix<S, 3, 1> v = m.platform[i];
    v[2] += z;
    Eigen::Matrix<S, 3, 1> u;
    for (int r = 0; r < 3; ++r) u[r] = rotate(v, r) + m.central[r] - m.base[i][r];
    f[i] = u[0] * u[0] + u[1] * u[1] + u[2] * u[2] - L[i] * L[i];
  }
  Eigen::Matrix<S, 3, 1> v = m.tool;
  v[2] += z;
  for (int r = 0; r < 3; ++r) Q[r] = rotate(v, r) + m.central[r];
}

/// True for double and Jets of doubles (of any depth): the scalars of the double routes.
template <class T>
inline constexpr bool over_doubles = std::is_same_v<T, double>;
template <class T, int N>
inline constexpr bool over_doubles<ceres::Jet<T, N>> = over_doubles<T>;

}  // namespace detail

/// J_Q_theta = dQ/dtheta [mm per unit of theta_k] at the nominal pose (angles by their sines and
/// cosines `trig`, shift z) with the nominal rod lengths `rods` the controller commands there:
///   J_pose_theta = -J_f_pose^-1 J_f_theta,  J_Q_theta = dQ/dtheta|_pose + J_Q_pose J_pose_theta.
/// Returns `ok`, or `singular` when the Hadamard ratio of J_f_pose (columns scaled by the lever
/// arm) is at most `singular_ratio` (as in the forward kinematics). `J_f_pose_out`, when given,
/// receives J_f_pose = df/d(alpha, beta, z). Allocation-free.
template <class T, class Tr = double>
Status full_sensitivity_at_pose(const Geometry<double>& nominal, const PoseTrig<Tr>& trig, const T& z,
                                const Eigen::Matrix<T, 3, 1>& rods, Eigen::Matrix<T, 3, kParameterCount>& J_Q_theta,
                                double singular_ratio = 1e-12, Eigen::Matrix<T, 3, 3>* J_f_pose_out = nullptr) noexcept {
  using J3 = ceres::Jet<T, 3>;
  // The trig may be doubles (a fixed ray) or of the scalar T itself (intervals over a box).
  const auto lift = [](const Tr& x) -> T {
    if constexpr (std::is_same_v<Tr, double>) {
      return constant<T>(x);
    } else {
      return x;
    }
  };
  // Pass 1: d/d(alpha, beta, z) of f and Q at the nominal machine, with d sin a / d a = cos a etc.
  Eigen::Matrix<T, 3, 3> J_f_pose, J_Q_pose;
  {
    J3 sa(lift(trig.sin_alpha)), ca(lift(trig.cos_alpha)), sb(lift(trig.sin_beta)), cb(lift(trig.cos_beta));
    sa.v[0] = lift(trig.cos_alpha);
    ca.v[0] = -lift(trig.sin_alpha);
    sb.v[1] = lift(trig.cos_beta);
    cb.v[1] = -lift(trig.sin_beta);
    const J3 zj = seed<J3>(z, 2);
    const PoseTrig<J3> t{sa, ca, sb, cb};
    const Eigen::Matrix<J3, 3, 3> R = rotation_fixed_platform(t);
    detail::MachineVectors<J3> g;
    for (int i = 0; i < kRodCount; ++i) {
      g.base[i] = detail::constants<J3>(nominal.base_joints[i]);
      g.platform[i] = detail::constants<J3>(nominal.platform_joints[i]);
    }
    g.central = detail::constants<J3>(nominal.central_joint);
    g.tool = detail::constants<J3>(nominal.tool);
    const Eigen::Matrix<J3, 3, 1> L{J3(rods[0]), J3(rods[1]), J3(rods[2])};
    Eigen::Matrix<J3, 3, 1> f, Q;
    detail::residuals_and_end_point(g, R, zj, L, f, Q);
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) {
        J_f_pose(r, c) = f[r].v[c];
        J_Q_pose(r, c) = Q[r].v[c];
      }
  }
  if (J_f_pose_out) *J_f_pose_out = J_f_pose;
  const double lever = singularity_lever(nominal, value_of(z));
  if (!(jacobian_hadamard_ratio(J_f_pose, lever) > singular_ratio)) {
    J_Q_theta.setZero();
    return Status::singular;
  }
  // Pass 2: d/dtheta at the fixed pose, where R is a constant. Q depends on 7 deviations (c, q,
  // e), and gets a Jet of that width; the rods below.
  Eigen::Matrix<T, 3, kParameterCount> J_f_theta, J_Q_theta_direct;
  J_f_theta.setZero();
  J_Q_theta_direct.setZero();
  Eigen::Matrix<T, 3, 3> R;
  if constexpr (std::is_same_v<Tr, double>) {
    R = detail::constants<T>(rotation_fixed_platform(trig));
  } else {
    R = rotation_fixed_platform(trig);
  }
  const auto rotate = [&](const auto& v, int r) { return R(r, 0) * v[0] + R(r, 1) * v[1] + R(r, 2) * v[2]; };
  // Rod i's equation f_i = |u|^2 - L^2 depends on 12 deviations (b_i, p_i, c, e, o_i, s_i), all
  // through u = R (p_i + dp_i + (z + de) e3) + c + dc - b_i - db_i and L = (1 + s_i + ds_i) c_i +
  // o_i + do_i, which are linear in them. So autodiff takes df/d(u, L) (a Jet of width 4), and
  // the chain rule the linear maps: du/db_i = -I, du/dc = I, du/dp_i = R, du/de = R e3,
  // dL/do_i = 1, dL/ds_i = c_i. (A Jet of width 12 through u multiplied mostly zeros: over
  // IntervalJet2, the full model's certification took 1.6 times as long with it.)
  for (int i = 0; i < kRodCount; ++i) {
    using J4 = ceres::Jet<T, 4>;
    Eigen::Matrix<T, 3, 1> v;
    for (int k = 0; k < 3; ++k) v[k] = constant<T>(nominal.platform_joints[i][k]);
    v[2] += z;
    Eigen::Matrix<J4, 3, 1> u;
    for (int r = 0; r < 3; ++r) {
      u[r] = seed<J4>(rotate(v, r) + constant<T>(nominal.central_joint[r]) - constant<T>(nominal.base_joints[i][r]), r);
    }
    const J4 L = seed<J4>(rods[i], 3);
    const J4 f = u[0] * u[0] + u[1] * u[1] + u[2] * u[2] - L * L;
    for (int k = 0; k < 3; ++k) {
      J_f_theta(i, parameter::base_joint(i, k)) = -f.v[k];
      J_f_theta(i, parameter::central_joint(k)) = f.v[k];
      J_f_theta(i, parameter::platform_joint(i, k)) = f.v[0] * R(0, k) + f.v[1] * R(1, k) + f.v[2] * R(2, k);
    }
    J_f_theta(i, parameter::platform_offset) = J_f_theta(i, parameter::platform_joint(i, 2));
    // L = (1 + s_i + ds_i) c_i + o_i + do_i with c_i the commanded length, (rods_i - o_i)/(1 + s_i);
    // c_i = rods_i without a rod calibration, so no rounding enters then.
    T commanded = rods[i];
    if (nominal.rod_offset[i] != 0.0 || nominal.rod_scale[i] != 0.0)
      commanded = (rods[i] - constant<T>(nominal.rod_offset[i])) / constant<T>(1.0 + nominal.rod_scale[i]);
    J_f_theta(i, parameter::rod_offset(i)) = f.v[3];
    J_f_theta(i, parameter::rod_scale(i)) = f.v[3] * commanded;
  }
  {
    using JQ = ceres::Jet<T, 7>;
    int slot[7];
    for (int k = 0; k < 3; ++k) {
      slot[k] = parameter::central_joint(k);
      slot[3 + k] = parameter::tool(k);
    }
    slot[6] = parameter::platform_offset;
    Eigen::Matrix<JQ, 3, 1> v;
    for (int k = 0; k < 3; ++k) v[k] = seed<JQ>(constant<T>(nominal.tool[k]), 3 + k);
    v[2] += JQ(z) + seed<JQ>(constant<T>(0.0), 6);
    for (int r = 0; r < 3; ++r) {
      const JQ Q = rotate(v, r) + seed<JQ>(constant<T>(nominal.central_joint[r]), r);
      for (int k = 0; k < 7; ++k) J_Q_theta_direct(r, slot[k]) = Q.v[k];
    }
  }
  if constexpr (detail::over_doubles<T>) {
    J_Q_theta = J_Q_theta_direct - J_Q_pose * (J_f_pose.inverse() * J_f_theta);
  } else {
    // Over intervals (the certification's nested Jets) the 3x3 product first: fewer
    // multiplications of the widest scalar; the double routes keep their rounding.
    const Eigen::Matrix<T, 3, 3> J_Q_f = J_Q_pose * J_f_pose.inverse();
    J_Q_theta = J_Q_theta_direct - J_Q_f * J_f_theta;
  }
  return Status::ok;
}

}  // namespace tricept

#if defined(TRICEPT_COMPILED)
namespace tricept {
// The double instantiation (the calibration's, the plan's and the full sensitivity's) is compiled
// once, in src/lib/sensitivity.cpp: a file that calls it does not instantiate its Jets again.
extern template Status full_sensitivity_at_pose<double, double>(const Geometry<double>&, const PoseTrig<double>&, const double&,
                                                                const Eigen::Matrix<double, 3, 1>&,
                                                                Eigen::Matrix<double, 3, kParameterCount>&, double,
                                                                Eigen::Matrix<double, 3, 3>*) noexcept;
}  // namespace tricept
#endif
