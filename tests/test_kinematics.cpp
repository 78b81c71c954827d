// Inverse and forward kinematics: round trips over random designs, the paper's eqs. (2)-(4)
// as printed, statuses at the edges, and derivatives through both (double and ceres::Jet).
#include <cmath>
#include <limits>
#include <numbers>
#include <random>

#include <catch2/catch.hpp>

#include "support/eigen_matchers.hpp"
#include "support/random_machines.hpp"
#include "tricept/kinematics.hpp"
#include "tricept/autodiff/jet.hpp"

using namespace tricept;
using tricept::test::IsNear;
using Jet3 = ceres::Jet<double, 3>;

namespace {

template <class Scalar>
Eigen::Matrix<Scalar, 3, 1> seeded(const Eigen::Vector3d& x) {
  Eigen::Matrix<Scalar, 3, 1> out;
  for (int i = 0; i < 3; ++i) {
    if constexpr (std::is_same_v<Scalar, double>) {
      out[i] = x[i];
    } else {
      out[i] = Scalar(x[i], i);
    }
  }
  return out;
}

template <class Scalar>
Eigen::Vector3d values(const Eigen::Matrix<Scalar, 3, 1>& x) {
  return Eigen::Vector3d(value_of(x[0]), value_of(x[1]), value_of(x[2]));
}

template <class Scalar>
Geometry<Scalar> geometry_as(const CircularDesign& d) {
  return make_geometry<Scalar>(d, Scalar(d.base_radius), Scalar(d.platform_radius));
}

}  // namespace

TEMPLATE_TEST_CASE("IK then FK returns the point within 1e-9 mm on random designs", "[kinematics][property]", double,
                   Jet3) {
  const auto seed = GENERATE(range(1, 301));
  std::mt19937_64 rng(static_cast<unsigned long>(seed));
  const bool paper_angles = seed % 3 != 0;
  const CircularDesign design = test::random_design(rng, paper_angles);
  const Pose<double> pose = test::random_pose(rng, design);
  const Eigen::Vector3d Q = end_point(pose, design.tool);
  INFO("seed " << seed << " R " << design.base_radius << " r " << design.platform_radius << " Q " << Q.transpose());

  const Geometry<TestType> g = geometry_as<TestType>(design);
  const InverseResult<TestType> ik = inverse_kinematics(g, seeded<TestType>(Q));
  REQUIRE(ik.status == Status::ok);
  // The closed form recovers the pose it came from (the K = S = 1 branch) to round-off.
  CHECK(std::abs(value_of(ik.pose.alpha) - pose.alpha) < 1e-12);
  CHECK(std::abs(value_of(ik.pose.beta) - pose.beta) < 1e-12);
  CHECK(std::abs(value_of(ik.pose.z) - pose.z) < 1e-9);
  // ... and satisfies eq. (1) to round-off.
  Pose<double> ik_pose{value_of(ik.pose.alpha), value_of(ik.pose.beta), value_of(ik.pose.z)};
  CHECK((end_point(ik_pose, design.tool) - Q).norm() < 1e-10);

  Eigen::Matrix<TestType, 3, 1> rods = ik.rods;
  if constexpr (!std::is_same_v<TestType, double>) {
    for (int i = 0; i < 3; ++i) rods[i] = TestType(value_of(ik.rods[i]), i);  // seed d/d rods
  }
  const ForwardResult<TestType> fk = forward_kinematics(g, rods);
  REQUIRE(fk.status == Status::ok);
  CHECK((values(fk.point) - Q).norm() < 1e-9);
}

TEST_CASE("Jacobians of IK and FK through Jets are inverse to each other", "[kinematics][autodiff]") {
  const auto seed = GENERATE(range(1, 51));
  std::mt19937_64 rng(static_cast<unsigned long>(seed));
  const CircularDesign design = test::random_design(rng);
  const Eigen::Vector3d Q = end_point(test::random_pose(rng, design), design.tool);
  const Geometry<Jet3> g = geometry_as<Jet3>(design);
  const InverseResult<Jet3> ik = inverse_kinematics(g, seeded<Jet3>(Q));
  REQUIRE(ik.status == Status::ok);
  Eigen::Matrix3d J_rods_Q, J_Q_rods;
  for (int i = 0; i < 3; ++i) J_rods_Q.row(i) = ik.rods[i].v.transpose();
  const ForwardResult<Jet3> fk = forward_kinematics(g, seeded<Jet3>(values(ik.rods)));
  REQUIRE(fk.status == Status::ok);
  for (int i = 0; i < 3; ++i) J_Q_rods.row(i) = fk.point[i].v.transpose();
  // Both are exact derivatives (IK in closed form, FK's Newton carried one step past convergence):
  // the product is the identity to round-off of O(cond) eps.
  CHECK_THAT(Eigen::MatrixXd(J_Q_rods * J_rods_Q), IsNear(Eigen::Matrix3d::Identity(), 0.0, 1e-11));
}

