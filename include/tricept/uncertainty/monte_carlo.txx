#pragma once
/// \file
/// Definitions of `tricept/uncertainty/monte_carlo.hpp`: included by that header in header-only
/// mode, compiled once into `tricept::compiled` otherwise (`tricept/support/compiled.hpp`).

#include <algorithm>
#include <array>
#include <cmath>
#include <memory>
#include <new>
#include <utility>
#include <vector>

#include "tricept/kinematics/forward.hpp"
#include "tricept/kinematics/inverse.hpp"
#include "tricept/model/parameters.hpp"
#include "tricept/batch.hpp"
#include "tricept/support/parallel.hpp"
#include "tricept/uncertainty/monte_carlo.hpp"
#include "tricept/uncertainty/input_sampler.hpp"
#include "tricept/uncertainty/random.hpp"

namespace tricept {

namespace detail {

/// An allocator whose `resize` leaves new elements uninitialised: every trial writes its own
/// values, and zero-filling 10^7 trials' arrays first took 0.9 s on one thread, where SIGINT
/// could not stop it (the first touch of the pages now happens in the parallel, cancellable
/// trials).
template <class T>
struct UninitialisedAllocator : std::allocator<T> {
  template <class U>
  struct rebind {
    using other = UninitialisedAllocator<U>;
  };
  UninitialisedAllocator() = default;
  template <class U>
  UninitialisedAllocator(const UninitialisedAllocator<U>&) noexcept {}
  template <class U>
  void construct(U* p) noexcept {
    ::new (static_cast<void*>(p)) U;
  }
  template <class U, class... Args>
  void construct(U* p, Args&&... args) {
    ::new (static_cast<void*>(p)) U(std::forward<Args>(args)...);
  }
};
/// The trials' values of one coordinate, and their success flags.
using TrialValues = std::vector<double, UninitialisedAllocator<double>>;
using TrialFlags = std::vector<char, UninitialisedAllocator<char>>;

/// Trials [t0, t1) of a run at the nominal pose `ik`: each its own random stream, theta = D x of
/// `sampler`'s draws (exact: every input acts linearly on theta), the perturbed machine; then
/// their exact forward kinematics from the nominal pose all at once (`forward_kinematics_batch`:
/// SIMD lanes, each lane's result its scalar run's); under `options.load` each end point then
/// deflected. Trial t is stored at t - shift (the failed trials before it compacted out).
inline void run_trials(const Geometry<double>& nominal, const InverseResult<double>& ik,
                       const Eigen::Matrix<double, kParameterCount, Eigen::Dynamic>& D, const InputSampler& sampler,
                       const MonteCarloOptions& options, long t0, long t1, long shift, TrialFlags& good, std::array<TrialValues, 3>& Q) {
  const UncertainLoad* const load = options.load;
  constexpr std::size_t kBlock = 256;  // machines a call: in cache
  thread_local std::vector<Geometry<double>> machines;
  thread_local std::vector<Eigen::Vector3d> lengths;
  thread_local std::vector<Status> status;
  thread_local std::array<std::vector<double>, 3> point;
  thread_local std::vector<StiffnessParameters> springs;  // under load: each trial's
  thread_local std::vector<Loads> loads;
  thread_local std::vector<char> load_ok;
  machines.resize(kBlock);
  lengths.resize(kBlock);
  status.resize(kBlock);
  for (auto& p : point) p.resize(kBlock);
  if (load) {
    springs.resize(kBlock);
    loads.resize(kBlock);
    load_ok.resize(kBlock);
  }
  for (long b0 = t0; b0 < t1; b0 += static_cast<long>(kBlock)) {
    const std::size_t m = static_cast<std::size_t>(std::min<long>(t1 - b0, static_cast<long>(kBlock)));
    for (std::size_t i = 0; i < m; ++i) {
      TrialRng rng(options.seed, static_cast<std::uint64_t>(b0) + i);
      const ParameterVector<double> theta = D * sampler.draw_inputs(rng);
      machines[i] = perturbed_geometry(nominal, theta);
      lengths[i] = joint_lengths_of_commanded(machines[i], ik.commanded);
      if (load) load_ok[i] = draw_load(*load, rng, springs[i], loads[i]) ? 1 : 0;
    }
    const ForwardBatchView view{std::span<Status>(status).first(m),
                                {std::span<double>(point[0]).first(m), std::span<double>(point[1]).first(m),
                                 std::span<double>(point[2]).first(m)},
                                {}, {}, {}};
    forward_kinematics_batch(std::span<const Geometry<double>>(machines).first(m),
                             std::span<const Eigen::Vector3d>(lengths).first(m), ik.pose, view);
    for (std::size_t i = 0; i < m; ++i) {
      const std::size_t t = static_cast<std::size_t>(b0 - shift) + i;
      bool ok_t = has_pose(status[i]);
      Eigen::Vector3d q(point[0][i], point[1][i], point[2][i]);
      if (ok_t && load) ok_t = load_ok[i] && add_deflection(machines[i], springs[i], loads[i], q);
      good[t] = ok_t ? 1 : 0;
      for (int k = 0; k < 3; ++k) Q[k][t] = ok_t ? q[k] : 0.0;
    }
  }
}

/// Mean, standard deviation and coverage interval of one coordinate over trials [begin, end).
struct Summary {
  double mean, u, low, high;
};
inline std::array<double, 2> mean_and_deviation(const TrialValues& values, std::size_t begin, std::size_t end) {
  const double n = static_cast<double>(end - begin);
  double mean = 0.0;
  for (std::size_t t = begin; t < end; ++t) mean += values[t];
  mean /= n;
  double ss = 0.0;
  for (std::size_t t = begin; t < end; ++t) ss += (values[t] - mean) * (values[t] - mean);
  return {mean, std::sqrt(ss / (n - 1.0))};
}

/// The q-quantile of the values (JCGM 101 7.7.2: the value at index round(q M), 1-based, of the
/// sorted values), selected in linear time without sorting (std::nth_element puts there the
/// value a sort would). Reorders v.
inline double selected_quantile(std::vector<double>& v, double q) noexcept {
  const long m = static_cast<long>(v.size());
  long k = std::lround(q * static_cast<double>(m));
  k = std::clamp(k, 1L, m);
  const auto at = v.begin() + (k - 1);
  std::nth_element(v.begin(), at, v.end());
  return *at;
}

inline Summary summarise(const TrialValues& values, std::size_t begin, std::size_t end, double p) {
  const auto [mean, u] = mean_and_deviation(values, begin, end);
  std::vector<double> v(values.begin() + static_cast<long>(begin), values.begin() + static_cast<long>(end));
  const double low = selected_quantile(v, 0.5 * (1.0 - p));
  const double high = selected_quantile(v, 0.5 * (1.0 + p));
  return {mean, u, low, high};
}

/// JCGM 101 7.9.4: the adaptive procedure has stabilised when, for every coordinate, the
/// standard deviations of the batch averages of mean, u, low and high (`per_batch`, h batches),
/// each over sqrt(h), are at most delta/2, delta the numerical tolerance of the u of all
/// `trials` trials so far (`values`).
/// `out`, when given, gets each coordinate's delta and the largest of its four 2 s_avg (every
/// coordinate evaluated, whatever the verdict).
inline bool adaptive_stable(const std::array<std::vector<std::array<double, 4>>, 3>& per_batch,
                            const std::array<TrialValues, 3>& values, std::size_t trials, int significant_digits,
                            MonteCarloResult* out = nullptr) {
  bool stable = true;
  for (int k = 0; k < 3; ++k) {
    const double h = static_cast<double>(per_batch[k].size());
    const double delta = numerical_tolerance(mean_and_deviation(values[k], 0, trials)[1], significant_digits);
    double worst = 0.0;
    for (int q = 0; q < 4; ++q) {
      double m = 0.0, ss = 0.0;
      for (const auto& b : per_batch[k]) m += b[q];
      m /= h;
      for (const auto& b : per_batch[k]) ss += (b[q] - m) * (b[q] - m);
      const double s_avg = std::sqrt(ss / (h - 1.0)) / std::sqrt(h);
      worst = std::max(worst, 2.0 * s_avg);
      if (!(2.0 * s_avg <= delta)) stable = false;
    }
    if (out) {
      out->numerical_tolerance[static_cast<std::size_t>(k)] = delta;
      out->achieved_two_s[static_cast<std::size_t>(k)] = worst;
    }
    if (!stable && !out) return false;
  }
  return stable;
}

/// The mean, coverage interval and covariance of the end points of all trials.
inline void summarise_trials(const std::array<TrialValues, 3>& values, double p, MonteCarloResult& out,
                             int threads) {
  const std::size_t m = values[0].size();
  out.trials = static_cast<long>(m);
  // The three coordinates side by side (each its own, in the same order whatever the threads).
  std::array<Summary, 3> s;
  parallel_for(3, threads, [&](int k) { s[static_cast<std::size_t>(k)] = summarise(values[k], 0, m, p); });
  for (int k = 0; k < 3; ++k) {
    out.mean[k] = s[static_cast<std::size_t>(k)].mean;
    out.low[k] = s[static_cast<std::size_t>(k)].low;
    out.high[k] = s[static_cast<std::size_t>(k)].high;
  }
  // The six sums of products in one pass (each in trial order, as six passes would add them).
  double c[3][3] = {};
  const double* v0 = values[0].data();
  const double* v1 = values[1].data();
  const double* v2 = values[2].data();
  for (std::size_t t = 0; t < m; ++t) {
    const double d0 = v0[t] - out.mean[0], d1 = v1[t] - out.mean[1], d2 = v2[t] - out.mean[2];
    c[0][0] += d0 * d0;
    c[0][1] += d0 * d1;
    c[0][2] += d0 * d2;
    c[1][1] += d1 * d1;
    c[1][2] += d1 * d2;
    c[2][2] += d2 * d2;
  }
  for (int k = 0; k < 3; ++k)
    for (int l = k; l < 3; ++l) out.covariance(k, l) = out.covariance(l, k) = c[k][l] / static_cast<double>(m - 1);
}

}  // namespace detail

TRICEPT_INLINE MonteCarloResult monte_carlo_point(const ErrorModel& model, const Eigen::Vector3d& Q,
                                                  const MonteCarloOptions& options) {
  MonteCarloResult out;
  const Geometry<double>& nominal = model.geometry;
  const InverseResult<double> ik = inverse_kinematics(nominal, Q);
  if (!has_pose(ik.status)) {
    out.status = ik.status;
    return out;
  }
  out.estimate = Q;
  const int n = model.size();
  if (!options.distributions.empty() && static_cast<int>(options.distributions.size()) != n) {
    out.status = Status::invalid_input;
    return out;
  }
  const UncertainLoad* const load = options.load;
  if (load) {
    if (!load->valid()) {
      out.status = Status::invalid_input;
      return out;
    }
    // The estimate: the nominal machine's end point under the nominal loads.
    if (!add_deflection(nominal, load->springs, load->loads, out.estimate)) {
      out.status = Status::singular;
      return out;
    }
  }
  std::vector<InputDistribution> distributions = options.distributions;
  if (distributions.empty()) {  // normal, of the standard deviations of U_x
    distributions.resize(static_cast<std::size_t>(n));
    for (int j = 0; j < n; ++j) distributions[static_cast<std::size_t>(j)].scale = std::sqrt(std::max(model.U_x(j, j), 0.0));
  }
  const detail::InputSampler sampler(model, std::move(distributions));
  const Eigen::Matrix<double, kParameterCount, Eigen::Dynamic> D = model.directions();
  const auto trials = [&](long t0, long t1, long shift, detail::TrialFlags& good, std::array<detail::TrialValues, 3>& Q) {
    detail::run_trials(nominal, ik, D, sampler, options, t0, t1, shift, good, Q);
  };
  const long batch = options.trials > 0 ? options.trials
                                        : std::max<long>(static_cast<long>(std::ceil(100.0 / (1.0 - options.probability))), 10000);
  out.batch_size = batch;
  std::array<detail::TrialValues, 3> values;
  std::array<std::vector<std::array<double, 4>>, 3> batch_summaries;  // adaptive: mean, u, low, high per batch
  detail::TrialFlags ok;
  const double p = options.probability;
  long drawn = 0;  // trials drawn so far; `ok.size()` of them kept
  for (int h = 1;; ++h) {
    const long begin = static_cast<long>(ok.size()), end = begin + batch, shift = drawn - begin;
    for (auto& v : values) v.resize(static_cast<std::size_t>(end));
    ok.resize(static_cast<std::size_t>(end));
    constexpr long kChunk = 4096;
    const int chunks = static_cast<int>((batch + kChunk - 1) / kChunk);
    parallel_for(chunks, options.threads, [&](int c) {
      trials(drawn + c * kChunk, std::min(drawn + batch, drawn + (c + 1) * kChunk), shift, ok, values);
    }, options.cancel);
    if (cancelled(options.cancel)) {
      out.status = Status::cancelled;
      return out;
    }
    out.batches = h;
    // The failed trials compacted out, in order (the kept ones' values unchanged).
    long kept = begin;
    for (long t = begin; t < end; ++t) {
      const std::size_t i = static_cast<std::size_t>(t);
      if (!ok[i]) {
        if (out.failed_trial_indices.size() < 10) out.failed_trial_indices.push_back(t + shift);
        ++out.failed_trials;
        continue;
      }
      if (kept != t)
        for (auto& v : values) v[static_cast<std::size_t>(kept)] = v[i];
      ok[static_cast<std::size_t>(kept)] = 1;
      ++kept;
    }
    drawn += batch;
    for (auto& v : values) v.resize(static_cast<std::size_t>(kept));
    ok.resize(static_cast<std::size_t>(kept));
    out.trials = kept;
    if (static_cast<double>(out.failed_trials) > options.max_failed_fraction * static_cast<double>(drawn) || kept < 2) {
      out.status = Status::not_converged;
      return out;
    }
    if (options.trials > 0) break;
    // Each batch is summarised once, when it is complete (two linear-time selections over its own
    // trials, no sort): the whole adaptive run visits each trial a few times, never re-sorts.
    for (int k = 0; k < 3; ++k) {
      const auto b = detail::summarise(values[k], static_cast<std::size_t>(begin), static_cast<std::size_t>(kept), p);
      batch_summaries[k].push_back({b.mean, b.u, b.low, b.high});
    }
    if (h >= 2 && detail::adaptive_stable(batch_summaries, values, static_cast<std::size_t>(kept), options.significant_digits, &out))
      break;
    if (h >= 2 && drawn + batch > options.max_trials) {
      out.stabilised = false;
      break;
    }
  }
  detail::summarise_trials(values, p, out, options.threads);
  out.status = Status::ok;
  return out;
}

}  // namespace tricept
