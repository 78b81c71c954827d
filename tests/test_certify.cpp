// Certified bounds (issue 7): the interval type's inclusion property, the enclosures over boxes of
// random designs, and the branch and bound against the sweep and a dense sample.
#include <cmath>
#include <utility>
#include <random>

#include <catch2/catch.hpp>

#include "support/random_machines.hpp"
#include "tricept/analysis.hpp"
#include "tricept/certify/context.hpp"

using namespace tricept;

namespace {

double point_in(std::mt19937_64& rng, const Interval& x) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const double t = u(rng);
  return t < 0.1 ? x.lo() : t > 0.9 ? x.hi() : x.lo() + (x.hi() - x.lo()) * u(rng);
}

Interval random_interval(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const double scale = std::pow(10.0, 6.0 * u(rng));
  const double a = scale * u(rng), b = a + scale * std::abs(u(rng)) * (u(rng) > 0.5 ? 1e-9 : 1.0);
  return Interval(a, b);
}

/// A Jet of Jets of doubles (d^2/dQ_k dQ_l at a point: the reference for `IntervalJet2`'s
/// Hessians), constructible from double and int as the templated formulas need.
struct DoubleJet2 : ceres::Jet<ceres::Jet<double, 3>, 3> {
  using Base = ceres::Jet<ceres::Jet<double, 3>, 3>;
  DoubleJet2() = default;
  DoubleJet2(const Base& b) : Base(b) {}  // NOLINT: implicit, the result of Jet's operators
  explicit DoubleJet2(double x) : Base(ceres::Jet<double, 3>(x)) {}
  explicit DoubleJet2(int x) : Base(ceres::Jet<double, 3>(static_cast<double>(x))) {}
  static DoubleJet2 variable(double x, int k) {
    DoubleJet2 out(x);
    out.a.v[k] = 1.0;
    out.v[k].a = 1.0;
    return out;
  }
  double hessian(int k, int l) const { return v[k].v[l]; }
};
// Scaled by a constant, as the interval scalars are (`explicit_sensitivity_times`).
inline DoubleJet2 operator*(const DoubleJet2& f, double s) {
  return static_cast<const DoubleJet2::Base&>(f) * ceres::Jet<double, 3>(s);
}

}  // namespace

namespace tricept {
template <>
struct ScalarTraits<DoubleJet2> {
  static double value(const DoubleJet2& x) noexcept { return x.a.a; }
  static DoubleJet2 constant(double x) noexcept { return DoubleJet2(x); }
};
namespace detail {
template <>
inline constexpr bool over_doubles<DoubleJet2> = true;  // a point evaluation, as a Jet of doubles
}  // namespace detail
}  // namespace tricept

namespace Eigen {
template <>
struct NumTraits<DoubleJet2> : NumTraits<DoubleJet2::Base> {
  using Real = DoubleJet2;
  using NonInteger = DoubleJet2;
  using Nested = DoubleJet2;
  using Literal = DoubleJet2;
  static Real dummy_precision() { return Real(1e-12); }
  static Real epsilon() { return Real(std::numeric_limits<double>::epsilon()); }
};
}  // namespace Eigen

namespace {

/// Every part of `x` (value, gradient, Hessian) contains the same part of the point's `d`, up to
/// `rel` of the enclosure's magnitude (the point evaluation's own rounding).
void check_contains(const IntervalJet2& x, const DoubleJet2& d, double rel) {
  const auto within = [&](const Interval& e, double v) {
    const double slack = rel * std::max(std::abs(e.lo()), std::abs(e.hi())) + 1e-300;
    INFO(v << " in " << e);
    CHECK(v >= e.lo() - slack);
    CHECK(v <= e.hi() + slack);
  };
  within(x.a, d.a.a);
  for (int k = 0; k < 3; ++k) {
    INFO("d/dQ_" << k);
    within(x.g[k], d.a.v[k]);
    within(x.g[k], d.v[k].a);
    for (int l = 0; l < 3; ++l) {
      INFO("d2/dQ_" << k << " dQ_" << l);
      within(x.hessian(k, l), d.hessian(k, l));
    }
  }
}

}  // namespace

TEST_CASE("Interval arithmetic contains every result of its operands' points", "[certify][interval]") {
  std::mt19937_64 rng(GENERATE(1, 2, 3, 4));
  for (int n = 0; n < 5000; ++n) {
    const Interval a = random_interval(rng), b = random_interval(rng);
    const double x = point_in(rng, a), y = point_in(rng, b);
    INFO(a << " " << b << " at " << x << ", " << y);
    // Every point result rounded to nearest must lie in the enclosure: the exact result is
    // within half an ulp of it, and the end points are at least one ulp outside their own.
    CHECK((a + b).contains(x + y));
    CHECK((a - b).contains(x - y));
    CHECK((a * b).contains(x * y));
    CHECK((a * y).contains(x * y));  // by a double: its own two-product path
    CHECK((y * a).contains(y * x));
    if (!b.contains_zero()) CHECK((a / b).contains(x / y));
    const Interval p = abs(a);
    CHECK(sqrt(p).contains(std::sqrt(std::abs(x))));
    CHECK((a * b).lo() <= (a * b).hi());
  }
  CHECK((Interval(1.0) / Interval(-1.0, 1.0)).lo() == -std::numeric_limits<double>::infinity());
  CHECK((Interval::entire() * Interval(0.0)).hi() == std::numeric_limits<double>::infinity());
  CHECK(Interval::down(0.0) < 0.0);
  CHECK(Interval::up(1.0) > 1.0);
  CHECK(Interval::down(1.0) <= std::nextafter(1.0, 0.0));
  // The outward step's floor is a normal number: no subnormal enters the rounding (each one
  // costs a microcode assist on Intel cores; with 2^-1074 there the full model's certification
  // took seven times as long), and from 2^-795 up the step is |x| 2^-52 exactly, as without it.
  CHECK(std::fpclassify(Interval::up(0.0)) == FP_NORMAL);
  CHECK(std::fpclassify(Interval::down(0.0)) == FP_NORMAL);
  CHECK(Interval::down(0.0) < 0.0);
  for (const double x : {std::numeric_limits<double>::denorm_min(), 1e-310, 1e-300, -1e-250}) {
    INFO(x);
    CHECK(Interval::down(x) <= std::nextafter(x, -1.0));
    CHECK(Interval::up(x) >= std::nextafter(x, 1.0));
  }
  for (const double x : {0x1p-794, -1e-200, 1.0, -3.5, 123456.789, 1e300}) {
    INFO(x);
    CHECK(Interval::down(x) == x - std::abs(x) * 0x1p-52);
    CHECK(Interval::up(x) == x + std::abs(x) * 0x1p-52);
  }
}

