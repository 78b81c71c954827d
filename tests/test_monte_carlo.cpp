// Monte Carlo (JCGM 101): samplers, reproducibility, agreement with the linear propagation,
// the GUM validation, coverage factors and regions, and the uncertainty budget.
#include <algorithm>
#include <cmath>
#include <numbers>
#include <limits>
#include <random>
#include <vector>

#include <catch2/catch.hpp>

#include "support/eigen_matchers.hpp"
#include "io/config.hpp"
#include "tricept/analysis.hpp"
#include "tricept/uncertainty/input_sampler.hpp"

using namespace tricept;
using tricept::test::IsNear;

namespace {

/// Table 1's inputs on the paper's machine.
ErrorModel table1_inputs() { return paper_error_model(CircularDesign{}, paper_input_covariance()); }

/// Monte Carlo options that draw Table 1's inputs from distribution d (normal: the same u).
MonteCarloOptions table1_options(Distribution d = Distribution::rectangular) {
  MonteCarloOptions o;
  for (int i = 0; i < 5; ++i) {
    const double a = i < 3 ? 0.005 : 0.010;
    o.distributions.push_back({d, d == Distribution::normal ? a / std::sqrt(3.0) : a});
  }
  return o;
}

}  // namespace

TEST_CASE("Samplers: mean, variance, fourth moment and distribution (Kolmogorov-Smirnov) are their closed forms", "[mc][samplers]") {
  struct Case {
    Distribution d;
    double variance, fourth, eighth;  // moments 2, 4, 8 of a unit half-width (or unit sigma)
  };
  const auto c = GENERATE(Case{Distribution::rectangular, 1.0 / 3, 1.0 / 5, 1.0 / 9}, Case{Distribution::triangular, 1.0 / 6, 1.0 / 15, 1.0 / 45},
                          Case{Distribution::u_shaped, 1.0 / 2, 3.0 / 8, 35.0 / 128}, Case{Distribution::normal, 1.0, 3.0, 105.0});
  const long n = 1'000'000;
  double sum = 0.0, sum2 = 0.0, sum4 = 0.0, lo = 1e9, hi = -1e9;
  std::vector<double> xs(static_cast<std::size_t>(n));
  for (long t = 0; t < n; ++t) {
    TrialRng rng(12345, static_cast<std::uint64_t>(t));
    const double x = draw(rng, c.d, 2.0);
    xs[static_cast<std::size_t>(t)] = x;
    sum += x;
    sum2 += x * x;
    sum4 += x * x * x * x;
    lo = std::min(lo, x);
    hi = std::max(hi, x);
  }
  const double mean = sum / n, var = sum2 / n - mean * mean;
  const double sigma2 = 4.0 * c.variance, mu4 = 16.0 * c.fourth;
  INFO("distribution " << to_string(c.d) << " mean " << mean << " variance " << var << " expected " << sigma2);
  // Five standard errors of each estimator: sqrt(sigma^2 / n) and sqrt((mu4 - sigma^4) / n).
  CHECK(std::abs(mean) <= 5.0 * std::sqrt(sigma2 / n));
  CHECK(std::abs(var - sigma2) <= 5.0 * std::sqrt((mu4 - sigma2 * sigma2) / n));
  if (c.d != Distribution::normal) {
    CHECK(lo >= -2.0);
    CHECK(hi <= 2.0);
  }
  // The fourth moment, to five standard errors sqrt((mu8 - mu4^2) / n): mean and variance alone
  // pass a rectangular sampler of half-width a / sqrt(2) for a triangular one (mu4 a^4/20, not
  // a^4/15).
  const double m4 = sum4 / n, mu8 = 256.0 * c.eighth;
  CHECK(std::abs(m4 - mu4) <= 5.0 * std::sqrt((mu8 - mu4 * mu4) / n));
  // The whole distribution: Kolmogorov-Smirnov against the exact CDF. sqrt(n) D exceeds 2.69
  // with probability 2 exp(-2 2.69^2) = 1.0e-6 under the right distribution.
  std::sort(xs.begin(), xs.end());
  const auto cdf = [&](double x) {
    const double a = 2.0;
    switch (c.d) {
      case Distribution::rectangular: return std::clamp((x + a) / (2 * a), 0.0, 1.0);
      case Distribution::triangular: {
        const double y = std::clamp(x, -a, a);
        return y <= 0 ? (y + a) * (y + a) / (2 * a * a) : 1.0 - (a - y) * (a - y) / (2 * a * a);
      }
      case Distribution::u_shaped: return 0.5 + std::asin(std::clamp(x / a, -1.0, 1.0)) / std::numbers::pi;
      case Distribution::normal: return normal_cdf(x / a);
    }
    return 0.0;
  };
  double D = 0.0;
  for (long i = 0; i < n; ++i) {
    const double F = cdf(xs[static_cast<std::size_t>(i)]);
    D = std::max({D, F - static_cast<double>(i) / n, static_cast<double>(i + 1) / n - F});
  }
  INFO("KS sqrt(n) D = " << std::sqrt(static_cast<double>(n)) * D);
  CHECK(std::sqrt(static_cast<double>(n)) * D < 2.69);
  // Draws are a function of (seed, trial) alone.
  TrialRng a(7, 99), b(7, 99), other(7, 100);
  const double xa = a.uniform();
  CHECK(xa == b.uniform());
  CHECK(xa != other.uniform());
}

