#pragma once
/// \file
/// Compensation of a program for a calibrated machine whose controller keeps its own (nominal)
/// kinematics: the commanded point Q_c such that the calibrated machine, driven by the
/// controller's inverse kinematics of Q_c, reaches the target Q,
///
///     FK_machine(IK_controller(Q_c)) = Q,
///
/// solved by Newton's method with the exact Jacobian d FK_machine(IK_controller(Q_c)) / dQ_c
/// (one `ceres::Jet<double, 3>` pass through both kinematics). The controller that replaces
/// its kinematics by the calibrated machine's needs none of this: it commands
/// `inverse_kinematics(calibrated).commanded` (docs/controller.md). The Jet code is in
/// `compensate.txx` (header-only mode includes it; compiled mode links it).

#include <Eigen/Core>

#include "tricept/kinematics/status.hpp"
#include "tricept/model/geometry.hpp"
#include "tricept/support/compiled.hpp"

namespace tricept {

struct CompensationOptions {
  double tolerance_mm = 1e-9;  ///< |FK_machine(IK_controller(Q_c)) - Q| at most this [mm]
  int max_iterations = 20;
};

/// A compensated point. Lengths [mm], fixed frame.
struct CompensationResult {
  /// `ok`; `out_of_stroke` (converged, but the commanded lengths leave the controller's stroke
  /// or the machine's joint lengths leave its stroke: the machine cannot reach Q within its
  /// limits); `unreachable` or `singular` (the controller's IK of an iterate, or the machine's
  /// FK, has no pose); `not_converged` (no step brought the residual under the tolerance);
  /// `invalid_input` (a non-finite target).
  Status status = Status::invalid_input;
  Eigen::Vector3d commanded_point = Eigen::Vector3d::Zero();    ///< Q_c: what the program must say
  Eigen::Vector3d commanded_lengths = Eigen::Vector3d::Zero();  ///< IK_controller(Q_c).commanded
  double residual_mm = 0.0;  ///< |FK_machine(IK_controller(Q_c)) - Q| at the end
  int iterations = 0;
};

/// Q_c for the target Q [mm] on `machine` (the calibrated, or true, geometry) driven through
/// `controller`'s inverse kinematics (the nominal geometry the controller holds). Starts from
/// Q_c = Q. Allocation-free, never throws.
TRICEPT_INLINE CompensationResult compensate_point(const Geometry<double>& controller, const Geometry<double>& machine,
                                                   const Eigen::Vector3d& Q, const CompensationOptions& options = {}) noexcept;

}  // namespace tricept

#if !defined(TRICEPT_COMPILED)
#include "tricept/compensation/compensate.txx"
#endif
