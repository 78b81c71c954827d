#pragma once
/// \file
/// Entry header of the batch kernels: the inverse kinematics and the uncertainty of many end
/// points at once, structure of arrays, SIMD (xsimd). Complete on its own; needs xsimd
/// (Debian's libxsimd-dev) besides Eigen, and Ceres' headers for the full model.
///
/// In compiled mode (`tricept::compiled`) the kernels run with the widest instruction set the CPU
/// has, chosen at run time: AVX2 + FMA (4 points a step) when the library was built with them
/// (`TRICEPT_SIMD_DISPATCH`, on by default on x86-64), else the compiler's baseline (SSE2 on
/// x86-64, 2 points a step). Header-only, they use the instruction set the including file is
/// compiled for (`-mavx2 -mfma` or `-march=native` for the wide one).

#include "tricept/batch.txx"
