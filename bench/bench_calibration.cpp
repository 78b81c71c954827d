// Calibration: identification of the full model from 200 tool-point measurements (solve and
// covariance, one core), and a measurement plan of 50 of 2000 candidate poses.
// Run: build/bench/tricept_bench_calibration --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include "tricept/calibration.hpp"
#include "tricept/kinematics/inverse.hpp"

using namespace tricept;

namespace {

/// The full config's machine (the paper's with a 100 mm tool) and its cube.
Geometry<double> machine() {
  CircularDesign d;
  d.tool = Eigen::Vector3d(0, 0, 100);
  return make_geometry(d);
}
const Cube kCube{Eigen::Vector3d(2.0, 0.0, 785.0), 158.6};

std::vector<Eigen::Vector3d> commanded(int n, std::uint64_t seed) {
  std::vector<Eigen::Vector3d> out;
  for (const Eigen::Vector3d& Q : random_points_in_cube(kCube, n, seed)) out.push_back(inverse_kinematics(machine(), Q).commanded);
  return out;
}

/// Prior standard uncertainties of the full config's order: joints 5.8 um, tool 2 um, offsets 2.9 um, scales 1e-5.
Eigen::Matrix<double, kParameterCount, kParameterCount> prior() {
  ParameterVector<double> u = ParameterVector<double>::Constant(0.0058);
  for (int k = 0; k < 3; ++k) {
    u[parameter::tool(k)] = 0.002;
    u[parameter::rod_offset(k)] = 0.0029;
    u[parameter::rod_scale(k)] = 1e-5;
  }
  return u.cwiseProduct(u).asDiagonal();
}

/// 200 measurements of a machine with every deviation at its prior size, 2 um noise.
std::vector<ToolPointMeasurement> measurements(MeasurementFrame frame) {
  ParameterVector<double> truth = prior().diagonal().cwiseSqrt();
  for (int k = 0; k < kParameterCount; k += 2) truth[k] = -truth[k];
  SimulationOptions so;
  so.noise_mm = 0.002;
  so.frame = frame;
  if (frame == MeasurementFrame::instrument) so.registration << 0.1, 0.2, -0.3, 1500, 200, -100;
  return simulate_measurements(machine(), perturbed_geometry(machine(), truth), commanded(200, 3), so).measurements;
}

void report(benchmark::State& state, const CalibrationResult& r) {
  state.counters["solve_s"] = r.solve_seconds;
  state.counters["covariance_s"] = r.covariance_seconds;
  state.counters["parameters"] = static_cast<double>(r.parameters.size());
  state.counters["iterations"] = r.iterations;
}

}  // namespace

/// All 31 deviations and the 6 of the registration, maximum a posteriori (--prior): the data
/// alone determine 25 combinations of the 31 in the instrument frame (the platform offset, a
/// tool/platform height combination and the machine's rigid motion against the registration are
/// invisible), the prior the rest.
static void BM_Calibrate31PlusRegistration(benchmark::State& state) {
  const auto m = measurements(MeasurementFrame::instrument);
  CalibrationOptions o;
  o.prior_covariance = prior();
  o.use_prior = true;
  o.frame = MeasurementFrame::instrument;
  for (int k = 0; k < kParameterCount; ++k) o.parameters.push_back(k);
  CalibrationResult r;
  for (auto _ : state) benchmark::DoNotOptimize(r = calibrate(machine(), m, o));
  report(state, r);
}
BENCHMARK(BM_Calibrate31PlusRegistration)->Unit(benchmark::kMillisecond);

/// `auto` in the machine frame: the identifiable subset.
static void BM_CalibrateAuto(benchmark::State& state) {
  const auto m = measurements(MeasurementFrame::machine);
  CalibrationOptions o;
  o.prior_covariance = prior();
  CalibrationResult r;
  for (auto _ : state) benchmark::DoNotOptimize(r = calibrate(machine(), m, o));
  report(state, r);
}
BENCHMARK(BM_CalibrateAuto)->Unit(benchmark::kMillisecond);

/// D-optimal plan: 50 of 2000 candidates for the 12 deviations `auto` identifies.
static void BM_Plan50Of2000(benchmark::State& state) {
  const auto candidates = commanded(2000, 5);
  PlanOptions o;
  o.poses = 50;
  for (int k = 0; k < 9; ++k) o.parameters.push_back(k);
  for (int i = 0; i < 3; ++i) o.parameters.push_back(parameter::rod_scale(i));
  const auto P = prior();
  for (int k : o.parameters) o.scales.push_back(std::sqrt(P(k, k)));
  o.random_plans = 0;
  PlanResult r;
  for (auto _ : state) benchmark::DoNotOptimize(r = plan_measurements(machine(), candidates, o));
  state.counters["exchanges"] = r.exchanges;
}
BENCHMARK(BM_Plan50Of2000)->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();
