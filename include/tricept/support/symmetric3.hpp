#pragma once
/// \file
/// The largest eigenvalue of a symmetric 3x3 matrix in closed form, for any scalar that has
/// sqrt, atan2, cos, sin, abs, max and `where` (double, SIMD batches): Eigen's
/// `SelfAdjointEigenSolver::computeDirect` (Eigen 3.4, Eigen/src/Eigenvalues), its shift to the
/// mean eigenvalue, scaling to [-1, 1] and trigonometric root of the characteristic cubic, written
/// once for every scalar. Reads the lower triangle.

#include <array>
#include <cmath>
#include <cstddef>

#include <Eigen/Core>

#include "tricept/support/scalar.hpp"

namespace tricept {

/// The largest eigenvalues of N symmetric 3x3 matrices [their unit], each to the same bits as
/// `largest_eigenvalue_symmetric3` of it alone. Each step is taken for all N before the next: one
/// eigenvalue is a long chain of dependent operations (two divisions, two square roots, an
/// atan2 and a cos), and N independent chains side by side in the instruction stream overlap in
/// the CPU, where one call after another waits on each (the batch kernels' condition number and
/// U_y: 3 at a time).
template <class S, std::size_t N>
std::array<S, N> largest_eigenvalues_symmetric3(const std::array<const Eigen::Matrix<S, 3, 3>*, N>& mats) noexcept {
  using std::abs;
  using std::atan2;
  using std::cos;
  using std::max;
  using std::sqrt;
  const S zero(0.0);
  // m[k]: m00, m11, m22, m10, m20, m21 of matrix k, shifted by the mean eigenvalue, then scaled.
  S m[N][6], shift[N], scale[N], c2_over_3[N], half_b[N], rho[N], root_q[N];
  for (std::size_t k = 0; k < N; ++k) {
    const Eigen::Matrix<S, 3, 3>& mat = *mats[k];
    shift[k] = (mat(0, 0) + mat(1, 1) + mat(2, 2)) / S(3.0);
    m[k][0] = mat(0, 0) - shift[k], m[k][1] = mat(1, 1) - shift[k], m[k][2] = mat(2, 2) - shift[k];
    m[k][3] = mat(1, 0), m[k][4] = mat(2, 0), m[k][5] = mat(2, 1);
    scale[k] = max(max(max(abs(m[k][0]), abs(m[k][1])), max(abs(m[k][2]), abs(m[k][3]))), max(abs(m[k][4]), abs(m[k][5])));
  }
  for (std::size_t k = 0; k < N; ++k) {
    const S divisor = where(scale[k] > zero, scale[k], S(1.0));
    for (int e = 0; e < 6; ++e) m[k][e] /= divisor;
  }
  for (std::size_t k = 0; k < N; ++k) {
    const S m00 = m[k][0], m11 = m[k][1], m22 = m[k][2], m10 = m[k][3], m20 = m[k][4], m21 = m[k][5];
    // The characteristic equation x^3 - c2 x^2 + c1 x - c0 = 0 of the scaled matrix.
    const S c0 = m00 * m11 * m22 + S(2.0) * m10 * m20 * m21 - m00 * m21 * m21 - m11 * m20 * m20 - m22 * m10 * m10;
    const S c1 = m00 * m11 - m10 * m10 + m00 * m22 - m20 * m20 + m11 * m22 - m21 * m21;
    const S c2 = m00 + m11 + m22;
    c2_over_3[k] = c2 * S(1.0 / 3.0);
    const S a_over_3 = max((c2 * c2_over_3[k] - c1) * S(1.0 / 3.0), zero);
    half_b[k] = S(0.5) * (c0 + c2_over_3[k] * (S(2.0) * c2_over_3[k] * c2_over_3[k] - c1));
    const S q = max(a_over_3 * a_over_3 * a_over_3 - half_b[k] * half_b[k], zero);
    rho[k] = sqrt(a_over_3);
    root_q[k] = sqrt(q);
  }
  S theta[N], cos_theta[N];
  // Where rho = 0 (a multiple of the identity, and one whose shift to the mean rounded its
  // diagonal by an ulp: then a = b = q = 0 after the scaling) theta does not matter, but
  // atan2(0, 0) is NaN in SIMD (xsimd; 0 or pi in libm), and 0 times NaN would be the result:
  // theta is 0 there. Elsewhere the scaled matrix, with an entry of magnitude 1, is far from a
  // multiple of the identity, so a is far from 0 and q = 0 only with b != 0.
  for (std::size_t k = 0; k < N; ++k) theta[k] = where(rho[k] > zero, atan2(root_q[k], half_b[k]) * S(1.0 / 3.0), zero);
  for (std::size_t k = 0; k < N; ++k) cos_theta[k] = cos(theta[k]);
  std::array<S, N> out;
  for (std::size_t k = 0; k < N; ++k) {
    const S largest = c2_over_3[k] + S(2.0) * rho[k] * cos_theta[k];
    out[k] = largest * scale[k] + shift[k];
  }
  return out;
}

/// The largest eigenvalue of a symmetric 3x3 matrix [its unit] (reads the lower triangle).
template <class S>
S largest_eigenvalue_symmetric3(const Eigen::Matrix<S, 3, 3>& mat) noexcept {
  return largest_eigenvalues_symmetric3<S, 1>({&mat})[0];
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
