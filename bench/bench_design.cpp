// The cost of one design of `tricept-unc design` (docs/benchmarks.md, "Design exploration"):
// before, the largest inscribed cube then the sweep over it (the chain `cube` + `sweep`); after,
// `design_metrics` (the same largest cube, then the accuracy by a batch grid and compass
// searches). Single-threaded, as each design runs on one thread.
#include <benchmark/benchmark.h>

#include "tricept/analysis.hpp"
#include "tricept/model/paper.hpp"

using namespace tricept;

namespace {

const Cube kPaperCube{Eigen::Vector3d(2, 0, 685), 158.6};

DesignModel paper_design() {
  DesignModel m;
  m.design = CircularDesign{};
  m.model = paper_error_model(m.design, paper_input_covariance());
  m.closed_form = true;
  return m;
}

/// The full model of data/tricept-full.yaml's kind: the paper's geometry with a 100 mm tool,
/// every joint, tool and rod deviation an input of 10 um (rod scales 1e-5).
DesignModel full_design() {
  DesignModel m;
  m.design = CircularDesign{};
  m.design.tool = Eigen::Vector3d(0, 0, 100);
  m.model.geometry = make_geometry(m.design);
  for (int p = 0; p < kParameterCount; ++p) {
    Input in;
    in.name = "p" + std::to_string(p);
    in.unit = "mm";
    in.direction[p] = 1.0;
    m.model.inputs.push_back(in);
  }
  const int n = m.model.size();
  m.model.U_x = Eigen::MatrixXd::Identity(n, n) * (0.01 * 0.01 / 3.0);
  return m;
}

void BM_LargestCube(benchmark::State& state) {
  const Geometry<double> g = make_geometry(CircularDesign{});
  for (auto _ : state) benchmark::DoNotOptimize(largest_inscribed_cube(g));
}
BENCHMARK(BM_LargestCube)->Unit(benchmark::kMillisecond);

void BM_SweepOverLargestCube(benchmark::State& state) {
  const CircularDesign d;
  const Cube cube = largest_inscribed_cube(make_geometry(d)).cube;
  SweepOptions o;
  o.threads = 1;
  for (auto _ : state) benchmark::DoNotOptimize(sweep_cube(d, paper_input_covariance(), cube, o));
}
BENCHMARK(BM_SweepOverLargestCube)->Unit(benchmark::kMillisecond);

void BM_DesignMetricsLargestCube(benchmark::State& state) {
  const DesignModel m = paper_design();
  for (auto _ : state) benchmark::DoNotOptimize(design_metrics(m));
}
BENCHMARK(BM_DesignMetricsLargestCube)->Unit(benchmark::kMillisecond);

void BM_DesignMetricsGivenCube(benchmark::State& state) {
  const DesignModel m = paper_design();
  DesignMetricOptions o;
  o.cube = kPaperCube;
  o.largest_cube = false;
  for (auto _ : state) benchmark::DoNotOptimize(design_metrics(m, o));
}
BENCHMARK(BM_DesignMetricsGivenCube)->Unit(benchmark::kMillisecond);

void BM_SweepFullModelGivenCube(benchmark::State& state) {
  const DesignModel m = full_design();
  const Cube cube{Eigen::Vector3d(2, 0, 785), 158.6};
  SweepOptions o;
  o.threads = 1;
  const SweepModel sm = general_sweep_model(m.model, false);
  for (auto _ : state) benchmark::DoNotOptimize(sweep_cube(sm, cube, o));
}
BENCHMARK(BM_SweepFullModelGivenCube)->Unit(benchmark::kMillisecond);

void BM_DesignMetricsFullModelGivenCube(benchmark::State& state) {
  const DesignModel m = full_design();
  DesignMetricOptions o;
  o.cube = Cube{Eigen::Vector3d(2, 0, 785), 158.6};
  o.largest_cube = false;
  for (auto _ : state) benchmark::DoNotOptimize(design_metrics(m, o));
}
BENCHMARK(BM_DesignMetricsFullModelGivenCube)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