TEST_CASE("TrialRng::below: every value of {0..n-1}, equally often, never n (the design's Latin hypercube)", "[mc][random]") {
  TrialRng rng(11, 0);
  CHECK(rng.below(1) == 0);
  for (const std::uint64_t n : {2ULL, 3ULL, 7ULL, 10ULL}) {
    std::vector<long> count(n, 0);
    const long draws = 70000;
    for (long i = 0; i < draws; ++i) {
      const std::uint64_t v = rng.below(n);
      REQUIRE(v < n);
      ++count[v];
    }
    // Pearson's chi-square against the uniform: below its 1 - 1e-6 quantile for n - 1 degrees
    // of freedom (at most 9: 44.6), so this fails by chance once in a million runs.
    double chi2 = 0.0;
    const double e = static_cast<double>(draws) / static_cast<double>(n);
    for (long c : count) chi2 += (c - e) * (c - e) / e;
    CAPTURE(n, chi2);
    CHECK(chi2 < 44.6);
  }
  // n just above 2^63: the rejection step keeps half of the products; a draw is below n.
  const std::uint64_t big = (1ULL << 63) + 1;
  long above_half = 0;
  for (int i = 0; i < 2000; ++i) {
    const std::uint64_t v = rng.below(big);
    REQUIRE(v < big);
    above_half += v >= (1ULL << 62) ? 1 : 0;  // the upper half of [0, n)
  }
  CHECK(above_half > 900);  // about 1000 of 2000 (binomial sd 22)
  CHECK(above_half < 1100);
}

TEST_CASE("TrialRng::uniform3 and normal3: three draws in one order whatever the compiler (z first)", "[mc][random]") {
  // A vector built as Vector3d(uniform(), uniform(), uniform()) took its draws in the order the
  // compiler chose for the arguments: GCC last to first, Clang first to last, so a seeded simulate
  // gave other measurements under Clang. The order is now fixed, GCC's.
  TrialRng a(7, 3), b(7, 3);
  const Eigen::Vector3d u = a.uniform3();
  const double uz = b.uniform(), uy = b.uniform(), ux = b.uniform();
  CHECK(u == Eigen::Vector3d(ux, uy, uz));
  const Eigen::Vector3d n1 = a.normal3(), n2 = a.normal3();  // the Box-Muller spare crosses vectors
  const double z1 = b.normal(), y1 = b.normal(), x1 = b.normal();
  const double z2 = b.normal(), y2 = b.normal(), x2 = b.normal();
  CHECK(n1 == Eigen::Vector3d(x1, y1, z1));
  CHECK(n2 == Eigen::Vector3d(x2, y2, z2));
  CHECK(a.next() == b.next());
}