TEST_CASE("Rod lengths are the paper's eqs. (2)-(4) as printed", "[kinematics][paper]") {
  const auto seed = GENERATE(range(1, 101));
  std::mt19937_64 rng(static_cast<unsigned long>(seed));
  const CircularDesign d = test::random_design(rng);
  const Pose<double> p = test::random_pose(rng, d);
  const double R = d.base_radius, r = d.platform_radius, z = p.z;
  const double sa = std::sin(p.alpha), ca = std::cos(p.alpha), sb = std::sin(p.beta), cb = std::cos(p.beta);
  const double s3 = std::sqrt(3.0);
  const double k = R * R + r * r + z * z;
  const double A0 = std::sqrt(k - 2 * R * (r * cb + z * sb * ca));                                      // (3)
  const double A1 = std::sqrt(k - 2 * R * (0.25 * r * cb + ca * (0.75 * r - 0.5 * z * sb) +
                                           s3 / 2 * sa * (z + 0.5 * r * sb)));                           // (4)
  const double Am1 = std::sqrt(k - 2 * R * (0.25 * r * cb + ca * (0.75 * r - 0.5 * z * sb) -
                                            s3 / 2 * sa * (z + 0.5 * r * sb)));                          // (2)
  const Eigen::Vector3d rods = rod_lengths(make_geometry(d), p);
  CHECK_THAT(Eigen::MatrixXd(rods), IsNear(Eigen::Vector3d(A0, A1, Am1), 1e-14));
  // Eqs. (7)-(9): the paper's linear combinations of the squared lengths vanish.
  const double L1 = -(A0 * A0 + A1 * A1 + Am1 * Am1) / 3 + r * r + R * R + z * z - r * R * ca - r * R * cb;
  const double L2 = -(Am1 * Am1 - A1 * A1) / s3 + 2 * R * z * sa + r * R * sa * sb;
  const double L3 = (2 * A0 * A0 - A1 * A1 - Am1 * Am1) / 3 + 2 * R * z * ca * sb + r * R * cb - r * R * ca;
  CHECK(std::abs(L1) < 1e-9 * k);
  CHECK(std::abs(L2) < 1e-9 * k);
  CHECK(std::abs(L3) < 1e-9 * k);
}

TEST_CASE("Inverse kinematics statuses", "[kinematics][status]") {
  CircularDesign d;  // the paper's machine, q = 0
  const Geometry<double> g = make_geometry(d);
  SECTION("inside the stroke: ok") {
    const auto ik = inverse_kinematics(g, Eigen::Vector3d(2, 0, 685));
    CHECK(ik.status == Status::ok);
    CHECK(ik.in_stroke == std::array<bool, 3>{true, true, true});
  }
  SECTION("too close to the base: out_of_stroke, with the pose and flags still valid") {
    const auto ik = inverse_kinematics(g, Eigen::Vector3d(0, 0, 100));
    CHECK(ik.status == Status::out_of_stroke);
    CHECK(ik.in_stroke == std::array<bool, 3>{false, false, false});
    CHECK(std::abs(ik.pose.z - 100.0) < 1e-12);
    CHECK(ik.rods.allFinite());
  }
  SECTION("exactly on the stroke limit counts as inside") {
    CircularDesign e = d;
    const auto ik0 = inverse_kinematics(g, Eigen::Vector3d(0, 0, 700));
    e.stroke_max = ik0.rods[0];  // all three rods equal at zero tilt
    const auto ik = inverse_kinematics(make_geometry(e), Eigen::Vector3d(0, 0, 700));
    CHECK(ik.status == Status::ok);
  }
  SECTION("one rod out of stroke flags only that rod") {
    const auto ik = inverse_kinematics(g, Eigen::Vector3d(-350, 0, 650));
    REQUIRE(ik.status == Status::out_of_stroke);
    int out = 0;
    for (int i = 0; i < 3; ++i) {
      const bool inside = ik.rods[i] >= d.stroke_min && ik.rods[i] <= d.stroke_max;
      CHECK(ik.in_stroke[i] == inside);
      out += inside ? 0 : 1;
    }
    CHECK(out >= 1);
    CHECK(out < 3);
  }
  SECTION("on the y axis beta is undetermined: singular") {
    CHECK(inverse_kinematics(g, Eigen::Vector3d(0, 300, 0)).status == Status::singular);
    CHECK(inverse_kinematics(g, Eigen::Vector3d(0, 0, 0)).status == Status::singular);
  }
  SECTION("a point nearer to the rod axis than the tool's offset: unreachable") {
    Geometry<double> gt = g;
    gt.tool = Eigen::Vector3d(50, 0, 0);
    CHECK(inverse_kinematics(gt, Eigen::Vector3d(10, 0, 20)).status == Status::unreachable);
    gt.tool = Eigen::Vector3d(0, 60, 0);
    CHECK(inverse_kinematics(gt, Eigen::Vector3d(10, 20, 20)).status == Status::unreachable);
  }
  SECTION("non-finite input: invalid_input, and no NaN in the result") {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    const double inf = std::numeric_limits<double>::infinity();
    for (const Eigen::Vector3d& Q : {Eigen::Vector3d(nan, 0, 700), Eigen::Vector3d(0, inf, 700)}) {
      const auto ik = inverse_kinematics(g, Q);
      CHECK(ik.status == Status::invalid_input);
      CHECK(ik.rods.allFinite());
    }
  }
}

