#pragma once
/// \file
/// Definitions of `tricept/sweep/functions.hpp`: the `ceres::Jet<double, 1>` pass along a ray.
/// Included by that header in header-only mode, compiled once by src/lib/sweep.cpp otherwise;
/// the `detail` overloads with a prepared Jet geometry serve the sweep's inner loop.

#include <Eigen/Eigenvalues>

#include "tricept/autodiff/full_sensitivity_at_pose.hpp"
#include "tricept/autodiff/jet.hpp"
#include "tricept/autodiff/seed.hpp"
#include "tricept/kinematics/rods.hpp"
#include "tricept/sweep/functions.hpp"
#include "tricept/uncertainty/sensitivity_paper.hpp"

namespace tricept {
namespace detail {

/// The nominal geometry of a sweep model with Jet scalars (constant parts only).
inline Geometry<ceres::Jet<double, 1>> sweep_geometry_jet(const SweepModel& m) {
  return geometry_cast<ceres::Jet<double, 1>>(m.model.geometry);
}

/// Evaluates every sweep function and its z-derivative at pose (t, z). `geometry_jet` is the
/// nominal geometry with Jet scalars (constant parts only). `only` >= 0: function `only` alone
/// (the refinement of one function); the other entries of `out` are then left as they were. The
/// function's arithmetic is the same either way, so its value and slope are too, to the bit.
inline void evaluate_sweep_functions(const SweepModel& m, const Geometry<ceres::Jet<double, 1>>& geometry_jet,
                                     const PoseTrig<double>& t, double z, FunctionValues& out, int only = -1) {
  using J = ceres::Jet<double, 1>;
  const int F = m.count(), n = m.inputs();
  out.value.resize(static_cast<std::size_t>(F));
  out.slope.resize(static_cast<std::size_t>(F));
  out.A_value.assign(static_cast<std::size_t>(3 * n), 0.0);
  out.A_slope.assign(static_cast<std::size_t>(3 * n), 0.0);
  const PoseTrig<J> tj{J(t.sin_alpha), J(t.cos_alpha), J(t.sin_beta), J(t.cos_beta)};
  const J zj = seed<J>(z, 0);
  const Eigen::Matrix<J, 3, 1> rods = rod_lengths(geometry_jet, tj, zj);
  const bool all = only < 0;
  const auto wanted = [&](int f) { return all || only == f; };
  if (!all && only >= m.rod_offset() && only < m.rod_offset() + 3) {  // a rod's length needs no A
    out.value[static_cast<std::size_t>(only)] = rods[only - m.rod_offset()].a;
    out.slope[static_cast<std::size_t>(only)] = rods[only - m.rod_offset()].v[0];
    return;
  }
  // A(k, j) as a Jet: its value and slope live in the scratch vectors.
  const auto slot = [](int k, int j) { return static_cast<std::size_t>(3 * j + k); };
  const auto store = [&](int k, int j, const J& x) {
    out.A_value[slot(k, j)] = x.a;
    out.A_slope[slot(k, j)] = x.v[0];
  };
  const auto A = [&](int k, int j) { return jet_of<J>(out.A_value[slot(k, j)], out.A_slope[slot(k, j)]); };
  if (m.closed_form) {
    const Eigen::Matrix<J, 3, 5> A5 = paper_sensitivity_matrix(m.design, tj, zj, rods);
    for (int j = 0; j < 5; ++j)
      for (int k = 0; k < 3; ++k) store(k, j, A5(k, j));
  } else {
    Eigen::Matrix<J, 3, kParameterCount> J_Q_theta;
    full_sensitivity_at_pose<J>(m.model.geometry, t, zj, rods, J_Q_theta);
    for (const auto& [p, j, d] : m.nonzeros.direction)
      for (int k = 0; k < 3; ++k) store(k, j, A(k, j) + J_Q_theta(k, p) * d);
  }
  Eigen::Matrix3d U_value, U_slope;  // U_y and dU_y/dz [mm^2, mm]
  const bool lambda = wanted(m.lambda_offset());
  for (int e = 0; e < 6; ++e) {
    if (!lambda && !wanted(kDirectOffset + e)) continue;
    const auto [k, l] = kUyElements[e];
    J u(0.0);
    for (const auto& [i, j, w] : m.nonzeros.covariance) {
      u += i == j ? w * A(k, i) * A(l, i) : w * (A(k, i) * A(l, j) + A(k, j) * A(l, i));
    }
    out.value[static_cast<std::size_t>(kDirectOffset + e)] = u.a;
    out.slope[static_cast<std::size_t>(kDirectOffset + e)] = u.v[0];
    U_value(k, l) = U_value(l, k) = u.a;
    U_slope(k, l) = U_slope(l, k) = u.v[0];
  }
  // lambda_max(U_y) and, where it is a simple eigenvalue with unit eigenvector v, its slope
  // v^T (dU_y/dz) v (first-order perturbation of a symmetric matrix). Where two eigenvalues
  // cross, lambda_max has a kink; the slope's sign change there still brackets it.
  // The iterative solver: Eigen's closed form (computeDirect, 25 % faster sweep) loses digits
  // where eigenvalues nearly coincide, which is where lambda_max is smallest.
  if (lambda) {
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(U_value);
    const Eigen::Vector3d v = eig.eigenvectors().col(2);
    out.value[static_cast<std::size_t>(m.lambda_offset())] = eig.eigenvalues()[2];
    out.slope[static_cast<std::size_t>(m.lambda_offset())] = v.dot(U_slope * v);
  }
  const auto base_function = [&](std::size_t b, int e) {
    const auto [i, j] = m.base[b];
    const auto [k, l] = kUyElements[e];
    const J u = i == j ? A(k, i) * A(l, i) : A(k, i) * A(l, j) + A(k, j) * A(l, i);
    out.value[kBaseOffset + 6 * b + static_cast<std::size_t>(e)] = u.a;
    out.slope[kBaseOffset + 6 * b + static_cast<std::size_t>(e)] = u.v[0];
  };
  if (all) {
    for (std::size_t b = 0; b < m.base.size(); ++b)
      for (int e = 0; e < 6; ++e) base_function(b, e);
  } else if (only >= kBaseOffset && only < m.rod_offset()) {
    base_function(static_cast<std::size_t>((only - kBaseOffset) / 6), (only - kBaseOffset) % 6);
  }
  for (int i = 0; i < 3; ++i) {
    out.value[static_cast<std::size_t>(m.rod_offset() + i)] = rods[i].a;
    out.slope[static_cast<std::size_t>(m.rod_offset() + i)] = rods[i].v[0];
  }
}

}  // namespace detail

TRICEPT_INLINE void evaluate_sweep_functions(const SweepModel& m, const PoseTrig<double>& t, double z, FunctionValues& out) {
  detail::evaluate_sweep_functions(m, detail::sweep_geometry_jet(m), t, z, out);
}

}  // namespace tricept