TEST_CASE("Coverage factors, chi-square quantile, ellipsoid, numerical tolerance", "[mc][coverage]") {
  CHECK(normal_coverage_factor(0.95) == Approx(1.959963984540054).epsilon(1e-13));
  CHECK(normal_coverage_factor(0.99) == Approx(2.5758293035489).epsilon(1e-12));
  CHECK(chi_square_3_quantile(0.95) == Approx(7.814727903251178).epsilon(1e-12));
  CHECK(chi_square_3_cdf(chi_square_3_quantile(0.5)) == Approx(0.5).epsilon(1e-13));
  CHECK(std::isnan(normal_quantile(0.0)));
  CHECK(std::isnan(normal_quantile(1.0)));
  CHECK(std::isnan(chi_square_3_quantile(1.0)));
  CHECK(std::isnan(normal_coverage_factor(1.0)));
}

TEST_CASE("Quantiles to a few ulp in both tails, against 40-digit references", "[mc][coverage]") {
  // References: mpmath 1.2.1 at 40 digits, on the exact double p (mpf(p)), solving the CDF (or
  // its complement above 1/2) in log space by bisection; the double p as written here.
  // 8 ulp: Boost.Math documents its erf_inv and gamma_p_inv to a few epsilon.
  const auto ulps = [](double got, double want) { return std::abs(got - want) / (std::numeric_limits<double>::epsilon() * std::abs(want)); };
  struct Q {
    double p, x;
  };
  for (const Q& q : {Q{0.975, 1.9599639845400538556}, Q{0.995, 2.5758293035489004539}, Q{0.6, 0.25334710313579974132},
                     Q{1.0 - 1e-12, 7.0344869100478352057}, Q{1e-12, -7.0344838253011319326}, Q{1e-300, -37.047096299361199237},
                     Q{1.0 - 0x1p-53, 8.2095361516013868556}}) {
    CAPTURE(q.p);
    CHECK(ulps(normal_quantile(q.p), q.x) < 8.0);  // the bisection on Phi was 1e-6 relative off at 1 - 1e-12
    if (q.p > 0.5) CHECK(ulps(normal_coverage_factor(2.0 * q.p - 1.0), q.x) < 8.0);
  }
  CHECK(normal_quantile(0.5) == 0.0);
  // k_p where 0.5 + 0.5 p is not a double (p = 1 - 3 2^-53: the half-way tail 1.5 2^-53 rounds
  // to 2^-53 or 2^-52): only the route through the exact 1 - p keeps its digits (mutant C2).
  CHECK(ulps(normal_coverage_factor(1.0 - 3 * 0x1p-53), 8.1607078408585831755) < 8.0);
  CHECK(ulps(normal_coverage_factor(1.0 - 5 * 0x1p-53), 8.0987842043543016312) < 8.0);
  for (const Q& q : {Q{0.95, 7.8147279032511779735}, Q{0.99, 11.34486673014437001}, Q{0.5, 2.3659738843753382661},
                     Q{1e-10, 5.2093976214344803303e-7}, Q{1e-100, 5.2093970786780450618e-67},  // was 1.7e-16
                     Q{1e-300, 2.4179879310247045015e-200}, Q{0.999999999999999, 72.944138671129390748}}) {
    CAPTURE(q.p);
    CHECK(ulps(chi_square_3_quantile(q.p), q.x) < 8.0);
    // The CDF at the reference is p again, also far in the lower tail (where erf - sqrt(2x/pi)
    // exp(-x/2) cancels to nothing).
    CHECK(ulps(chi_square_3_cdf(q.x), q.p) < 16.0);
  }
  const Eigen::Matrix3d U = Eigen::Vector3d(4e-6, 9e-6, 1e-6).asDiagonal();
  const CoverageEllipsoid e = coverage_ellipsoid(U);
  CHECK(e.semi_axes[0] == Approx(std::sqrt(7.814727903251178 * 9e-6)).epsilon(1e-12));
  CHECK(e.semi_axes[2] == Approx(std::sqrt(7.814727903251178 * 1e-6)).epsilon(1e-12));
  CHECK(std::abs(e.directions(1, 0)) == Approx(1.0));
  CHECK(e.largest_standard_uncertainty == Approx(3e-3));
  // JCGM 101 7.9.2: u = 5.0757e-3 with 2 significant digits is 51e-4: delta = 0.5e-4.
  CHECK(numerical_tolerance(5.0757e-3, 2) == Approx(0.5e-4));
  CHECK(numerical_tolerance(0.0000321, 2) == Approx(0.5e-6));
  CHECK(numerical_tolerance(2.85e-3, 1) == Approx(0.5e-3));
}

