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

namespace tricept {

/// The standard normal CDF.
inline double normal_cdf(double x) noexcept { return 0.5 * std::erfc(-x / std::numbers::sqrt2); }

/// The standard normal quantile for p in (0, 1), by bisection and Newton on erfc to full
/// double precision. NaN outside (0, 1).
inline double normal_quantile(double p) noexcept {
  if (!(p > 0.0 && p < 1.0)) return std::nan("");
  double lo = -40.0, hi = 40.0;
  for (int i = 0; i < 200 && hi - lo > 1e-15 * (1.0 + std::abs(lo)); ++i) {
    const double m = 0.5 * (lo + hi);
    (normal_cdf(m) < p ? lo : hi) = m;
  }
  double x = 0.5 * (lo + hi);
  for (int i = 0; i < 3; ++i) {  // Newton polish
    const double pdf = std::exp(-0.5 * x * x) / std::sqrt(2.0 * std::numbers::pi);
    if (pdf > 0.0) x -= (normal_cdf(x) - p) / pdf;
  }
  return x;
}

/// The coverage factor k_p of a normal distribution for a symmetric coverage probability p:
/// 1.959963984540054 for p = 0.95 (GUM G.1.3).
inline double normal_coverage_factor(double p) noexcept { return normal_quantile(0.5 + 0.5 * p); }

/// CDF of the chi-square distribution with 3 degrees of freedom:
/// erf(sqrt(x/2)) - sqrt(2x/pi) exp(-x/2).
inline double chi_square_3_cdf(double x) noexcept {
  if (!(x > 0.0)) return 0.0;
  return std::erf(std::sqrt(0.5 * x)) - std::sqrt(2.0 * x / std::numbers::pi) * std::exp(-0.5 * x);
}

/// The p-quantile of chi-square with 3 degrees of freedom (7.814727903251178 for p = 0.95).
inline double chi_square_3_quantile(double p) noexcept {
  if (!(p > 0.0 && p < 1.0)) return std::nan("");
  double lo = 0.0, hi = 1.0;
  while (chi_square_3_cdf(hi) < p) hi *= 2.0;
  for (int i = 0; i < 200 && hi - lo > 1e-15 * hi; ++i) {
    const double m = 0.5 * (lo + hi);
    (chi_square_3_cdf(m) < p ? lo : hi) = m;
  }
  return 0.5 * (lo + hi);
}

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
