// The batch kernels for AVX2 + FMA, compiled with -mavx2 -mfma (TRICEPT_SIMD_DISPATCH) and called
// only when the CPU has them (src/lib/batch.cpp). This file instantiates nothing but the kernels'
// batch-typed templates: an inline function on plain doubles instantiated here could be the
// copy the linker keeps for the whole program, with AVX2 instructions in it (the kernels take
// the geometry's flags from their caller for that reason).
#include "tricept/kinematics/batch.hpp"
#include "tricept/uncertainty/batch.hpp"
#include "tricept/uncertainty/full_batch.hpp"

namespace tricept::detail {

using Avx2 = xsimd::fma3<xsimd::avx2>;

void inverse_kinematics_avx2(const Geometry<double>& geometry, bool finite, bool calibrated, const PointsSoA& P,
                             const InverseBatchView& out, std::size_t begin, std::size_t end) noexcept {
  inverse_kinematics_lanes<Avx2>(geometry, finite, calibrated, P, out, begin, end);
}

void paper_uncertainty_avx2(const CircularDesign& design, const Geometry<double>& nominal, bool finite, bool calibrated,
                            const Eigen::Matrix<double, 5, 5>& U_x, const PointsSoA& P, const UncertaintyBatchView& out,
                            const UncertaintyBatchOptions& options, std::size_t begin, std::size_t end) noexcept {
  paper_uncertainty_lanes<Avx2>(design, nominal, finite, calibrated, U_x, P, out, options, begin, end);
}

void forward_machines_avx2(const double* soa, std::size_t n, const Pose<double>& start, const ForwardBatchView& out,
                           const ForwardOptions& options, std::size_t begin, std::size_t end) noexcept {
  forward_machines_lanes<Avx2>(soa, n, start, out, options, begin, end);
}

void model_uncertainty_avx2(const Geometry<double>& nominal, bool finite, bool calibrated, const PropagationFactor& prop,
                            double singular_ratio, double* scratch, const PointsSoA& P, const UncertaintyBatchView& out,
                            std::size_t begin, std::size_t end) noexcept {
  model_uncertainty_lanes<Avx2>(nominal, finite, calibrated, prop, singular_ratio, scratch, P, out, begin, end);
}

}  // namespace tricept::detail
