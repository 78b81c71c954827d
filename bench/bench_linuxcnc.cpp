// The LinuxCNC module's kinematics per call, as motion calls them: tricept_kins.so loaded with
// dlopen (tests/linuxcnc/module_host.hpp stands in for rtapi_app), on the deviated machine
// (data/tricept-full-deviated.yaml: rod offsets and scales), at points of its cube. Inverse: the
// closed form; forward: Newton from the previous cycle's position (motion's warm start: a point
// 0.05 mm away, one servo cycle at 50 mm/s) and from a far start (the closed-form pose of the
// previous point is still the start; here the cube's centre).
// Run: build/bench/tricept_bench_linuxcnc --benchmark_repetitions=10 --benchmark_report_aggregates_only=true
#include <cstring>
#include <random>
#include <stdexcept>
#include <vector>

#include <benchmark/benchmark.h>

#include "linuxcnc/module_host.hpp"

namespace {

EmcPose world_at(double x, double y, double z) {
  EmcPose w;
  std::memset(&w, 0, sizeof w);
  w.tran.x = x;
  w.tran.y = y;
  w.tran.z = z;
  return w;
}

struct Fixture {
  module_host::Module module{TRICEPT_KINS_PATH};
  std::vector<EmcPose> points, near, centre;
  std::vector<double> joints;
  Fixture() {
    if (!module.ok || module.load(TRICEPT_DEVIATED_CONFIG) != 0) throw std::runtime_error("tricept_kins did not load: " + module_host::messages);
    std::mt19937_64 rng(42);
    std::uniform_real_distribution<double> u(-0.5, 0.5);
    const double cx = -15.006, cy = 0.0227, cz = 784.728, side = 194.36;  // the machine's largest cube
    for (int i = 0; i < 1024; ++i) {
      const double x = cx + side * u(rng), y = cy + side * u(rng), z = cz + side * u(rng);
      points.push_back(world_at(x, y, z));
      near.push_back(world_at(x + 0.05 * 0.577, y - 0.05 * 0.577, z + 0.05 * 0.577));
      centre.push_back(world_at(cx, cy, cz));
      double j[3];
      if (module.inverse(&points.back(), j, nullptr, nullptr) != 0) throw std::runtime_error("no pose");
      joints.insert(joints.end(), j, j + 3);
    }
  }
};

Fixture& fixture() {
  static Fixture f;
  return f;
}

void BM_ModuleInverse(benchmark::State& state) {
  Fixture& f = fixture();
  std::size_t i = 0;
  double j[3];
  for (auto _ : state) {
    benchmark::DoNotOptimize(f.module.inverse(&f.points[i], j, nullptr, nullptr));
    benchmark::DoNotOptimize(j);
    i = (i + 1) & 1023;
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_ModuleInverse);

/// With the tool-length and temperature pins set (unchanged between calls: the machine is not
/// rebuilt), and with the temperature changing on every call (rebuilt every time, the worst case).
void inverse_with_pins(benchmark::State& state, bool changing) {
  Fixture& f = fixture();
  hal_float_t* tool = module_host::float_pins.at("tricept-kins.tool-length");
  hal_float_t* temperature = module_host::float_pins.at("tricept-kins.temperature");
  *tool = -1.0;
  *temperature = 21.0;
  std::size_t i = 0;
  double j[3];
  for (auto _ : state) {
    if (changing) *temperature = (i & 1) ? 21.0 : 21.5;
    benchmark::DoNotOptimize(f.module.inverse(&f.points[i], j, nullptr, nullptr));
    benchmark::DoNotOptimize(j);
    i = (i + 1) & 1023;
  }
  *tool = 0.0;
  *temperature = 20.0;
  state.SetItemsProcessed(state.iterations());
}
void BM_ModuleInverseToolTemperature(benchmark::State& state) { inverse_with_pins(state, false); }
void BM_ModuleInverseTemperatureChanging(benchmark::State& state) { inverse_with_pins(state, true); }
BENCHMARK(BM_ModuleInverseToolTemperature);
BENCHMARK(BM_ModuleInverseTemperatureChanging);

void forward_from(benchmark::State& state, const std::vector<EmcPose>& start) {
  Fixture& f = fixture();
  std::size_t i = 0;
  for (auto _ : state) {
    EmcPose w = start[i];
    benchmark::DoNotOptimize(f.module.forward(&f.joints[3 * i], &w, nullptr, nullptr));
    benchmark::DoNotOptimize(w);
    i = (i + 1) & 1023;
  }
  state.SetItemsProcessed(state.iterations());
}
void BM_ModuleForwardWarm(benchmark::State& state) { forward_from(state, fixture().near); }
void BM_ModuleForwardFromCentre(benchmark::State& state) { forward_from(state, fixture().centre); }
BENCHMARK(BM_ModuleForwardWarm);
BENCHMARK(BM_ModuleForwardFromCentre);

}  // namespace

BENCHMARK_MAIN();
