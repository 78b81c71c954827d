#pragma once
/// \file
/// The instruction sets of the batch kernels (tricept/batch.hpp), and the names the environment
/// variable TRICEPT_BATCH_ISA gives them: a light header for fronts that check the variable.

#include <string_view>

namespace tricept::detail {

/// The instruction sets the batch kernels are built for, narrowest first: the compiler's baseline
/// (SSE2 on x86-64, 2 doubles a step), AVX2 + FMA (4) and AVX-512F (8); the wide ones in compiled
/// mode with `TRICEPT_SIMD_DISPATCH` (src/lib/batch_avx2.cpp, batch_avx512.cpp).
enum class BatchIsa { baseline, avx2, avx512 };

/// The instruction set a TRICEPT_BATCH_ISA value names (`baseline` or `sse2`, `avx2`, `avx512`);
/// false for any other text.
inline bool parse_batch_isa(const char* text, BatchIsa& isa) noexcept {
  const std::string_view t = text == nullptr ? std::string_view() : std::string_view(text);
  if (t == "baseline" || t == "sse2")
    isa = BatchIsa::baseline;
  else if (t == "avx2")
    isa = BatchIsa::avx2;
  else if (t == "avx512")
    isa = BatchIsa::avx512;
  else
    return false;
  return true;
}

}  // namespace tricept::detail
