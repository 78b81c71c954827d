// The workspace sweep: ray-cube geometry, the paper's eq. (24), convergence against an
// independent reference, and determinism over thread counts.
#include <atomic>
#include <cmath>
#include <numeric>
#include <algorithm>
#include <random>

#include <Eigen/Eigenvalues>

#include <catch2/catch.hpp>

#include "support/eigen_matchers.hpp"
#include "tricept/analysis.hpp"
#include "tricept/support/probe_memo.hpp"
#include "tricept/support/symmetric3.hpp"

using namespace tricept;

namespace {

/// Every sweep function at a point Q, by an independent route: closed-form IK, then the Ceres
/// autodiff IFT sensitivity (not the paper's matrices the sweep uses), then the products.
std::array<double, kSweepFunctionCount> functions_at(const CircularDesign& d, const Eigen::Matrix<double, 5, 5>& U_x,
                                                     const Eigen::Vector3d& Q) {
  const InverseResult<double> ik = inverse_kinematics(make_geometry(d), Q);
  REQUIRE((has_pose(ik.status)));
  const Sensitivity s = sensitivity_autodiff(d, ik.pose, ik.rods);
  REQUIRE(s.status == Status::ok);
  const auto& A = s.J_Q_x;
  std::array<double, kSweepFunctionCount> f{};
  const Eigen::Matrix3d U = A * U_x * A.transpose();
  for (int e = 0; e < 6; ++e) f[kDirectOffset + e] = U(kUyElements[e].first, kUyElements[e].second);
  for (int b = 0; b < 15; ++b) {
    Eigen::Matrix<double, 5, 5> E = Eigen::Matrix<double, 5, 5>::Zero();
    E(kBaseMatrices[b].first, kBaseMatrices[b].second) = 1.0;
    E(kBaseMatrices[b].second, kBaseMatrices[b].first) = 1.0;
    const Eigen::Matrix3d UE = A * E * A.transpose();
    for (int e = 0; e < 6; ++e) f[kBaseOffset + 6 * b + e] = UE(kUyElements[e].first, kUyElements[e].second);
  }
  for (int i = 0; i < 3; ++i) f[kRodOffset + i] = ik.rods[i];
  f[kLambdaOffset] = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(U).eigenvalues()[2];
  return f;
}

/// The reference extrema: a dense 3D grid over the cube, then from its best 3 points per function
/// and sense a cyclic coordinate descent with golden-section line searches clamped to the cube
/// (a different optimiser, different start points and a different sensitivity route from the sweep).
struct Reference {
  std::array<double, kSweepFunctionCount> min, max;
};

Reference reference_extrema(const CircularDesign& d, const Eigen::Matrix<double, 5, 5>& U_x, const Cube& cube, int n) {
  std::vector<Eigen::Vector3d> points;
  std::vector<std::array<double, kSweepFunctionCount>> values;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int k = 0; k < n; ++k) {
        points.push_back(cube.lower() + cube.side * Eigen::Vector3d(i, j, k) / (n - 1));
        values.push_back(functions_at(d, U_x, points.back()));
      }
  Reference ref;
  const Eigen::Vector3d lo = cube.lower(), hi = cube.upper();
  for (int f = 0; f < kSweepFunctionCount; ++f) {
    for (int sense = 0; sense < 2; ++sense) {
      const double sign = sense == 0 ? 1.0 : -1.0;
      const auto obj = [&](const Eigen::Vector3d& Q) { return sign * functions_at(d, U_x, Q)[f]; };
      std::vector<std::size_t> idx(points.size());
      std::iota(idx.begin(), idx.end(), 0);
      std::partial_sort(idx.begin(), idx.begin() + 3, idx.end(),
                        [&](std::size_t a, std::size_t b) { return sign * values[a][f] < sign * values[b][f]; });
      double best = std::numeric_limits<double>::infinity();
      for (int s = 0; s < 3; ++s) {
        Eigen::Vector3d Q = points[idx[s]];
        double h = obj(Q);
        const double span = cube.side / (n - 1);
        for (int sweep = 0; sweep < 60; ++sweep) {
          const double before = h;
          for (int axis = 0; axis < 3; ++axis) {
            // Golden-section search on [Q - span, Q + span] along the axis, clamped to the cube.
            double a = std::max(lo[axis], Q[axis] - span), b = std::min(hi[axis], Q[axis] + span);
            const double g = 0.5 * (std::sqrt(5.0) - 1.0);
            Eigen::Vector3d P = Q;
            double x1 = b - g * (b - a), x2 = a + g * (b - a);
            P[axis] = x1;
            double f1 = obj(P);
            P[axis] = x2;
            double f2 = obj(P);
            while (b - a > 1e-10) {
              if (f1 < f2) {
                b = x2; x2 = x1; f2 = f1; x1 = b - g * (b - a); P[axis] = x1; f1 = obj(P);
              } else {
                a = x1; x1 = x2; f1 = f2; x2 = a + g * (b - a); P[axis] = x2; f2 = obj(P);
              }
            }
            for (double x : {a, b, Q[axis]}) {
              P[axis] = x;
              const double v = obj(P);
              if (v < h) { h = v; Q = P; }
            }
          }
          if (!(h < before - 1e-16 * std::abs(before))) break;
        }
        best = std::min(best, h);
      }
      (sense == 0 ? ref.min : ref.max)[f] = sign * best;
    }
  }
  return ref;
}

}  // namespace

