#pragma once
/// \file
/// The functions of the pose that the workspace sweep extremises, with their derivative along
/// the ray (d/dz at fixed alpha, beta) from a `ceres::Jet<double, 1>` pass of the paper's
/// closed-form sensitivity (eq. 20).

#include <array>
#include <utility>

#include <Eigen/Core>

#include "tricept/autodiff/jet.hpp"
#include "tricept/kinematics/rods.hpp"
#include "tricept/model/geometry.hpp"
#include "tricept/model/pose.hpp"
#include "tricept/uncertainty/sensitivity_paper.hpp"

namespace tricept {

/// The 6 distinct elements (k, l), k <= l, of a symmetric 3x3 U_y, in this order.
inline constexpr std::array<std::pair<int, int>, 6> kUyElements = {
    {{0, 0}, {0, 1}, {0, 2}, {1, 1}, {1, 2}, {2, 2}}};

/// The 15 symmetric base matrices E of the paper's section 4: 5 diagonal (ones at (i, i)), then
/// 10 off-diagonal pairs (ones at (i, j) and (j, i)), i < j, over inputs (A_0, A_1, A_-1, r, R).
inline constexpr std::array<std::pair<int, int>, 15> kBaseMatrices = {
    {{0, 0}, {1, 1}, {2, 2}, {3, 3}, {4, 4}, {0, 1}, {0, 2}, {0, 3}, {0, 4}, {1, 2}, {1, 3}, {1, 4}, {2, 3}, {2, 4}, {3, 4}}};

/// Layout of the function vector: [0, 6) the elements of U_y = A U_x A^T (the direct method);
/// [6, 96) the elements of A E_b A^T, index 6 + 6 b + e (the base method); [96, 99) the rod
/// lengths A_0, A_1, A_-1 [mm] (the stroke check of the cube).
inline constexpr int kDirectOffset = 0;
inline constexpr int kBaseOffset = 6;
inline constexpr int kRodOffset = 96;
inline constexpr int kSweepFunctionCount = 99;

/// Values f and slopes df/dz [per mm] of all sweep functions at one pose.
struct FunctionValues {
  std::array<double, kSweepFunctionCount> value;
  std::array<double, kSweepFunctionCount> slope;
};

/// Evaluates every sweep function and its z-derivative at pose (t, z). `geometry_jet` is the
/// design's geometry with Jet scalars (constant parts only). Paper joint angles required.
inline void evaluate_sweep_functions(const CircularDesign& design, const Geometry<ceres::Jet<double, 1>>& geometry_jet,
                                     const Eigen::Matrix<double, 5, 5>& U_x, const PoseTrig<double>& t, double z,
                                     FunctionValues& out) noexcept {
  using J = ceres::Jet<double, 1>;
  const PoseTrig<J> tj{J(t.sin_alpha), J(t.cos_alpha), J(t.sin_beta), J(t.cos_beta)};
  const J zj(z, 0);
  const Eigen::Matrix<J, 3, 1> rods = rod_lengths(geometry_jet, tj, zj);
  const Eigen::Matrix<J, 3, 5> A = paper_sensitivity_matrix(design, tj, zj, rods);
  const Eigen::Matrix<J, 3, 3> U = A * U_x.cast<J>() * A.transpose();
  for (int e = 0; e < 6; ++e) {
    const J& u = U(kUyElements[e].first, kUyElements[e].second);
    out.value[kDirectOffset + e] = u.a;
    out.slope[kDirectOffset + e] = u.v[0];
  }
  for (int b = 0; b < 15; ++b) {
    const auto [i, j] = kBaseMatrices[b];
    for (int e = 0; e < 6; ++e) {
      const auto [k, l] = kUyElements[e];
      const J u = i == j ? A(k, i) * A(l, i) : A(k, i) * A(l, j) + A(k, j) * A(l, i);
      out.value[kBaseOffset + 6 * b + e] = u.a;
      out.slope[kBaseOffset + 6 * b + e] = u.v[0];
    }
  }
  for (int i = 0; i < 3; ++i) {
    out.value[kRodOffset + i] = rods[i].a;
    out.slope[kRodOffset + i] = rods[i].v[0];
  }
}

}  // namespace tricept
