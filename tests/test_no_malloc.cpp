// The controller paths allocate nothing and throw nothing. The whole test binary is built with
// EIGEN_RUNTIME_NO_MALLOC, so Eigen asserts on any heap allocation while it is forbidden.
#include <type_traits>

#include <catch2/catch.hpp>

#include "tricept/autodiff/full_sensitivity.hpp"
#include "tricept/autodiff/sensitivity.hpp"
#include "tricept/kinematics/forward.hpp"
#include "tricept/kinematics/inverse.hpp"
#include "tricept/uncertainty/propagation.hpp"
#include "tricept/uncertainty/sensitivity_paper.hpp"
#include "tricept/model/paper.hpp"

#ifndef EIGEN_RUNTIME_NO_MALLOC
#error "tests must be built with EIGEN_RUNTIME_NO_MALLOC"
#endif

using namespace tricept;

static_assert(noexcept(inverse_kinematics(std::declval<const Geometry<double>&>(), std::declval<const Eigen::Vector3d&>())));
static_assert(noexcept(forward_kinematics(std::declval<const Geometry<double>&>(), std::declval<const Eigen::Vector3d&>())));
static_assert(noexcept(sensitivity_paper(std::declval<const CircularDesign&>(), std::declval<const Pose<double>&>(),
                                         std::declval<const Eigen::Vector3d&>())));
static_assert(noexcept(full_sensitivity(std::declval<const Geometry<double>&>(), std::declval<const PoseTrig<double>&>(), 1.0,
                                        std::declval<const Eigen::Vector3d&>())));
static_assert(noexcept(sensitivity_autodiff(std::declval<const CircularDesign&>(), std::declval<const Pose<double>&>(),
                                            std::declval<const Eigen::Vector3d&>())));

TEST_CASE("IK, FK, sensitivities and propagation do not allocate", "[no-malloc]") {
  const CircularDesign design;
  const Geometry<double> g = make_geometry(design);
  const Eigen::Matrix<double, 5, 5> U_x = paper_input_covariance();
  // Points inside the workspace, one with rods out of stroke (the results still valid), and one
  // on the y axis, where beta is undetermined (a status, no result).
  struct Case {
    Eigen::Vector3d Q;
    Status ik;
  };
  const Case cases[] = {{Eigen::Vector3d(2, 0, 685), Status::ok},
                        {Eigen::Vector3d(-70, 75, 610), Status::ok},
                        {Eigen::Vector3d(0, 0, 100), Status::out_of_stroke},
                        {Eigen::Vector3d(0, 9, 0), Status::singular}};
  InverseResult<double> ik[4];
  ForwardResult<double> fk[4], warm[4], perturbed[4];
  Sensitivity paper[4], autodiff[4];
  FullSensitivity full[4];
  Eigen::Matrix3d U_y[4];
  CovarianceCheck check = CovarianceCheck::not_finite;
  Eigen::internal::set_is_malloc_allowed(false);
  for (int i = 0; i < 4; ++i) {
    ik[i] = inverse_kinematics(g, cases[i].Q);
    fk[i] = forward_kinematics(g, ik[i].rods);
    warm[i] = forward_kinematics(g, ik[i].rods, ik[i].pose);
    paper[i] = sensitivity_paper(design, ik[i].pose, ik[i].rods);
    autodiff[i] = sensitivity_autodiff(design, ik[i].pose, ik[i].rods);
    full[i] = full_sensitivity(g, ik[i].trig, ik[i].pose.z, ik[i].rods);
    perturbed[i] = forward_kinematics(perturbed_geometry(g, ParameterVector<double>(ParameterVector<double>::Constant(1e-3))),
                                      ik[i].rods, ik[i].pose);
    U_y[i] = propagate(autodiff[i].J_Q_x, U_x);
    check = check_covariance(U_x);
  }
  Eigen::internal::set_is_malloc_allowed(true);
  CHECK(check == CovarianceCheck::ok);
  for (int i = 0; i < 4; ++i) {
    INFO("Q = " << cases[i].Q.transpose());
    CHECK(ik[i].status == cases[i].ik);
    if (cases[i].ik == Status::singular) {
      // No pose, no sensitivity: every route says so, and nothing is NaN.
      CHECK(fk[i].status == Status::invalid_input);  // zero rod lengths
      CHECK(ik[i].rods.isZero());
      continue;
    }
    const Status kinematic = cases[i].ik;  // ok or out_of_stroke, passed on by the FK
    // FK from the cold and the warm start returns the point (round trip within 1e-9 mm).
    CHECK(fk[i].status == kinematic);
    CHECK(warm[i].status == kinematic);
    CHECK((fk[i].point - cases[i].Q).norm() <= 1e-9);
    CHECK((warm[i].point - cases[i].Q).norm() <= 1e-9);
    // The perturbed machine (every deviation 1 um) moves the point by a few um, not more.
    REQUIRE(perturbed[i].status != Status::not_converged);
    CHECK((perturbed[i].point - cases[i].Q).norm() > 1e-4);
    CHECK((perturbed[i].point - cases[i].Q).norm() < 0.1);
    // The three sensitivity routes agree: closed form and autodiff to 1e-10 relative, and the
    // full model's rod-offset columns are the paper's A0, A1, A-1 columns.
    REQUIRE(paper[i].status == Status::ok);
    REQUIRE(autodiff[i].status == Status::ok);
    REQUIRE(full[i].status == Status::ok);
    const double scale = autodiff[i].J_Q_x.cwiseAbs().maxCoeff();
    CHECK((paper[i].J_Q_x - autodiff[i].J_Q_x).cwiseAbs().maxCoeff() <= 1e-10 * scale);
    CHECK((full[i].J_Q_theta.middleCols<3>(parameter::rod_offset(0)) - autodiff[i].J_Q_x.leftCols<3>()).cwiseAbs().maxCoeff() <=
          1e-10 * scale);
    CHECK(paper[i].condition == Approx(autodiff[i].condition).epsilon(1e-9));
    // U_y is the propagation of U_x: finite, symmetric, its diagonal the sum of squares.
    CHECK(check_covariance(U_y[i]) == CovarianceCheck::ok);
    for (int k = 0; k < 3; ++k) {
      double v = 0.0;
      for (int j = 0; j < 5; ++j) v += autodiff[i].J_Q_x(k, j) * autodiff[i].J_Q_x(k, j) * U_x(j, j);
      CHECK(U_y[i](k, k) == Approx(v).epsilon(1e-12));
    }
  }
}
