// The stiffness (issue 53): 10^5 points of the paper's cube on 1 and 2 threads (the stiffness,
// the translational stiffness and the deflection under the loads, as Machine.stiffness computes
// them), and `stiffness --cube` (the grid and the two polished extrema) on the machine.
// Run: build/bench/tricept_bench_stiffness --benchmark_repetitions=10 --benchmark_report_aggregates_only=true
#include <random>
#include <vector>

#include <benchmark/benchmark.h>

#include "app/stiffness.hpp"
#include "io/config.hpp"
#include "tricept/stiffness/loads.hpp"
#include "tricept/support/parallel.hpp"

using namespace tricept;

namespace {

const app::Config& config() {
  static const app::Config c = app::load_config_file(TRICEPT_STIFFNESS_CONFIG);
  return c;
}

const std::vector<Eigen::Vector3d>& points() {
  static const std::vector<Eigen::Vector3d> p = [] {
    std::vector<Eigen::Vector3d> out;
    std::mt19937_64 rng(53);
    std::uniform_real_distribution<double> u(-0.5, 0.5);
    for (int i = 0; i < 100000; ++i) out.push_back(Eigen::Vector3d(2, 0, 685) + 158.6 * Eigen::Vector3d(u(rng), u(rng), u(rng)));
    return out;
  }();
  return p;
}

void BM_StiffnessPoints(benchmark::State& state) {
  const app::Config& c = config();
  const std::vector<Eigen::Vector3d>& Q = points();
  const int threads = static_cast<int>(state.range(0));
  std::vector<double> weakest(Q.size());
  std::vector<Eigen::Vector3d> sag(Q.size());
  constexpr int kChunk = 1024;
  const int chunks = static_cast<int>((Q.size() + kChunk - 1) / kChunk);
  for (auto _ : state) {
    parallel_for(chunks, threads, [&](int chunk) {
      const std::size_t end = std::min(Q.size(), static_cast<std::size_t>(chunk + 1) * kChunk);
      for (std::size_t k = static_cast<std::size_t>(chunk) * kChunk; k < end; ++k) {
        const PoseStiffness p = pose_stiffness(c.model.geometry, c.stiffness->springs, Q[k]);
        weakest[k] = translational_stiffness(p.compliance).min();
        sag[k] = deflection(p, load_wrench(p, c.model.geometry.tool, *c.stiffness->loads)).tool;
      }
    });
    benchmark::DoNotOptimize(weakest.data());
    benchmark::DoNotOptimize(sag.data());
  }
  state.SetItemsProcessed(state.iterations() * static_cast<long>(Q.size()));
}
BENCHMARK(BM_StiffnessPoints)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_StiffnessCube(benchmark::State& state) {
  app::StiffnessOptions o;
  o.cube = true;
  o.threads = static_cast<int>(state.range(0));
  for (auto _ : state) benchmark::DoNotOptimize(app::compute(config(), o));
}
BENCHMARK(BM_StiffnessCube)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
