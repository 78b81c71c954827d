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
  Eigen::Matrix<double, 5, 5> U_x = Eigen::Matrix<double, 5, 5>::Identity() * 1e-5;
  Eigen::internal::set_is_malloc_allowed(false);
  double sink = 0.0;
  for (const Eigen::Vector3d& Q : {Eigen::Vector3d(2, 0, 685), Eigen::Vector3d(-70, 75, 610),
                                   Eigen::Vector3d(0, 0, 100), Eigen::Vector3d(0, 9, 0)}) {
    const InverseResult<double> ik = inverse_kinematics(g, Q);
    const ForwardResult<double> fk = forward_kinematics(g, ik.rods);
    const ForwardResult<double> warm = forward_kinematics(g, ik.rods, ik.pose);
    const Sensitivity a = sensitivity_paper(design, ik.pose, ik.rods);
    const Sensitivity b = sensitivity_autodiff(design, ik.pose, ik.rods);
    const FullSensitivity c = full_sensitivity(g, ik.trig, ik.pose.z, ik.rods);
    const ForwardResult<double> perturbed =
        forward_kinematics(perturbed_geometry(g, ParameterVector<double>(ParameterVector<double>::Constant(1e-3))), ik.rods, ik.pose);
    sink += c.J_Q_theta.sum() + perturbed.point.sum();
    const Eigen::Matrix3d U_y = propagate(b.J_Q_x, U_x);
    const CovarianceCheck check = check_covariance(U_x);
    sink += fk.point.sum() + warm.point.sum() + a.J_Q_x.sum() + U_y.sum() + static_cast<int>(check);
  }
  Eigen::internal::set_is_malloc_allowed(true);
  CHECK(sink == sink);
}
