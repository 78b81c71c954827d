// Certified bounds (issue 7): the interval type's inclusion property, the enclosures over boxes of
// random designs, and the branch and bound against the sweep and a dense sample.
#include <cmath>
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
}

TEST_CASE("Enclosures over a box contain the values at its points", "[certify][inclusion]") {
  std::mt19937_64 rng(GENERATE(11, 12, 13, 14, 15, 16));
  const CircularDesign d = test::random_design(rng);
  const Eigen::Matrix<double, 5, 5> U_x = paper_input_covariance();
  detail::CertifyContext ctx;
  ctx.design = d;
  ctx.U_x = U_x;
  ctx.geometry_d = make_geometry(d);
  ctx.geometry_i = geometry_cast<Interval>(ctx.geometry_d);
  ctx.geometry_j = geometry_cast<ceres::Jet<Interval, 3>>(ctx.geometry_d);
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
  ctx.geometry_d = make_geometry(d);
  ctx.geometry_i = geometry_cast<Interval>(ctx.geometry_d);
  ctx.geometry_j = geometry_cast<ceres::Jet<Interval, 3>>(ctx.geometry_d);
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

TEST_CASE("Certified bounds contain the sweep's extrema and a dense sample; gaps shrink with the tolerance",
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