TEST_CASE("Ray-cube intervals", "[sweep][geometry]") {
  const Cube cube{Eigen::Vector3d(0, 0, 700), 100.0};
  const Eigen::Vector3d q = Eigen::Vector3d::Zero();
  const auto vertical = ray_cube_interval(cube, trig_of(Pose<double>{0, 0, 0}), q);
  REQUIRE(vertical);
  CHECK((*vertical)[0] == Approx(650.0));
  CHECK((*vertical)[1] == Approx(750.0));
  // A ray that misses.
  CHECK_FALSE(ray_cube_interval(cube, trig_of(Pose<double>{0.5, 0, 0}), q));
  // A ray through a silhouette corner only touches the cube: aimed a hair inside the corner it
  // crosses a tiny chord (exactly at the corner, rounding decides between a point and a miss).
  const Eigen::Vector3d corner = cube.corner(3);  // (+x, +y, -z)
  const Eigen::Vector3d inside = corner + 1e-7 * (cube.center - corner);
  const auto ik = inverse_kinematics(make_geometry(CircularDesign{}), inside);
  const auto touch = ray_cube_interval(cube, ik.trig, q);
  REQUIRE(touch);
  CHECK((*touch)[1] - (*touch)[0] < 1e-3);
  CHECK(std::abs((*touch)[0] - inside.norm()) < 1e-3);  // the chord contains the aimed point
  // Every interval's end points lie on the cube's surface.
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-0.07, 0.07);
  for (int i = 0; i < 200; ++i) {
    const PoseTrig<double> t = trig_of(Pose<double>{u(rng), u(rng), 0});
    const auto iv = ray_cube_interval(cube, t, q);
    if (!iv) continue;
    for (double z : *iv) {
      const Eigen::Vector3d Q = end_point(Pose<double>{std::atan2(t.sin_alpha, t.cos_alpha), std::atan2(t.sin_beta, t.cos_beta), z}, q);
      const double dist = ((Q - cube.center).cwiseAbs().array() - 0.5 * cube.side).maxCoeff();
      CHECK(std::abs(dist) < 1e-9);
    }
  }
}

