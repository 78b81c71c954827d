// The batch kernels against the scalar path, per point, one core (docs/benchmarks.md): points of
// the paper's cube, 4096 per iteration (in cache), items/s = points/s.
#include <random>
#include <vector>

#include <benchmark/benchmark.h>

#if defined(__x86_64__)
#include <immintrin.h>
#endif

#include "batch_inputs.hpp"
#include "tricept/analysis.hpp"
#include "tricept/batch.hpp"

using namespace tricept;
using tricept::bench::full_model;
using tricept::bench::kPoints;
using tricept::bench::points;

namespace {

void BM_ScalarIk(benchmark::State& state) {
  const Geometry<double> g = make_geometry(CircularDesign{});
  for (auto _ : state)
    for (const Eigen::Vector3d& q : points().q) benchmark::DoNotOptimize(inverse_kinematics(g, q));
  state.SetItemsProcessed(state.iterations() * kPoints);
}
BENCHMARK(BM_ScalarIk);

void BM_BatchIk(benchmark::State& state) {
  const Geometry<double> g = make_geometry(CircularDesign{});
  InverseBatch out;
  out.resize(kPoints);
  for (auto _ : state) {
    inverse_kinematics_batch(g, points().soa(), out.view());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * kPoints);
  state.SetLabel(batch_architecture());
}
BENCHMARK(BM_BatchIk);

void BM_ScalarPaperUy(benchmark::State& state) {
  const CircularDesign d;
  const Geometry<double> g = make_geometry(d);
  const Eigen::Matrix<double, 5, 5> U_x = paper_input_covariance();
  for (auto _ : state)
    for (const Eigen::Vector3d& q : points().q) {
      const InverseResult<double> ik = inverse_kinematics(g, q);
      const Sensitivity s = sensitivity_paper(d, ik.pose, ik.rods);
      const Eigen::Matrix3d U = propagate(s.J_Q_x, U_x);
      benchmark::DoNotOptimize(standard_uncertainties(U));
      benchmark::DoNotOptimize(largest_standard_uncertainty(U));
    }
  state.SetItemsProcessed(state.iterations() * kPoints);
}
BENCHMARK(BM_ScalarPaperUy);

/// Arg 1: with the condition number (the scalar path's statuses); 0: without.
void BM_BatchPaperUy(benchmark::State& state) {
  const CircularDesign d;
  const Eigen::Matrix<double, 5, 5> U_x = paper_input_covariance();
  UncertaintyBatch out;
  out.resize(kPoints, kPaperInputCount);
  UncertaintyBatchView view = out.view();
  view.sensitivity = {};
  // Arg 1: the condition check, its verdict only (the Frobenius bound); 2: the condition numbers
  // written too (two more eigenvalues a point, the verdicts' route before 2026-12-18); 0: no check.
  if (state.range(0) != 2) view.condition = {};
  UncertaintyBatchOptions options;
  options.check_condition = state.range(0) != 0;
  for (auto _ : state) {
    paper_uncertainty_batch(d, U_x, points().soa(), view, options);
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * kPoints);
  state.SetLabel(batch_architecture());
}
BENCHMARK(BM_BatchPaperUy)->Arg(1)->Arg(2)->Arg(0);

/// The kernels per instruction set, in one run (docs/benchmarks.md, "Per instruction set"): first
/// arg the `detail::BatchIsa` (0 baseline, 1 AVX2 + FMA, 2 AVX-512F; stopped with an error where
/// the build or the CPU lacks it), the work of BM_BatchIk (arg 0 after it), BM_BatchPaperUy/1
/// (1) and /0 (2), and BM_BatchFullModelUy/0/0 (3).
void BM_BatchIsa(benchmark::State& state) {
  const auto isa = static_cast<detail::BatchIsa>(state.range(0));
  if (!detail::batch_isa_available(isa)) {
    state.SkipWithError("this instruction set is not in this build or not on this CPU");
    return;
  }
  const int work = static_cast<int>(state.range(1));
  const CircularDesign d;
  const Geometry<double> g = make_geometry(d);
  const Eigen::Matrix<double, 5, 5> U_x = paper_input_covariance();
  const ErrorModel m = full_model(false);
  InverseBatch ik;
  ik.resize(kPoints);
  UncertaintyBatch out;
  out.resize(kPoints, work == 3 ? m.size() : kPaperInputCount);
  UncertaintyBatchView view = out.view();
  if (work != 3) view.sensitivity = {}, view.condition = {};
  UncertaintyBatchOptions options;
  options.check_condition = work == 1;
  for (auto _ : state) {
    if (work == 0)
      detail::inverse_kinematics_batch_with(isa, g, points().soa(), ik.view());
    else if (work == 3)
      detail::model_uncertainty_batch_with(isa, m, points().soa(), view);
    else
      detail::paper_uncertainty_batch_with(isa, d, U_x, points().soa(), view, options);
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * kPoints);
  state.SetLabel(detail::batch_isa_name(isa));
}
BENCHMARK(BM_BatchIsa)->ArgsProduct({{0, 1, 2}, {0, 1, 2, 3}});

/// First arg 0: the SIMD kernel; 1: the scalar route point by point (the kernel before it).
/// Second arg 0: independent inputs, every result written (A too); 1: correlated inputs, what
/// `path` asks for (rods, in-stroke bits, u, sqrt(lambda_max)), the condition's verdict by the
/// Frobenius bound; 2: the same with the condition numbers written (the verdicts' route before
/// 2026-12-18).
void BM_BatchFullModelUy(benchmark::State& state) {
  const bool correlated = state.range(1) != 0;
  const ErrorModel m = full_model(correlated);
  UncertaintyBatch out;
  out.resize(kPoints, m.size());
  UncertaintyBatchView view = out.view();
  if (correlated) {
    view.sensitivity = {};
    if (state.range(1) == 1) view.condition = {};
    for (auto& c : view.covariance) c = {};
  }
  for (auto _ : state) {
    if (state.range(0) == 0)
      model_uncertainty_batch(m, points().soa(), view);
    else
      detail::model_uncertainty_scalar(m, points().soa(), view);
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * kPoints);
  state.SetLabel(state.range(0) == 0 ? batch_architecture() : "scalar route");
}
BENCHMARK(BM_BatchFullModelUy)->ArgsProduct({{0, 1}, {0, 1, 2}})->Unit(benchmark::kMillisecond);

/// The Monte Carlo inner loop: the forward kinematics of 4096 different (perturbed) machines from
/// the nominal pose, scalar against batch.
struct Machines {
  std::vector<Geometry<double>> g;
  std::vector<Eigen::Vector3d> L;
  Pose<double> start;
  Machines() {
    std::mt19937_64 rng(8);
    std::normal_distribution<double> e(0.0, 0.005);
    const Geometry<double> nominal = make_geometry(CircularDesign{});
    const InverseResult<double> ik = inverse_kinematics(nominal, Eigen::Vector3d(2.0, 0.0, 685.0));
    start = ik.pose;
    for (std::size_t k = 0; k < kPoints; ++k) {
      Geometry<double> m = nominal;
      for (int i = 0; i < kRodCount; ++i)
        for (int c = 0; c < 3; ++c) {
          m.base_joints[i][c] += e(rng);
          m.platform_joints[i][c] += e(rng);
        }
      g.push_back(m);
      L.push_back(ik.rods + Eigen::Vector3d(e(rng), e(rng), e(rng)));
    }
  }
};

const Machines& machines() {
  static const Machines m;
  return m;
}

void BM_ScalarFkMachines(benchmark::State& state) {
  const Machines& m = machines();
  for (auto _ : state)
    for (std::size_t k = 0; k < kPoints; ++k) benchmark::DoNotOptimize(forward_kinematics(m.g[k], m.L[k], m.start));
  state.SetItemsProcessed(state.iterations() * kPoints);
}
BENCHMARK(BM_ScalarFkMachines);

void BM_BatchFkMachines(benchmark::State& state) {
  const Machines& m = machines();
  std::vector<Status> status(kPoints);
  std::array<std::vector<double>, 3> Q;
  for (auto& q : Q) q.resize(kPoints);
  const ForwardBatchView view{status, {Q[0], Q[1], Q[2]}, {}, {}, {}};
  for (auto _ : state) {
    forward_kinematics_batch(m.g, m.L, m.start, view);
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * kPoints);
  state.SetLabel(batch_architecture());
}
BENCHMARK(BM_BatchFkMachines);

}  // namespace

