#pragma once
/// \file
/// The instruction sets of the batch kernels (tricept/batch.hpp), and the names the environment
/// variable TRICEPT_BATCH_ISA gives them: a light header for fronts that check the variable.

#include <cstdlib>
#include <string>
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

/// The TRICEPT_BATCH_ISA value that names `isa` (the inverse of `parse_batch_isa`).
inline const char* batch_isa_name(BatchIsa isa) noexcept {
  return isa == BatchIsa::baseline ? "baseline" : isa == BatchIsa::avx2 ? "avx2" : "avx512";
}

/// The cap TRICEPT_BATCH_ISA sets: `avx512` (no cap) where the variable is unset; false, `cap`
/// unchanged, where its value names no instruction set.
inline bool batch_isa_cap_from_environment(BatchIsa& cap) noexcept {
  const char* text = std::getenv("TRICEPT_BATCH_ISA");
  if (text == nullptr) {
    cap = BatchIsa::avx512;
    return true;
  }
  return parse_batch_isa(text, cap);
}

/// What a front (tricept-unc, the Python module) says of a TRICEPT_BATCH_ISA that names no
/// instruction set, which the library would take as no cap; empty where the variable is unset
/// or valid.
inline std::string batch_isa_environment_error() {
  BatchIsa cap;
  if (batch_isa_cap_from_environment(cap)) return {};
  return "environment TRICEPT_BATCH_ISA=" + std::string(std::getenv("TRICEPT_BATCH_ISA")) +
         ": not one of baseline, sse2, avx2, avx512";
}

}  // namespace tricept::detail
