// Benchmarks of the machine's history (issue 57 asks: `history add` at most 50 ms, `trend` over
// 1,000 records at most 1 s): a record added to a SQLite file as one command does (open, schema
// check, one transaction, synced), and the trend of 1,000 calibrations (the payloads read, 999
// change tests, the drift's GLS), without and with the next calibration's date (--spec-um).
// Run: build/bench/tricept_bench_history --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>

#include <nlohmann/json.hpp>

#include "app/history.hpp"
#include "app/model.hpp"
#include "io/calibrated_config.hpp"
#include "tricept/calibration.hpp"

using namespace tricept;

namespace {

/// One calibration of the deviated machine as `history add` makes it.
const app::HistoryRecord& calibration_record() {
  static const app::HistoryRecord r = [] {
    const app::Config config = app::load_config_file(TRICEPT_FULL_CONFIG);
    const app::Config truth = app::load_config_file(TRICEPT_DEVIATED_CONFIG);
    SimulationOptions so;
    so.noise_mm = 0.002;
    const SimulationResult sim = simulate_measurements(config.model.geometry, truth.model.geometry, app::commanded_in_cube(config, 200, 3, "bench"), so);
    CalibrationOptions co;
    co.prior_covariance = app::prior_of_config(config);
    const CalibrationResult cal = calibrate(config.model.geometry, sim.measurements, co);
    const std::string path = (std::filesystem::temp_directory_path() / "tricept-bench-history.yaml").string();
    std::ofstream(path) << app::calibrated_config_yaml(config, cal, "bench");
    app::HistoryRecord rec = app::record_of_file(path, "M", "2024-01-01");
    std::filesystem::remove(path);
    return rec;
  }();
  return r;
}

/// 1,000 calibrations a day apart, their values moved by a few um each.
const std::vector<app::HistoryRecord>& thousand() {
  static const std::vector<app::HistoryRecord> rs = [] {
    std::vector<app::HistoryRecord> out;
    std::mt19937_64 rng(1);
    std::normal_distribution<double> z;
    nlohmann::json p = nlohmann::json::parse(calibration_record().payload);
    const std::vector<double> v0 = p["values"].get<std::vector<double>>();
    for (int i = 0; i < 1000; ++i) {
      app::HistoryRecord r = calibration_record();
      r.id = i + 1;
      r.date = app::date_of_days(app::days_of_date("2024-01-01", "bench") + i) + "T00:00";
      std::vector<double> v = v0;
      for (std::size_t k = 0; k < v.size(); ++k) v[k] += 0.002 * z(rng) * (k >= 9 ? 1e-3 : 1.0);
      p["values"] = v;
      r.payload = p.dump();
      out.push_back(std::move(r));
    }
    return out;
  }();
  return rs;
}

void BM_HistoryAdd(benchmark::State& state) {
  const std::string db = (std::filesystem::temp_directory_path() / "tricept-bench-history.sqlite").string();
  for (const char* ext : {"", "-wal", "-shm"}) std::filesystem::remove(db + ext);
  app::HistoryRecord r = calibration_record();
  long long n = 0;
  for (auto _ : state) {
    r.sha256 = std::to_string(++n);  // a new file each time
    const auto h = app::HistoryDb::open(db, true);
    benchmark::DoNotOptimize(h->add(r));
  }
  for (const char* ext : {"", "-wal", "-shm"}) std::filesystem::remove(db + ext);
}
BENCHMARK(BM_HistoryAdd)->Unit(benchmark::kMillisecond);

void BM_HistoryTrend1000(benchmark::State& state) {
  const std::vector<app::HistoryRecord>& rs = thousand();
  const double spec_um = static_cast<double>(state.range(0));
  for (auto _ : state) {
    const app::HistoryTrend t = app::trend_of("M", rs, 0.01, spec_um);
    if (!t.drift.computed) state.SkipWithError("no drift");
    benchmark::DoNotOptimize(t.changes.size());
  }
}
BENCHMARK(BM_HistoryTrend1000)->Arg(0)->Arg(30)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