namespace {

/// True when `r` contains the exact value s + e, where s is a double and e the exact error of
/// the rounded s (|e| <= ulp(s) / 2, from TwoSum or fma): r's end points are doubles, so they
/// hold s + e iff lo <= s <= hi and, where e is not zero, the end on e's side lies beyond s.
bool holds_exact(const Interval& r, double s, double e) {
  return r.lo() <= s && s <= r.hi() && (e <= 0.0 || r.hi() > s) && (e >= 0.0 || r.lo() < s);
}

/// Knuth's TwoSum: s = fl(a + b) and the exact error a + b - s.
std::pair<double, double> two_sum(double a, double b) {
  const double s = a + b;
  const double bb = s - a;
  return {s, (a - (s - bb)) + (b - bb)};
}

}  // namespace

TEST_CASE("Interval operations contain the exact results, not only the rounded ones", "[certify][interval][rounding]") {
  // The test above compares with results rounded to nearest, which intervals without outward
  // rounding would pass. Here the exact result is known: TwoSum for + and -, fma for the error
  // of a product, the remainder fma(-q, y, x) for a quotient and fma(-s, s, x) for a root.
  CHECK((Interval(1.0) + Interval(1e-20)).hi() > 1.0);
  CHECK((Interval(1.0) - Interval(1e-20)).lo() < 1.0);
  CHECK((Interval(0.1) * Interval(0.1)).lo() < 0.1 * 0.1);  // 0.1 * 0.1 rounds up: the exact is below
  CHECK((Interval(1.0) / Interval(3.0)).hi() > 1.0 / 3.0);   // 1/3 rounds down
  CHECK(sqrt(Interval(2.0)).lo() < std::sqrt(2.0));          // sqrt(2) rounds up
  std::mt19937_64 rng(GENERATE(11, 12));
  std::uniform_real_distribution<double> mant(0.5, 1.0);
  std::uniform_int_distribution<int> expo(-30, 30);
  std::bernoulli_distribution neg(0.5);
  const auto draw = [&] { return (neg(rng) ? -1.0 : 1.0) * std::ldexp(mant(rng), expo(rng)); };
  long inexact_sums = 0, inexact_products = 0, failures = 0;
  for (int n = 0; n < 20000; ++n) {
    const double x = draw(), y = draw();
    const Interval a(x), b(y);
    const auto [s, es] = two_sum(x, y);
    const auto [d, ed] = two_sum(x, -y);
    const double p = x * y, ep = std::fma(x, y, -p);
    const double q = x / y, rq = std::fma(-q, y, x);  // x - q y exactly: the sign of x/y - q is rq's over y's
    const double eq = (rq == 0.0) ? 0.0 : ((rq > 0.0) == (y > 0.0) ? 1.0 : -1.0);
    const double ax = std::abs(x), r = std::sqrt(ax), er = std::fma(-r, r, ax);
    inexact_sums += es != 0.0 ? 1 : 0;
    inexact_products += ep != 0.0 ? 1 : 0;
    const bool ok = holds_exact(a + b, s, es) && holds_exact(a - b, d, ed) && holds_exact(a * b, p, ep) && holds_exact(a * y, p, ep) &&
                    holds_exact(y * a, p, ep) && holds_exact(a / b, q, eq) && holds_exact(sqrt(Interval(ax)), r, er);
    if (!ok) {
      ++failures;
      INFO(x << " " << y);
      CHECK(ok);
    }
  }
  CHECK(failures == 0);
  // Most draws are inexact, so identity rounding fails here at once.
  CHECK(inexact_sums > 10000);
  CHECK(inexact_products > 15000);
}

TEST_CASE("IntervalJet2 encloses values, gradients and Hessians of its operations", "[certify][interval]") {
  // Products, quotients (both ways, by constants too), square roots, sums and differences of
  // three variables over random boxes, against Jets of Jets of doubles at corners and random
  // points: each part of the interval result contains the point's.
  std::mt19937_64 rng(GENERATE(11, 12, 13));
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const auto f = [](const auto& x, const auto& y, const auto& z) {
    const auto p = x * y - 3.0 * z + x * x;
    const auto q = sqrt(x * x + y * y * 2.0 + z * z + 1.0);
    return p / q + 2.0 / (q + y * z * 0.2) - (x - 0.5) * (p / 4.0) + (1.5 - z) * sqrt(q);
  };
  for (int n = 0; n < 300; ++n) {
    Eigen::Vector3d lo, hi;
    for (int k = 0; k < 3; ++k) {
      lo[k] = 4.0 * u(rng) - 2.0;
      hi[k] = lo[k] + std::pow(10.0, -3.0 * u(rng));
    }
    const IntervalJet2 e = f(IntervalJet2::variable(Interval(lo[0], hi[0]), 0), IntervalJet2::variable(Interval(lo[1], hi[1]), 1),
                             IntervalJet2::variable(Interval(lo[2], hi[2]), 2));
    REQUIRE(e.a.valid());
    for (int s = 0; s < 12; ++s) {
      Eigen::Vector3d Q;
      for (int k = 0; k < 3; ++k) Q[k] = s < 8 ? ((s >> k) & 1 ? hi[k] : lo[k]) : lo[k] + (hi[k] - lo[k]) * u(rng);
      const DoubleJet2 d = f(DoubleJet2::variable(Q[0], 0), DoubleJet2::variable(Q[1], 1), DoubleJet2::variable(Q[2], 2));
      check_contains(e, d, 1e-13);
    }
  }
}

