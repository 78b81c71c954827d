// The batch kernels for AVX2 + FMA, compiled with -mavx2 -mfma (TRICEPT_SIMD_DISPATCH) and called
// only when the CPU has them (src/lib/batch.cpp). This file instantiates nothing but the kernels'
// batch-typed templates: an inline function on plain doubles instantiated here could be the
// copy the linker keeps for the whole program, with AVX2 instructions in it (the kernels take
// the geometry's flags from their caller for that reason; tricept/uncertainty/batch_kernels.hpp
// says why the baseline copy is the one kept of what is shared).
#include "tricept/uncertainty/batch_kernels.hpp"

namespace tricept::detail {
TRICEPT_BATCH_KERNELS(, Avx2)
}  // namespace tricept::detail