TEST_CASE("Monte Carlo agrees with the linear propagation across the cube", "[mc][property]") {
  const CircularDesign d;
  const Cube cube{Eigen::Vector3d(2, 0, 685), 158.6};
  const auto which = GENERATE(0, 1, 2, 3, 4, 7, 8);  // corners 0-7 and the centre (8)
  const Eigen::Vector3d Q = which == 8 ? cube.center : cube.corner(which);
  const bool correlated = which % 2 == 1;
  ErrorModel inputs = table1_inputs();
  if (correlated) {  // (A0, A1) and (r, R) jointly normal with correlations, A-1 rectangular
    inputs.U_x(0, 1) = inputs.U_x(1, 0) = 0.6 * inputs.U_x(0, 0);
    inputs.U_x(3, 4) = inputs.U_x(4, 3) = 0.8 * inputs.U_x(3, 3);
  }
  MonteCarloOptions o = table1_options();
  o.trials = 100'000;
  o.seed = 2026;
  const MonteCarloResult mc = monte_carlo_point(inputs, Q, o);
  REQUIRE(mc.status == Status::ok);
  const Sensitivity A = sensitivity_at_point(d, Q);
  const Eigen::Matrix3d U = propagate(A.J_Q_x, Eigen::Matrix<double, 5, 5>(inputs.U_x));
  INFO("point " << Q.transpose() << (correlated ? " correlated" : " independent") << "\nMC\n" << mc.covariance << "\nGUM\n" << U);
  // The model is linear to ~1e-5 relative over +-10 um, so the statistics set the tolerance:
  // a variance to 5 standard errors sqrt(2/N) (kurtosis <= 3), a correlation to 5/sqrt(N),
  // the mean to 5 sqrt(U_kk/N).
  const double n = static_cast<double>(mc.trials);
  for (int k = 0; k < 3; ++k) {
    CHECK(std::abs(mc.covariance(k, k) / U(k, k) - 1.0) <= 5.0 * std::sqrt(2.0 / n));
    CHECK(std::abs(mc.mean[k] - Q[k]) <= 5.0 * std::sqrt(U(k, k) / n));
    for (int l = k + 1; l < 3; ++l) {
      const double r_mc = mc.covariance(k, l) / std::sqrt(mc.covariance(k, k) * mc.covariance(l, l));
      const double r_gum = U(k, l) / std::sqrt(U(k, k) * U(l, l));
      CHECK(std::abs(r_mc - r_gum) <= 5.0 / std::sqrt(n));
    }
  }
}

