// The paper's sweep (both methods come from one sweep) against brute force on a dense 3D grid.
// Run: build/bench/tricept_bench_sweep --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include "tricept/model/paper.hpp"
#include "tricept/certify/certify.hpp"
#include "tricept/sweep/sweep.hpp"

using namespace tricept;

namespace {

void BM_SweepPaperCube(benchmark::State& state) {
  const CircularDesign d;
  const Cube cube{Eigen::Vector3d(2, 0, 685), 158.6};
  SweepOptions o;
  o.threads = static_cast<int>(state.range(0));
  SweepResult r;
  for (auto _ : state) {
    r = sweep_cube(d, paper_input_covariance(), cube, o);
    benchmark::DoNotOptimize(r);
  }
  state.counters["rays/s"] = benchmark::Counter(static_cast<double>(r.rays), benchmark::Counter::kIsIterationInvariantRate);
  state.counters["evals/s"] =
      benchmark::Counter(static_cast<double>(r.evaluations), benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_SweepPaperCube)->Arg(1)->Arg(2)->UseRealTime()->Unit(benchmark::kMillisecond);

/// The paper's machine with every deviation of theta an input (u = 5 um, 5e-6 for the scales)
/// and a thermal term (u = 0.58 K, steel): 32 inputs, the full model's autodiff route.
ErrorModel all_parameters_model() {
  ErrorModel m;
  m.geometry = make_geometry(CircularDesign{});
  for (int k = 0; k < kParameterCount; ++k) {
    Input x;
    x.name = parameter_name(k);
    x.direction[k] = 1.0;
    m.inputs.push_back(x);
  }
  Input t;
  t.name = "thermal.shop";
  t.direction = thermal_direction(m.geometry, {11.5e-6, 11.5e-6, 11.5e-6, 11.5e-6});
  m.inputs.push_back(t);
  m.U_x = Eigen::MatrixXd::Identity(kParameterCount + 1, kParameterCount + 1) * 25e-6;
  for (int i = 0; i < 3; ++i) m.U_x(parameter::rod_scale(i), parameter::rod_scale(i)) = 25e-12;
  m.U_x(kParameterCount, kParameterCount) = 1.0 / 3.0;
  return m;
}

void BM_SweepFullModel(benchmark::State& state) {
  const SweepModel model = general_sweep_model(all_parameters_model(), false);
  const Cube cube{Eigen::Vector3d(2, 0, 685), 158.6};
  SweepOptions o;
  o.threads = static_cast<int>(state.range(0));
  SweepResult r;
  for (auto _ : state) {
    r = sweep_cube(model, cube, o);
    benchmark::DoNotOptimize(r);
  }
  state.counters["evals/s"] =
      benchmark::Counter(static_cast<double>(r.evaluations), benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_SweepFullModel)->Arg(1)->Arg(2)->UseRealTime()->Unit(benchmark::kMillisecond);

void BM_CertifyPaperCube(benchmark::State& state) {
  // Certified bounds of all six elements of U_y (min and max), the rods and sqrt(lambda_max),
  // gap 1e-3 of each range, on the paper's cube.
  const CircularDesign d;
  const Cube cube{Eigen::Vector3d(2, 0, 685), 158.6};
  CertifyOptions o;
  o.threads = static_cast<int>(state.range(0));
  CertifyResult r;
  for (auto _ : state) {
    r = certify_cube(d, paper_input_covariance(), cube, o);
    benchmark::DoNotOptimize(r);
  }
  state.counters["boxes/s"] = benchmark::Counter(static_cast<double>(r.boxes), benchmark::Counter::kIsIterationInvariantRate);
  double worst = 0.0;
  for (int e = 0; e < 6; ++e) {
    const double range = r.max[static_cast<std::size_t>(e)].attained - r.min[static_cast<std::size_t>(e)].attained;
    worst = std::max({worst, r.min[static_cast<std::size_t>(e)].gap / range, r.max[static_cast<std::size_t>(e)].gap / range});
  }
  state.counters["worst_gap/range"] = worst;
}
BENCHMARK(BM_CertifyPaperCube)->Arg(1)->Arg(2)->UseRealTime()->Unit(benchmark::kMillisecond)->Iterations(1);

void BM_BruteForceGrid(benchmark::State& state) {
  // Every sweep function at n^3 grid points over the cube, one thread (evaluations only).
  const CircularDesign d;
  const Cube cube{Eigen::Vector3d(2, 0, 685), 158.6};
  const Geometry<double> g = make_geometry(d);
  const int n = static_cast<int>(state.range(0));
  const auto U_x = paper_input_covariance();
  const SweepModel model = paper_sweep_model(d, U_x);
  FunctionValues fv{};
  for (auto _ : state) {
    double best = -1e300;
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j)
        for (int k = 0; k < n; ++k) {
          const Eigen::Vector3d Q = cube.lower() + cube.side * Eigen::Vector3d(i, j, k) / (n - 1);
          const auto ik = inverse_kinematics(g, Q);
          evaluate_sweep_functions(model, ik.trig, ik.pose.z, fv);
          best = std::max(best, fv.value[0]);
        }
    benchmark::DoNotOptimize(best);
  }
  state.counters["points"] = static_cast<double>(n) * n * n;
}
BENCHMARK(BM_BruteForceGrid)->Arg(41)->Arg(161)->UseRealTime()->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
