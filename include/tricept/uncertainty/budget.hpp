#pragma once
/// \file
/// The uncertainty budget (the paper's "uncertainty balance", section 4): for every input, its
/// sensitivity coefficients, its contribution u_i(Q_k) = |c_ki| u(x_i) and its share of each
/// variance, with the covariance terms shown apart.

#include <array>
#include <cmath>

#include <Eigen/Core>

namespace tricept {

/// The budget of the end point for the paper's five inputs.
struct UncertaintyBudget {
  Eigen::Matrix<double, 3, 5> sensitivity = Eigen::Matrix<double, 3, 5>::Zero();  ///< c_ki [mm/mm]
  Eigen::Matrix<double, 5, 1> input_uncertainty = Eigen::Matrix<double, 5, 1>::Zero();  ///< u(x_i) [mm]
  Eigen::Matrix<double, 3, 5> contribution = Eigen::Matrix<double, 3, 5>::Zero();  ///< |c_ki| u(x_i) [mm]
  /// c_ki^2 u(x_i)^2 / u^2(Q_k): the share of input i in the variance of Q_k.
  Eigen::Matrix<double, 3, 5> share = Eigen::Matrix<double, 3, 5>::Zero();
  /// sum over i != j of c_ki c_kj U_x(i, j) / u^2(Q_k): the share of the covariance terms
  /// (0 for uncorrelated inputs; may be negative). The shares of a row and this sum to 1.
  Eigen::Vector3d covariance_share = Eigen::Vector3d::Zero();
  Eigen::Vector3d variance = Eigen::Vector3d::Zero();  ///< u^2(Q_k) = (A U_x A^T)_kk [mm^2]
};

inline UncertaintyBudget uncertainty_budget(const Eigen::Matrix<double, 3, 5>& A, const Eigen::Matrix<double, 5, 5>& U_x) noexcept {
  UncertaintyBudget b;
  b.sensitivity = A;
  for (int i = 0; i < 5; ++i) b.input_uncertainty[i] = std::sqrt(std::max(U_x(i, i), 0.0));
  for (int k = 0; k < 3; ++k) {
    double diagonal = 0.0, off = 0.0;
    for (int i = 0; i < 5; ++i) {
      b.contribution(k, i) = std::abs(A(k, i)) * b.input_uncertainty[i];
      diagonal += A(k, i) * A(k, i) * U_x(i, i);
      for (int j = 0; j < 5; ++j)
        if (j != i) off += A(k, i) * A(k, j) * U_x(i, j);
    }
    b.variance[k] = diagonal + off;
    for (int i = 0; i < 5; ++i) b.share(k, i) = b.variance[k] > 0.0 ? A(k, i) * A(k, i) * U_x(i, i) / b.variance[k] : 0.0;
    b.covariance_share[k] = b.variance[k] > 0.0 ? off / b.variance[k] : 0.0;
  }
  return b;
}

}  // namespace tricept