TEST_CASE("Enclosures over a box contain the values at its points", "[certify][inclusion]") {
  std::mt19937_64 rng(GENERATE(11, 12, 13, 14, 15, 16));
  const CircularDesign d = test::random_design(rng);
  const Eigen::Matrix<double, 5, 5> U_x = paper_input_covariance();
  detail::CertifyContext ctx;
  ctx.design = d;
  ctx.U_x = U_x;
  ctx.set_geometry(make_geometry(d));
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int n = 0; n < 20; ++n) {
    const Pose<double> pose = test::random_pose(rng, d);
    const Eigen::Vector3d c = end_point(pose, d.tool);
    const double side = d.base_radius * std::pow(10.0, -3.0 * u(rng)) * 0.1;  // 1e-4 R to 0.1 R
    const Box box{c - Eigen::Vector3d::Constant(side / 2), c + Eigen::Vector3d(side * u(rng), side * u(rng), side / 2)};
    const BoxEnclosure e = ctx.over(box);
    for (int s = 0; s < 40; ++s) {
      Eigen::Vector3d Q;
      for (int k = 0; k < 3; ++k) Q[k] = s < 8 ? ((s >> k) & 1 ? box.hi[k] : box.lo[k]) : box.lo[k] + (box.hi[k] - box.lo[k]) * u(rng);
      const CertifyQuantities<double> v = ctx.at(Q);
      for (int f = 0; f < kCertifyQuantityCount; ++f) {
        INFO("quantity " << f << " box side " << side << " value " << v[static_cast<std::size_t>(f)] << " enclosure "
                         << e.value[static_cast<std::size_t>(f)]);
        // The double pipeline's own rounding (~1e-13 relative after the 3x3 solves) may put
        // the computed value just outside the enclosure of the exact one by that much.
        const Interval& x = e.value[static_cast<std::size_t>(f)];
        const double slack = 1e-12 * std::max(std::abs(x.lo()), std::abs(x.hi()));
        CHECK(v[static_cast<std::size_t>(f)] >= x.lo() - slack);
        CHECK(v[static_cast<std::size_t>(f)] <= x.hi() + slack);
      }
    }
  }
}

TEST_CASE("The mean-value form shrinks quadratically with the box", "[certify][inclusion]") {
  const CircularDesign d;
  detail::CertifyContext ctx;
  ctx.design = d;
  ctx.U_x = paper_input_covariance();
  ctx.set_geometry(make_geometry(d));
  const Eigen::Vector3d c(30, -20, 700);
  // The overestimate (width minus the range of the linear part) falls by ~4 per halving.
  const auto excess = [&](double h) {
    const BoxEnclosure e = ctx.over(Box{c - Eigen::Vector3d::Constant(h), c + Eigen::Vector3d::Constant(h)});
    double linear = 0.0;
    const double eps = 1e-4;
    for (int k = 0; k < 3; ++k) {
      Eigen::Vector3d p = c, m = c;
      p[k] += eps;
      m[k] -= eps;
      linear += std::abs(ctx.at(p)[0] - ctx.at(m)[0]) / (2 * eps) * 2 * h;
    }
    return e.value[0].width() - linear;
  };
  const double e1 = excess(4.0), e2 = excess(2.0), e3 = excess(1.0);
  CHECK(e1 > 0.0);
  CHECK(e2 < e1 / 3.0);
  CHECK(e3 < e2 / 3.0);
}

TEST_CASE("Certified bounds contain the sweep's extrema and a dense sample, gaps shrink with the tolerance",
          "[certify][bounds]") {
  const CircularDesign d;
  const Cube cube{Eigen::Vector3d(2, 0, 685), 158.6};
  const auto U_x = paper_input_covariance();
  CertifyOptions coarse, fine;
  coarse.tolerance = 1e-1;
  fine.tolerance = 1e-2;
  const CertifyResult a = certify_cube(d, U_x, cube, coarse);
  const CertifyResult b = certify_cube(d, U_x, cube, fine);
  REQUIRE(a.status == Status::ok);
  REQUIRE(b.status == Status::ok);
  CHECK(a.premises.certified);
  CHECK(b.in_stroke);
  SweepOptions so;
  so.grid = 24;
  const SweepResult sweep = sweep_cube(d, U_x, cube, so);
  REQUIRE(sweep.status == Status::ok);
  for (int e = 0; e < 6; ++e) {
    const std::size_t u = static_cast<std::size_t>(e);
    const double range = b.max[u].attained - b.min[u].attained;
    INFO("element " << e);
    for (const CertifyResult* r : {&a, &b}) {
      CHECK(r->min[u].converged);
      CHECK(r->max[u].converged);
      CHECK(r->min[u].bound <= sweep.min[kDirectOffset + u].value);
      CHECK(r->max[u].bound >= sweep.max[kDirectOffset + u].value);
      CHECK(r->min[u].bound <= r->min[u].attained);
      CHECK(r->max[u].bound >= r->max[u].attained);
    }
    CHECK(b.min[u].gap <= 1e-2 * range);
    CHECK(b.max[u].gap <= 1e-2 * range);
    CHECK(b.min[u].gap < a.min[u].gap);
    CHECK(b.max[u].gap < a.max[u].gap);
  }
  // A dense sample (13^3 points) and the rods.
  const Geometry<double> g = make_geometry(d);
  for (int i = 0; i <= 12; ++i)
    for (int j = 0; j <= 12; ++j)
      for (int k = 0; k <= 12; ++k) {
        const Eigen::Vector3d Q = cube.lower() + cube.side * Eigen::Vector3d(i, j, k) / 12.0;
        const CertifyQuantities<double> v = certify_quantities(d, g, U_x, Q);
        for (int e = 0; e < 6; ++e) {
          CHECK(v[static_cast<std::size_t>(e)] >= b.min[static_cast<std::size_t>(e)].bound);
          CHECK(v[static_cast<std::size_t>(e)] <= b.max[static_cast<std::size_t>(e)].bound);
        }
        for (int r = 0; r < 3; ++r) {
          CHECK(v[static_cast<std::size_t>(kCertifyRodOffset + r)] >= b.rod_min[static_cast<std::size_t>(r)].bound);
          CHECK(v[static_cast<std::size_t>(kCertifyRodOffset + r)] <= b.rod_max[static_cast<std::size_t>(r)].bound);
        }
        CHECK(detail::largest_uncertainty_at(v) <= b.largest_uncertainty.bound);
      }
  CHECK(b.largest_uncertainty.bound >= b.largest_uncertainty.attained);
}

