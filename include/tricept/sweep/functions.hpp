#pragma once
/// \file
/// The functions of the pose that the workspace sweep extremises, with their derivative along
/// the ray (d/dz at fixed alpha, beta) from a `ceres::Jet<double, 1>` pass of the paper's
/// closed-form sensitivity (eq. 20) or of the full model's autodiff sensitivity. The Jet code
/// is in `functions.txx` (header-only mode includes it; compiled mode links it).

#include <array>
#include <tuple>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "tricept/model/error_model.hpp"
#include "tricept/model/geometry.hpp"
#include "tricept/model/pose.hpp"
#include "tricept/support/compiled.hpp"
#include "tricept/uncertainty/propagation.hpp"

namespace tricept {

/// The 15 symmetric base matrices E of the paper's section 4: 5 diagonal (ones at (i, i)), then
/// 10 off-diagonal pairs (ones at (i, j) and (j, i)), i < j, over inputs (A_0, A_1, A_-1, r, R).
inline constexpr std::array<std::pair<int, int>, 15> kBaseMatrices = {
    {{0, 0}, {1, 1}, {2, 2}, {3, 3}, {4, 4}, {0, 1}, {0, 2}, {0, 3}, {0, 4}, {1, 2}, {1, 3}, {1, 4}, {2, 3}, {2, 4}, {3, 4}}};

/// Layout of the paper model's function vector: [0, 6) the elements of U_y = A U_x A^T (the
/// direct method); [6, 96) the elements of A E_b A^T, index 6 + 6 b + e (the base method);
/// [96, 99) the rod lengths A_0, A_1, A_-1 [mm] (the stroke check of the cube); [99] the largest
/// eigenvalue lambda_max(U_y) [mm^2] (the worst direction's variance; its square root is the
/// largest standard uncertainty; its maximum over the cube is a smooth point, its minimum lies
/// where eigenvalues cross, a kink the sweep resolves to about 1e-5 relative only). A general `SweepModel` has the same layout with its own number
/// of base matrices.
inline constexpr int kDirectOffset = 0;
inline constexpr int kBaseOffset = 6;
inline constexpr int kRodOffset = 96;
inline constexpr int kLambdaOffset = 99;
inline constexpr int kSweepFunctionCount = 100;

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
  /// Nonzeros of D = dtheta/dx and of the upper triangle of U_x (`index_sweep_model`).
  ModelNonzeros nonzeros;

  int count() const noexcept { return kBaseOffset + 6 * static_cast<int>(base.size()) + 4; }
  int rod_offset() const noexcept { return kBaseOffset + 6 * static_cast<int>(base.size()); }
  int lambda_offset() const noexcept { return rod_offset() + 3; }
  int inputs() const noexcept { return model.size(); }
};

/// Fills the nonzero lists of a model whose `model` and `base` are set.
inline void index_sweep_model(SweepModel& m) { m.nonzeros = nonzeros_of(m.model); }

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

/// Values f and slopes df/dz [per mm] of all sweep functions at one pose, with scratch space
/// (reused across calls: one per thread).
struct FunctionValues {
  std::vector<double> value, slope;
  /// Scratch: A = dQ/dx (3 x n, column-major) and its slope dA/dz.
  std::vector<double> A_value, A_slope;
};

/// Evaluates every sweep function of `m` and its z-derivative at the pose (t, z) [rad by its
/// sines and cosines, mm] into `out` (layout of `SweepModel`).
TRICEPT_INLINE void evaluate_sweep_functions(const SweepModel& m, const PoseTrig<double>& t, double z, FunctionValues& out);

}  // namespace tricept

#if !defined(TRICEPT_COMPILED)
#include "tricept/sweep/functions.txx"
#endif
