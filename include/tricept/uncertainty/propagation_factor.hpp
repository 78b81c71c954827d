#pragma once
/// \file
/// Eq. (21) of a model prepared once for the full model's batch kernel
/// (tricept/uncertainty/full_batch.hpp): D's nonzeros for A = J_Q_theta D, and a factor
/// U_x = F W F^T (W diagonal) for U_y = sum_j w_j (A f_j)(A f_j)^T.

#include <cmath>
#include <limits>
#include <utility>
#include <cstddef>
#include <vector>

#include <Eigen/Core>

#include "tricept/model/error_model.hpp"
#include "tricept/model/parameters.hpp"

namespace tricept {
namespace detail {

/// Eq. (21) of a model prepared for the batch kernel, as plain arrays (the AVX2 kernel's file
/// instantiates nothing on doubles): A = J_Q_theta D from D's nonzeros, then
/// U_y = sum_j w_j c_j c_j^T with c_j = A f_j from F's nonzeros, where U_x = F W F^T (W
/// diagonal). Both lists are sorted by column. Owned by the caller.
struct PropagationFactor {
  struct Term {
    int row, column;
    double value;
  };
  const Term* directions = nullptr;  ///< D's nonzeros: (deviation k, input j, dtheta_k/dx_j)
  std::size_t direction_count = 0;
  const Term* factor = nullptr;      ///< F's nonzeros: (input i, column j, F(i, j))
  std::size_t factor_count = 0;
  const double* weight = nullptr;    ///< W's diagonal, one a column of F
  int inputs = 0;                    ///< m, the columns of A
  /// Where each column with nonzeros ends in `factor` (one past its last term), in order: the
  /// kernel's loop over columns without a scan for their ends at every batch.
  const std::size_t* column_end = nullptr;
  std::size_t column_count = 0;
};

/// A factor F (m x rank) with U = F F^T for a covariance matrix U (m x m, symmetric positive
/// semi-definite): the Cholesky factorisation with diagonal pivoting (LAPACK's pstrf) of the
/// correlation matrix S^-1 U S^-1, S = diag(sqrt(U_ii)), then F = S P^T L. It stops where the
/// largest remaining diagonal is at most m eps: what it leaves out is at most m eps of each
/// input's own variance, whatever the inputs' units (mm^2 beside 1e-10 for a rod scale). Inputs
/// of zero variance get no row; the rank is the number of columns. Rank-deficient matrices (a
/// posterior with exactly correlated inputs) are fine; a negative diagonal gives NaN columns.
inline Eigen::MatrixXd covariance_factor(const Eigen::MatrixXd& U) {
  const int m = static_cast<int>(U.rows());
  std::vector<int> active;
  for (int i = 0; i < m; ++i)
    if (U(i, i) != 0.0) active.push_back(i);
  const int n = static_cast<int>(active.size());
  Eigen::VectorXd sigma(n);
  for (int i = 0; i < n; ++i) sigma[i] = std::sqrt(U(active[i], active[i]));
  Eigen::MatrixXd C(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) C(i, j) = U(active[i], active[j]) / (sigma[i] * sigma[j]);
  std::vector<int> order(active.size());
  for (int i = 0; i < n; ++i) order[i] = i;
  Eigen::MatrixXd L = Eigen::MatrixXd::Zero(n, n);
  const double tol = n * std::numeric_limits<double>::epsilon();
  int rank = 0;
  for (int k = 0; k < n; ++k) {
    int p = k;
    for (int i = k + 1; i < n; ++i)
      if (C(i, i) > C(p, p)) p = i;
    if (!(C(p, p) > tol)) break;
    C.row(k).swap(C.row(p));
    C.col(k).swap(C.col(p));
    L.row(k).swap(L.row(p));
    std::swap(order[k], order[p]);
    L(k, k) = std::sqrt(C(k, k));
    for (int i = k + 1; i < n; ++i) L(i, k) = C(i, k) / L(k, k);
    for (int j = k + 1; j < n; ++j)
      for (int i = j; i < n; ++i) {
        C(i, j) -= L(i, k) * L(j, k);
        C(j, i) = C(i, j);
      }
    rank = k + 1;
  }
  Eigen::MatrixXd F = Eigen::MatrixXd::Zero(m, rank);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < rank; ++j) F(active[order[i]], j) = sigma[order[i]] * L(i, j);
  return F;
}

/// The storage of a `PropagationFactor` for a model: D's nonzeros, and F, W with U_x = F W F^T:
/// for independent inputs (U_x diagonal) F = I and W = diag(U_x), so that U_y is the scalar
/// route's sum_j U_x(j, j) a_j a_j^T; else F the pivoted Cholesky factor (`covariance_factor`),
/// W = I, m (m + 1) / 2 nonzeros at most (3 multiplications each a point, where A U_x A^T
/// costs 3 m^2). `ok` false when F is not finite (a negative variance).
struct PropagationFactorStorage {
  std::vector<PropagationFactor::Term> directions, factor;
  std::vector<double> weight;
  std::vector<std::size_t> column_end;
  int inputs = 0;
  bool ok = true;

  explicit PropagationFactorStorage(const ErrorModel& model) : inputs(model.size()) {
    fill(model);
    for (std::size_t e = 0; e < factor.size(); ++e)
      if (e + 1 == factor.size() || factor[e + 1].column != factor[e].column) column_end.push_back(e + 1);
  }
  PropagationFactor view() const noexcept {
    return {directions.data(), directions.size(), factor.data(), factor.size(), weight.data(), inputs, column_end.data(), column_end.size()};
  }
  /// Doubles of scratch the kernel needs for A: 3 m a lane of the widest batch (8), aligned.
  std::size_t scratch_size() const noexcept { return 3 * static_cast<std::size_t>(inputs) * 8 + 8; }

 private:
  void fill(const ErrorModel& model) {
    for (int j = 0; j < inputs; ++j) {
      const ParameterVector<double>& d = model.inputs[static_cast<std::size_t>(j)].direction;
      for (int k = 0; k < kParameterCount; ++k)
        if (d[k] != 0.0) directions.push_back({k, j, d[k]});
    }
    bool diagonal = true;
    for (int j = 0; j < inputs && diagonal; ++j) diagonal = !model.correlated(j);
    if (diagonal) {
      for (int j = 0; j < inputs; ++j) {
        weight.push_back(model.U_x(j, j));
        if (model.U_x(j, j) != 0.0) factor.push_back({j, j, 1.0});
      }
      return;
    }
    const Eigen::MatrixXd F = covariance_factor(model.U_x);
    ok = F.allFinite();
    for (int j = 0; j < F.cols(); ++j) {
      weight.push_back(1.0);
      for (int i = 0; i < inputs; ++i)
        if (F(i, j) != 0.0) factor.push_back({i, j, F(i, j)});
    }
  }
};

}  // namespace detail
}  // namespace tricept
