#pragma once
/// \file
/// The paper's machine and inputs (Table 1, eq. 23), for tests, benchmarks and examples.

#include <Eigen/Core>

#include "tricept/model/geometry.hpp"

namespace tricept {

/// Eq. (23): U_x [mm^2] of Table 1's rectangular tolerances, 0.005 mm on each rod and 0.010 mm on
/// r and R, u = a / sqrt(3), no covariances; order (A_0, A_1, A_-1, r, R).
inline Eigen::Matrix<double, 5, 5> paper_input_covariance() {
  Eigen::Matrix<double, 5, 5> U = Eigen::Matrix<double, 5, 5>::Zero();
  const double rods = 0.005 * 0.005 / 3.0, radii = 0.010 * 0.010 / 3.0;
  U.diagonal() << rods, rods, rods, radii, radii;
  return U;
}

}  // namespace tricept