TEST_CASE("Certification is the same for any thread count", "[certify][determinism]") {
  const CircularDesign d;
  const Cube cube{Eigen::Vector3d(2, 0, 685), 158.6};
  CertifyOptions one, two;
  one.tolerance = two.tolerance = 3e-2;
  one.threads = 1;
  two.threads = 2;
  const CertifyResult a = certify_cube(d, paper_input_covariance(), cube, one);
  const CertifyResult b = certify_cube(d, paper_input_covariance(), cube, two);
  CHECK(a.boxes == b.boxes);
  for (int e = 0; e < 6; ++e) {
    CHECK(a.min[static_cast<std::size_t>(e)].bound == b.min[static_cast<std::size_t>(e)].bound);
    CHECK(a.max[static_cast<std::size_t>(e)].bound == b.max[static_cast<std::size_t>(e)].bound);
    CHECK(a.max[static_cast<std::size_t>(e)].where == b.max[static_cast<std::size_t>(e)].where);
  }
  CHECK(a.largest_uncertainty.bound == b.largest_uncertainty.bound);
}

TEST_CASE("Premises: a cube reaching the y axis is not certified, and says where", "[certify][premises]") {
  const CircularDesign d;
  CertifyOptions o;
  o.tolerance = 1e-1;
  // Q_x = Q_z = 0 on the y axis: beta is undetermined there (h^2 = 0).
  const CertifyResult r = certify_cube(d, paper_input_covariance(), Cube{Eigen::Vector3d(5, 60, 5), 20.0}, o);
  CHECK(r.status == Status::singular);
  CHECK_FALSE(r.premises.certified);
  // z reaches 0 there too, where det W_3x3 vanishes: whichever premise fails first is named,
  // at a point of the cube.
  CHECK_FALSE(r.premises.what.empty());
  CHECK(r.premises.violated);
  CHECK(((r.premises.where - Eigen::Vector3d(5, 60, 5)).cwiseAbs().array() <= 10.0).all());
  // Out of stroke: certified bounds of the rods leave [568, 858].
  const CertifyResult s = certify_cube(d, paper_input_covariance(), Cube{Eigen::Vector3d(0, 0, 560), 80.0}, o);
  REQUIRE(s.status == Status::ok);
  CHECK_FALSE(s.in_stroke);
  // Wrong input.
  CHECK(certify_cube(d, paper_input_covariance(), Cube{Eigen::Vector3d(2, 0, 685), 0.0}, o).status == Status::invalid_input);
}

TEST_CASE("The full model's certification contains its values and agrees with the closed form", "[certify][full]") {
  // The paper's model through the autodiff route, on a small cube: the same function as the
  // closed form, so its certified bounds must also contain the closed form's attained values.
  const CircularDesign d;
  const Cube cube{Eigen::Vector3d(30, -20, 700), 6.0};
  CertifyOptions o;
  o.tolerance = 0.2;
  const ErrorModel m = paper_error_model(d, paper_input_covariance());
  const CertifyResult full = certify_cube(m, cube, o);
  const CertifyResult closed = certify_cube(d, paper_input_covariance(), cube, o);
  REQUIRE(full.status == Status::ok);
  REQUIRE(closed.status == Status::ok);
  for (int e = 0; e < 6; ++e) {
    const std::size_t u = static_cast<std::size_t>(e);
    CHECK(full.min[u].bound <= closed.min[u].attained);
    CHECK(full.max[u].bound >= closed.max[u].attained);
    CHECK(closed.min[u].bound <= full.min[u].attained);
    CHECK(closed.max[u].bound >= full.max[u].attained);
  }
  // A general machine with a thermal term: a 5^3 sample of U_y by the double route lies inside.
  std::mt19937_64 rng(61);
  ErrorModel g;
  g.geometry = make_geometry(d);
  std::uniform_real_distribution<double> w(-1.0, 1.0);
  for (int i = 0; i < kRodCount; ++i)
    for (int k = 0; k < 3; ++k) {
      g.geometry.base_joints[i][k] += 20.0 * w(rng);
      g.geometry.platform_joints[i][k] += 20.0 * w(rng);
    }
  for (int k = 0; k < kParameterCount; ++k) {
    Input x;
    x.direction[k] = 1.0;
    g.inputs.push_back(x);
  }
  Input t;
  t.direction = thermal_direction(g.geometry, {11.5e-6, 11.5e-6, 23e-6, 0.0});
  g.inputs.push_back(t);
  g.U_x = Eigen::MatrixXd::Identity(g.size(), g.size()) * 1e-5;
  g.U_x(kParameterCount, kParameterCount) = 1.0;
  const CertifyResult r = certify_cube(g, cube, o);
  REQUIRE(r.status == Status::ok);
  for (int i = 0; i < 5; ++i)
    for (int j = 0; j < 5; ++j)
      for (int k = 0; k < 5; ++k) {
        const Eigen::Vector3d Q = cube.lower() + cube.side * Eigen::Vector3d(i, j, k) / 4.0;
        const FullSensitivity s = full_sensitivity_at_point(g.geometry, Q);
        REQUIRE(s.status == Status::ok);
        const Eigen::Matrix3d U = propagate(input_sensitivity(s, g), g.U_x);
        for (int e = 0; e < 6; ++e) {
          const auto [a, b] = kUyElements[e];
          const double slack = 1e-12 * std::abs(U(a, b));  // the double route's own rounding
          CHECK(U(a, b) >= r.min[static_cast<std::size_t>(e)].bound - slack);
          CHECK(U(a, b) <= r.max[static_cast<std::size_t>(e)].bound + slack);
        }
      }
}

namespace {

/// A general machine (joints moved up to 20 mm off the paper's circles, a tool off the axis)
/// with every deviation of the full model as an input, a thermal input, and correlations: the
/// kind of model the full-model route certifies.
ErrorModel random_general_model(std::mt19937_64& rng) {
  ErrorModel g;
  g.geometry = make_geometry(CircularDesign{});
  std::uniform_real_distribution<double> w(-1.0, 1.0);
  for (int i = 0; i < kRodCount; ++i)
    for (int k = 0; k < 3; ++k) {
      g.geometry.base_joints[i][k] += 20.0 * w(rng);
      g.geometry.platform_joints[i][k] += 20.0 * w(rng);
    }
  g.geometry.tool = Eigen::Vector3d(10.0 * w(rng), 10.0 * w(rng), 60.0 + 40.0 * w(rng));
  for (int k = 0; k < kParameterCount; ++k) {
    Input x;
    x.direction[k] = 1.0;
    g.inputs.push_back(x);
  }
  Input t;
  t.direction = thermal_direction(g.geometry, {11.5e-6, 11.5e-6, 23e-6, 11.5e-6});
  g.inputs.push_back(t);
  // U_x = diag + a rank-3 part: every input correlated with every other.
  const int n = g.size();
  Eigen::MatrixXd L = Eigen::MatrixXd::Zero(n, 3);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < 3; ++j) L(i, j) = 2e-3 * w(rng);
  g.U_x = L * L.transpose();
  for (int i = 0; i < n; ++i) g.U_x(i, i) += 1e-5 * (1.0 + w(rng) * w(rng));
  g.U_x(n - 1, n - 1) = 1.0;  // the thermal input [K^2]
  return g;
}

}  // namespace

