#pragma once
/// \file
/// The functions of the pose that the workspace sweep extremises, with their derivative along
/// the ray (d/dz at fixed alpha, beta) from a `ceres::Jet<double, 1>` pass of the paper's
/// closed-form sensitivity (eq. 20) or of the full model's autodiff sensitivity.

#include <array>
#include <tuple>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "tricept/autodiff/full_sensitivity.hpp"
#include "tricept/autodiff/jet.hpp"
#include "tricept/kinematics/rods.hpp"
#include "tricept/model/error_model.hpp"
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

/// Layout of the paper model's function vector: [0, 6) the elements of U_y = A U_x A^T (the
/// direct method); [6, 96) the elements of A E_b A^T, index 6 + 6 b + e (the base method);
/// [96, 99) the rod lengths A_0, A_1, A_-1 [mm] (the stroke check of the cube). A general
/// `SweepModel` has the same layout with its own number of base matrices.
inline constexpr int kDirectOffset = 0;
inline constexpr int kBaseOffset = 6;
inline constexpr int kRodOffset = 96;
inline constexpr int kSweepFunctionCount = 99;

/// What the sweep extremises: a model's U_y, its base matrices and the rod lengths.
struct SweepModel {
  /// The machine and its inputs. U_x is n x n in the inputs' units.
  ErrorModel model;
  /// True: the paper's closed-form route (eq. 20) for its five inputs, on `design` (paper joint
  /// angles). False: the autodiff route of the full model, any geometry.
  bool closed_form = false;
  CircularDesign design;
  /// Base matrices (i, j), i <= j, over the inputs: ones at (i, j) and (j, i).
  std::vector<std::pair<int, int>> base;
  /// Nonzeros of D = dtheta/dx (parameter k, input j, value) and of the upper triangle of U_x.
  std::vector<std::tuple<int, int, double>> direction_nonzeros, covariance_nonzeros;

  int count() const noexcept { return kBaseOffset + 6 * static_cast<int>(base.size()) + 3; }
  int rod_offset() const noexcept { return kBaseOffset + 6 * static_cast<int>(base.size()); }
  int inputs() const noexcept { return model.size(); }
};

/// Fills the nonzero lists of a model whose `model` and `base` are set.
inline void index_sweep_model(SweepModel& m) {
  m.direction_nonzeros.clear();
  m.covariance_nonzeros.clear();
  for (int j = 0; j < m.model.size(); ++j) {
    const ParameterVector<double>& d = m.model.inputs[static_cast<std::size_t>(j)].direction;
    for (int k = 0; k < kParameterCount; ++k)
      if (d[k] != 0.0) m.direction_nonzeros.emplace_back(k, j, d[k]);
    for (int i = 0; i <= j; ++i)
      if (m.model.U_x(i, j) != 0.0) m.covariance_nonzeros.emplace_back(i, j, m.model.U_x(i, j));
  }
}

/// The paper's model: closed-form route, all 15 base matrices (Figures 3-10 need them all).
inline SweepModel paper_sweep_model(const CircularDesign& design, const Eigen::Matrix<double, 5, 5>& U_x) {
  SweepModel m;
  m.model = paper_error_model(design, U_x);
  m.closed_form = has_paper_joint_angles(design);
  m.design = design;
  m.base.assign(kBaseMatrices.begin(), kBaseMatrices.end());
  index_sweep_model(m);
  return m;
}

/// A general model on the autodiff route. `base_matrices`: include the base matrices of every
/// nonzero of U_x (the paper's method; a zero weight adds nothing to eq. 24), else none.
inline SweepModel general_sweep_model(const ErrorModel& model, bool base_matrices) {
  SweepModel m;
  m.model = model;
  for (int j = 0; base_matrices && j < model.size(); ++j) m.base.emplace_back(j, j);
  for (int i = 0; base_matrices && i < model.size(); ++i)
    for (int j = i + 1; j < model.size(); ++j)
      if (model.U_x(i, j) != 0.0) m.base.emplace_back(i, j);
  index_sweep_model(m);
  return m;
}