#if defined(__x86_64__)
/// The divider's throughput, the bound of the kernels above (their square roots and divisions):
/// 8 independent chains of vdivpd (arg 0) or vsqrtpd (arg 1) on 4 doubles, time per instruction.
__attribute__((target("avx2"))) void BM_DividerThroughputYmm(benchmark::State& state) {
  __m256d a[8];
  for (int k = 0; k < 8; ++k) a[k] = _mm256_set1_pd(1.0 + k * 1e-3);
  const __m256d d = _mm256_set1_pd(1.0000001);
  const bool sqrt = state.range(0) != 0;
  constexpr int kSteps = 1024;
  for (auto _ : state) {
    for (int i = 0; i < kSteps; ++i)
      for (int k = 0; k < 8; ++k) a[k] = sqrt ? _mm256_sqrt_pd(a[k]) : _mm256_div_pd(a[k], d);
    benchmark::DoNotOptimize(a);
  }
  state.SetItemsProcessed(state.iterations() * kSteps * 8);
  state.SetLabel(sqrt ? "vsqrtpd ymm" : "vdivpd ymm");
}
BENCHMARK(BM_DividerThroughputYmm)->Arg(0)->Arg(1);

/// The same on 8 doubles (zmm: the AVX-512 kernels' bound); stopped with an error on a CPU without.
__attribute__((target("avx512f"))) void BM_DividerThroughputZmm(benchmark::State& state) {
  if (!__builtin_cpu_supports("avx512f")) {
    state.SkipWithError("this CPU has no AVX-512F");
    return;
  }
  __m512d a[8];
  for (int k = 0; k < 8; ++k) a[k] = _mm512_set1_pd(1.0 + k * 1e-3);
  const __m512d d = _mm512_set1_pd(1.0000001);
  const bool sqrt = state.range(0) != 0;
  constexpr int kSteps = 1024;
  for (auto _ : state) {
    for (int i = 0; i < kSteps; ++i)
      for (int k = 0; k < 8; ++k) a[k] = sqrt ? _mm512_sqrt_pd(a[k]) : _mm512_div_pd(a[k], d);
    benchmark::DoNotOptimize(a);
  }
  state.SetItemsProcessed(state.iterations() * kSteps * 8);
  state.SetLabel(sqrt ? "vsqrtpd zmm" : "vdivpd zmm");
}
BENCHMARK(BM_DividerThroughputZmm)->Arg(0)->Arg(1);
#endif

BENCHMARK_MAIN();
