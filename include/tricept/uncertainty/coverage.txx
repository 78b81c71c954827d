#pragma once
/// \file
/// Definitions of `tricept/uncertainty/coverage.hpp`: included by that header in header-only
/// mode, compiled once into `tricept::compiled` otherwise (`tricept/support/compiled.hpp`), so
/// that Boost.Math's distributions are parsed where they are used.

#include <cmath>
#include <limits>
#include <numbers>

#include <boost/math/policies/policy.hpp>
#include <boost/math/special_functions/erf.hpp>
#include <boost/math/special_functions/gamma.hpp>

#include "tricept/uncertainty/coverage.hpp"

namespace tricept {
namespace detail {

/// Boost.Math without exceptions (the functions are noexcept; their arguments are checked first).
using QuantilePolicy = boost::math::policies::policy<
    boost::math::policies::domain_error<boost::math::policies::ignore_error>,
    boost::math::policies::overflow_error<boost::math::policies::ignore_error>,
    boost::math::policies::underflow_error<boost::math::policies::ignore_error>,
    boost::math::policies::evaluation_error<boost::math::policies::ignore_error>,
    boost::math::policies::pole_error<boost::math::policies::ignore_error>>;

}  // namespace detail

TRICEPT_INLINE double normal_cdf(double x) noexcept {
  if (std::isnan(x)) return x;
  return 0.5 * boost::math::erfc(-x / std::numbers::sqrt2, detail::QuantilePolicy());
}

TRICEPT_INLINE double normal_quantile(double p) noexcept {
  if (!(p > 0.0 && p < 1.0)) return std::numeric_limits<double>::quiet_NaN();
  // Phi^-1(p) = -sqrt(2) erfc^-1(2p); for p > 1/2 from the exact tail 1 - p (Sterbenz).
  if (p <= 0.5) return -std::numbers::sqrt2 * boost::math::erfc_inv(2.0 * p, detail::QuantilePolicy());
  return std::numbers::sqrt2 * boost::math::erfc_inv(2.0 * (1.0 - p), detail::QuantilePolicy());
}

TRICEPT_INLINE double normal_coverage_factor(double p) noexcept {
  if (!(p > 0.0 && p < 1.0)) return std::numeric_limits<double>::quiet_NaN();
  // k_p = Phi^-1(1 - (1 - p) / 2) = sqrt(2) erf^-1(p); Boost's erf_inv works on the exact 1 - p
  // above 1/2, so neither tail loses digits.
  return std::numbers::sqrt2 * boost::math::erf_inv(p, detail::QuantilePolicy());
}

TRICEPT_INLINE double chi_square_3_cdf(double x) noexcept {
  if (std::isnan(x)) return x;
  if (!(x > 0.0)) return 0.0;
  if (std::isinf(x)) return 1.0;
  return boost::math::gamma_p(1.5, 0.5 * x, detail::QuantilePolicy());
}

TRICEPT_INLINE double chi_square_3_quantile(double p) noexcept {
  if (!(p > 0.0 && p < 1.0)) return std::numeric_limits<double>::quiet_NaN();
  if (p <= 0.5) return 2.0 * boost::math::gamma_p_inv(1.5, p, detail::QuantilePolicy());
  return 2.0 * boost::math::gamma_q_inv(1.5, 1.0 - p, detail::QuantilePolicy());
}

}  // namespace tricept
