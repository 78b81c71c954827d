#pragma once
/// \file
/// Entry header of the batch kernels: the inverse kinematics and the uncertainty of many end
/// points at once, structure of arrays, SIMD (xsimd). Complete on its own; needs xsimd
/// (Debian's libxsimd-dev) besides Eigen, and Ceres' headers for the full model.
///
/// In compiled mode (`tricept::compiled`) the kernels run with the widest instruction set the CPU
/// has, chosen at run time: AVX-512F (8 points a step, `TRICEPT_SIMD_AVX512`), else AVX2 + FMA
/// (4 points a step) when the library was built with them (`TRICEPT_SIMD_DISPATCH`, both on by
/// default on x86-64), else the compiler's baseline (SSE2 on x86-64, 2 points a step); the
/// environment variable TRICEPT_BATCH_ISA (`baseline`, `avx2`, `avx512`) caps the choice.
/// AVX-512 and AVX2 give the same bits. Header-only, they use the instruction set the including
/// file is compiled for (`-mavx2 -mfma`, `-mavx512f` or `-march=native` for a wide one).

#include "tricept/batch_entry_points.txx"
