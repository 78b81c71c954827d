#pragma once
/// \file
/// Coverage factors and regions: the normal quantile for expanded uncertainties (GUM G.1.3,
/// JCGM 101 5.3), the chi-square quantile with 3 degrees of freedom and the coverage ellipsoid
/// of a 3D estimate (JCGM 102 5.7, 6.5).

#include <array>
#include <cmath>
#include <numbers>

#include <Eigen/Core>
#include <Eigen/Eigenvalues>

#include "tricept/support/compiled.hpp"

namespace tricept {

/// The standard normal CDF Phi(x), to a few ulp in both tails (erfc).
TRICEPT_INLINE double normal_cdf(double x) noexcept;

/// The standard normal quantile Phi^-1(p) for p in (0, 1): Boost.Math's (erfc_inv), to a few ulp
/// of the exact quantile of the double p given, in both tails (tested against 40-digit values
/// for p from 1e-300 to 1 - 2^-53, tests/test_monte_carlo.cpp). NaN outside (0, 1).
TRICEPT_INLINE double normal_quantile(double p) noexcept;

/// The coverage factor k_p of a normal distribution for a symmetric coverage probability p in
/// (0, 1): 1.959963984540054 for p = 0.95 (GUM G.1.3); sqrt(2) erf^-1(p), from the exact tail
/// 1 - p for p >= 0.5, so p = 1 - 1e-12 gives its k to a few ulp. NaN outside (0, 1).
TRICEPT_INLINE double normal_coverage_factor(double p) noexcept;

/// CDF of the chi-square distribution with 3 degrees of freedom, P(3/2, x/2) (the regularised
/// lower incomplete gamma function; erf(sqrt(x/2)) - sqrt(2x/pi) exp(-x/2), which cancels for
/// small x), to a few ulp. 0 for x <= 0.
TRICEPT_INLINE double chi_square_3_cdf(double x) noexcept;

/// The p-quantile of chi-square with 3 degrees of freedom (7.814727903251178 for p = 0.95), for p
/// in (0, 1): Boost.Math's (gamma_p_inv, and gamma_q_inv on the exact 1 - p above 0.5), to a few
/// ulp in both tails (p = 1e-100 gives 5.209397078678045e-67). NaN outside (0, 1).
TRICEPT_INLINE double chi_square_3_quantile(double p) noexcept;

/// The coverage ellipsoid {Q : (Q - y)^T U_y^-1 (Q - y) <= chi2_3(p)} of a trivariate normal:
/// semi-axes sqrt(chi2_3(p) lambda_i) [mm] along the eigenvectors of U_y, largest first.
struct CoverageEllipsoid {
  double probability = 0.95;
  double chi_square = 0.0;                     ///< chi2_3(p)
  std::array<double, 3> semi_axes{};           ///< [mm], largest first
  Eigen::Matrix3d directions = Eigen::Matrix3d::Identity();  ///< column i is the axis of semi_axes[i]
  double largest_standard_uncertainty = 0.0;   ///< sqrt(lambda_max) [mm]
};

inline CoverageEllipsoid coverage_ellipsoid(const Eigen::Matrix3d& U_y, double p = 0.95) noexcept {
  CoverageEllipsoid e;
  e.probability = p;
  e.chi_square = chi_square_3_quantile(p);
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(U_y);
  for (int i = 0; i < 3; ++i) {
    const int k = 2 - i;  // eigenvalues ascend
    const double lambda = std::max(eig.eigenvalues()[k], 0.0);
    e.semi_axes[i] = std::sqrt(e.chi_square * lambda);
    e.directions.col(i) = eig.eigenvectors().col(k);
    // A sign convention, so the output is reproducible: the largest component is positive.
    Eigen::Index m;
    e.directions.col(i).cwiseAbs().maxCoeff(&m);
    if (e.directions(m, i) < 0.0) e.directions.col(i) *= -1.0;
  }
  e.largest_standard_uncertainty = std::sqrt(std::max(eig.eigenvalues()[2], 0.0));
  return e;
}

}  // namespace tricept

#if !defined(TRICEPT_COMPILED)
#include "tricept/uncertainty/coverage.txx"
#endif
