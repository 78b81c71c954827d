#pragma once
/// \file
/// The uncertainty of many end points at once (layer 3): inverse kinematics, the paper's
/// closed-form sensitivity A (eq. 20), U_y = A U_x A^T (eq. 21), the standard uncertainties
/// sqrt(U_ii), sqrt(lambda_max(U_y)) and the condition number, with a SIMD batch of points as
/// the scalar of the same templated functions as the scalar path (`paper_W3x3`,
/// `paper_sensitivity_matrix`, `largest_eigenvalue_symmetric3`). Structure of arrays into the
/// caller's arrays; no allocation; a point without a result has status != ok / out_of_stroke and
/// zeros, never a NaN.
///
/// Entry points in tricept/batch.hpp; `detail::paper_uncertainty_lanes<Arch>` is the kernel for
/// one architecture.

#include <array>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <span>
#include <vector>

#include <Eigen/Core>
#include <Eigen/LU>

#include "tricept/kinematics/batch_kinematics.hpp"
#include "tricept/model/geometry.hpp"
#include "tricept/support/symmetric3.hpp"
#include "tricept/uncertainty/propagation.hpp"
#include "tricept/uncertainty/sensitivity.hpp"
#include "tricept/uncertainty/sensitivity_paper.hpp"

namespace tricept {

/// Where the batch uncertainty kernels write point k's results (element k of each array; the
/// sensitivity row-major at [k * 3 * n_inputs, (k + 1) * 3 * n_inputs)). `status` is required;
/// an empty array is not written; any other must be large enough for every point.
/// `status` is the scalar path's: `ok` or `out_of_stroke` with results, else the inverse
/// kinematics' failure, `singular`, `ill_conditioned` (with `check_condition`) or `invalid_input`.
/// Without a result every uncertainty, the condition number and A are zero; the rods and the
/// in-stroke bits are the inverse kinematics' whenever it has a pose (zero otherwise).
struct UncertaintyBatchView {
  std::span<Status> status;
  std::array<std::span<double>, kRodCount> rods;  ///< joint-to-joint lengths [mm]
  std::span<std::uint8_t> in_stroke;              ///< bit i set: rod i within its stroke
  std::array<std::span<double>, 6> covariance;    ///< U_y in the order of kUyElements [mm^2]
  std::array<std::span<double>, 3> u;             ///< u(Q_x), u(Q_y), u(Q_z) = sqrt(U_ii) [mm]
  std::span<double> largest;                      ///< sqrt(lambda_max(U_y)) [mm]
  std::span<double> condition;                    ///< kappa of dQ/d(rods) (with `check_condition`)
  std::span<double> sensitivity;                  ///< A = dQ/dx, 3 x n_inputs per point [mm/unit]