/// Values f and slopes df/dz [per mm] of all sweep functions at one pose, with scratch space.
struct FunctionValues {
  std::vector<double> value, slope;
  std::vector<ceres::Jet<double, 1>> A;  ///< scratch: A = dQ/dx, 3 x n, column-major
};

/// Evaluates every sweep function and its z-derivative at pose (t, z). `geometry_jet` is the
/// nominal geometry with Jet scalars (constant parts only).
inline void evaluate_sweep_functions(const SweepModel& m, const Geometry<ceres::Jet<double, 1>>& geometry_jet,
                                     const PoseTrig<double>& t, double z, FunctionValues& out) {
  using J = ceres::Jet<double, 1>;
  const int F = m.count(), n = m.inputs();
  out.value.resize(static_cast<std::size_t>(F));
  out.slope.resize(static_cast<std::size_t>(F));
  out.A.assign(static_cast<std::size_t>(3 * n), J(0.0));
  const PoseTrig<J> tj{J(t.sin_alpha), J(t.cos_alpha), J(t.sin_beta), J(t.cos_beta)};
  const J zj(z, 0);
  const Eigen::Matrix<J, 3, 1> rods = rod_lengths(geometry_jet, tj, zj);
  const auto A = [&](int k, int j) -> J& { return out.A[static_cast<std::size_t>(3 * j + k)]; };
  if (m.closed_form) {
    const Eigen::Matrix<J, 3, 5> A5 = paper_sensitivity_matrix(m.design, tj, zj, rods);
    for (int j = 0; j < 5; ++j)
      for (int k = 0; k < 3; ++k) A(k, j) = A5(k, j);
  } else {
    Eigen::Matrix<J, 3, kParameterCount> J_Q_theta;
    full_sensitivity_at_pose<J>(m.model.geometry, t, zj, rods, J_Q_theta);
    for (const auto& [p, j, d] : m.direction_nonzeros)
      for (int k = 0; k < 3; ++k) A(k, j) += J_Q_theta(k, p) * d;
  }
  for (int e = 0; e < 6; ++e) {
    const auto [k, l] = kUyElements[e];
    J u(0.0);
    for (const auto& [i, j, w] : m.covariance_nonzeros) {
      u += i == j ? w * A(k, i) * A(l, i) : w * (A(k, i) * A(l, j) + A(k, j) * A(l, i));
    }
    out.value[static_cast<std::size_t>(kDirectOffset + e)] = u.a;
    out.slope[static_cast<std::size_t>(kDirectOffset + e)] = u.v[0];
  }
  for (std::size_t b = 0; b < m.base.size(); ++b) {
    const auto [i, j] = m.base[b];
    for (int e = 0; e < 6; ++e) {
      const auto [k, l] = kUyElements[e];
      const J u = i == j ? A(k, i) * A(l, i) : A(k, i) * A(l, j) + A(k, j) * A(l, i);
      out.value[kBaseOffset + 6 * b + static_cast<std::size_t>(e)] = u.a;
      out.slope[kBaseOffset + 6 * b + static_cast<std::size_t>(e)] = u.v[0];
    }
  }
  for (int i = 0; i < 3; ++i) {
    out.value[static_cast<std::size_t>(m.rod_offset() + i)] = rods[i].a;
    out.slope[static_cast<std::size_t>(m.rod_offset() + i)] = rods[i].v[0];
  }
}

/// The geometry of a sweep model with Jet scalars (constant parts only).
inline Geometry<ceres::Jet<double, 1>> sweep_geometry_jet(const SweepModel& m) {
  using J = ceres::Jet<double, 1>;
  if (m.closed_form) return make_geometry<J>(m.design, J(m.design.base_radius), J(m.design.platform_radius));
  Geometry<J> g;
  for (int i = 0; i < kRodCount; ++i) {
    g.base_joints[i] = m.model.geometry.base_joints[i].cast<J>();
    g.platform_joints[i] = m.model.geometry.platform_joints[i].cast<J>();
  }
  g.central_joint = m.model.geometry.central_joint.cast<J>();
  g.tool = m.model.geometry.tool.cast<J>();
  g.stroke_min = J(m.model.geometry.stroke_min);
  g.stroke_max = J(m.model.geometry.stroke_max);
  return g;
}

}  // namespace tricept