TEST_CASE("inverse_kinematics_lengths is inverse_kinematics without the angles, to the bit", "[kinematics][status]") {
  // The workspace's stroke checks call it. Random designs with a tool offset, and points from
  // well inside the stroke to unreachable, singular and non-finite: every status, z, the trig,
  // the lengths and the verdicts equal, the angles 0.
  std::mt19937_64 rng(GENERATE(21, 22, 23));
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int with_pose = 0, without = 0;
  for (int n = 0; n < 2000; ++n) {
    Geometry<double> g = make_geometry(tricept::test::random_design(rng));
    g.tool = Eigen::Vector3d(20 * u(rng), 20 * u(rng), 30 * u(rng));
    Eigen::Vector3d Q(600 * u(rng), 600 * u(rng), 500 + 500 * u(rng));
    if (n % 97 == 0) Q = Eigen::Vector3d(0, 300, 0);  // singular
    if (n % 101 == 0) Q[0] = std::numeric_limits<double>::quiet_NaN();
    const auto full = inverse_kinematics(g, Q);
    const auto lengths = inverse_kinematics_lengths(g, Q);
    INFO(n << ": " << Q.transpose());
    REQUIRE(lengths.status == full.status);
    CHECK(lengths.pose.alpha == 0.0);
    CHECK(lengths.pose.beta == 0.0);
    CHECK(lengths.pose.z == full.pose.z);
    CHECK(lengths.trig.sin_alpha == full.trig.sin_alpha);
    CHECK(lengths.trig.cos_beta == full.trig.cos_beta);
    for (int i = 0; i < 3; ++i) {
      CHECK(lengths.rods[i] == full.rods[i]);
      CHECK(lengths.commanded[i] == full.commanded[i]);
      CHECK(lengths.in_stroke[i] == full.in_stroke[i]);
    }
    (has_pose(full.status) ? with_pose : without) += 1;
  }
  CHECK(with_pose > 1000);
  CHECK(without > 20);
}

TEST_CASE("Forward kinematics statuses", "[kinematics][status]") {
  CircularDesign d;
  const Geometry<double> g = make_geometry(d);
  SECTION("the paper's cube centre") {
    const auto ik = inverse_kinematics(g, Eigen::Vector3d(2, 0, 685));
    const auto fk = forward_kinematics(g, ik.rods);
    CHECK(fk.status == Status::ok);
    CHECK(fk.iterations <= 8);
    CHECK(fk.last_step_mm <= 1e-12);
  }
  SECTION("rods out of stroke still solve, flagged") {
    const auto fk = forward_kinematics(g, Eigen::Vector3d(500, 500, 500));
    CHECK(fk.status == Status::out_of_stroke);
    CHECK(fk.point.allFinite());
    CHECK((rod_lengths(g, fk.pose) - Eigen::Vector3d(500, 500, 500)).norm() < 1e-9);
  }
  SECTION("invalid lengths") {
    CHECK(forward_kinematics(g, Eigen::Vector3d(0, 700, 700)).status == Status::invalid_input);
    CHECK(forward_kinematics(g, Eigen::Vector3d(-700, 700, 700)).status == Status::invalid_input);
    CHECK(forward_kinematics(g, Eigen::Vector3d(std::numeric_limits<double>::quiet_NaN(), 700, 700)).status ==
          Status::invalid_input);
  }
  SECTION("lengths no assembly can have: not_converged or singular, never ok, never NaN") {
    // A rod far longer than the other two plus the platform can span.
    const auto fk = forward_kinematics(g, Eigen::Vector3d(5000, 600, 600));
    CHECK((fk.status == Status::not_converged || fk.status == Status::singular));
    CHECK(fk.point.allFinite());
  }
  SECTION("a warm start from the previous pose converges in fewer iterations") {
    const auto ik1 = inverse_kinematics(g, Eigen::Vector3d(40, -30, 700));
    const auto ik2 = inverse_kinematics(g, Eigen::Vector3d(40.01, -30.01, 700.01));
    const auto cold = forward_kinematics(g, ik2.rods);
    const auto warm = forward_kinematics(g, ik2.rods, ik1.pose);
    REQUIRE(warm.status == Status::ok);
    CHECK(warm.iterations < cold.iterations);
    CHECK((warm.point - Eigen::Vector3d(40.01, -30.01, 700.01)).norm() < 1e-9);
  }
}
