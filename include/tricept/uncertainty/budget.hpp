#pragma once
/// \file
/// The uncertainty budget (the paper's "uncertainty balance", section 4): for every input, its
/// sensitivity coefficients, its contribution u_i(Q_k) = |c_ki| u(x_i) and its share of each
/// variance, with the covariance terms shown apart.

#include <array>
#include <cmath>

#include <Eigen/Core>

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

}  // namespace tricept