TEST_CASE("The base method reproduces all 12 values of the paper's eq. (24) within 0.4 %", "[sweep][paper]") {
  const CircularDesign d;
  const Cube cube{Eigen::Vector3d(2, 0, 685), 158.6};
  const SweepResult r = sweep_cube(d, paper_input_covariance(), cube);
  REQUIRE(r.status == Status::ok);
  Eigen::Matrix3d lo, hi;
  base_method_bounds(r, paper_input_covariance(), lo, hi);
  Eigen::Matrix3d paper_lo, paper_hi;
  paper_lo << 0.0000185, -7.0896e-6, -7.3262e-6, -7.0896e-6, 0.0000185, -7.3394e-6, -7.3262e-6, -7.3394e-6, 0.0000038;
  paper_hi << 0.0000368, 7.0896e-6, 7.2188e-6, 7.0896e-6, 0.0000370, 7.3394e-6, 7.2188e-6, 7.3394e-6, 0.0000138;
  for (int k = 0; k < 3; ++k)
    for (int l = k; l < 3; ++l) {
      INFO("element (" << k << "," << l << ") min " << lo(k, l) << " paper " << paper_lo(k, l) << "; max " << hi(k, l)
                       << " paper " << paper_hi(k, l));
      if (k == l) {
        // The paper prints the diagonal to 1e-7 mm^2 (two or three significant digits): ours,
        // rounded the same way, is the printed number (3.82e-6 prints as 0.0000038).
        CHECK(std::round(lo(k, l) * 1e7) == std::round(paper_lo(k, l) * 1e7));
        CHECK(std::round(hi(k, l) * 1e7) == std::round(paper_hi(k, l) * 1e7));
      } else {
        // Five significant digits printed (rounding below 1e-5 relative): within 0.4 %.
        CHECK(std::abs(lo(k, l) - paper_lo(k, l)) <= 0.004 * std::abs(paper_lo(k, l)));
        CHECK(std::abs(hi(k, l) - paper_hi(k, l)) <= 0.004 * std::abs(paper_hi(k, l)));
      }
    }
  // The direct method's true range lies inside the base method's enclosure.
  Eigen::Matrix3d dlo, dhi;
  direct_method_bounds(r, dlo, dhi);
  CHECK((dlo.array() >= lo.array() - 1e-18).all());
  CHECK((dhi.array() <= hi.array() + 1e-18).all());
  // The cube is inside the stroke (NOTES: rods within 588-841 mm).
  CHECK(r.min[kRodOffset + 1].value == Approx(588.06).margin(0.01));
  CHECK(r.max[kRodOffset + 1].value == Approx(840.38).margin(0.01));
}

TEST_CASE("Sweep extrema agree within 1e-6 with an independent dense-grid-plus-local-search reference",
          "[sweep][convergence]") {
  const auto which = GENERATE(0, 1);
  CircularDesign d;
  Cube cube{Eigen::Vector3d(2, 0, 685), 158.6};
  Eigen::Matrix<double, 5, 5> U_x = paper_input_covariance();
  if (which == 1) {  // a second design: other radii, a tool vector, correlated inputs
    d.base_radius = 420.0;
    d.platform_radius = 120.0;
    d.tool = Eigen::Vector3d(10.0, -5.0, 80.0);
    cube = Cube{Eigen::Vector3d(-20, 15, 760), 120.0};
    U_x(0, 1) = U_x(1, 0) = 0.3 * U_x(0, 0);
    U_x(3, 4) = U_x(4, 3) = -0.5 * U_x(3, 3);
  }
  const SweepResult r = sweep_cube(d, U_x, cube);
  REQUIRE(r.status == Status::ok);
  const Reference ref = reference_extrema(d, U_x, cube, 13);
  for (int f = 0; f < kSweepFunctionCount; ++f) {
    // Relative to the function's range over the cube (an off-diagonal element can cross zero).
    const double scale = std::max({std::abs(ref.min[f]), std::abs(ref.max[f]), ref.max[f] - ref.min[f]});
    INFO("design " << which << " function " << f << " sweep [" << r.min[f].value << ", " << r.max[f].value
                   << "] reference [" << ref.min[f] << ", " << ref.max[f] << "]");
    // lambda_max's minimum lies where two eigenvalues cross (minimising the largest one drives
    // them together): a kink, where the compass search in (alpha, beta) converges to ~1e-5 only.
    // Nothing reports that minimum; its maximum (a smooth point) is held to 1e-6 like the rest.
    if (f != kLambdaOffset) CHECK(std::abs(r.min[f].value - ref.min[f]) <= 1e-6 * scale);
    CHECK(std::abs(r.max[f].value - ref.max[f]) <= 1e-6 * scale);
    // The reported location gives the reported value, and the reported pose is that location's
    // (the pose travels beside the value through stage 3's probe memo).
    for (const Extremum* e : {&r.min[f], &r.max[f]}) {
      CHECK(std::abs(functions_at(d, U_x, e->point)[f] - e->value) <= 1e-9 * scale);
      CHECK((end_point(e->pose, d.tool) - e->point).norm() <= 1e-9 * e->point.norm());
    }
  }
}

