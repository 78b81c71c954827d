#pragma once
/// \file
/// The GUM law of propagation of uncertainty, U_y = A U_x A^T (eq. 21), and the checks that a
/// covariance matrix U_x must pass (eq. 22: symmetric, positive semi-definite).

#include <array>
#include <cmath>
#include <utility>

#include <Eigen/Core>
#include <Eigen/Eigenvalues>

namespace tricept {

/// The 6 distinct elements (k, l), k <= l, of a symmetric 3x3 U_y, in this order (the layout of
/// every per-element result: the sweep's functions, the certified bounds, the JSON).
inline constexpr std::array<std::pair<int, int>, 6> kUyElements = {
    {{0, 0}, {0, 1}, {0, 2}, {1, 1}, {1, 2}, {2, 2}}};

/// Why a matrix is not a covariance matrix.
enum class CovarianceCheck {
  ok = 0,
  not_finite,      ///< an element is NaN or infinite
  not_symmetric,   ///< |U_ij - U_ji| > 1e-12 max|U|
  not_psd,         ///< smallest eigenvalue < -1e-12 max|U| (tolerance for rounding of the input)
};

/// Checks that U is a finite, symmetric, positive semi-definite matrix (eq. 22 and GUM 5.2).
template <int N>
CovarianceCheck check_covariance(const Eigen::Matrix<double, N, N>& U) noexcept {
  if (!U.allFinite()) return CovarianceCheck::not_finite;
  const double scale = U.cwiseAbs().maxCoeff();
  if (scale == 0.0) return CovarianceCheck::ok;
  if ((U - U.transpose()).cwiseAbs().maxCoeff() > 1e-12 * scale) return CovarianceCheck::not_symmetric;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, N, N>> eig(U, Eigen::EigenvaluesOnly);
  if (eig.info() != Eigen::Success) return CovarianceCheck::not_finite;
  if (eig.eigenvalues().minCoeff() < -1e-12 * scale) return CovarianceCheck::not_psd;
  return CovarianceCheck::ok;
}

#if defined(TRICEPT_COMPILED)
// Compiled once into tricept::compiled (src/lib/sensitivity.cpp): the eigen solver behind these
// three is the heaviest code a file that checks a covariance would otherwise instantiate.
extern template CovarianceCheck check_covariance<3>(const Eigen::Matrix<double, 3, 3>&) noexcept;
extern template CovarianceCheck check_covariance<5>(const Eigen::Matrix<double, 5, 5>&) noexcept;
extern template CovarianceCheck check_covariance<Eigen::Dynamic>(const Eigen::MatrixXd&) noexcept;
#endif

/// Eq. (21): U_y = A U_x A^T [mm^2] for the sensitivity A (rows outputs, columns inputs) and the
/// input covariance U_x [mm^2]. The result is symmetrised, so that rounding leaves no asymmetry.
template <int M, int N>
Eigen::Matrix<double, M, M> propagate(const Eigen::Matrix<double, M, N>& A,
                                      const Eigen::Matrix<double, N, N>& U_x) noexcept {
  const Eigen::Matrix<double, M, M> U_y = A * U_x * A.transpose();
  return 0.5 * (U_y + U_y.transpose());
}

/// Standard uncertainties sqrt(U_ii) [mm] of the diagonal of a covariance matrix.
template <int M>
Eigen::Matrix<double, M, 1> standard_uncertainties(const Eigen::Matrix<double, M, M>& U) noexcept {
  return U.diagonal().cwiseMax(0.0).cwiseSqrt();
}

}  // namespace tricept