TEST_CASE("The adaptive run stops no sooner than JCGM 101 7.9's rule allows", "[mc][adaptive]") {
  // JCGM 101 7.9.4 stops when twice the standard deviation of the h batch averages is within
  // delta (numerical_tolerance of u with n_dig digits) for the mean, u and both interval ends.
  // For the mean alone that deviation is u / sqrt(B h) (B trials a batch), so the rule cannot
  // stop before h >= 4 u^2 / (B delta^2); the interval ends need more. A rule that stopped
  // after two batches gives h = 2 here (needed: about 6 for Qx).
  long total_h = 0;
  double total_needed = 0.0;
  for (const std::uint64_t seed : {1ULL, 2ULL, 3ULL, 4ULL, 5ULL}) {
    MonteCarloOptions o = table1_options();
    o.seed = seed;
    const MonteCarloResult mc = monte_carlo_point(table1_inputs(), Eigen::Vector3d(2, 0, 685), o);
    REQUIRE(mc.status == Status::ok);
    REQUIRE(mc.stabilised);
    CHECK(mc.trials == static_cast<long>(mc.batches) * mc.batch_size);
    double needed = 0.0;
    for (int k = 0; k < 3; ++k) {
      const double u = std::sqrt(mc.covariance(k, k)), delta = numerical_tolerance(u, o.significant_digits);
      needed = std::max(needed, 4.0 * u * u / (static_cast<double>(mc.batch_size) * delta * delta));
    }
    CAPTURE(seed, mc.batches, needed);
    CHECK(mc.batches >= 0.5 * needed);  // one run: its own batches' spread may be half the expected
    total_h += mc.batches;
    total_needed += needed;
  }
  CHECK(static_cast<double>(total_h) >= total_needed);  // over five runs, at least the mean's rule
}

TEST_CASE("Monte Carlo is identical for any thread count and reproducible by seed", "[mc][determinism]") {
  const CircularDesign d;
  MonteCarloOptions one = table1_options(), two = table1_options();
  one.trials = two.trials = 30'000;
  one.threads = 1;
  two.threads = 2;
  const MonteCarloResult a = monte_carlo_point(table1_inputs(), Eigen::Vector3d(30, -20, 700), one);
  const MonteCarloResult b = monte_carlo_point(table1_inputs(), Eigen::Vector3d(30, -20, 700), two);
  CHECK(a.covariance == b.covariance);
  CHECK(a.mean == b.mean);
  CHECK(a.low == b.low);
  two.seed = 2;
  const MonteCarloResult c = monte_carlo_point(table1_inputs(), Eigen::Vector3d(30, -20, 700), two);
  CHECK(c.mean != a.mean);
}

