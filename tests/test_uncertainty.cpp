// Sensitivities by two independent routes and against finite differences of the exact forward
// kinematics; the law of propagation; type-B uncertainties (Table 1, eq. 23).
#include <cmath>
#include <random>

#include <catch2/catch.hpp>

#include "support/eigen_matchers.hpp"
#include "support/random_machines.hpp"
#include "tricept/uncertainty.hpp"

using namespace tricept;
using tricept::test::IsNear;

namespace {

/// Central differences of the exact forward kinematics: column j is
/// (Q(x + h e_j) - Q(x - h e_j)) / 2h with x = (A_0, A_1, A_-1, r, R), each Q by Newton.
Eigen::Matrix<double, 3, 5> finite_difference_sensitivity(const CircularDesign& d, const Eigen::Vector3d& rods,
                                                          double h) {
  Eigen::Matrix<double, 3, 5> A;
  for (int j = 0; j < 5; ++j) {
    Eigen::Vector3d Qpm[2];
    for (int s = 0; s < 2; ++s) {
      const double step = s == 0 ? h : -h;
      CircularDesign e = d;
      Eigen::Vector3d l = rods;
      if (j < 3) l[j] += step;
      if (j == 3) e.platform_radius += step;
      if (j == 4) e.base_radius += step;
      const auto fk = forward_kinematics(make_geometry(e), l);
      REQUIRE(fk.status == Status::ok);
      Qpm[s] = fk.point;
    }
    A.col(j) = (Qpm[0] - Qpm[1]) / (2 * h);
  }
  return A;
}

}  // namespace

TEST_CASE("Paper's closed form (eqs. 10-20) and autodiff IFT agree to 1e-10 relative", "[sensitivity][property]") {
  const auto seed = GENERATE(range(1, 201));
  std::mt19937_64 rng(static_cast<unsigned long>(seed));
  const CircularDesign d = test::random_design(rng);
  const Pose<double> pose = test::random_pose(rng, d);
  const Eigen::Vector3d rods = rod_lengths(make_geometry(d), pose);
  const Sensitivity paper = sensitivity_paper(d, pose, rods);
  const Sensitivity autodiff = sensitivity_autodiff(d, pose, rods);
  REQUIRE(paper.status == Status::ok);
  REQUIRE(autodiff.status == Status::ok);
  INFO("seed " << seed);
  CHECK_THAT(Eigen::MatrixXd(autodiff.J_Q_x), IsNear(paper.J_Q_x, 1e-10));
}

TEST_CASE("Autodiff sensitivity matches central differences of the exact forward kinematics", "[sensitivity][fd]") {
  const auto seed = GENERATE(range(1, 41));
  std::mt19937_64 rng(static_cast<unsigned long>(seed));
  const bool paper_angles = seed % 2 == 0;  // route 2 holds for any joint angles
  const CircularDesign d = test::random_design(rng, paper_angles);
  const Pose<double> pose = test::random_pose(rng, d);
  const Eigen::Vector3d rods = rod_lengths(make_geometry(d), pose);
  const Sensitivity A = sensitivity_autodiff(d, pose, rods);
  REQUIRE(A.status == Status::ok);
  // h = 1e-3 mm: truncation error h^2/6 |Q'''| ~ 1e-6 * 1e-5 is negligible; the forward
  // kinematics converges to about 1e-12 mm, so round-off is ~1e-12 / 2h = 5e-10. Tolerance 5e-9.
  const Eigen::Matrix<double, 3, 5> fd = finite_difference_sensitivity(d, rods, 1e-3);
  INFO("seed " << seed);
  CHECK_THAT(Eigen::MatrixXd(A.J_Q_x), IsNear(fd, 0.0, 5e-9));
}

TEST_CASE("Mirror y -> -y swaps the A_1 and A_-1 columns and flips the Q_y row", "[sensitivity][symmetry]") {
  const CircularDesign d;  // the paper's machine
  const auto x = GENERATE(-60.0, 0.0, 35.0);
  const auto y = GENERATE(10.0, 55.0);
  const auto z = GENERATE(620.0, 745.0);
  const Sensitivity a = sensitivity_at_point(d, Eigen::Vector3d(x, y, z));
  const Sensitivity b = sensitivity_at_point(d, Eigen::Vector3d(x, -y, z));
  REQUIRE(a.status == Status::ok);
  REQUIRE(b.status == Status::ok);
  Eigen::Matrix<double, 5, 5> swap = Eigen::Matrix<double, 5, 5>::Identity();
  swap.block<2, 2>(1, 1) << 0, 1, 1, 0;
  const Eigen::Matrix3d flip = Eigen::Vector3d(1, -1, 1).asDiagonal();
  CHECK_THAT(Eigen::MatrixXd(b.J_Q_x), IsNear(flip * a.J_Q_x * swap, 1e-13));
}

