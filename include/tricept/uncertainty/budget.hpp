#pragma once
/// \file
/// The uncertainty budget (the paper's "uncertainty balance", section 4): for every input, its
/// sensitivity coefficients, its contribution u_i(Q_k) = |c_ki| u(x_i) and its share of each
/// variance, with the covariance terms shown apart.

#include <array>
#include <cmath>

#include <Eigen/Core>

#include "tricept/support/compiled.hpp"
#include <vector>
#include <algorithm>

namespace tricept {

/// The budget of the end point for n inputs (columns in the order of the model's inputs).
struct UncertaintyBudget {
  Eigen::Matrix<double, 3, Eigen::Dynamic> sensitivity;   ///< c_ki [mm per unit of x_i]
  Eigen::VectorXd input_uncertainty;                      ///< u(x_i) [unit of x_i]
  Eigen::Matrix<double, 3, Eigen::Dynamic> contribution;  ///< |c_ki| u(x_i) [mm]
  /// c_ki^2 u(x_i)^2 / u^2(Q_k): the share of input i in the variance of Q_k.
  Eigen::Matrix<double, 3, Eigen::Dynamic> share;
  /// sum over i != j of c_ki c_kj U_x(i, j) / u^2(Q_k): the share of the covariance terms
  /// (0 for uncorrelated inputs; may be negative). The shares of a row and this sum to 1.
  Eigen::Vector3d covariance_share = Eigen::Vector3d::Zero();
  Eigen::Vector3d variance = Eigen::Vector3d::Zero();  ///< u^2(Q_k) = (A U_x A^T)_kk [mm^2]
};

/// The budget for the sensitivity A (3 x n) and the input covariance U_x (n x n).
inline UncertaintyBudget uncertainty_budget(const Eigen::Matrix<double, 3, Eigen::Dynamic>& A, const Eigen::MatrixXd& U_x) {
  const Eigen::Index n = A.cols();
  UncertaintyBudget b;
  b.sensitivity = A;
  b.input_uncertainty = U_x.diagonal().cwiseMax(0.0).cwiseSqrt();
  b.contribution.setZero(3, n);
  b.share.setZero(3, n);
  for (int k = 0; k < 3; ++k) {
    double diagonal = 0.0, off = 0.0;
    for (Eigen::Index i = 0; i < n; ++i) {
      b.contribution(k, i) = std::abs(A(k, i)) * b.input_uncertainty[i];
      diagonal += A(k, i) * A(k, i) * U_x(i, i);
      for (Eigen::Index j = 0; j < n; ++j)
        if (j != i) off += A(k, i) * A(k, j) * U_x(i, j);
    }
    b.variance[k] = diagonal + off;
    for (Eigen::Index i = 0; i < n; ++i) b.share(k, i) = b.variance[k] > 0.0 ? A(k, i) * A(k, i) * U_x(i, i) / b.variance[k] : 0.0;
    b.covariance_share[k] = b.variance[k] > 0.0 ? off / b.variance[k] : 0.0;
  }
  return b;
}

/// A term of the variance that is never negative, for correlated inputs too: an uncorrelated
/// input alone, or a principal direction of a group of correlated inputs (a connected set of
/// nonzero off-diagonals of U_x), taken in the inputs' standard units z_i = x_i / u(x_i) so that
/// it does not depend on their units: the group's correlation matrix R = W Lambda W^T, direction
/// m the combination sum_i W_im z_i with variance lambda_m. The terms' variances add up to
/// u^2(Q_k) exactly: sum_m (sum_i A_ki u_i W_im)^2 lambda_m = (A U_x A^T)_kk.
struct BudgetDirection {
  std::vector<int> inputs;  ///< the inputs it combines (ascending; one for an uncorrelated input)
  Eigen::VectorXd weights;  ///< W_im over `inputs`, a unit vector (1 alone); the sign of its largest entry positive
  double eigenvalue = 1.0;  ///< lambda_m, the variance of the combination in standard units (1 alone)
};

/// The directions of U_x (n x n): the uncorrelated inputs in order, then each group's principal
/// directions, largest eigenvalue first (those below 1e-12 of the group's trace dropped: they
/// carry no variance). An input of zero variance stands alone. (budget.txx: compiled once in
/// compiled mode; its eigensolver is no part of every file that includes this header.)
TRICEPT_INLINE std::vector<BudgetDirection> budget_directions(const Eigen::MatrixXd& U_x);

/// Each direction's contribution to each coordinate [mm], |sum_i A_ki u_i W_im| sqrt(lambda_m)
/// (3 x directions): its share of u^2(Q_k) is its square over (A U_x A^T)_kk, and the shares of
/// a coordinate add up to 1.
TRICEPT_INLINE Eigen::Matrix<double, 3, Eigen::Dynamic> budget_direction_contributions(const Eigen::Matrix<double, 3, Eigen::Dynamic>& A,
                                                                                       const Eigen::MatrixXd& U_x,
                                                                                       const std::vector<BudgetDirection>& directions);

}  // namespace tricept

#if !defined(TRICEPT_COMPILED)
#include "tricept/uncertainty/budget.txx"
#endif
