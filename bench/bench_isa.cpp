// The batch kernels per instruction set, on the same points: AVX2 + FMA (4 doubles a batch, what
// the library's dispatch runs) against AVX-512F (8 doubles), instantiated here from the same
// templates. A measurement for the choice of a wider kernel (docs/benchmarks.md, "Per instruction
// set"), not a kernel the library ships: this file alone is compiled with the AVX-512 flags, and
// its AVX-512 benchmarks stop with an error on a CPU without them. 4096 points of the paper's
// cube a call, as tricept_bench_batch.
#include <benchmark/benchmark.h>

#include <random>
#include <type_traits>
#include <vector>

#include <xsimd/xsimd.hpp>

#include "tricept/kinematics/batch.hpp"
#include "tricept/model/error_model.hpp"
#include "tricept/model/paper.hpp"
#include "tricept/uncertainty/batch.hpp"
#include "tricept/uncertainty/full_batch.hpp"

using namespace tricept;

namespace {

constexpr std::size_t kPoints = 4096;
using Avx2 = xsimd::fma3<xsimd::avx2>;
using Avx512 = xsimd::avx512f;

struct Points {
  std::vector<double> x, y, z;
  Points() {
    std::mt19937_64 rng(3);
    std::uniform_real_distribution<double> u(-79.3, 79.3);
    for (std::size_t k = 0; k < kPoints; ++k) {
      x.push_back(2.0 + u(rng));
      y.push_back(u(rng));
      z.push_back(685.0 + u(rng));
    }
  }
  PointsSoA soa() const { return {x, y, z}; }
};

const Points& points() {
  static const Points p;
  return p;
}

/// False (and the benchmark stopped) when the CPU lacks the instruction set.
template <class Arch>
bool runnable(benchmark::State& state) {
  const bool has = std::is_same_v<Arch, Avx512> ? __builtin_cpu_supports("avx512f") != 0
                                                : __builtin_cpu_supports("avx2") != 0 && __builtin_cpu_supports("fma") != 0;
  if (has) return true;
  state.SkipWithError("the CPU lacks this instruction set");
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
  if (!runnable<Arch>(state)) return;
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
  if (!runnable<Arch>(state)) return;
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
  if (!runnable<Arch>(state)) return;
  ErrorModel m = paper_error_model(CircularDesign{}, paper_input_covariance());
  m.inputs.clear();
  for (int k = 0; k < kParameterCount; ++k) {
    Input x;
    x.name = parameter_name(k);
    x.direction[k] = 1.0;
    m.inputs.push_back(x);
  }
  m.U_x = Eigen::MatrixXd::Identity(kParameterCount, kParameterCount) * 25e-6;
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
