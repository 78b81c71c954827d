#pragma once
/// \file
/// Outcome of a kinematic computation. The double paths never throw and never return NaN:
/// every failure is one of these values.

#include <string_view>

namespace tricept {

/// What a kinematic or sensitivity computation found.
enum class Status {
  /// The result is valid and every rod is within [stroke_min, stroke_max].
  ok = 0,
  /// The result is valid (pose and rod lengths are finite) but at least one rod length lies
  /// outside [stroke_min, stroke_max]; the per-rod flags say which.
  out_of_stroke,
  /// No pose reaches the point: |Q|^2 < q_x^2 + q_y^2, or Q_x^2 + Q_z^2 < q_x^2 (the square
  /// roots of the inverse kinematics, section 2, would be of negative numbers).
  unreachable,
  /// The pose is not determined: Q_x^2 + Q_z^2 or q_y^2 + w^2 vanishes (relative to |Q|^2,
  /// below 1e-24) in the inverse kinematics, or the rod equations' Jacobian with respect to
  /// (alpha, beta, z) has a Hadamard ratio |det J| / prod |row_i| below 1e-12.
  singular,
  /// The pose is determined, but so badly that the result is refused: the condition number of
  /// dQ/d(rod lengths) exceeds `kMaxCondition` (1e6, `tricept/uncertainty/sensitivity.hpp`), so a
  /// rod error is amplified a million times more along one direction than another and the
  /// first-order (GUM) propagation is no longer a safe model. Sensitivities only.
  ill_conditioned,
  /// Forward kinematics: Newton's iteration did not reach a step below the tolerance within
  /// its iteration limit, or it ended on another assembly mode than the inverse kinematics'
  /// branch (K = S = 1: |alpha|, |beta| < 90 deg and q_z + z > 0).
  not_converged,
  /// An input is not a finite number, or a length that must be positive is not.
  invalid_input,
  /// A long computation (sweep, maps, Monte Carlo) saw its caller's cancel flag set and stopped;
  /// its results are incomplete and must not be used.
  cancelled,
  /// The only pose that reaches the point has the platform on the far side of the base: the
  /// central rod points away from the workspace (|alpha| or |beta| of 90 deg or more, cos alpha
  /// or cos beta not positive), the platform flipped through the base. No Tricept takes it, so
  /// the inverse kinematics refuses it as it refuses an unreachable point (zero results).
  behind_base,
  /// The result is valid (pose and rod lengths are finite) and every rod is within its stroke,
  /// but a joint tilts beyond the limit the machine states (`Geometry::joint_limits`):
  /// `InverseResult::joint` / `ForwardResult::joint` say which joint, its tilt and its limit.
  joint_limit,
};

/// True for the statuses that come with a pose (finite pose, point and rod lengths): `ok`,
/// `out_of_stroke` and `joint_limit`.
constexpr bool has_pose(Status s) noexcept {
  return s == Status::ok || s == Status::out_of_stroke || s == Status::joint_limit;
}

/// A stable lower-case name for messages and JSON.
constexpr std::string_view to_string(Status s) noexcept {
  switch (s) {
    case Status::ok: return "ok";
    case Status::out_of_stroke: return "out_of_stroke";
    case Status::unreachable: return "unreachable";
    case Status::singular: return "singular";
    case Status::ill_conditioned: return "ill_conditioned";
    case Status::not_converged: return "not_converged";
    case Status::invalid_input: return "invalid_input";
    case Status::cancelled: return "cancelled";
    case Status::behind_base: return "behind_base";
    case Status::joint_limit: return "joint_limit";
  }
  return "unknown";
}

}  // namespace tricept