TEST_CASE("GUM validation (JCGM 101 section 8): normal inputs pass, Table 1's rectangular ones do not", "[mc][validation]") {
  const CircularDesign d;
  const Eigen::Vector3d Q(2, 0, 685);
  const Sensitivity A = sensitivity_at_point(d, Q);
  SECTION("normal inputs: the output is normal and the GUM interval is validated") {
    const ErrorModel inputs = table1_inputs();
    const MonteCarloOptions o = table1_options(Distribution::normal);  // adaptive
    const MonteCarloResult mc = monte_carlo_point(inputs, Q, o);
    REQUIRE(mc.status == Status::ok);
    CHECK(mc.stabilised);
    CHECK(mc.trials >= 20'000);
    const auto v = validate_gum(mc, propagate(A.J_Q_x, Eigen::Matrix<double, 5, 5>(inputs.U_x)), o);
    for (int k = 0; k < 3; ++k) {
      INFO("coordinate " << k << " d_low " << v[k].d_low << " d_high " << v[k].d_high << " delta " << v[k].delta);
      CHECK(v[k].passed);
    }
  }
  SECTION("rectangular inputs: Q_x is a sum of three rectangulars, flatter than a normal") {
    const ErrorModel inputs = table1_inputs();
    MonteCarloOptions o = table1_options();
    o.trials = 200'000;
    const MonteCarloResult mc = monte_carlo_point(inputs, Q, o);
    const auto v = validate_gum(mc, propagate(A.J_Q_x, Eigen::Matrix<double, 5, 5>(inputs.U_x)), o);
    // The true 95 % half-width is about 3.8 % below 1.96 u: d ~ 3.8e-4 mm against delta = 5e-5 mm,
    // far beyond the quantiles' statistical error (~2e-5 mm at 2e5 trials).
    CHECK_FALSE(v[0].passed);
    CHECK(v[0].d_high > 4 * v[0].delta);
    CHECK(mc.high[0] - mc.low[0] < v[0].gum_high - v[0].gum_low);  // the GUM interval is the wider
  }
}

TEST_CASE("Budget: contributions, and shares that sum to the whole variance", "[budget]") {
  const CircularDesign d;
  const Sensitivity A = sensitivity_at_point(d, Eigen::Vector3d(-40, 60, 720));
  REQUIRE(A.status == Status::ok);
  Eigen::Matrix<double, 5, 5> U_x = paper_input_covariance();
  const auto correlated = GENERATE(false, true);
  if (correlated) {
    U_x(0, 2) = U_x(2, 0) = -0.4 * U_x(0, 0);
    U_x(1, 4) = U_x(4, 1) = 0.5 * std::sqrt(U_x(1, 1) * U_x(4, 4));
  }
  const UncertaintyBudget b = uncertainty_budget(A.J_Q_x, U_x);
  const Eigen::Matrix3d U_y = propagate(A.J_Q_x, U_x);
  for (int k = 0; k < 3; ++k) {
    CHECK(b.variance[k] == Approx(U_y(k, k)).epsilon(1e-13));
    CHECK(b.share.row(k).sum() + b.covariance_share[k] == Approx(1.0).epsilon(1e-13));
    for (int i = 0; i < 5; ++i) CHECK(b.contribution(k, i) == Approx(std::abs(A.J_Q_x(k, i)) * std::sqrt(U_x(i, i))));
    // Each share and the covariance share on their own (the sum to 1 alone would pass a
    // covariance share computed as the remainder, or shares scaled together).
    double off = 0.0;
    for (int i = 0; i < 5; ++i) {
      CHECK(b.share(k, i) == Approx(A.J_Q_x(k, i) * A.J_Q_x(k, i) * U_x(i, i) / U_y(k, k)).epsilon(1e-13));
      for (int j = 0; j < 5; ++j)
        if (j != i) off += A.J_Q_x(k, i) * A.J_Q_x(k, j) * U_x(i, j);
    }
    CHECK(b.covariance_share[k] == Approx(off / U_y(k, k)).margin(1e-15));
  }
  if (!correlated) CHECK(b.covariance_share.isZero());
  if (correlated) CHECK_FALSE(b.covariance_share.isZero());
}

TEST_CASE("Monte Carlo leaves out the machines that find no pose, while they are few, and says how many", "[mc][failed]") {
  // The paper's machine with a rod tolerance of +-600 mm on A0: a share of the machines drawn
  // have a rod too short (or too long) for any pose of the nominal branch. Their trials are
  // counted, named by index, left out, and the results are those of the other trials; above
  // `max_failed_fraction` the run stops.
  ErrorModel model = table1_inputs();
  model.U_x(0, 0) = 600.0 * 600.0 / 3.0;
  MonteCarloOptions o = table1_options();
  o.distributions[0].scale = 600.0;
  o.trials = 20000;
  o.threads = 2;
  o.max_failed_fraction = 1.0;
  const Eigen::Vector3d Q(2.0, 0.0, 685.0);
  const MonteCarloResult r = monte_carlo_point(model, Q, o);
  REQUIRE(r.status == Status::ok);
  // Recounted trial by trial with the scalar forward kinematics from the same draws.
  const InverseResult<double> ik = inverse_kinematics(model.geometry, Q);
  const detail::InputSampler sampler(model, o.distributions);
  const auto D = model.directions();
  // Trials [0, n): the sum of the points found, and the trials that found none.
  const auto recount = [&](long n, std::vector<long>& failed) {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    for (long t = 0; t < n; ++t) {
      TrialRng rng(o.seed, static_cast<std::uint64_t>(t));
      const Geometry<double> g = perturbed_geometry(model.geometry, ParameterVector<double>(D * sampler.draw_inputs(rng)));
      const ForwardResult<double> fk = forward_kinematics(g, joint_lengths_of_commanded(g, ik.commanded), ik.pose);
      if (has_pose(fk.status))
        sum += fk.point;
      else
        failed.push_back(t);
    }
    return sum;
  };
  std::vector<long> failed;
  const Eigen::Vector3d sum = recount(o.trials, failed);
  INFO(failed.size() << " of " << o.trials << " failed");
  REQUIRE(failed.size() > 100);
  REQUIRE(failed.size() < static_cast<std::size_t>(o.trials / 2));
  CHECK(r.failed_trials == static_cast<long>(failed.size()));
  CHECK(r.trials == o.trials - r.failed_trials);
  REQUIRE(r.failed_trial_indices.size() == 10);
  for (std::size_t i = 0; i < 10; ++i) CHECK(r.failed_trial_indices[i] == failed[i]);
  const Eigen::Vector3d mean = sum / static_cast<double>(r.trials);
  CHECK((r.mean - mean).norm() <= 1e-9);
  // Adaptive, every failure allowed: the batches compacted one by one keep the same trials.
  MonteCarloOptions all = o;
  all.trials = 0;
  all.max_failed_fraction = 1.0;
  all.significant_digits = 1;
  const MonteCarloResult ar = monte_carlo_point(model, Q, all);
  REQUIRE(ar.status == Status::ok);
  REQUIRE(ar.batches >= 2);
  const long drawn = ar.batches * ar.batch_size;
  CHECK(ar.trials + ar.failed_trials == drawn);
  std::vector<long> afailed;
  const Eigen::Vector3d asum = recount(drawn, afailed);
  CHECK(ar.failed_trials == static_cast<long>(afailed.size()));
  CHECK((ar.mean - asum / static_cast<double>(ar.trials)).norm() <= 1e-9);
  // Above the allowed share: not_converged, the counts as far as it got.
  o.max_failed_fraction = 0.5 * static_cast<double>(failed.size()) / o.trials;
  const MonteCarloResult stop = monte_carlo_point(model, Q, o);
  CHECK(stop.status == Status::not_converged);
  CHECK(stop.failed_trials == static_cast<long>(failed.size()));
  // The default share (0.1 %) with adaptive batches: stops at the first batch, as before.
  MonteCarloOptions adaptive = table1_options();
  adaptive.distributions[0].scale = 600.0;
  const MonteCarloResult a = monte_carlo_point(model, Q, adaptive);
  CHECK(a.status == Status::not_converged);
  CHECK(a.batches == 1);
  // Without failures nothing changes: Table 1's inputs, every trial kept.
  const MonteCarloResult plain = monte_carlo_point(table1_inputs(), Q, table1_options());
  CHECK(plain.status == Status::ok);
  CHECK(plain.failed_trials == 0);
  CHECK(plain.failed_trial_indices.empty());
}

TEST_CASE("Budget terms: non-negative, adding up to each variance, unit-free, canonical for equal eigenvalues", "[budget]") {
  // Issue 51: with correlated inputs (a calibration's covariance) the per-input shares
  // c^2 u^2 / u^2(Q) ran to 34,428 % beside a covariance share of about -34,300 %.
  std::mt19937_64 rng(5151);
  std::normal_distribution<double> N(0.0, 1.0);
  for (int trial = 0; trial < 50; ++trial) {
    const int n = 7;
    // Inputs 0, 1 alone; 2-4 one correlated group, 5-6 another (rank-deficient in some trials).
    Eigen::MatrixXd U = Eigen::MatrixXd::Zero(n, n);
    U(0, 0) = std::pow(1e-3 * (1 + trial % 3), 2);
    U(1, 1) = 4e-6;
    const auto block = [&](int at, int g, bool singular) {
      Eigen::MatrixXd B(g, g + (singular ? -1 : 2));
      for (Eigen::Index i = 0; i < B.rows(); ++i)
        for (Eigen::Index j = 0; j < B.cols(); ++j) B(i, j) = N(rng) * std::pow(10.0, -3.0 - (i % 3));
      U.block(at, at, g, g) = B * B.transpose();
    };
    block(2, 3, trial % 5 == 0);
    block(5, 2, false);
    Eigen::Matrix<double, 3, Eigen::Dynamic> A(3, n);
    for (int k = 0; k < 3; ++k)
      for (int i = 0; i < n; ++i) A(k, i) = N(rng) * std::pow(10.0, i % 4);
    const std::vector<BudgetDirection> dirs = budget_directions(U);
    REQUIRE(dirs.size() >= 5);
    CHECK(dirs[0].inputs == std::vector<int>{0});
    CHECK(dirs[1].inputs == std::vector<int>{1});
    const Eigen::Matrix<double, 3, Eigen::Dynamic> c = budget_direction_contributions(A, U, dirs);
    const Eigen::Vector3d var = (A * U * A.transpose()).diagonal();
    for (int k = 0; k < 3; ++k) {
      CHECK(c.row(k).minCoeff() >= 0.0);
      CHECK(c.row(k).squaredNorm() == Approx(var[k]).epsilon(1e-12));
    }
    // Alone, a term is the input's own contribution |c| u.
    for (int k = 0; k < 3; ++k) CHECK(c(k, 0) == Approx(std::abs(A(k, 0)) * std::sqrt(U(0, 0))).epsilon(1e-14));
    // Units: input 3 in other units (x1000, its sensitivity / 1000): the same terms.
    Eigen::MatrixXd U2 = U;
    U2.row(3) *= 1000.0;
    U2.col(3) *= 1000.0;
    Eigen::Matrix<double, 3, Eigen::Dynamic> A2 = A;
    A2.col(3) /= 1000.0;
    const Eigen::Matrix<double, 3, Eigen::Dynamic> c2 = budget_direction_contributions(A2, U2, budget_directions(U2));
    REQUIRE(c2.cols() == c.cols());
    CHECK_THAT(Eigen::MatrixXd(c2), IsNear(Eigen::MatrixXd(c), 1e-10 * c.maxCoeff(), 0.0));
  }
  // Three lead errors equally correlated (0.5): lambda 2 along (1, 1, 1), 0.5 twice, whose basis
  // is the inputs' own projected in order: (2, -1, -1) / sqrt 6, then (0, 1, -1) / sqrt 2.
  Eigen::MatrixXd R = Eigen::MatrixXd::Constant(3, 3, 0.5);
  R.diagonal().setOnes();
  const std::vector<BudgetDirection> d = budget_directions(1e-10 * R);
  REQUIRE(d.size() == 3);
  CHECK(d[0].eigenvalue == Approx(2.0));
  CHECK_THAT(Eigen::MatrixXd(d[0].weights), IsNear(Eigen::MatrixXd(Eigen::Vector3d::Constant(1.0 / std::sqrt(3.0))), 1e-12, 0.0));
  CHECK(d[1].eigenvalue == Approx(0.5));
  CHECK_THAT(Eigen::MatrixXd(d[1].weights), IsNear(Eigen::MatrixXd(Eigen::Vector3d(2, -1, -1) / std::sqrt(6.0)), 1e-12, 0.0));
  CHECK_THAT(Eigen::MatrixXd(d[2].weights), IsNear(Eigen::MatrixXd(Eigen::Vector3d(0, 1, -1) / std::sqrt(2.0)), 1e-12, 0.0));
}
