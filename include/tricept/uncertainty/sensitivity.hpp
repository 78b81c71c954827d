#pragma once
/// \file
/// Sensitivity of the end point to the paper's five inputs: the common result type and the
/// input order.

#include <array>
#include <string_view>

#include <Eigen/Core>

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
  Status status = Status::invalid_input;
  Eigen::Matrix<double, 3, kPaperInputCount> J_Q_x = Eigen::Matrix<double, 3, kPaperInputCount>::Zero();
};

}  // namespace tricept
