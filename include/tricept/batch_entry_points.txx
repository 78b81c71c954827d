#pragma once
/// \file
/// Declarations (and in header-only mode definitions) of the batch entry points; compiled mode
/// defines them once in src/lib/batch.cpp, the wide kernels in src/lib/batch_avx2.cpp and batch_avx512.cpp.

#include <cstddef>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "tricept/autodiff/full_sensitivity.hpp"
#include "tricept/kinematics/batch_kinematics.hpp"
#include "tricept/kinematics/inverse.hpp"
#include "tricept/model/error_model.hpp"
#include "tricept/support/batch_isa.hpp"
#include "tricept/support/compiled.hpp"
#include "tricept/uncertainty/batch_uncertainty.hpp"
#include "tricept/uncertainty/batch_kernels.hpp"
#include "tricept/uncertainty/full_batch.hpp"
#include "tricept/uncertainty/propagation_factor.hpp"
#include "tricept/uncertainty/model_propagation.hpp"
#include "tricept/uncertainty/propagation.hpp"

namespace tricept {

/// The instruction set the batch kernels run with here: "fma3+avx2", "sse2", ...
TRICEPT_INLINE const char* batch_architecture() noexcept;

/// The inverse kinematics of every point of P (as `inverse_kinematics`, point by point) into
/// `out`. `invalid_input` (nothing written) when P's arrays differ in length or `out` is too
/// small; else `ok`, the points' own statuses in `out.status`.
TRICEPT_INLINE Status inverse_kinematics_batch(const Geometry<double>& geometry, const PointsSoA& P,
                                               const InverseBatchView& out) noexcept;

/// The paper's model at every point of P (eq. 20, 21): as the inverse kinematics, then
/// `sensitivity_paper` and `propagate` point by point. `design` must have the paper's joint
/// angles; U_x is the covariance of (A_0, A_1, A_-1, r, R) [mm^2]. `invalid_input` (nothing
/// written) for other joint angles, inconsistent arrays or a too small `out`; else `ok`.
TRICEPT_INLINE Status paper_uncertainty_batch(const CircularDesign& design, const Eigen::Matrix<double, 5, 5>& U_x,
                                              const PointsSoA& P, const UncertaintyBatchView& out,
                                              const UncertaintyBatchOptions& options = {}) noexcept;

/// Any model (the full error model's 31 deviations through its inputs, thermal and correlated
/// ones included) at every point of P: the batch inverse kinematics, the sensitivity with its
/// derivatives written out (`full_sensitivity_explicit`, SIMD), the scalar route's singularity
/// and condition checks, A = J_Q_theta D and eq. (21) through a factor of U_x prepared once
/// (tricept/uncertainty/full_batch.hpp). Statuses as `full_sensitivity_at_point`; the numbers
/// equal the scalar route's (`full_sensitivity` and `propagate`) to rounding (1e-12 relative,
/// tests/test_batch.cpp). The sensitivity is 3 x model.size() per point; `condition` is always
/// computed (the status needs it). Allocates once a call (the model's size is dynamic), not a
/// point. A U_x without a finite factor (a negative variance, which the config's checks refuse)
/// goes the scalar route point by point.
TRICEPT_INLINE Status model_uncertainty_batch(const ErrorModel& model, const PointsSoA& P,
                                              const UncertaintyBatchView& out) noexcept;

/// The forward kinematics of many machines at once (as `forward_kinematics`, machine by
/// machine, from the same start pose): `machines` holds one geometry for all, or one per length
/// triple; `lengths` are joint-to-joint [mm]. Each lane's Newton iterates are its scalar run's
/// (a lane that has stopped is frozen), so a result does not depend on its neighbours. The
/// Monte Carlo inner loop. `invalid_input` (nothing written) for inconsistent sizes; else `ok`.
/// Keeps a per-thread scratch of 31 doubles a machine (allocated when it grows).
TRICEPT_INLINE Status forward_kinematics_batch(std::span<const Geometry<double>> machines,
                                               std::span<const Eigen::Vector3d> lengths, const Pose<double>& start,
                                               const ForwardBatchView& out, const ForwardOptions& options = {});

namespace detail {
/// Whether this build has the kernels for `isa` and this CPU (and its OS) runs them.
TRICEPT_INLINE bool batch_isa_available(BatchIsa isa) noexcept;
/// The kernels the batch entry points run: the widest available, at most the environment's
/// TRICEPT_BATCH_ISA (`baseline`, `avx2` or `avx512`: for the same bits as another machine, or
/// to keep a CPU that slows its clock for 512-bit work out of it). Read once.
TRICEPT_INLINE BatchIsa batch_isa() noexcept;
/// The entry points with the kernels of `isa` (`invalid_input`, nothing written, where
/// `batch_isa_available(isa)` is false), for tests and benchmarks that compare the kernels.
TRICEPT_INLINE Status inverse_kinematics_batch_with(BatchIsa isa, const Geometry<double>& geometry, const PointsSoA& P,
                                                    const InverseBatchView& out) noexcept;
TRICEPT_INLINE Status paper_uncertainty_batch_with(BatchIsa isa, const CircularDesign& design,
                                                   const Eigen::Matrix<double, 5, 5>& U_x, const PointsSoA& P,
                                                   const UncertaintyBatchView& out,
                                                   const UncertaintyBatchOptions& options = {}) noexcept;
TRICEPT_INLINE Status model_uncertainty_batch_with(BatchIsa isa, const ErrorModel& model, const PointsSoA& P,
                                                   const UncertaintyBatchView& out) noexcept;
TRICEPT_INLINE Status forward_kinematics_batch_with(BatchIsa isa, std::span<const Geometry<double>> machines,
                                                    std::span<const Eigen::Vector3d> lengths, const Pose<double>& start,
                                                    const ForwardBatchView& out, const ForwardOptions& options = {});
/// `model_uncertainty_batch` point by point through the scalar route (`inverse_kinematics`,
/// `full_sensitivity`, `ModelPropagation`): its fallback, and the reference of tests and
/// benchmarks.
TRICEPT_INLINE Status model_uncertainty_scalar(const ErrorModel& model, const PointsSoA& P,
                                               const UncertaintyBatchView& out) noexcept;
}  // namespace detail

#if defined(TRICEPT_SIMD_DISPATCH)
namespace detail {
// Declared here for batch.cpp (TRICEPT_BATCH_DEFINITIONS), defined by each wide file.
#if defined(TRICEPT_BATCH_DEFINITIONS)
TRICEPT_BATCH_KERNELS(extern, Avx2)
#if defined(TRICEPT_SIMD_AVX512)
TRICEPT_BATCH_KERNELS(extern, xsimd::avx512f)
#endif
#endif
}  // namespace detail
#endif

#if !defined(TRICEPT_COMPILED) || defined(TRICEPT_BATCH_DEFINITIONS)

namespace detail {
/// Calls f(Arch{}) with the architecture of `isa` (which must be available).
template <class F>
decltype(auto) with_batch_arch(BatchIsa isa, F&& f) {
#if defined(TRICEPT_SIMD_DISPATCH)
#if defined(TRICEPT_SIMD_AVX512)
  if (isa == BatchIsa::avx512) return f(xsimd::avx512f{});
#endif
  if (isa == BatchIsa::avx2) return f(Avx2{});
#endif
  (void)isa;
  return f(xsimd::default_arch{});
}

TRICEPT_INLINE bool batch_isa_available(BatchIsa isa) noexcept {
  switch (isa) {
    case BatchIsa::baseline:
      return true;
#if defined(TRICEPT_SIMD_DISPATCH) && (defined(__GNUC__) || defined(__clang__))
    // __builtin_cpu_supports also asks whether the OS saves the wide registers (XCR0).
    case BatchIsa::avx2: {
      static const bool has = __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
      return has;
    }
#if defined(TRICEPT_SIMD_AVX512)
    case BatchIsa::avx512: {  // its file is compiled with -mavx2 -mfma too
      static const bool has = batch_isa_available(BatchIsa::avx2) && __builtin_cpu_supports("avx512f");
      return has;
    }
#endif
#endif
    default:
      return false;
  }
}

TRICEPT_INLINE BatchIsa batch_isa() noexcept {
  static const BatchIsa chosen = [] {
    BatchIsa cap = BatchIsa::avx512;  // kept where the variable names nothing (the fronts refuse that)
    batch_isa_cap_from_environment(cap);
    for (BatchIsa isa : {BatchIsa::avx512, BatchIsa::avx2})
      if (isa <= cap && batch_isa_available(isa)) return isa;
    return BatchIsa::baseline;
  }();
  return chosen;
}
}  // namespace detail

TRICEPT_INLINE const char* batch_architecture() noexcept {
  return detail::with_batch_arch(detail::batch_isa(), [](auto arch) { return decltype(arch)::name(); });
}

TRICEPT_INLINE Status detail::inverse_kinematics_batch_with(BatchIsa isa, const Geometry<double>& geometry, const PointsSoA& P,
                                                            const InverseBatchView& out) noexcept {
  const std::size_t n = P.size();
  if (!batch_isa_available(isa) || !P.consistent() || !view_fits(out, n)) return Status::invalid_input;
  const bool finite = inverse_geometry_finite(geometry), calibrated = has_rod_calibration(geometry);
  with_batch_arch(isa, [&](auto arch) { inverse_kinematics_lanes<decltype(arch)>(geometry, finite, calibrated, P, out, 0, n); });
  return Status::ok;
}

TRICEPT_INLINE Status inverse_kinematics_batch(const Geometry<double>& geometry, const PointsSoA& P,
                                               const InverseBatchView& out) noexcept {
  return detail::inverse_kinematics_batch_with(detail::batch_isa(), geometry, P, out);
}

TRICEPT_INLINE Status detail::paper_uncertainty_batch_with(BatchIsa isa, const CircularDesign& design,
                                                           const Eigen::Matrix<double, 5, 5>& U_x, const PointsSoA& P,
                                                           const UncertaintyBatchView& out,
                                                           const UncertaintyBatchOptions& options) noexcept {
  const std::size_t n = P.size();
  if (!batch_isa_available(isa) || !has_paper_joint_angles(design) || !P.consistent() || !view_fits(out, n, kPaperInputCount))
    return Status::invalid_input;
  const Geometry<double> nominal = make_geometry(design);
  const bool finite = inverse_geometry_finite(nominal), calibrated = has_rod_calibration(nominal);
  with_batch_arch(isa, [&](auto arch) {
    paper_uncertainty_lanes<decltype(arch)>(design, nominal, finite, calibrated, U_x, P, out, options, 0, n);
  });
  return Status::ok;
}

TRICEPT_INLINE Status paper_uncertainty_batch(const CircularDesign& design, const Eigen::Matrix<double, 5, 5>& U_x,
                                              const PointsSoA& P, const UncertaintyBatchView& out,
                                              const UncertaintyBatchOptions& options) noexcept {
  return detail::paper_uncertainty_batch_with(detail::batch_isa(), design, U_x, P, out, options);
}

TRICEPT_INLINE Status detail::forward_kinematics_batch_with(BatchIsa isa, std::span<const Geometry<double>> machines,
                                                            std::span<const Eigen::Vector3d> lengths, const Pose<double>& start,
                                                            const ForwardBatchView& out, const ForwardOptions& options) {
  const std::size_t n = lengths.size();
  if (!batch_isa_available(isa) || (machines.size() != 1 && machines.size() != n) || out.status.size() < n ||
      !fits(out.point[0], n) || !fits(out.point[1], n) || !fits(out.point[2], n) || !fits(out.alpha, n) || !fits(out.beta, n) ||
      !fits(out.z, n))
    return Status::invalid_input;
  // Blocks of 256 machines, packed then solved while the packed block (62 KB) is in cache.
  constexpr std::size_t kBlock = 256;
  thread_local std::vector<double> soa;
  for (std::size_t b = 0; b < n; b += kBlock) {
    const std::size_t m = std::min(kBlock, n - b);
    pack_machines(machines.size() == 1 ? machines : machines.subspan(b, m), lengths.subspan(b, m), start, soa);
    const ForwardBatchView block{out.status.subspan(b, m),
                                 {out.point[0].empty() ? out.point[0] : out.point[0].subspan(b, m),
                                  out.point[1].empty() ? out.point[1] : out.point[1].subspan(b, m),
                                  out.point[2].empty() ? out.point[2] : out.point[2].subspan(b, m)},
                                 out.alpha.empty() ? out.alpha : out.alpha.subspan(b, m),
                                 out.beta.empty() ? out.beta : out.beta.subspan(b, m),
                                 out.z.empty() ? out.z : out.z.subspan(b, m)};
    with_batch_arch(isa, [&](auto arch) { forward_machines_lanes<decltype(arch)>(soa.data(), m, start, block, options, 0, m); });
  }
  return Status::ok;
}

TRICEPT_INLINE Status forward_kinematics_batch(std::span<const Geometry<double>> machines,
                                               std::span<const Eigen::Vector3d> lengths, const Pose<double>& start,
                                               const ForwardBatchView& out, const ForwardOptions& options) {
  return detail::forward_kinematics_batch_with(detail::batch_isa(), machines, lengths, start, out, options);
}

TRICEPT_INLINE Status detail::model_uncertainty_batch_with(BatchIsa isa, const ErrorModel& model, const PointsSoA& P,
                                                           const UncertaintyBatchView& out) noexcept {
  const std::size_t n = P.size();
  const int m = model.size();
  if (!batch_isa_available(isa) || !P.consistent() || !view_fits(out, n, m) || model.U_x.rows() != m || model.U_x.cols() != m)
    return Status::invalid_input;
  const PropagationFactorStorage factor(model);
  if (!factor.ok) return model_uncertainty_scalar(model, P, out);
  std::vector<double> scratch(factor.scratch_size());
  const Geometry<double>& g = model.geometry;
  const bool finite = inverse_geometry_finite(g), calibrated = has_rod_calibration(g);
  // The singularity threshold of `full_sensitivity_at_pose`'s default.
  constexpr double kSingularRatio = 1e-12;
  with_batch_arch(isa, [&](auto arch) {
    model_uncertainty_lanes<decltype(arch)>(g, finite, calibrated, factor.view(), kSingularRatio, scratch.data(), P, out, 0, n);
  });
  return Status::ok;
}

TRICEPT_INLINE Status model_uncertainty_batch(const ErrorModel& model, const PointsSoA& P,
                                              const UncertaintyBatchView& out) noexcept {
  return detail::model_uncertainty_batch_with(detail::batch_isa(), model, P, out);
}

TRICEPT_INLINE Status detail::model_uncertainty_scalar(const ErrorModel& model, const PointsSoA& P,
                                                       const UncertaintyBatchView& out) noexcept {
  const std::size_t n = P.size();
  const int m = model.size();
  if (!P.consistent() || !detail::view_fits(out, n, m) || model.U_x.rows() != m || model.U_x.cols() != m)
    return Status::invalid_input;
  // Eq. (21) prepared once for all points (tricept/uncertainty/model_propagation.hpp).
  const ModelPropagation propagation(model);
  Eigen::Matrix<double, 3, Eigen::Dynamic> A(3, m);
  for (std::size_t k = 0; k < n; ++k) {
    const InverseResult<double> ik = inverse_kinematics(model.geometry, Eigen::Vector3d(P.x[k], P.y[k], P.z[k]));
    Status status = ik.status;
    FullSensitivity s;
    const bool posed = has_pose(status);
    if (posed) {
      s = full_sensitivity(model.geometry, ik.trig, ik.pose.z, ik.rods);
      if (s.status != Status::ok) status = s.status;
    }
    const bool good = posed && s.status == Status::ok;
    Eigen::Matrix3d U_y = Eigen::Matrix3d::Zero();
    A.setZero();
    if (good) {
      propagation.sensitivity(s.J_Q_theta, A);
      U_y = propagation.covariance(s.J_Q_theta, A);
    }
    out.status[k] = status;
    for (int i = 0; i < kRodCount; ++i)
      if (!out.rods[i].empty()) out.rods[i][k] = ik.rods[i];
    if (!out.in_stroke.empty())
      out.in_stroke[k] = static_cast<std::uint8_t>((ik.in_stroke[0] ? 1 : 0) | (ik.in_stroke[1] ? 2 : 0) | (ik.in_stroke[2] ? 4 : 0));
    for (int e = 0; e < 6; ++e)
      if (!out.covariance[e].empty()) out.covariance[e][k] = U_y(kUyElements[e].first, kUyElements[e].second);
    for (int i = 0; i < 3; ++i)
      if (!out.u[i].empty()) out.u[i][k] = std::sqrt(std::max(U_y(i, i), 0.0));
    if (!out.largest.empty()) out.largest[k] = good ? std::sqrt(std::max(largest_eigenvalue_symmetric3(U_y), 0.0)) : 0.0;
    if (!out.condition.empty()) out.condition[k] = good ? s.condition : 0.0;
    if (!out.sensitivity.empty())
      for (int row = 0; row < 3; ++row)
        for (int col = 0; col < m; ++col) out.sensitivity[k * 3 * m + static_cast<std::size_t>(row * m + col)] = A(row, col);
  }
  return Status::ok;
}

#endif

}  // namespace tricept