TEST_CASE("Sensitivity statuses", "[sensitivity][status]") {
  const CircularDesign d;
  SECTION("a point out of stroke still has its sensitivity, flagged") {
    const Sensitivity s = sensitivity_at_point(d, Eigen::Vector3d(0, 0, 300));
    CHECK(s.status == Status::out_of_stroke);
    CHECK(s.J_Q_x.allFinite());
  }
  SECTION("a singular point") { CHECK(sensitivity_at_point(d, Eigen::Vector3d(0, 200, 0)).status == Status::singular); }
  SECTION("the paper's route refuses joint angles other than 0, +-120 deg") {
    CircularDesign e = d;
    e.joint_angles[1] += 0.01;
    const Pose<double> p{0.0, 0.0, 700.0};
    CHECK(sensitivity_paper(e, p, rod_lengths(make_geometry(e), p)).status == Status::invalid_input);
  }
  SECTION("z = 0 puts the platform in the base plane: W_3x3 singular") {
    const Pose<double> p{0.0, 0.0, 0.0};
    const Eigen::Vector3d rods = rod_lengths(make_geometry(d), p);
    CHECK(sensitivity_paper(d, p, rods).status == Status::singular);
    CHECK(sensitivity_autodiff(d, p, rods).status == Status::singular);
  }
}

TEST_CASE("Type-B standard uncertainties (GUM 4.3) and Table 1", "[uncertainty][type-b]") {
  CHECK(standard_uncertainty(0.005, Distribution::rectangular) == Approx(0.005 / std::sqrt(3.0)).epsilon(1e-15));
  CHECK(standard_uncertainty(0.006, Distribution::triangular) == Approx(0.006 / std::sqrt(6.0)).epsilon(1e-15));
  CHECK(standard_uncertainty(0.004, Distribution::u_shaped) == Approx(0.004 / std::sqrt(2.0)).epsilon(1e-15));
  CHECK(standard_uncertainty(0.010, Distribution::normal) == Approx(0.005).epsilon(1e-15));
  CHECK(standard_uncertainty(0.010, Distribution::normal, 3.0) == Approx(0.010 / 3.0).epsilon(1e-15));
  // Table 1 prints the rectangular uncertainties rounded to 0.1 um.
  CHECK(std::round(1e4 * standard_uncertainty(0.005, Distribution::rectangular)) == 29.0);
  CHECK(std::round(1e4 * standard_uncertainty(0.010, Distribution::rectangular)) == 58.0);
  CHECK(parse_distribution("rectangular") == Distribution::rectangular);
  CHECK(parse_distribution("u_shaped") == Distribution::u_shaped);
  CHECK_FALSE(parse_distribution("poisson").has_value());
}

TEST_CASE("Propagation U_y = A U_x A^T (eq. 21) with covariances (eq. 22)", "[uncertainty][propagation]") {
  const CircularDesign d;
  const Sensitivity A = sensitivity_at_point(d, Eigen::Vector3d(30, -20, 700));
  REQUIRE(A.status == Status::ok);
  Eigen::Matrix<double, 5, 5> U_x = Eigen::Matrix<double, 5, 5>::Zero();
  U_x.diagonal() << 1e-5, 2e-5, 3e-5, 4e-5, 5e-5;
  U_x(0, 1) = U_x(1, 0) = 0.5 * std::sqrt(1e-5 * 2e-5);
  U_x(3, 4) = U_x(4, 3) = -0.9 * std::sqrt(4e-5 * 5e-5);
  REQUIRE(check_covariance(U_x) == CovarianceCheck::ok);
  const Eigen::Matrix3d U_y = propagate(A.J_Q_x, U_x);
  // Element by element, the double sum of GUM eq. (13).
  for (int k = 0; k < 3; ++k)
    for (int l = 0; l < 3; ++l) {
      double s = 0.0;
      for (int i = 0; i < 5; ++i)
        for (int j = 0; j < 5; ++j) s += A.J_Q_x(k, i) * U_x(i, j) * A.J_Q_x(l, j);
      CHECK(U_y(k, l) == Approx(s).epsilon(1e-13).margin(1e-20));
    }
  CHECK((U_y - U_y.transpose()).cwiseAbs().maxCoeff() == 0.0);
  CHECK(check_covariance(U_y) == CovarianceCheck::ok);
}

TEST_CASE("Covariance checks reject what is not a covariance", "[uncertainty][propagation]") {
  Eigen::Matrix<double, 5, 5> U = Eigen::Matrix<double, 5, 5>::Identity() * 1e-5;
  CHECK(check_covariance(U) == CovarianceCheck::ok);
  CHECK(check_covariance(Eigen::Matrix<double, 5, 5>::Zero().eval()) == CovarianceCheck::ok);
  Eigen::Matrix<double, 5, 5> asym = U;
  asym(0, 1) = 1e-6;
  CHECK(check_covariance(asym) == CovarianceCheck::not_symmetric);
  Eigen::Matrix<double, 5, 5> indefinite = U;
  indefinite(0, 1) = indefinite(1, 0) = 2e-5;  // correlation 2
  CHECK(check_covariance(indefinite) == CovarianceCheck::not_psd);
  Eigen::Matrix<double, 5, 5> nan = U;
  nan(2, 2) = std::nan("");
  CHECK(check_covariance(nan) == CovarianceCheck::not_finite);
}