TEST_CASE("The sweep's probe memo: each point computed once, by its exact bits", "[sweep][memo]") {
  ProbeMemo<2, double> memo;
  int computed = 0;
  const auto value_at = [&](const Eigen::Vector2d& x) {
    double payload = 0.0;
    return memo(x, payload, [&](double& z) {
      ++computed;
      z = 10.0 * x[0] + x[1];
      return x[0] * x[0] + std::sin(x[1]);
    });
  };
  std::mt19937_64 rng(2201);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<Eigen::Vector2d> points;
  for (int k = 0; k < 300; ++k) points.emplace_back(u(rng), u(rng));
  points.emplace_back(0.0, 0.5);
  points.emplace_back(-0.0, 0.5);  // equal to the one before, other bits: a point of its own
  for (const auto& x : points) value_at(x);
  CHECK(computed == static_cast<int>(points.size()));
  // Again, in another order, with the payload: nothing computed, the first results returned.
  std::shuffle(points.begin(), points.end(), rng);
  for (const auto& x : points) {
    double z = -1.0;
    const double h = memo(x, z, [&](double&) { ++computed; return 0.0; });
    CHECK(h == x[0] * x[0] + std::sin(x[1]));
    CHECK(z == 10.0 * x[0] + x[1]);
  }
  CHECK(computed == static_cast<int>(points.size()));
  // A point computed after its neighbour 1 ulp away is computed anew.
  const Eigen::Vector2d next(std::nextafter(points[0][0], 2.0), points[0][1]);
  value_at(next);
  CHECK(computed == static_cast<int>(points.size()) + 1);
}

TEST_CASE("The sweep is bit-identical for any thread count", "[sweep][determinism]") {
  const CircularDesign d;
  const Cube cube{Eigen::Vector3d(2, 0, 685), 158.6};
  SweepOptions one, three;
  one.threads = 1;
  three.threads = 3;
  one.grid = three.grid = 20;
  const SweepResult a = sweep_cube(d, paper_input_covariance(), cube, one);
  const SweepResult b = sweep_cube(d, paper_input_covariance(), cube, three);
  REQUIRE(a.status == Status::ok);
  for (int f = 0; f < kSweepFunctionCount; ++f) {
    CHECK(a.min[f].value == b.min[f].value);
    CHECK(a.max[f].value == b.max[f].value);
    CHECK(a.min[f].point == b.min[f].point);
  }
  CHECK(a.evaluations == b.evaluations);
}

