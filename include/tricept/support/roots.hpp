#pragma once
/// \file
/// The one root finder of tricept: TOMS 748 (Alefeld, Potra, Shi 1995) from Boost.Math, for a
/// root bracketed by a sign change. The sweep polishes each stationary point along a ray with it.

#include <cmath>
#include <cstdint>

#include <boost/math/policies/policy.hpp>
#include <boost/math/tools/toms748_solve.hpp>

namespace tricept {

/// A root of f on [a, b], where f(a) = fa and f(b) = fb have opposite signs: the midpoint of the
/// final bracket, once it is at most `tolerance` wide [the unit of a and b], or after
/// `max_iterations` evaluations of f. Never throws: Boost's errors are ignored by policy.
template <class F>
double bracketed_root(F&& f, double a, double b, double fa, double fb, double tolerance, int max_iterations = 100) {
  using namespace boost::math::policies;
  using Quiet = policy<domain_error<ignore_error>, evaluation_error<ignore_error>, overflow_error<ignore_error>,
                       pole_error<ignore_error>>;
  std::uintmax_t iterations = static_cast<std::uintmax_t>(max_iterations);
  const auto done = [tolerance](double x, double y) { return std::abs(y - x) <= tolerance; };
  const auto bracket = boost::math::tools::toms748_solve(f, a, b, fa, fb, done, iterations, Quiet());
  return 0.5 * (bracket.first + bracket.second);
}

}  // namespace tricept
