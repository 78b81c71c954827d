#pragma once
/// \file
/// SIMD batches as the scalar of the templated kinematics (layer 0): `xsimd::batch<double, Arch>`
/// (Debian's libxsimd-dev 8.1) made an Eigen scalar, and the few lane-wise helpers the batch
/// kernels need. A batch has no single value part, so `value_of` is not defined for it: a kernel
/// that branches on a value does not compile with a batch, and every per-lane decision is a mask.
/// The one place xsimd is included.

#include <cstddef>

#include <Eigen/Core>
#include <xsimd/config/xsimd_config.hpp>

// xsimd 8.1 has no fused multiply-adds for AVX-512F: its generic fma there is x * y + z, two
// roundings and two instructions, where the AVX2 + FMA kernels fuse; so the AVX-512 kernels
// differed from the AVX2 ones by an ulp (xsimd's atan2 and cos are polynomials in fma) and ran
// slower. The four below fuse them for avx512f and the architectures derived from it, declared
// before xsimd's API (whose qualified calls of the kernels see only what precedes it). Only for
// xsimd 8, where they are missing; tests/test_batch.cpp checks the AVX-512 and AVX2 kernels for
// the same bits.
#if XSIMD_VERSION_MAJOR == 8 && XSIMD_WITH_AVX512F
// xsimd.hpp's own order up to its API (its macro the same, token for token).
#if defined(__GNUC__)
#define XSIMD_NO_DISCARD __attribute__((warn_unused_result))
#else
#define XSIMD_NO_DISCARD
#endif
#include <xsimd/arch/xsimd_scalar.hpp>
#include <xsimd/memory/xsimd_aligned_allocator.hpp>
#include <xsimd/types/xsimd_batch.hpp>
namespace xsimd::kernel {
#define TRICEPT_XSIMD_FUSED(NAME, INTRINSIC)                                                                    \
  template <class A>                                                                                        \
  inline batch<double, A> NAME(batch<double, A> const& x, batch<double, A> const& y, batch<double, A> const& z, \
                               requires_arch<avx512f>) noexcept {                                           \
    return INTRINSIC(x, y, z);                                                                              \
  }
TRICEPT_XSIMD_FUSED(fma, _mm512_fmadd_pd)    // x * y + z
TRICEPT_XSIMD_FUSED(fms, _mm512_fmsub_pd)    // x * y - z
TRICEPT_XSIMD_FUSED(fnma, _mm512_fnmadd_pd)  // -x * y + z
TRICEPT_XSIMD_FUSED(fnms, _mm512_fnmsub_pd)  // -x * y - z
#undef TRICEPT_XSIMD_FUSED
}  // namespace xsimd::kernel
#endif
#include <xsimd/xsimd.hpp>

#include "tricept/support/scalar.hpp"

namespace Eigen {
/// A batch of doubles is a real, signed, non-integer Eigen scalar of the cost of a double.
template <class Arch>
struct NumTraits<xsimd::batch<double, Arch>> : NumTraits<double> {
  using Real = xsimd::batch<double, Arch>;
  using NonInteger = Real;
  using Nested = Real;
  using Literal = double;
  enum { IsComplex = 0, IsInteger = 0, IsSigned = 1, RequireInitialization = 1, ReadCost = 1, AddCost = 1, MulCost = 1 };
  static Real epsilon() { return Real(NumTraits<double>::epsilon()); }
  static Real dummy_precision() { return Real(NumTraits<double>::dummy_precision()); }
};
}  // namespace Eigen

namespace tricept {

/// `constant<Batch>(x)`: x in every lane.
template <class Arch>
struct ScalarTraits<xsimd::batch<double, Arch>> {
  static xsimd::batch<double, Arch> constant(double x) noexcept { return xsimd::batch<double, Arch>(x); }
};

/// `where` per lane: a where the mask is set, b elsewhere.
template <class Arch>
xsimd::batch<double, Arch> where(const xsimd::batch_bool<double, Arch>& m, const xsimd::batch<double, Arch>& a,
                                 const xsimd::batch<double, Arch>& b) noexcept {
  return xsimd::select(m, a, b);
}

namespace simd {

template <class Arch>
using Batch = xsimd::batch<double, Arch>;
template <class Arch>
using Mask = xsimd::batch_bool<double, Arch>;

/// Lanes whose value is finite (not NaN, not infinite).
template <class Arch>
Mask<Arch> finite(const Batch<Arch>& x) noexcept {
  return (x - x) == Batch<Arch>(0.0);
}

/// Loads `n` <= Batch::size values from `p`, the missing lanes set to `fill`.
template <class Arch>
Batch<Arch> load_partial(const double* p, std::size_t n, double fill) noexcept {
  alignas(Batch<Arch>::arch_type::alignment()) double lanes[Batch<Arch>::size];
  for (std::size_t k = 0; k < Batch<Arch>::size; ++k) lanes[k] = k < n ? p[k] : fill;
  return Batch<Arch>::load_aligned(lanes);
}

/// Stores the first `n` <= Batch::size lanes of `x` at `p`.
template <class Arch>
void store_partial(const Batch<Arch>& x, double* p, std::size_t n) noexcept {
  alignas(Batch<Arch>::arch_type::alignment()) double lanes[Batch<Arch>::size];
  x.store_aligned(lanes);
  for (std::size_t k = 0; k < n; ++k) p[k] = lanes[k];
}

/// The lanes of a mask as booleans.
template <class Arch>
void store_mask(const Mask<Arch>& m, bool* lanes) noexcept {
  m.store_unaligned(lanes);
}

}  // namespace simd
}  // namespace tricept
