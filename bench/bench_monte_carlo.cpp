// Monte Carlo through the exact forward kinematics at the paper's cube centre, Table 1's inputs.
// Run: build/bench/tricept_bench_mc --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include "tricept/model/paper.hpp"
#include "tricept/uncertainty/monte_carlo.hpp"

using namespace tricept;

static void BM_MonteCarloMillionTrials(benchmark::State& state) {
  const CircularDesign d;
  const ErrorModel inputs = paper_error_model(d, paper_input_covariance());
  MonteCarloOptions o;
  for (int i = 0; i < 5; ++i) o.distributions.push_back({Distribution::rectangular, i < 3 ? 0.005 : 0.010});
  o.trials = 1'000'000;
  o.threads = static_cast<int>(state.range(0));
  for (auto _ : state) benchmark::DoNotOptimize(monte_carlo_point(inputs, Eigen::Vector3d(2, 0, 685), o));
  state.counters["trials/s"] = benchmark::Counter(1e6, benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_MonteCarloMillionTrials)->Arg(1)->Arg(2)->UseRealTime()->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();
