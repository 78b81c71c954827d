// tricept's outward-rounded Interval against Boost.Interval (directed rounding by switching the
// FPU's rounding mode, Boost's default policy for double), on the operations the certification
// uses: the squared distance and the length of a rod, sqrt((x - a)^2 + (y - b)^2 + z^2), and a
// division, over 1024 random boxes. Each reports its enclosures' mean width and how many missed
// the value at their box's midpoint (none may) (docs/benchmarks.md).
//   build/bench/tricept_bench_interval --benchmark_repetitions=10 --benchmark_report_aggregates_only=true
#include <random>
#include <vector>

#include <benchmark/benchmark.h>
#include <boost/numeric/interval.hpp>

#include "tricept/certify/interval.hpp"

namespace {

/// Boost.Interval with its default policies for double (directed rounding, the rounding mode
/// saved and restored around each operation; strict checking).
using BoostInterval = boost::numeric::interval<double>;

struct Boxes {
  std::vector<double> x_lo, x_hi, y_lo, y_hi, z_lo, z_hi, a, b;
};

const Boxes& boxes() {
  static const Boxes data = [] {
    Boxes d;
    std::mt19937_64 rng(3);
    std::uniform_real_distribution<double> c(-100.0, 100.0), w(1e-4, 1.0), z(500.0, 800.0);
    for (int i = 0; i < 1024; ++i) {
      const double x = c(rng), y = c(rng), zz = z(rng), h = w(rng);
      d.x_lo.push_back(x - h);
      d.x_hi.push_back(x + h);
      d.y_lo.push_back(y - h);
      d.y_hi.push_back(y + h);
      d.z_lo.push_back(zz - h);
      d.z_hi.push_back(zz + h);
      d.a.push_back(c(rng));
      d.b.push_back(c(rng));
    }
    return d;
  }();
  return data;
}

/// The rod-length kernel of the enclosures, for either interval type (and for doubles).
template <class I>
I rod_kernel(const I& x, const I& y, const I& z, double a, double b) {
  using std::sqrt;
  const I dx = x - I(a), dy = y - I(b);
  const I L = sqrt(dx * dx + dy * dy + z * z);
  return L / (z + I(1.0));
}

double lower(const tricept::Interval& x) { return x.lo(); }
double upper(const tricept::Interval& x) { return x.hi(); }
double lower(const BoostInterval& x) { return x.lower(); }
double upper(const BoostInterval& x) { return x.upper(); }

template <class I>
void run(benchmark::State& state) {
  const Boxes& d = boxes();
  double width = 0.0;
  long missed = 0;
  for (auto _ : state) {
    width = 0.0;
    missed = 0;
    for (std::size_t i = 0; i < d.a.size(); ++i) {
      const I r = rod_kernel(I(d.x_lo[i], d.x_hi[i]), I(d.y_lo[i], d.y_hi[i]), I(d.z_lo[i], d.z_hi[i]), d.a[i], d.b[i]);
      width += upper(r) - lower(r);
      // The value at the box's midpoint (in doubles) lies inside the enclosure.
      const double v = rod_kernel(0.5 * (d.x_lo[i] + d.x_hi[i]), 0.5 * (d.y_lo[i] + d.y_hi[i]),
                                  0.5 * (d.z_lo[i] + d.z_hi[i]), d.a[i], d.b[i]);
      missed += v < lower(r) || v > upper(r) ? 1 : 0;
    }
    benchmark::DoNotOptimize(width);
  }
  state.counters["boxes/s"] = benchmark::Counter(static_cast<double>(d.a.size()), benchmark::Counter::kIsIterationInvariantRate);
  state.counters["mean_width"] = width / static_cast<double>(d.a.size());
  state.counters["missed"] = static_cast<double>(missed);
}

void BM_IntervalTricept(benchmark::State& state) { run<tricept::Interval>(state); }
void BM_IntervalBoost(benchmark::State& state) { run<BoostInterval>(state); }
BENCHMARK(BM_IntervalTricept);
BENCHMARK(BM_IntervalBoost);

}  // namespace

BENCHMARK_MAIN();
