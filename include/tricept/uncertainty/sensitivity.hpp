#pragma once
/// \file
/// Sensitivity of the end point to the paper's five inputs: the common result type and the
/// input order.

#include <array>
#include <cmath>
#include <string_view>

#include <limits>

#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>

#include "tricept/kinematics/status.hpp"

namespace tricept {

/// Number of inputs of the paper's model, x = (A_0, A_1, A_-1, r, R) (eq. 6, section 4).
inline constexpr int kPaperInputCount = 5;

/// Names of the paper's inputs in the order of the columns of A and of the rows of U_x.
inline constexpr std::array<std::string_view, kPaperInputCount> kPaperInputNames = {"A0", "A1", "A-1", "r",
                                                                                    "R"};

/// The sensitivity matrix A = J_Q_x = dQ/dx (eq. 20): rows (Q_x, Q_y, Q_z), columns
/// (A_0, A_1, A_-1, r, R), dimensionless [mm/mm]. Valid when `status` is `ok` or `out_of_stroke`.
struct Sensitivity {
  /// `ok`; `singular` when the rod equations' Jacobian is singular (Hadamard ratio, the one
  /// singularity test of every route: `jacobian_hadamard_ratio`); `ill_conditioned` when
  /// `condition` exceeds kMaxCondition; `invalid_input` for non-finite results (overflow) or
  /// unsupported geometry.
  Status status = Status::invalid_input;
  /// kappa = sigma_max / sigma_min of dQ/d(A_0, A_1, A_-1), the dimensionless Jacobian of the
  /// forward kinematics (the inverse of Merlet's dexterity index): 2.6 to 3.4 over the paper's
  /// cube, growing like 233 mm / z towards the base plane z = 0.
  double condition = 0.0;
  Eigen::Matrix<double, 3, kPaperInputCount> J_Q_x = Eigen::Matrix<double, 3, kPaperInputCount>::Zero();
};

/// Beyond this condition number a pose is refused as (near-)singular: a rod error is then
/// amplified a million times more along one direction than along another, the forward kinematics
/// loses six digits, and the first-order (GUM) propagation stops being a safe model.
inline constexpr double kMaxCondition = 1e6;

/// kappa = sigma_max / sigma_min of a 3x3 matrix M, as sqrt(lambda_max(M^T M) lambda_max(M^-T M^-1)):
/// both largest eigenvalues by the closed form, accurate where the smallest would not be.
/// Infinite for a singular M. About 10x faster than a Jacobi SVD.
inline double condition_number(const Eigen::Matrix3d& M) noexcept {
  const double det = M.determinant();
  if (!(std::abs(det) > 0.0) || !M.allFinite()) return std::numeric_limits<double>::infinity();
  const Eigen::Matrix3d Minv = M.inverse();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> a, b;
  a.computeDirect(M.transpose() * M, Eigen::EigenvaluesOnly);
  b.computeDirect(Minv.transpose() * Minv, Eigen::EigenvaluesOnly);
  return std::sqrt(a.eigenvalues()[2] * b.eigenvalues()[2]);
}

/// The status of a sensitivity whose matrix is finite, from the condition number kappa of
/// dQ/d(rod lengths): `ok`, or `ill_conditioned` beyond kMaxCondition (NaN included).
inline Status condition_status(double condition) noexcept {
  return condition <= kMaxCondition ? Status::ok : Status::ill_conditioned;
}

/// Fills `condition` from J_Q_x and sets `ill_conditioned` beyond kMaxCondition; zeroes a refused matrix.
inline void finish_sensitivity(Sensitivity& s) noexcept {
  s.condition = condition_number(s.J_Q_x.leftCols<3>().eval());
  s.status = condition_status(s.condition);
  if (s.status != Status::ok) s.J_Q_x.setZero();
}

}  // namespace tricept