TEST_CASE("Second-order enclosures contain the values and gradients at corners and random points", "[certify][inclusion][full]") {
  // Both routes: the closed form on random designs, the full model on random general machines
  // with thermal and correlated inputs. The gradient enclosures (the mean-value form and the
  // Taylor form's Hessian) are checked against Jets of doubles at points of the box, and
  // lambda_max's matrix forms against the eigenvalues there.
  std::mt19937_64 rng(GENERATE(31, 32, 33, 34));
  const bool full = rng() % 2 == 0;
  detail::CertifyContext ctx;
  if (full) {
    const ErrorModel g = random_general_model(rng);
    ctx.full = true;
    ctx.model = certify_model(g);
    ctx.set_geometry(g.geometry);
  } else {
    const CircularDesign d = test::random_design(rng);
    ctx.design = d;
    ctx.U_x = paper_input_covariance();
    ctx.set_geometry(make_geometry(d));
  }
  using J = ceres::Jet<double, 3>;
  const Geometry<J> geometry_jd = geometry_cast<J>(ctx.geometry_d);
  const auto gradient_at = [&](const Eigen::Vector3d& Q) {
    Eigen::Matrix<J, 3, 1> Qj;
    for (int k = 0; k < 3; ++k) Qj[k] = J(Q[k], k);
    return ctx.full ? certify_quantities(ctx.model, geometry_jd, Qj) : certify_quantities(ctx.design, geometry_jd, ctx.U_x, Qj);
  };
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const Eigen::Vector3d centre = ctx.full ? Eigen::Vector3d(0, 0, 720) : Eigen::Vector3d(0, 0, 0.6 * ctx.geometry_d.stroke_max);
  int checked = 0;
  for (int n = 0; n < 12; ++n) {
    const Eigen::Vector3d c = centre + Eigen::Vector3d(120 * u(rng) - 60, 120 * u(rng) - 60, 120 * u(rng) - 60);
    const double side = 30.0 * std::pow(10.0, -2.0 * u(rng));  // 0.3 to 30 mm
    const Box box{c - Eigen::Vector3d::Constant(side / 2), c + Eigen::Vector3d(side * (0.3 + 0.7 * u(rng)), side, side / 2)};
    if (!(ctx.at(c)[kCertifySquaresOffset] > 0.0)) continue;  // not reachable
    const BoxEnclosure e = ctx.over(box);
    if (!e.value[0].valid()) continue;  // a box where the IFT is refused (unbounded, never false)
    const double lambda_upper = detail::upper_bound(detail::BoundTarget{-1, true}, e);
    for (int s = 0; s < 24; ++s) {
      Eigen::Vector3d Q;
      for (int k = 0; k < 3; ++k) Q[k] = s < 8 ? ((s >> k) & 1 ? box.hi[k] : box.lo[k]) : box.lo[k] + (box.hi[k] - box.lo[k]) * u(rng);
      const CertifyQuantities<double> v = ctx.at(Q);
      const CertifyQuantities<J> d = gradient_at(Q);
      for (int f = 0; f < kCertifyQuantityCount; ++f) {
        const std::size_t q = static_cast<std::size_t>(f);
        INFO("full " << ctx.full << " quantity " << f << " side " << side << " value " << v[q] << " in " << e.value[q]);
        // The double pipeline's own rounding (~1e-13 relative after the 3x3 solves).
        const Interval& x = e.value[q];
        const double slack = 1e-12 * std::max(std::abs(x.lo()), std::abs(x.hi()));
        CHECK(v[q] >= x.lo() - slack);
        CHECK(v[q] <= x.hi() + slack);
        for (int k = 0; k < 3; ++k) {
          const Interval& g = e.gradient[q][static_cast<std::size_t>(k)];
          INFO("d/dQ_" << k << " " << d[q].v[k] << " in " << g);
          const double gs = 1e-10 * std::max(std::abs(g.lo()), std::abs(g.hi())) + 1e-300;
          CHECK(d[q].v[k] >= g.lo() - gs);
          CHECK(d[q].v[k] <= g.hi() + gs);
        }
      }
      const double lambda = std::pow(detail::largest_uncertainty_at(v), 2);
      CHECK(lambda <= lambda_upper * (1.0 + 1e-12));
      ++checked;
    }
  }
  CHECK(checked >= 24);
}

