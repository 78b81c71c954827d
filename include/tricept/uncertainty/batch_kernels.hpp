#pragma once
/// \file
/// The batch kernels' explicit instantiations for one architecture (TRICEPT_BATCH_KERNELS):
/// `extern` in src/lib/batch.cpp (through tricept/batch_entry_points.txx), definitions in the wide files
/// src/lib/batch_avx2.cpp (-mavx2 -mfma) and batch_avx512.cpp (-mavx512f as well), which include
/// only this header and the kernels' own. The wide files are reached only through batch.cpp,
/// which the linker therefore takes first: an inline function on plain doubles that they share
/// with it (xsimd's __kernel_rem_pio2) is batch.cpp's baseline copy in the program.

#include <cstddef>

#include <Eigen/Core>

#include "tricept/kinematics/batch_kinematics.hpp"
#include "tricept/uncertainty/batch_uncertainty.hpp"
#include "tricept/uncertainty/full_batch.hpp"

namespace tricept::detail {
using Avx2 = xsimd::fma3<xsimd::avx2>;
}  // namespace tricept::detail

/// Declares (EXTERN = extern) or defines (EXTERN empty) the four kernels for ARCH, inside
/// namespace tricept::detail.
#define TRICEPT_BATCH_KERNELS(EXTERN, ARCH)                                                                                   \
  EXTERN template void inverse_kinematics_lanes<ARCH>(const Geometry<double>&, bool, bool, const PointsSoA&,                 \
                                                      const InverseBatchView&, std::size_t, std::size_t) noexcept;           \
  EXTERN template void paper_uncertainty_lanes<ARCH>(const CircularDesign&, const Geometry<double>&, bool, bool,             \
                                                     const Eigen::Matrix<double, 5, 5>&, const PointsSoA&,                  \
                                                     const UncertaintyBatchView&, const UncertaintyBatchOptions&,           \
                                                     std::size_t, std::size_t) noexcept;                                     \
  EXTERN template void forward_machines_lanes<ARCH>(const double*, std::size_t, const Pose<double>&, const ForwardBatchView&, \
                                                    const ForwardOptions&, std::size_t, std::size_t) noexcept;               \
  EXTERN template void model_uncertainty_lanes<ARCH>(const Geometry<double>&, bool, bool, const PropagationFactor&, double,   \
                                                     double*, const PointsSoA&, const UncertaintyBatchView&, std::size_t,    \
                                                     std::size_t) noexcept;
