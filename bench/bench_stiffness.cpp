// The stiffness (issue 53): 10^5 points of the paper's cube on 1 and 2 threads (the stiffness,
// the translational stiffness and the deflection under the loads, as Machine.stiffness computes
// them), and `stiffness --cube` (the grid and the two polished extrema) on the machine;
// `path` of those points and `mc` at the cube's centre, rigid (the config without its loads)
// against under load, to read the loads' cost as a ratio within one run.
// Run: build/bench/tricept_bench_stiffness --benchmark_repetitions=10 --benchmark_report_aggregates_only=true
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <vector>

#include <benchmark/benchmark.h>

#include "app/mc.hpp"
#include "app/path.hpp"
#include "app/stiffness.hpp"
#include "io/config.hpp"
#include "io/output.hpp"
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

/// The config with its loads (state.range(0) 1) or without them (0): the rigid machine's run.
app::Config loaded_or_rigid(bool loaded) {
  app::Config c = config();
  if (!loaded) c.stiffness.reset();
  return c;
}

void BM_PathPoints(benchmark::State& state) {
  const app::Config c = loaded_or_rigid(state.range(0) != 0);
  static const std::string file = [] {
    const std::string f = (std::filesystem::temp_directory_path() / "tricept-bench-stiffness-path.csv").string();
    std::ofstream out(f);
    out << "x,y,z\n";
    for (const Eigen::Vector3d& q : points()) out << app::format("%.4f,%.4f,%.4f\n", q[0], q[1], q[2]);
    return f;
  }();
  app::PathOptions o;
  o.input = file;
  o.threads = 2;
  std::size_t bytes = 0;
  for (auto _ : state) benchmark::DoNotOptimize(app::compute(c, o, [&](const std::string& t) { bytes += t.size(); }));
  benchmark::DoNotOptimize(bytes);
  state.SetItemsProcessed(state.iterations() * static_cast<long>(points().size()));
}
BENCHMARK(BM_PathPoints)->ArgName("loaded")->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_MonteCarlo(benchmark::State& state) {
  const app::Config c = loaded_or_rigid(state.range(0) != 0);
  app::McOptions o;
  o.point = Eigen::Vector3d(2, 0, 685);
  o.trials = 100000;
  o.threads = 2;
  for (auto _ : state) benchmark::DoNotOptimize(app::compute(c, o));
  state.SetItemsProcessed(state.iterations() * o.trials);
}
BENCHMARK(BM_MonteCarlo)->ArgName("loaded")->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