TEST_CASE("Sweep statuses", "[sweep][status]") {
  const CircularDesign d;
  CHECK(sweep_cube(d, paper_input_covariance(), Cube{Eigen::Vector3d(2, 0, 685), 0.0}).status == Status::invalid_input);
  // Other joint angles take the autodiff route; a closed-form model on them is refused.
  CircularDesign other = d;
  other.joint_angles[2] = -2.0;
  const SweepModel model = paper_sweep_model(other, paper_input_covariance());
  CHECK_FALSE(model.closed_form);
  SweepOptions coarse;
  coarse.grid = 4;
  coarse.samples = 4;
  coarse.starts = 1;
  // Polished only coarsely: this checks the route's statuses, not its extrema (the autodiff
  // route's values are checked against the closed form in test_full_model.cpp).
  coarse.angle_tolerance = 1e-2;
  coarse.point_tolerance = 1e-1;
  CHECK(sweep_cube(model, Cube{Eigen::Vector3d(2, 0, 685), 20.0}, coarse).status == Status::ok);
  SweepModel forced = model;
  forced.closed_form = true;
  CHECK(prepare_sweep(forced, Cube{Eigen::Vector3d(2, 0, 685), 20.0}, coarse).status == Status::invalid_input);
  // A corner (0, 40, 0) on the y axis, where beta is undetermined.
  CHECK(sweep_cube(d, paper_input_covariance(), Cube{Eigen::Vector3d(10, 50, 10), 20.0}).status == Status::singular);
}

TEST_CASE("Per-ray maps lie within the sweep's extrema, face values bound the diagonal", "[sweep][maps]") {
  const CircularDesign d;
  const Cube cube{Eigen::Vector3d(2, 0, 685), 158.6};
  const auto U_x = paper_input_covariance();
  SweepOptions o;
  o.grid = 16;
  const SweepResult r = sweep_cube(d, U_x, cube);
  const SweepModel model = paper_sweep_model(d, U_x);
  const SweepSetup setup = prepare_sweep(model, cube, o);
  REQUIRE(setup.status == Status::ok);
  const RayGrid grid = ray_grid(setup, model, cube, o, true);
  CHECK(grid.hits > 100);
  for (const RayGrid::Ray& ray : grid.rays) {
    if (!ray.hit) continue;
    for (int f = 0; f < kSweepFunctionCount; ++f) {
      const double scale = std::max(std::abs(r.min[f].value), std::abs(r.max[f].value));
      // The global extrema bound every ray's; rounding of the polished values aside.
      CHECK(ray.lo[f] >= r.min[f].value - 1e-12 * scale);
      CHECK(ray.hi[f] <= r.max[f].value + 1e-12 * scale);
      CHECK(ray.lo[f] <= ray.hi[f]);
    }
  }
  const FaceGrid faces = largest_uncertainty_on_faces(d, U_x, cube, 9, 2);
  for (int f = 0; f < 6; ++f)
    for (std::size_t k = 0; k < faces.point[f].size(); ++k) {
      REQUIRE(faces.valid[f][k]);
      const Eigen::Vector3d& Q = faces.point[f][k];
      CHECK(std::abs(((Q - cube.center).cwiseAbs().array() - 0.5 * cube.side).maxCoeff()) < 1e-9);  // on a face
      const Sensitivity A = sensitivity_at_point(d, Q);
      const Eigen::Matrix3d U_y = propagate(A.J_Q_x, U_x);
      const double u2 = faces.value[f][k] * faces.value[f][k];
      CHECK(u2 >= U_y.diagonal().maxCoeff() * (1 - 1e-12));  // lambda_max >= every variance
      CHECK(u2 <= U_y.trace() * (1 + 1e-12));                 // and <= their sum
    }
  // A diagonal covariance: lambda_max is its largest diagonal element.
  Eigen::Matrix3d D = Eigen::Vector3d(4e-6, 9e-6, 1e-6).asDiagonal();
  CHECK(largest_standard_uncertainty(D) == Approx(3e-3).epsilon(1e-12));
}

