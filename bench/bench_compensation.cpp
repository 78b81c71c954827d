// Benchmarks of compensation (tricept/compensation/compensate.hpp): one point (Newton with the
// Jet Jacobian) against the controller's IK and the machine's FK it wraps, on points of the
// paper's cube, for a machine with every deviation drawn (tens of um).
// Run: build/bench/tricept_bench_compensation --benchmark_repetitions=10 --benchmark_report_aggregates_only=true
#include <random>
#include <vector>

#include <benchmark/benchmark.h>

#include "tricept/compensation.hpp"
#include "tricept/kinematics/forward.hpp"
#include "tricept/kinematics/inverse.hpp"
#include "tricept/model/parameters.hpp"

using namespace tricept;

namespace {

struct Fixture {
  Geometry<double> nominal = make_geometry(CircularDesign{});
  Geometry<double> machine;
  std::vector<Eigen::Vector3d> points;

  Fixture() {
    std::mt19937_64 rng(42);
    std::normal_distribution<double> n;
    ParameterVector<double> theta;
    for (int k = 0; k < kParameterCount; ++k) theta[k] = (k >= parameter::rod_scale(0) ? 3e-5 : 0.02) * n(rng);
    machine = perturbed_geometry(nominal, theta);
    std::uniform_real_distribution<double> u(-0.5, 0.5);
    for (int i = 0; i < 1024; ++i) points.push_back(Eigen::Vector3d(2, 0, 685) + 158.6 * Eigen::Vector3d(u(rng), u(rng), u(rng)));
  }
};

const Fixture& fixture() {
  static const Fixture f;
  return f;
}

void BM_CompensatePoint(benchmark::State& state) {
  const Fixture& f = fixture();
  std::size_t i = 0;
  for (auto _ : state) {
    const CompensationResult r = compensate_point(f.nominal, f.machine, f.points[i++ & 1023]);
    benchmark::DoNotOptimize(r.commanded_point);
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()));
}

/// What one Newton step costs in plain doubles: the controller's IK and the machine's FK.
void BM_InverseThenForward(benchmark::State& state) {
  const Fixture& f = fixture();
  std::size_t i = 0;
  for (auto _ : state) {
    const InverseResult<double> ik = inverse_kinematics(f.nominal, f.points[i++ & 1023]);
    const ForwardResult<double> fk = forward_kinematics_commanded(f.machine, ik.commanded);
    benchmark::DoNotOptimize(fk.point);
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()));
}

}  // namespace

BENCHMARK(BM_CompensatePoint);
BENCHMARK(BM_InverseThenForward);
BENCHMARK_MAIN();