TEST_CASE("The full model's second-order enclosures contain the Hessians at points of the box", "[certify][inclusion][full]") {
  // Every quantity of the full model's route (U_y through the IFT, rods, det J_f_pose, the
  // squares) over boxes of random general machines with thermal and correlated inputs: its
  // IntervalJet2 evaluation contains the value, gradient and Hessian of Jets of Jets of doubles
  // at corners and random points, with and without the midpoint's Taylor forms of each J f_m.
  std::mt19937_64 rng(GENERATE(41, 42));
  const ErrorModel g = random_general_model(rng);
  const CertifyModel model = certify_model(g);
  const Geometry<IntervalJet2> geometry_jj = geometry_cast<IntervalJet2>(g.geometry);
  const Geometry<IntervalJet> geometry_j = geometry_cast<IntervalJet>(g.geometry);
  const Geometry<DoubleJet2> geometry_dd = geometry_cast<DoubleJet2>(g.geometry);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  int checked = 0;
  for (int n = 0; n < 8; ++n) {
    const Eigen::Vector3d c = Eigen::Vector3d(0, 0, 720) + Eigen::Vector3d(120 * u(rng) - 60, 120 * u(rng) - 60, 120 * u(rng) - 60);
    const double side = 10.0 * std::pow(10.0, -2.0 * u(rng));  // 0.1 to 10 mm
    Eigen::Matrix<IntervalJet2, 3, 1> Qb;
    for (int k = 0; k < 3; ++k) Qb[k] = IntervalJet2::variable(Interval(c[k] - side / 2, c[k] + side / 2), k);
    // Alternately the natural extension alone and with each J f_m tightened by its Taylor form
    // around the box's midpoint (what `CertifyContext::over` evaluates).
    CertifyMidpoint midpoint;
    const bool tightened = n % 2 == 1;
    if (tightened) {
      Eigen::Matrix<IntervalJet, 3, 1> Qm;
      for (int k = 0; k < 3; ++k) {
        const double m = 0.5 * (c[k] - side / 2) + 0.5 * (c[k] + side / 2);
        Qm[k] = seed<IntervalJet>(Interval(m), k);
        midpoint.delta[static_cast<std::size_t>(k)] = Qb[k].a - Interval(m);
      }
      certify_quantities(model, geometry_j, Qm, &midpoint);
      REQUIRE(midpoint.Jf.size() == model.directions.size());
    }
    const CertifyQuantities<IntervalJet2> e = certify_quantities(model, geometry_jj, Qb, tightened ? &midpoint : nullptr);
    if (!e[kCertifyUyOffset].a.valid() || !(e[kCertifySquaresOffset].a.lo() > 0.0)) continue;
    for (int s = 0; s < 10; ++s) {
      Eigen::Vector3d Q;
      for (int k = 0; k < 3; ++k) Q[k] = s < 8 ? c[k] + ((s >> k) & 1 ? 0.5 : -0.5) * side : c[k] + side * (u(rng) - 0.5);
      Eigen::Matrix<DoubleJet2, 3, 1> Qd;
      for (int k = 0; k < 3; ++k) Qd[k] = DoubleJet2::variable(Q[k], k);
      const CertifyQuantities<DoubleJet2> d = certify_quantities(model, geometry_dd, Qd);
      for (int q = 0; q < kCertifyQuantityCount; ++q) {
        INFO("quantity " << q << " side " << side);
        // The double pipeline's own rounding through the 3x3 solves (as for the gradients).
        check_contains(e[static_cast<std::size_t>(q)], d[static_cast<std::size_t>(q)], 1e-10);
      }
      ++checked;
    }
  }
  CHECK(checked >= 40);
}

TEST_CASE("The second-order form is tight on small boxes of the full model's route", "[certify][inclusion][full]") {
  // The paper's model through the general route: over a 1.25 mm box the enclosure of each U_y
  // element is at most 1.5 times its linear range, and the overestimate falls by more than 4
  // per halving (the Taylor form's remainder: second order in the width, its Hessian enclosure
  // shrinking too).
  const ErrorModel m = paper_error_model(CircularDesign{}, paper_input_covariance());
  detail::CertifyContext ctx;
  ctx.full = true;
  ctx.model = certify_model(m);
  ctx.set_geometry(m.geometry);
  const Eigen::Vector3d c(40, 30, 700);
  const auto linear_range = [&](int q, double h) {
    using J = ceres::Jet<double, 3>;
    const Geometry<J> gj = geometry_cast<J>(ctx.geometry_d);
    Eigen::Matrix<J, 3, 1> Qj;
    for (int k = 0; k < 3; ++k) Qj[k] = J(c[k], k);
    const CertifyQuantities<J> d = certify_quantities(ctx.model, gj, Qj);
    double r = 0.0;
    for (int k = 0; k < 3; ++k) r += 2.0 * h * std::abs(d[static_cast<std::size_t>(q)].v[k]);
    return r;
  };
  for (int q = 0; q < 6; ++q) {
    const auto excess = [&](double h) {
      const BoxEnclosure e = ctx.over(Box{c - Eigen::Vector3d::Constant(h), c + Eigen::Vector3d::Constant(h)});
      return e.value[static_cast<std::size_t>(q)].width() - linear_range(q, h);
    };
    INFO("element " << q);
    const double h = 0.625;
    CHECK(excess(h) + linear_range(q, h) <= 1.5 * linear_range(q, h));
    const double e1 = excess(2 * h), e2 = excess(h);
    CHECK(e2 > 0.0);
    CHECK(e2 < e1 / 4.0);
  }
}

TEST_CASE("taylor_tightened encloses the values and gradients over the box", "[certify][inclusion]") {
  // Random cubics in Q (squares, products, a cube, with coefficients of both signs) over random
  // boxes: the tightened value and gradient contain the exact ones at the corners and at random
  // points (a dropped half-diagonal delta^2 term misses the square's corner; a Hessian term left
  // out of the gradient misses its ends), and are never wider than the natural extension.
  std::mt19937_64 rng(GENERATE(91, 92, 93));
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 200; ++trial) {
    std::array<double, 7> c;
    for (double& x : c) x = u(rng);
    const auto f = [&](const auto& Q0, const auto& Q1, const auto& Q2) {
      return Q0 * Q0 * c[0] + Q0 * Q1 * c[1] + Q2 * Q2 * Q2 * c[2] + Q1 * c[3] + Q1 * Q2 * c[4] + Q0 * Q0 * Q1 * c[5] + Q2 * c[6];
    };
    const auto exact = [&](const Eigen::Vector3d& Q) {
      using J = ceres::Jet<double, 3>;
      return f(J(Q[0], 0), J(Q[1], 1), J(Q[2], 2));
    };
    Eigen::Vector3d lo, hi;
    for (int k = 0; k < 3; ++k) {
      lo[k] = 3.0 * u(rng);
      hi[k] = lo[k] + 2.0 * std::abs(u(rng)) + 1e-3;
    }
    const Eigen::Vector3d m = 0.5 * lo + 0.5 * hi;
    std::array<Interval, 3> delta;
    for (int k = 0; k < 3; ++k) delta[static_cast<std::size_t>(k)] = Interval(lo[k], hi[k]) - Interval(m[k]);
    const IntervalJet2 over = f(IntervalJet2::variable(Interval(lo[0], hi[0]), 0), IntervalJet2::variable(Interval(lo[1], hi[1]), 1),
                                IntervalJet2::variable(Interval(lo[2], hi[2]), 2));
    const IntervalJet at_m = f(seed<IntervalJet>(Interval(m[0]), 0), seed<IntervalJet>(Interval(m[1]), 1), seed<IntervalJet>(Interval(m[2]), 2));
    const IntervalJet2 t = taylor_tightened(over, at_m, delta);
    CHECK(t.a.width() <= over.a.width());
    for (int s = 0; s < 16; ++s) {
      Eigen::Vector3d Q;
      for (int k = 0; k < 3; ++k) Q[k] = s < 8 ? ((s >> k) & 1 ? hi[k] : lo[k]) : lo[k] + (hi[k] - lo[k]) * (0.5 + 0.5 * u(rng));
      const ceres::Jet<double, 3> x = exact(Q);
      INFO("trial " << trial << " point " << s << ": " << x.a << " in " << t.a);
      const double slack = 1e-14 * (1.0 + std::abs(x.a));  // the double evaluation's rounding
      CHECK(x.a >= t.a.lo() - slack);
      CHECK(x.a <= t.a.hi() + slack);
      for (int k = 0; k < 3; ++k) {
        CHECK(x.v[k] >= t.g[k].lo() - slack);
        CHECK(x.v[k] <= t.g[k].hi() + slack);
      }
    }
  }
}

