// The batch kernels per instruction set, on the same points: AVX2 + FMA (4 doubles a batch, what
// the library's dispatch runs) against AVX-512F (8 doubles), instantiated here from the same
// templates. A measurement for the choice of a wider kernel (docs/benchmarks.md, "Per instruction
// set"), not a kernel the library ships: this file alone is compiled with the AVX-512 flags, and
// its benchmarks stop with an error on a CPU without them. 4096 points of the paper's
// cube a call, the same as tricept_bench_batch (bench/batch_inputs.hpp).
#include <benchmark/benchmark.h>

#include <vector>

#include <xsimd/xsimd.hpp>

#include "batch_inputs.hpp"
#include "tricept/kinematics/batch.hpp"
#include "tricept/uncertainty/batch.hpp"
#include "tricept/uncertainty/full_batch.hpp"

using namespace tricept;

namespace {

using Avx2 = xsimd::fma3<xsimd::avx2>;
using Avx512 = xsimd::avx512f;
using bench::full_model;
using bench::kPoints;
using bench::points;

/// False (and the benchmark stopped) when the CPU lacks AVX-512F, AVX2 or FMA: every benchmark
/// of this binary needs all three, since the inline functions on doubles it instantiates (the
/// geometry, the error model, the factor) are compiled here with the AVX-512 flags and may be
/// the copies the binary keeps.
bool runnable(benchmark::State& state) {
  if (__builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma")) return true;
  state.SkipWithError("this benchmark binary needs a CPU with AVX-512F, AVX2 and FMA");
  return false;
}

template <class Arch>
void label(benchmark::State& state) {
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(kPoints));
  state.SetLabel(Arch::name());
}

/// The batch IK with the angles (BM_BatchIk's work).
template <class Arch>
void BM_IsaIk(benchmark::State& state) {
  if (!runnable(state)) return;
  const Geometry<double> g = make_geometry(CircularDesign{});
  InverseBatch out;
  out.resize(kPoints);
  const InverseBatchView view = out.view();
  for (auto _ : state) {
    detail::inverse_kinematics_lanes<Arch>(g, true, false, points().soa(), view, 0, kPoints);
    benchmark::ClobberMemory();
  }
  label<Arch>(state);
}

/// The paper's U_y, with the condition number (arg 1) or without (0): BM_BatchPaperUy's work.
template <class Arch>
void BM_IsaPaperUy(benchmark::State& state) {
  if (!runnable(state)) return;
  const CircularDesign d;
  const Geometry<double> g = make_geometry(d);
  UncertaintyBatch out;
  out.resize(kPoints, kPaperInputCount);
  const UncertaintyBatchView view = out.view();
  UncertaintyBatchOptions options;
  options.check_condition = state.range(0) != 0;
  for (auto _ : state) {
    detail::paper_uncertainty_lanes<Arch>(d, g, true, false, paper_input_covariance(), points().soa(), view, options, 0, kPoints);
    benchmark::ClobberMemory();
  }
  label<Arch>(state);
}

/// The full model, 31 independent deviations, every result written (BM_BatchFullModelUy/0/0).
template <class Arch>
void BM_IsaFullModelUy(benchmark::State& state) {
  if (!runnable(state)) return;
  const ErrorModel m = full_model(false);
  const detail::PropagationFactorStorage factor(m);
  std::vector<double> scratch(factor.scratch_size());
  UncertaintyBatch out;
  out.resize(kPoints, m.size());
  const UncertaintyBatchView view = out.view();
  for (auto _ : state) {
    detail::model_uncertainty_lanes<Arch>(m.geometry, true, false, factor.view(), 1e-12, scratch.data(), points().soa(), view, 0,
                                          kPoints);
    benchmark::ClobberMemory();
  }
  label<Arch>(state);
}

BENCHMARK(BM_IsaIk<Avx2>);
BENCHMARK(BM_IsaIk<Avx512>);
BENCHMARK(BM_IsaPaperUy<Avx2>)->Arg(1)->Arg(0);
BENCHMARK(BM_IsaPaperUy<Avx512>)->Arg(1)->Arg(0);
BENCHMARK(BM_IsaFullModelUy<Avx2>)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_IsaFullModelUy<Avx512>)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
