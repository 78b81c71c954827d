// Compiled mode (tricept::compiled): the batch entry points, with the dispatch to the AVX2 + FMA
// kernels of batch_avx2.cpp when the CPU has them (TRICEPT_SIMD_DISPATCH); the baseline kernels
// (the compiler's instruction set) are instantiated here.
#define TRICEPT_BATCH_DEFINITIONS
#include "tricept/batch.hpp"