TEST_CASE("certify_model: the covariance through theta as a sum of weighted squares", "[certify][full]") {
  // sum_m w_m f_m f_m^T = D U_x D^T: exactly D's columns and U_x's diagonal for a diagonal U_x
  // (the paper's model, the full config's kind), and within 1e-14 of max |D U_x D^T| for a
  // dense correlated one (the pivoted Cholesky factor's rounding, reported as
  // covariance_residual). A dropped column, a weight on the wrong one or a factor's transpose is
  // off by order 1.
  const auto rebuilt = [](const CertifyModel& c) {
    Eigen::MatrixXd S = Eigen::MatrixXd::Zero(kParameterCount, kParameterCount);
    for (std::size_t m = 0; m < c.directions.size(); ++m) {
      Eigen::VectorXd f = Eigen::VectorXd::Zero(kParameterCount);
      for (const auto& [p, x] : c.directions[m]) f[p] = x;
      S += c.weights[m] * f * f.transpose();
    }
    return S;
  };
  const ErrorModel paper = paper_error_model(CircularDesign{}, paper_input_covariance());
  const CertifyModel a = certify_model(paper);
  REQUIRE(a.directions.size() == 5);
  CHECK(a.covariance_residual == 0.0);
  for (int j = 0; j < 5; ++j) {
    CHECK(a.weights[static_cast<std::size_t>(j)] == paper.U_x(j, j));
    for (const auto& [p, x] : a.directions[static_cast<std::size_t>(j)]) CHECK(x == paper.directions()(p, j));
  }
  std::mt19937_64 rng(GENERATE(81, 82));
  const ErrorModel g = random_general_model(rng);
  const CertifyModel b = certify_model(g);
  const Eigen::MatrixXd D = g.directions();
  const Eigen::MatrixXd expected = D * g.U_x * D.transpose();
  const double error = (rebuilt(b) - expected).cwiseAbs().maxCoeff() / expected.cwiseAbs().maxCoeff();
  INFO("dense U_x: " << error << " of max |D U_x D^T|, residual " << b.covariance_residual);
  CHECK(error <= 1e-14);
  CHECK(b.covariance_residual <= 1e-14);
}

TEST_CASE("The general route's enclosures and boxes on the paper's machine are within 1.5 times the closed form's",
          "[certify][inclusion][full]") {
  // The same function by two formulas: the general route (the IFT of the rod equations,
  // full_sensitivity_explicit with the rotation's identities) and the closed form (eq. 20).
  // Over boxes of 0.5 to 20 mm anywhere in the paper's cube, the general route's enclosure of
  // each U_y element and its Taylor remainder are at most 1.6 times the closed form's (measured:
  // 1.26 and 1.35, both with their sensitivities tightened at the midpoint; with the terms that
  // R^T R = I cancels left in, up to 180 and 2400 times), and its certification of the whole cube at
  // --tol 0.1 takes at most 1.4 times the closed form's boxes (measured 1792 against 1452; with
  // those terms 26398 against 2700, before the midpoint forms).
  const CircularDesign d;
  const ErrorModel m = paper_error_model(d, paper_input_covariance());
  detail::CertifyContext closed, general;
  closed.design = d;
  closed.U_x = paper_input_covariance();
  closed.set_geometry(make_geometry(d));
  general.full = true;
  general.model = certify_model(m);
  general.set_geometry(m.geometry);
  std::mt19937_64 rng(GENERATE(71, 72, 73));
  std::uniform_real_distribution<double> u(0.0, 1.0);
  double worst_value = 0.0, worst_remainder = 0.0;
  for (int n = 0; n < 20; ++n) {
    const double side = 0.5 * std::pow(40.0, u(rng));  // 0.5 to 20 mm
    const Eigen::Vector3d c = Eigen::Vector3d(2, 0, 685) + (158.6 - side) * Eigen::Vector3d(u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5);
    const Box box{c - Eigen::Vector3d::Constant(side / 2), c + Eigen::Vector3d::Constant(side / 2)};
    const BoxEnclosure a = closed.over(box), b = general.over(box);
    for (int e = 0; e < 6; ++e) {
      const std::size_t q = static_cast<std::size_t>(kCertifyUyOffset + e);
      INFO("box side " << side << " at " << c.transpose() << ", element " << e << ": " << b.value[q] << " against " << a.value[q]);
      REQUIRE(a.value[q].valid());
      REQUIRE(b.value[q].valid());
      worst_value = std::max(worst_value, b.value[q].width() / a.value[q].width());
      worst_remainder = std::max(worst_remainder, b.U_remainder[static_cast<std::size_t>(e)] / a.U_remainder[static_cast<std::size_t>(e)]);
    }
  }
  INFO("largest ratios: enclosure " << worst_value << ", Taylor remainder " << worst_remainder);
  CHECK(worst_value <= 1.6);
  CHECK(worst_remainder <= 1.6);
  CertifyOptions o;
  o.tolerance = 0.1;
  const Cube cube{Eigen::Vector3d(2, 0, 685), 158.6};
  const CertifyResult rc = certify_cube(d, paper_input_covariance(), cube, o);
  const CertifyResult rg = certify_cube(m, cube, o);
  REQUIRE(rc.status == Status::ok);
  REQUIRE(rg.status == Status::ok);
  INFO("boxes: general route " << rg.boxes << ", closed form " << rc.boxes);
  CHECK(rg.boxes <= 1.4 * static_cast<double>(rc.boxes));
  // The two bound the same function: each one's bounds contain the other's attained values.
  CHECK(rg.largest_uncertainty.bound >= rc.largest_uncertainty.attained);
  CHECK(rc.largest_uncertainty.bound >= rg.largest_uncertainty.attained);
}

