#pragma once
/// \file
/// Sensitivity of the end point to every deviation of the full geometric error model
/// (`tricept/model/parameters.hpp`): J_Q_theta = dQ/dtheta by Ceres autodiff and the implicit
/// function theorem (`tricept/autodiff/full_sensitivity_at_pose.hpp`, any scalar), here for
/// doubles with the condition check. The Jet code is in `full_sensitivity.txx`: included here in
/// header-only mode, compiled once into `tricept::compiled` otherwise.

#include <Eigen/Core>

#include "tricept/kinematics/status.hpp"
#include "tricept/model/error_model.hpp"
#include "tricept/model/geometry.hpp"
#include "tricept/model/parameters.hpp"
#include "tricept/model/pose.hpp"
#include "tricept/support/compiled.hpp"
#include "tricept/uncertainty/sensitivity.hpp"

namespace tricept {

/// The full model's sensitivity at one pose.
struct FullSensitivity {
  /// `ok`; `singular` as `full_sensitivity_at_pose`; `ill_conditioned` when `condition` exceeds kMaxCondition;
  /// `invalid_input` for non-finite results (overflow).
  Status status = Status::invalid_input;
  /// kappa of dQ/d(rod lengths), as `Sensitivity::condition`.
  double condition = 0.0;
  /// dQ/dtheta, rows (Q_x, Q_y, Q_z), columns in the order of theta; zero unless `ok`.
  Eigen::Matrix<double, 3, kParameterCount> J_Q_theta = Eigen::Matrix<double, 3, kParameterCount>::Zero();
};

/// `full_sensitivity_at_pose` at a pose (its sines and cosines `trig`, shift z [mm]) with the
/// nominal rod lengths `rods` [mm], and the condition check of `finish_sensitivity`: `singular`
/// when the rod equations' Jacobian is singular, `ill_conditioned` when `condition` exceeds
/// kMaxCondition. Allocation-free.
TRICEPT_INLINE FullSensitivity full_sensitivity(const Geometry<double>& nominal, const PoseTrig<double>& trig, double z,
                                                const Eigen::Vector3d& rods) noexcept;

/// The full sensitivity at an end point Q [mm]: the inverse kinematics of the nominal machine,
/// then `full_sensitivity`. The status is the inverse kinematics' when that fails (an
/// out-of-stroke point still gets its sensitivity, with `Status::out_of_stroke`).
TRICEPT_INLINE FullSensitivity full_sensitivity_at_point(const Geometry<double>& nominal, const Eigen::Vector3d& Q) noexcept;

/// A = dQ/dx = J_Q_theta D for a model's inputs (3 x n) [mm per unit of x_j].
inline Eigen::Matrix<double, 3, Eigen::Dynamic> input_sensitivity(const FullSensitivity& s, const ErrorModel& model) {
  return s.J_Q_theta * model.directions();
}

}  // namespace tricept

#if !defined(TRICEPT_COMPILED)
#include "tricept/autodiff/full_sensitivity.txx"
#endif
