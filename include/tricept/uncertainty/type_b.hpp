#pragma once
/// \file
/// Type-B evaluation of standard uncertainty from a tolerance (GUM 4.3, JCGM 100:2008):
/// the input lies in [x - a, x + a] with a stated distribution.

#include <cmath>
#include <optional>
#include <string_view>

namespace tricept {

/// Distribution of an input within its tolerance +-a.
enum class Distribution {
  rectangular,  ///< uniform on [-a, a]: u = a / sqrt(3) (GUM 4.3.7)
  triangular,   ///< symmetric triangle on [-a, a]: u = a / sqrt(6) (GUM 4.3.9)
  u_shaped,     ///< arcsine on [-a, a]: u = a / sqrt(2) (JCGM 101 6.4.6)
  normal,       ///< a is an expanded uncertainty with coverage factor k: u = a / k (GUM 4.3.4)
};

/// How an input's error is drawn for Monte Carlo (JCGM 101 6.4): its distribution and `scale`,
/// the half-width a (rectangular, triangular, U-shaped) or the standard deviation (normal)
/// [the input's unit].
struct InputDistribution {
  Distribution distribution = Distribution::normal;
  double scale = 0.0;
};

/// Parses "rectangular", "triangular", "u_shaped" (also "u-shaped", "arcsine") or "normal".
inline std::optional<Distribution> parse_distribution(std::string_view name) noexcept {
  if (name == "rectangular" || name == "uniform") return Distribution::rectangular;
  if (name == "triangular") return Distribution::triangular;
  if (name == "u_shaped" || name == "u-shaped" || name == "arcsine") return Distribution::u_shaped;
  if (name == "normal" || name == "gaussian") return Distribution::normal;
  return std::nullopt;
}

/// The canonical name of a distribution.
constexpr std::string_view to_string(Distribution d) noexcept {
  switch (d) {
    case Distribution::rectangular: return "rectangular";
    case Distribution::triangular: return "triangular";
    case Distribution::u_shaped: return "u_shaped";
    case Distribution::normal: return "normal";
  }
  return "unknown";
}

/// Standard uncertainty u [same unit as a] of an input with half-width (tolerance) a >= 0.
/// `coverage_factor` k is used by the normal distribution only (default k = 2).
inline double standard_uncertainty(double a, Distribution d, double coverage_factor = 2.0) noexcept {
  switch (d) {
    case Distribution::rectangular: return a / std::sqrt(3.0);
    case Distribution::triangular: return a / std::sqrt(6.0);
    case Distribution::u_shaped: return a / std::sqrt(2.0);
    case Distribution::normal: return a / coverage_factor;
  }
  return a;
}

}  // namespace tricept