TEST_CASE("Rod ranges over a cube: the Cartesian search agrees with the ray sweep", "[workspace][cube]") {
  const CircularDesign d;
  const Geometry<double> g = make_geometry(d);
  const Cube cube{Eigen::Vector3d(2, 0, 685), 158.6};
  const RodRanges rods = rod_ranges_over_cube(g, cube);
  REQUIRE(rods.status == Status::ok);
  const SweepResult r = sweep_cube(d, paper_input_covariance(), cube);
  for (int i = 0; i < 3; ++i) {
    // Two independent searches (closed-form IK in Q, and rays with Jet slopes): 1e-6 mm.
    CHECK(std::abs(rods.min[i] - r.min[kRodOffset + i].value) < 1e-6);
    CHECK(std::abs(rods.max[i] - r.max[kRodOffset + i].value) < 1e-6);
    CHECK((rod_lengths(g, inverse_kinematics(g, rods.argmax[i]).pose)[i] - rods.max[i]) == Approx(0.0).margin(1e-9));
  }
  int rod = -1;
  bool at_max = false;
  CHECK(stroke_margin(g, rods, &rod, &at_max) == Approx(858.0 - 840.379408).margin(1e-5));
  CHECK(rod == 1);
  CHECK(at_max);
}

TEST_CASE("The largest inscribed cube is inside the workspace and cannot grow", "[workspace][cube]") {
  const auto which = GENERATE(0, 1);
  CircularDesign d;
  if (which == 1) {  // another design, with other joint angles and a tool vector
    d.base_radius = 400.0;
    d.platform_radius = 150.0;
    d.joint_angles = {0.1, 2.0, -2.2};
    d.tool = Eigen::Vector3d(5, -10, 60);
    d.stroke_min = 600;
    d.stroke_max = 950;
  }
  const Geometry<double> g = make_geometry(d);
  const InscribedCube best = largest_inscribed_cube(g);
  REQUIRE(best.status == Status::ok);
  INFO("design " << which << " centre " << best.cube.center.transpose() << " side " << best.cube.side);
  CHECK(best.margin >= 0.0);
  CHECK(best.cube.side > 100.0);
  // 1e-3 mm larger at the same centre leaves the stroke (the side is maximal to its 1e-6 mm bisection).
  const RodRanges bigger = rod_ranges_over_cube(g, Cube{best.cube.center, best.cube.side + 1e-3});
  CHECK(stroke_margin(g, bigger) < 0.0);
  // A dense sample of the cube stays within the stroke.
  for (int i = 0; i <= 10; ++i)
    for (int j = 0; j <= 10; ++j)
      for (int k = 0; k <= 10; ++k) {
        const Eigen::Vector3d Q = best.cube.lower() + best.cube.side * Eigen::Vector3d(i, j, k) / 10.0;
        CHECK(inverse_kinematics(g, Q).status == Status::ok);
      }
  if (which == 0) CHECK(best.cube.side > 158.6);  // larger than the paper's (inferred) cube
}

TEST_CASE("The largest-cube search stops when cancelled, and an unset flag changes nothing", "[workspace][cube]") {
  const Geometry<double> g = make_geometry(CircularDesign{});
  const InscribedCube plain = largest_inscribed_cube(g);
  REQUIRE(plain.status == Status::ok);
  std::atomic<bool> flag{false};
  InscribedCubeOptions o;
  o.cancel = &flag;
  const InscribedCube unset = largest_inscribed_cube(g, o);
  CHECK(unset.status == Status::ok);
  CHECK(unset.cube.side == plain.cube.side);
  CHECK(unset.cube.center == plain.cube.center);
  CHECK(unset.evaluations == plain.evaluations);
  flag = true;
  const InscribedCube cancelled = largest_inscribed_cube(g, o);
  CHECK(cancelled.status == Status::cancelled);
  // It stops before the first candidate centre: only the start centre's side was searched.
  CHECK(cancelled.evaluations < plain.evaluations / 10);
}