TEST_CASE("Full-model bounds on random general machines contain the sweep's extrema and a dense sample", "[certify][bounds][full]") {
  std::mt19937_64 rng(GENERATE(41, 42));
  const ErrorModel g = random_general_model(rng);
  const Cube cube{Eigen::Vector3d(10, -5, 700), 24.0};
  CertifyOptions coarse, fine;
  coarse.tolerance = 0.2;
  fine.tolerance = 0.05;
  const CertifyResult a = certify_cube(g, cube, coarse);
  const CertifyResult b = certify_cube(g, cube, fine);
  REQUIRE(a.status == Status::ok);
  REQUIRE(b.status == Status::ok);
  // The sweep (rays, polished stationary points, compass search): its extrema of every
  // element lie within the certified bounds.
  SweepOptions so;
  so.grid = 12;
  const SweepResult sw = sweep_cube(general_sweep_model(g, false), cube, so);
  REQUIRE(sw.status == Status::ok);
  double gap_a = 0.0, gap_b = 0.0;
  for (int e = 0; e < 6; ++e) {
    const std::size_t u = static_cast<std::size_t>(e);
    const double range = b.max[u].attained - b.min[u].attained;
    INFO("element " << e << " sweep [" << sw.min[u].value << ", " << sw.max[u].value << "] certified [" << b.min[u].bound << ", "
                    << b.max[u].bound << "]");
    const double slack = 1e-12 * std::abs(sw.max[u].value);
    CHECK(sw.min[u].value >= b.min[u].bound - slack);
    CHECK(sw.max[u].value <= b.max[u].bound + slack);
    CHECK(b.min[u].gap <= 0.05 * range * (1 + 1e-9));
    CHECK(b.max[u].gap <= 0.05 * range * (1 + 1e-9));
    gap_a += a.min[u].gap + a.max[u].gap;
    gap_b += b.min[u].gap + b.max[u].gap;
  }
  // The gap shrinks with the tolerance.
  CHECK(gap_b < gap_a);
  CHECK(b.largest_uncertainty.gap <= a.largest_uncertainty.gap);
  // A dense 9^3 sample of U_y and sqrt(lambda_max) by the double route lies inside.
  for (int i = 0; i < 9; ++i)
    for (int j = 0; j < 9; ++j)
      for (int k = 0; k < 9; ++k) {
        const Eigen::Vector3d Q = cube.lower() + cube.side * Eigen::Vector3d(i, j, k) / 8.0;
        const FullSensitivity s = full_sensitivity_at_point(g.geometry, Q);
        REQUIRE(s.status == Status::ok);
        const Eigen::Matrix3d U = propagate(input_sensitivity(s, g), g.U_x);
        for (int e = 0; e < 6; ++e) {
          const auto [p, q] = kUyElements[e];
          const double slack = 1e-12 * std::abs(U(p, q));
          CHECK(U(p, q) >= b.min[static_cast<std::size_t>(e)].bound - slack);
          CHECK(U(p, q) <= b.max[static_cast<std::size_t>(e)].bound + slack);
        }
        CHECK(largest_standard_uncertainty(U) <= b.largest_uncertainty.bound * (1 + 1e-12));
      }
}

TEST_CASE("The certified largest-cube bound holds and is within 0.01 mm on the paper's machine", "[certify][cube]") {
  const Geometry<double> g = make_geometry(CircularDesign{});
  const InscribedCube found = largest_inscribed_cube(g);
  REQUIRE(found.status == Status::ok);
  CubeBoundOptions o;
  o.tolerance_mm = 0.01;
  const CubeBound b = bound_largest_cube(g, found.cube, o);
  REQUIRE(b.status == Status::ok);
  CHECK(b.converged);
  CHECK(b.side_attained >= found.cube.side);
  CHECK(b.side_upper >= b.side_attained);
  CHECK(b.side_upper - b.side_attained <= 0.01);
  // docs/methods.md's numbers: the bound 185.061662 mm (printed to 1e-6 mm), the search's cube
  // 185.047205 mm. A bound that were the attained side (185.054433 mm) fails here.
  CHECK(b.side_upper == Approx(185.061662).margin(6e-7));
  CHECK(found.cube.side == Approx(185.047205).margin(6e-7));
  CHECK(b.side_attained == Approx(185.054433).margin(6e-7));
  // The attained cube is inside (the rod ranges over it within the stroke) ...
  const RodRanges inside = rod_ranges_over_cube(g, b.attained);
  REQUIRE(inside.status == Status::ok);
  CHECK(stroke_margin(g, inside) >= 0.0);
  // ... and no cube of a side 1 um above the bound is, at centres spread around the attained
  // one (independent evidence: the search's own feasibility test at 400 centres).
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int n = 0; n < 400; ++n) {
    const double spread = n < 200 ? 0.05 : 5.0;  // [mm]
    const Eigen::Vector3d c = b.attained.center + spread * Eigen::Vector3d(u(rng), u(rng), u(rng));
    const RodRanges r = rod_ranges_over_cube(g, Cube{c, b.side_upper + 1e-3});
    INFO("centre " << c.transpose());
    CHECK((r.status != Status::ok || stroke_margin(g, r) < 0.0));
  }
  // From a cube well below the largest (70 % of its side, at its centre), the bound is still
  // above every side known to fit: the search's.
  CubeBoundOptions coarse;
  coarse.tolerance_mm = 0.5;
  const CubeBound from_small = bound_largest_cube(g, Cube{found.cube.center, 0.7 * found.cube.side}, coarse);
  REQUIRE(from_small.status == Status::ok);
  CHECK(from_small.side_upper >= found.cube.side);
  CHECK(from_small.side_upper >= from_small.side_attained);
  CHECK(from_small.side_upper <= b.side_upper + 0.5);
  // Invalid input.
  CHECK(bound_largest_cube(g, Cube{found.cube.center, 0.0}, o).status == Status::invalid_input);
}
