// The batch kernels for AVX-512F (8 doubles a step), compiled with -mavx512f -mavx2 -mfma
// (TRICEPT_SIMD_AVX512) and called only when the CPU and the OS have them (src/lib/batch.cpp);
// the same templates as batch_avx2.cpp, whose note on inline functions holds here too.
#include "tricept/uncertainty/batch_kernels.hpp"

namespace tricept::detail {
TRICEPT_BATCH_KERNELS(, xsimd::avx512f)
}  // namespace tricept::detail