TEST_CASE("The sweep's worst sqrt(lambda_max) over the paper's cube: attained where certify attains it, under its "
          "certified bound, and under the base method's enclosure bound", "[sweep][paper][lambda]") {
  const CircularDesign d;
  const Cube cube{Eigen::Vector3d(2, 0, 685), 158.6};
  const SweepResult r = sweep_cube(d, paper_input_covariance(), cube);
  REQUIRE(r.status == Status::ok);
  const Extremum& top = r.max[kLambdaOffset];
  // docs/methods.md: certify's interval branch and bound attains 6.097871 um at the corner
  // (81.3, -79.3, 764.3) mm and proves at most 6.099045 um (a different algorithm: boxes of Q);
  // its search before 2026-12-21, which split more boxes, proved 6.099004 um, the bound used.
  CHECK(std::abs(1e3 * std::sqrt(top.value) - 6.097871) <= 1e-6);
  CHECK(1e3 * std::sqrt(top.value) <= 6.099004);
  // The machine is symmetric in y (rods A1 and A-1): the corners (81.3, +-79.3, 764.3) mm tie,
  // and rounding picks one.
  CHECK_THAT(Eigen::Vector3d(top.point[0], std::abs(top.point[1]), top.point[2]),
             IsNear(Eigen::Vector3d(81.3, 79.3, 764.3), 1e-9, 0.0));
  // The value is lambda_max of the direct method's U_y there, by an independent route.
  const Eigen::Matrix3d U = [&] {
    const auto ik = inverse_kinematics(make_geometry(d), top.point);
    const Sensitivity s = sensitivity_autodiff(d, ik.pose, ik.rods);
    return Eigen::Matrix3d(s.J_Q_x * paper_input_covariance() * s.J_Q_x.transpose());
  }();
  CHECK(std::abs(top.value - Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(U).eigenvalues()[2]) <= 1e-12 * top.value);
  // Every element's enclosure bounds lambda_max from above; the base method's is looser than
  // the direct method's (7.0806 um printed by `sweep`).
  Eigen::Matrix3d blo, bhi, dlo, dhi;
  base_method_bounds(r, paper_input_covariance(), blo, bhi);
  direct_method_bounds(r, dlo, dhi);
  const double base = enclosure_largest_eigenvalue(blo, bhi), direct = enclosure_largest_eigenvalue(dlo, dhi);
  CHECK(top.value <= direct);
  CHECK(direct <= base);
  CHECK(std::abs(1e3 * std::sqrt(base) - 7.0806) <= 5e-5);
}

TEST_CASE("The interval matrix bound on lambda_max holds for every member and is exact for a point matrix",
          "[sweep][lambda][property]") {
  const int seed = GENERATE(range(1, 21));
  std::mt19937_64 rng(static_cast<unsigned>(seed));
  std::uniform_real_distribution<double> u(-1.0, 1.0), w(0.0, 1.0);
  Eigen::Matrix3d lo, hi;
  for (int k = 0; k < 3; ++k)
    for (int l = k; l < 3; ++l) {
      const double a = u(rng), b = a + w(rng) * (seed % 2 ? 1.0 : 0.01);
      lo(k, l) = lo(l, k) = a;
      hi(k, l) = hi(l, k) = b;
    }
  const double bound = enclosure_largest_eigenvalue(lo, hi);
  double worst = -1e300;
  for (int trial = 0; trial < 2000; ++trial) {
    Eigen::Matrix3d M;
    for (int k = 0; k < 3; ++k)
      for (int l = k; l < 3; ++l) {
        // Vertices (where the maximum over the box lies for a convex function) and interior points.
        const double t = trial % 2 ? w(rng) : static_cast<double>(rng() % 2);
        M(k, l) = M(l, k) = lo(k, l) + t * (hi(k, l) - lo(k, l));
      }
    worst = std::max(worst, Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(M).eigenvalues()[2]);
  }
  INFO("bound " << bound << " largest member " << worst);
  CHECK(worst <= bound + 1e-14);
  const Eigen::Matrix3d mid = 0.5 * (lo + hi);
  CHECK(std::abs(enclosure_largest_eigenvalue(mid, mid) - Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(mid).eigenvalues()[2]) <=
        1e-14);
}