  /// The points [offset, offset + n) of this view (of status.size() points): every column it has,
  /// an empty one left empty (the kernels skip a column not asked for), the sensitivity's 3 x
  /// n_inputs a point. For a chunk cut into pieces, one a thread (path's rows).
  UncertaintyBatchView subview(std::size_t offset, std::size_t n) const noexcept {
    const auto part = [&](auto column, std::size_t per_point) {
      return column.empty() ? column : column.subspan(offset * per_point, n * per_point);
    };
    UncertaintyBatchView v;
    v.status = part(status, 1);
    for (int i = 0; i < kRodCount; ++i) v.rods[i] = part(rods[i], 1);
    v.in_stroke = part(in_stroke, 1);
    for (int e = 0; e < 6; ++e) v.covariance[e] = part(covariance[e], 1);
    for (int i = 0; i < 3; ++i) v.u[i] = part(u[i], 1);
    v.largest = part(largest, 1);
    v.condition = part(condition, 1);
    v.sensitivity = part(sensitivity, status.empty() ? 0 : sensitivity.size() / status.size());
    return v;
  }
};

/// Options of the batch uncertainty kernels.
struct UncertaintyBatchOptions {
  /// Compute the condition number of dQ/d(rods) and refuse a pose beyond kMaxCondition
  /// (`ill_conditioned`), as the scalar path does. Off: no pose is refused for its conditioning;
  /// about a fifth less work per point where `condition` is written (two eigenvalues a batch),
  /// a few per cent where it is not (the verdict by `condition_verdict_lanes`).
  bool check_condition = true;
  /// The Hadamard ratio below which W_3x3 is singular (as `sensitivity_paper`).
  double singular_ratio = 1e-12;
};

/// Owning storage for `UncertaintyBatchView` (every array, the sensitivity for `inputs` inputs).
struct UncertaintyBatch {
  std::vector<Status> status;
  std::array<std::vector<double>, kRodCount> rods;
  std::vector<std::uint8_t> in_stroke;
  std::array<std::vector<double>, 6> covariance;
  std::array<std::vector<double>, 3> u;
  std::vector<double> largest, condition, sensitivity;
  void resize(std::size_t n, int inputs) {
    status.resize(n);
    for (auto& a : rods) a.resize(n);
    in_stroke.resize(n);
    for (auto& a : covariance) a.resize(n);
    for (auto& a : u) a.resize(n);
    largest.resize(n);
    condition.resize(n);
    sensitivity.resize(n * 3 * static_cast<std::size_t>(inputs));
  }
  UncertaintyBatchView view() noexcept {
    UncertaintyBatchView v;
    v.status = status;
    for (int i = 0; i < kRodCount; ++i) v.rods[i] = rods[i];
    v.in_stroke = in_stroke;
    for (int e = 0; e < 6; ++e) v.covariance[e] = covariance[e];
    for (int i = 0; i < 3; ++i) v.u[i] = u[i];
    v.largest = largest;
    v.condition = condition;
    v.sensitivity = sensitivity;
    return v;
  }
};

namespace detail {

/// Validates a view for n points and `inputs` inputs.
inline bool view_fits(const UncertaintyBatchView& v, std::size_t n, int inputs) noexcept {
  bool ok = v.status.size() >= n && fits(v.in_stroke, n) && fits(v.largest, n) && fits(v.condition, n) &&
            fits(v.sensitivity, n * 3 * static_cast<std::size_t>(inputs));
  for (const auto& a : v.rods) ok = ok && fits(a, n);
  for (const auto& a : v.covariance) ok = ok && fits(a, n);
  for (const auto& a : v.u) ok = ok && fits(a, n);
  return ok;
}

/// What a batch kernel needs of the condition number kappa of dQ/d(rods).
enum class ConditionNeed {
  none,     ///< nothing (`check_condition` off)
  verdict,  ///< whether kappa <= kMaxCondition only (the caller writes no condition numbers)
  value,    ///< kappa itself (the caller writes it)
};

/// The Frobenius bound's verdicts on kappa = sqrt(lambda_max(M^T M) lambda_max(M^-T M^-1)) <=
/// kMaxCondition, per lane, without the eigenvalues: `ok` where kappa is certainly within it,
/// `ill` where certainly beyond it (or M singular or not finite, as `condition_number` says),
/// neither in between. With P = ||M||_F^2 ||M^-1||_F^2 = ||M||_F^2 ||adj M||_F^2 / det^2, the
/// traces of M^T M and of M^-T M^-1 give kappa^2 <= P <= 9 kappa^2 (each lambda_max is at least a
/// third of its matrix's trace and at most all of it). Decides only where det is well above its
/// own rounding: |det| >= 1e6 eps ||M||_F^3 (a 3 x 3 determinant's cofactor formula errs by a few
/// eps sigma_1^3, so det, the minors and P are then good to about 1e-5 relative, and so is the
/// value route's inverse; below it, e.g. a rank-1 matrix whose det is rounding noise, the value
/// route decides, NaN and all), every element at most 1e50 in magnitude and det^2 at least
/// 1e-250 (no overflow or underflow in P). The margins of 1e-3 on each side cover that rounding
/// and the value route's eigenvalues (to at most 2 sqrt(eps) relative, tests/test_batch.cpp), so
/// a lane decided here gets the verdict that route gives. Every kappa below about kMaxCondition / 3
/// at |det| >= 1e6 eps ||M||_F^3 is decided, and every kappa above about 3 kMaxCondition.
template <class Arch>
std::array<simd::Mask<Arch>, 2> condition_verdict_lanes(const Eigen::Matrix<simd::Batch<Arch>, 3, 3>& M) noexcept {
  using B = simd::Batch<Arch>;
  const B det = M.determinant();
  simd::Mask<Arch> finite = simd::finite(det);
  B largest(0.0), norm2(0.0);
  for (int k = 0; k < 9; ++k) {
    finite = finite && simd::finite(M.data()[k]);
    largest = xsimd::max(largest, xsimd::abs(M.data()[k]));
    norm2 = xsimd::fma(M.data()[k], M.data()[k], norm2);
  }
  B adj2(0.0);  // ||adj M||_F^2: the squares of the nine 2 x 2 minors
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      const int i1 = (i + 1) % 3, i2 = (i + 2) % 3, j1 = (j + 1) % 3, j2 = (j + 2) % 3;
      const B minor = M(i1, j1) * M(i2, j2) - M(i1, j2) * M(i2, j1);
      adj2 = xsimd::fma(minor, minor, adj2);
    }
  const B det2 = det * det, P = norm2 * adj2;
  const simd::Mask<Arch> invertible = finite && xsimd::abs(det) > B(0.0);
  const double floor = 1e6 * std::numeric_limits<double>::epsilon();
  const simd::Mask<Arch> scaled = invertible && largest <= B(1e50) && det2 >= B(1e-250) && det2 >= B(floor * floor) * (norm2 * norm2 * norm2);
  const double k2 = kMaxCondition * kMaxCondition;
  return {scaled && P <= B(k2 * (1.0 - 1e-3)) * det2, !invertible || (scaled && P >= B(9.0 * k2 * (1.0 + 1e-3)) * det2)};
}

/// Per lane, the condition number kappa of M and lambda_max(U_y) [mm^2] (when `largest`; else
/// 0), the eigenvalues side by side (`largest_eigenvalues_symmetric3`). kappa: with
/// `ConditionNeed::value`, `condition_number`'s sqrt(lambda_max(M^T M) lambda_max(M^-T M^-1)),
/// infinite where M is singular or not finite; with `verdict`, where the Frobenius bound decides
/// every lane of `relevant` (`condition_verdict_lanes`), 0 for a lane within kMaxCondition and
/// infinity beyond it (the same verdicts, without two eigenvalues), else the values; with
/// `none`, 0.
template <class Arch>
std::array<simd::Batch<Arch>, 2> condition_and_largest_lanes(const Eigen::Matrix<simd::Batch<Arch>, 3, 3>& M,
                                                             const Eigen::Matrix<simd::Batch<Arch>, 3, 3>& U_y, ConditionNeed need,
                                                             bool largest, const simd::Mask<Arch>& relevant) noexcept {
  using B = simd::Batch<Arch>;
  const B zero(0.0), infinity(std::numeric_limits<double>::infinity());
  if (need == ConditionNeed::none) return {zero, largest ? largest_eigenvalue_symmetric3(U_y) : zero};
  if (need == ConditionNeed::verdict) {
    const auto [ok, ill] = condition_verdict_lanes<Arch>(M);
    if (xsimd::all(ok || ill || !relevant)) return {xsimd::select(ill, infinity, zero), largest ? largest_eigenvalue_symmetric3(U_y) : zero};
  }
  const B det = M.determinant();
  simd::Mask<Arch> finite = simd::finite(det);
  for (int k = 0; k < 9; ++k) finite = finite && simd::finite(M.data()[k]);
  const Eigen::Matrix<B, 3, 3> Minv = M.inverse();
  const Eigen::Matrix<B, 3, 3> MtM = M.transpose() * M, NtN = Minv.transpose() * Minv;
  B lambda_MtM, lambda_NtN, lambda_U = zero;
  if (largest) {
    const std::array<B, 3> l = largest_eigenvalues_symmetric3<B, 3>({&MtM, &NtN, &U_y});
    lambda_MtM = l[0], lambda_NtN = l[1], lambda_U = l[2];
  } else {
    const std::array<B, 2> l = largest_eigenvalues_symmetric3<B, 2>({&MtM, &NtN});
    lambda_MtM = l[0], lambda_NtN = l[1];
  }
  const B kappa = xsimd::sqrt(lambda_MtM * lambda_NtN);
  return {xsimd::select(finite && xsimd::abs(det) > B(0.0), kappa, infinity), lambda_U};
}

/// Writes lanes [0, n) of one batch's results from element `at`: the statuses (the inverse
/// kinematics' with its in-stroke verdict, then the sensitivity's: `singular`, `overflow` as
/// invalid_input, `ill` as ill_conditioned), rods, in-stroke bits, U_y, u, sqrt(lambda_max) and
/// kappa, zeros where a lane is not `good`. Both uncertainty kernels' common tail (A apart).
template <class Arch>
void store_uncertainty_lanes(const InverseLanes<Arch>& ik, const simd::Mask<Arch>& singular, const simd::Mask<Arch>& overflow,
                             const simd::Mask<Arch>& ill, const simd::Mask<Arch>& good,
                             const Eigen::Matrix<simd::Batch<Arch>, 3, 3>& U_y, const simd::Batch<Arch>& lambda_max,
                             const simd::Batch<Arch>& kappa, const UncertaintyBatchView& out, std::size_t at,
                             std::size_t n) noexcept {
  using B = simd::Batch<Arch>;
  const B zero(0.0);
  // The sensitivity's verdicts over the kinematics' (each set only where the pose is), by
  // precedence: singular, then overflow, then ill-conditioned.
  B codes = xsimd::select(ill, status_code<Arch>(Status::ill_conditioned), lane_status_codes(ik));
  codes = xsimd::select(overflow, status_code<Arch>(Status::invalid_input), codes);
  codes = xsimd::select(singular, status_code<Arch>(Status::singular), codes);
  store_statuses<Arch>(codes, out.status.data() + at, n);
  for (int i = 0; i < kRodCount; ++i) put<Arch>(out.rods[i], at, n, ik.rods[i]);
  if (!out.in_stroke.empty()) lane_in_stroke(ik, out.in_stroke.data() + at, n);
  for (int e = 0; e < 6; ++e)
    put<Arch>(out.covariance[e], at, n, xsimd::select(good, U_y(kUyElements[e].first, kUyElements[e].second), zero));
  for (int i = 0; i < 3; ++i) put<Arch>(out.u[i], at, n, xsimd::select(good, xsimd::sqrt(xsimd::max(U_y(i, i), zero)), zero));
  if (!out.largest.empty())
    put<Arch>(out.largest, at, n, xsimd::select(good, xsimd::sqrt(xsimd::max(lambda_max, zero)), zero));
  if (!out.condition.empty()) put<Arch>(out.condition, at, n, xsimd::select(good, kappa, zero));
}

/// The paper's model for points [begin, end): `paper_uncertainty_batch` for one architecture.
/// `nominal` is `make_geometry(design)`, `finite` and `calibrated` as in `inverse_kinematics_lanes`.
template <class Arch>
void paper_uncertainty_lanes(const CircularDesign& design, const Geometry<double>& nominal, bool finite, bool calibrated,
                             const Eigen::Matrix<double, 5, 5>& U_x, const PointsSoA& P, const UncertaintyBatchView& out,
                             const UncertaintyBatchOptions& options, std::size_t begin, std::size_t end) noexcept {
  using B = simd::Batch<Arch>;
  using M = simd::Mask<Arch>;
  constexpr std::size_t W = B::size;
  const Geometry<B> g = geometry_cast<B>(nominal);
  Eigen::Matrix<B, 5, 5> U_x_b;
  for (int i = 0; i < 5; ++i)
    for (int j = 0; j < 5; ++j) U_x_b(i, j) = B(U_x(i, j));
  const bool diagonal = U_x.isDiagonal(0.0);
  const double R = design.base_radius, r = design.platform_radius;
  const double tx = design.tool[0], ty = design.tool[1], tz = design.tool[2];
  const B zero(0.0);
  const ConditionNeed need = !options.check_condition ? ConditionNeed::none
                             : out.condition.empty() ? ConditionNeed::verdict
                                                     : ConditionNeed::value;
  for (std::size_t at = begin; at < end; at += W) {
    const std::size_t n = end - at < W ? end - at : W;
    const InverseLanes<Arch> ik = inverse_lanes<Arch>(g, finite, calibrated, load_points<Arch>(P, at, n), false);
    const M posed = ik.posed();
    // sensitivity_paper: W_3x3, the singularity test on its Hadamard ratio, eq. (20).
    const Eigen::Matrix<B, 3, 3> W33 = paper_W3x3(R, r, ik.trig, ik.z);
    const B w = B(tz) + ik.z;
    const B lever = xsimd::max(xsimd::sqrt(B(tx * tx + ty * ty) + w * w), xsimd::sqrt(B(r * r) + ik.z * ik.z));
    const M singular = posed && hadamard_singular_lanes<Arch>(W33, lever, options.singular_ratio, posed);
    const Eigen::Matrix<B, 3, 5> A = paper_sensitivity_matrix(design, ik.trig, ik.z, ik.rods, W33);
    M a_finite(true);
    for (int k = 0; k < 15; ++k) a_finite = a_finite && simd::finite(A.data()[k]);
    const M overflow = posed && !singular && !a_finite;
    // propagate(): U_y = A U_x A^T, symmetrised. For independent inputs (the paper's tolerances)
    // A U_x is A's columns scaled: 15 products instead of 75 and 60 sums of zeros.
    Eigen::Matrix<B, 3, 5> AU;
    if (diagonal) {
      for (int c = 0; c < 5; ++c)
        for (int row = 0; row < 3; ++row) AU(row, c) = A(row, c) * U_x_b(c, c);
    } else {
      AU = A * U_x_b;
    }
    Eigen::Matrix<B, 3, 3> U_y = AU * A.transpose();
    U_y = (B(0.5) * (U_y + U_y.transpose())).eval();
    const M relevant = posed && !singular && !overflow;
    const auto [kappa, lambda_max] =
        condition_and_largest_lanes<Arch>(A.template leftCols<3>().eval(), U_y, need, !out.largest.empty(), relevant);
    const M ill = options.check_condition ? relevant && !(kappa <= B(kMaxCondition)) : M(false);
    const M good = relevant && !ill;

    store_uncertainty_lanes<Arch>(ik, singular, overflow, ill, good, U_y, lambda_max, kappa, out, at, n);
    if (!out.sensitivity.empty()) {
      alignas(64) double lanes[W];
      for (int row = 0; row < 3; ++row)
        for (int col = 0; col < 5; ++col) {
          xsimd::select(good, A(row, col), zero).store_unaligned(lanes);
          for (std::size_t k = 0; k < n; ++k) out.sensitivity[(at + k) * 15 + static_cast<std::size_t>(row * 5 + col)] = lanes[k];
        }
    }
  }
}

}  // namespace detail
}  // namespace tricept
