#pragma once
/// \file
/// The largest eigenvalue of a symmetric 3x3 matrix in closed form, for any scalar that has
/// sqrt, atan2, cos, sin, abs, max and `where` (double, SIMD batches): Eigen's
/// `SelfAdjointEigenSolver::computeDirect` (Eigen 3.4, Eigen/src/Eigenvalues), its shift to the
/// mean eigenvalue, scaling to [-1, 1] and trigonometric root of the characteristic cubic, written
/// once for every scalar. Reads the lower triangle.

#include <cmath>

#include <Eigen/Core>

#include "tricept/support/scalar.hpp"

namespace tricept {

template <class S>
S largest_eigenvalue_symmetric3(const Eigen::Matrix<S, 3, 3>& mat) noexcept {
  using std::abs;
  using std::atan2;
  using std::cos;
  using std::max;
  using std::sqrt;
  const S zero(0.0);
  const S shift = (mat(0, 0) + mat(1, 1) + mat(2, 2)) / S(3.0);
  S m00 = mat(0, 0) - shift, m11 = mat(1, 1) - shift, m22 = mat(2, 2) - shift;
  S m10 = mat(1, 0), m20 = mat(2, 0), m21 = mat(2, 1);
  const S scale = max(max(max(abs(m00), abs(m11)), max(abs(m22), abs(m10))), max(abs(m20), abs(m21)));
  const S divisor = where(scale > zero, scale, S(1.0));
  m00 /= divisor, m11 /= divisor, m22 /= divisor, m10 /= divisor, m20 /= divisor, m21 /= divisor;
  // The characteristic equation x^3 - c2 x^2 + c1 x - c0 = 0 of the scaled matrix.
  const S c0 = m00 * m11 * m22 + S(2.0) * m10 * m20 * m21 - m00 * m21 * m21 - m11 * m20 * m20 - m22 * m10 * m10;
  const S c1 = m00 * m11 - m10 * m10 + m00 * m22 - m20 * m20 + m11 * m22 - m21 * m21;
  const S c2 = m00 + m11 + m22;
  const S c2_over_3 = c2 * S(1.0 / 3.0);
  const S a_over_3 = max((c2 * c2_over_3 - c1) * S(1.0 / 3.0), zero);
  const S half_b = S(0.5) * (c0 + c2_over_3 * (S(2.0) * c2_over_3 * c2_over_3 - c1));
  const S q = max(a_over_3 * a_over_3 * a_over_3 - half_b * half_b, zero);
  const S rho = sqrt(a_over_3);
  const S theta = atan2(sqrt(q), half_b) * S(1.0 / 3.0);
  const S largest = c2_over_3 + S(2.0) * rho * cos(theta);
  return largest * scale + shift;
}

/// An upper bound on the largest eigenvalue of every symmetric matrix whose elements lie in
/// [lower, upper] (an interval matrix; Rohn 1994): lambda_max(M_c) + lambda_max(D) with the
/// midpoint M_c = (lower + upper) / 2 and the radius D = (upper - lower) / 2 >= 0. Any such M is
/// M_c + E with |E| <= D elementwise, so lambda_max(M) <= lambda_max(M_c) + lambda_max(E) (Weyl)
/// and lambda_max(E) <= rho(|E|) <= rho(D) = lambda_max(D) (Perron-Frobenius). Exact when the
/// radius is zero. For the base method's enclosure of U_y (eq. 24) [mm^2].
inline double enclosure_largest_eigenvalue(const Eigen::Matrix3d& lower, const Eigen::Matrix3d& upper) noexcept {
  const Eigen::Matrix3d mid = 0.5 * (lower + upper), radius = 0.5 * (upper - lower);
  return largest_eigenvalue_symmetric3(mid) + largest_eigenvalue_symmetric3(radius);
}

}  // namespace tricept
