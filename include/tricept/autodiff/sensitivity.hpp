#pragma once
/// \file
/// Route 2 to the sensitivity matrix: Ceres autodiff (`ceres::Jet`) of the general rod equations
/// and of eq. (1), with the implicit function theorem. This route does not use the paper's
/// matrices and holds for any joint angles; later models extend its parameter vector.
/// The definitions (Jet code) are in `sensitivity.txx`: included here in header-only mode,
/// compiled once into `tricept::compiled` otherwise (`tricept/support/compiled.hpp`).

#include <Eigen/Core>

#include "tricept/model/geometry.hpp"
#include "tricept/model/pose.hpp"
#include "tricept/support/compiled.hpp"
#include "tricept/uncertainty/sensitivity.hpp"

namespace tricept {

/// A = J_Q_x by the implicit function theorem on f(pose, x) = 0, the squared rod equations
/// with x = (A_0, A_1, A_-1, r, R):
///   J_pose_x = -J_f_pose^-1 J_f_x,   J_Q_x = J_Q_pose J_pose_x,
/// where J_f_pose, J_f_x come from one `ceres::Jet<double, 8>` pass over
/// (alpha, beta, z, A_0, A_1, A_-1, r, R) and J_Q_pose from a `Jet<double, 3>` pass of eq. (1).
/// `rods` are the pose's lengths [mm]. `Status::singular` as in the forward kinematics,
/// `Status::ill_conditioned` beyond kMaxCondition. Allocation-free.
TRICEPT_INLINE Sensitivity sensitivity_autodiff(const CircularDesign& design, const Pose<double>& pose,
                                                const Eigen::Vector3d& rods, double singular_ratio = 1e-12) noexcept;

/// Sensitivity at an end point Q [mm]: inverse kinematics, then `sensitivity_autodiff`.
/// The status is the inverse kinematics' when that fails (an out-of-stroke point still gets
/// its sensitivity, with `Status::out_of_stroke`).
TRICEPT_INLINE Sensitivity sensitivity_at_point(const CircularDesign& design, const Eigen::Vector3d& Q) noexcept;

}  // namespace tricept

#if !defined(TRICEPT_COMPILED)
#include "tricept/autodiff/sensitivity.txx"
#endif
