#pragma once
/// \file
/// Propagation of distributions by Monte Carlo (JCGM 101:2008) through the exact forward
/// kinematics, and the validation of the GUM (linear) result against it (JCGM 101 section 8).

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Eigenvalues>

#include "tricept/kinematics/forward.hpp"
#include "tricept/model/error_model.hpp"
#include "tricept/model/parameters.hpp"
#include "tricept/kinematics/inverse.hpp"
#include "tricept/sweep/parallel.hpp"
#include "tricept/uncertainty/coverage.hpp"
#include "tricept/uncertainty/random.hpp"
#include "tricept/uncertainty/type_b.hpp"

namespace tricept {

/// Settings of a Monte Carlo run.
struct MonteCarloOptions {
  std::uint64_t seed = 1;       ///< the same seed gives the same draws, for any thread count
  long trials = 0;              ///< fixed number of trials; 0: adaptive (JCGM 101 7.9)
  double probability = 0.95;    ///< coverage probability p
  int significant_digits = 2;   ///< n_dig of the numerical tolerance (JCGM 101 7.9.2, 8.2)
  long max_trials = 20'000'000; ///< the adaptive procedure stops here at the latest
  int threads = 0;              ///< 0: all cores
  const std::atomic<bool>* cancel = nullptr;  ///< when set, stop soon with Status::cancelled
};

/// The numerical tolerance of a standard uncertainty u expressed with n_dig significant digits:
/// u = c 10^l with c an n_dig-digit integer, delta = 10^l / 2 (JCGM 101 7.9.2).
inline double numerical_tolerance(double u, int significant_digits) noexcept {
  if (!(u > 0.0)) return 0.0;
  const double l = std::floor(std::log10(u)) - (significant_digits - 1);
  return 0.5 * std::pow(10.0, l);
}

/// What Monte Carlo found for the end point.
struct MonteCarloResult {
  /// `ok`; the inverse kinematics' status at the point; or `not_converged` when any trial's
  /// forward kinematics failed (`failed_trials`).
  Status status = Status::invalid_input;
  long trials = 0;
  long failed_trials = 0;
  int batches = 0;               ///< adaptive: batches of `batch_size` trials; fixed: 1
  long batch_size = 0;
  bool stabilised = true;        ///< adaptive: the JCGM 101 7.9 criterion was met before max_trials
  Eigen::Vector3d estimate = Eigen::Vector3d::Zero();   ///< the nominal Q [mm]
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();       ///< average of the trials' Q [mm]
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero(); ///< [mm^2]
  std::array<double, 3> low{}, high{};  ///< probabilistically symmetric coverage interval [mm] (JCGM 101 7.7)
};

namespace detail {

/// The q-quantile of sorted values (JCGM 101 7.7.2: the value at index round(q M), 1-based).
inline double sorted_quantile(const std::vector<double>& sorted, double q) noexcept {
  const long m = static_cast<long>(sorted.size());
  long k = std::lround(q * static_cast<double>(m));
  k = std::clamp(k, 1L, m);
  return sorted[static_cast<std::size_t>(k - 1)];
}

/// Mean, standard deviation and coverage interval of one coordinate over trials [begin, end).
struct Summary {
  double mean, u, low, high;
};
inline Summary summarise(const std::vector<double>& values, std::size_t begin, std::size_t end, double p) {
  std::vector<double> v(values.begin() + static_cast<long>(begin), values.begin() + static_cast<long>(end));
  const double n = static_cast<double>(v.size());
  double mean = 0.0;
  for (double x : v) mean += x;
  mean /= n;
  double ss = 0.0;
  for (double x : v) ss += (x - mean) * (x - mean);
  std::sort(v.begin(), v.end());
  return {mean, std::sqrt(ss / (n - 1.0)), sorted_quantile(v, 0.5 * (1.0 - p)), sorted_quantile(v, 0.5 * (1.0 + p))};
}

}  // namespace detail

/// Monte Carlo at the end point Q [mm] for a model (JCGM 101): the nominal rod lengths come from
/// the inverse kinematics of the nominal machine. Each trial draws the input errors x, builds the
/// perturbed machine theta = D x (`perturbed_geometry`, `actual_rod_lengths`: exact, since every
/// input acts linearly on theta) and takes its exact forward kinematics from the nominal pose.
/// Inputs correlated with another input (a nonzero off-diagonal of U_x) are drawn jointly normal,
/// N(0, U_x) restricted to them (JCGM 101 6.4.8), from the eigendecomposition V Lambda V^T (a
/// positive semi-definite block allowed); every other input independently from its own
/// distribution (`Input::distribution`, `Input::scale`). The results are the same for any thread
/// count (each trial has its own random stream, reductions are in order).
inline MonteCarloResult monte_carlo_point(const ErrorModel& model, const Eigen::Vector3d& Q,
                                          const MonteCarloOptions& options = {}) {
  MonteCarloResult out;
  const Geometry<double>& nominal = model.geometry;
  const InverseResult<double> ik = inverse_kinematics(nominal, Q);
  if (ik.status != Status::ok && ik.status != Status::out_of_stroke) {
    out.status = ik.status;
    return out;
  }
  out.estimate = Q;
  const int n = model.size();
  const Eigen::Matrix<double, kParameterCount, Eigen::Dynamic> D = model.directions();
  std::vector<int> joint, single;
  for (int j = 0; j < n; ++j) (model.correlated(j) ? joint : single).push_back(j);
  const int nj = static_cast<int>(joint.size());
  Eigen::MatrixXd L = Eigen::MatrixXd::Zero(nj, nj);
  if (nj > 0) {
    Eigen::MatrixXd U(nj, nj);
    for (int a = 0; a < nj; ++a)
      for (int b = 0; b < nj; ++b) U(a, b) = model.U_x(joint[static_cast<std::size_t>(a)], joint[static_cast<std::size_t>(b)]);
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(U);
    L = eig.eigenvectors() * eig.eigenvalues().cwiseMax(0.0).cwiseSqrt().asDiagonal();
  }
  const auto trial = [&](long t, Eigen::Vector3d& Q_t) {
    TrialRng rng(options.seed, static_cast<std::uint64_t>(t));
    Eigen::VectorXd x = Eigen::VectorXd::Zero(n);
    for (int j : single) {
      const Input& in = model.inputs[static_cast<std::size_t>(j)];
      x[j] = draw(rng, in.distribution, in.scale);
    }
    if (nj > 0) {
      Eigen::VectorXd z(nj);
      for (int a = 0; a < nj; ++a) z[a] = rng.normal();
      const Eigen::VectorXd e = L * z;
      for (int a = 0; a < nj; ++a) x[joint[static_cast<std::size_t>(a)]] = e[a];
    }
    const ParameterVector<double> theta = D * x;
    const Geometry<double> g = perturbed_geometry(nominal, theta);
    const ForwardResult<double> fk = forward_kinematics(g, actual_rod_lengths<double>(ik.rods, theta), ik.pose);
    if (fk.status != Status::ok && fk.status != Status::out_of_stroke) return false;
    Q_t = fk.point;
    return true;
  };
  const long batch = options.trials > 0 ? options.trials
                                        : std::max<long>(static_cast<long>(std::ceil(100.0 / (1.0 - options.probability))), 10000);
  out.batch_size = batch;
  std::array<std::vector<double>, 3> values;
  std::vector<char> ok;
  const double p = options.probability;
  for (int h = 1;; ++h) {
    const long begin = static_cast<long>(ok.size()), end = begin + batch;
    for (auto& v : values) v.resize(static_cast<std::size_t>(end));
    ok.resize(static_cast<std::size_t>(end));
    constexpr long kChunk = 4096;
    const int chunks = static_cast<int>((batch + kChunk - 1) / kChunk);
    parallel_for(chunks, options.threads, [&](int c) {
      for (long t = begin + c * kChunk; t < std::min(end, begin + (c + 1) * kChunk); ++t) {
        Eigen::Vector3d Q_t;
        const bool good = trial(t, Q_t);
        ok[static_cast<std::size_t>(t)] = good ? 1 : 0;
        for (int k = 0; k < 3; ++k) values[k][static_cast<std::size_t>(t)] = good ? Q_t[k] : 0.0;
      }
    }, options.cancel);
    if (cancelled(options.cancel)) {
      out.status = Status::cancelled;
      return out;
    }
    out.batches = h;
    for (long t = begin; t < end; ++t) out.failed_trials += ok[static_cast<std::size_t>(t)] ? 0 : 1;
    if (out.failed_trials > 0) {
      out.status = Status::not_converged;
      out.trials = end;
      return out;
    }
    if (options.trials > 0) break;
    if (h < 2) continue;
    // JCGM 101 7.9.4: the standard deviations of the batch averages of mean, u, low and high,
    // each over sqrt(h), must all be at most delta/2 (delta from the u of all trials so far).
    bool stable = true;
    for (int k = 0; k < 3 && stable; ++k) {
      std::vector<std::array<double, 4>> per_batch;
      for (int r = 0; r < h; ++r) {
        const auto s = detail::summarise(values[k], static_cast<std::size_t>(r * batch), static_cast<std::size_t>((r + 1) * batch), p);
        per_batch.push_back({s.mean, s.u, s.low, s.high});
      }
      const double delta =
          numerical_tolerance(detail::summarise(values[k], 0, static_cast<std::size_t>(end), p).u, options.significant_digits);
      for (int q = 0; q < 4 && stable; ++q) {
        double m = 0.0, ss = 0.0;
        for (const auto& b : per_batch) m += b[q];
        m /= h;
        for (const auto& b : per_batch) ss += (b[q] - m) * (b[q] - m);
        const double s_avg = std::sqrt(ss / (h - 1.0)) / std::sqrt(static_cast<double>(h));
        stable = 2.0 * s_avg <= delta;
      }
    }
    if (stable) break;
    if (end + batch > options.max_trials) {
      out.stabilised = false;
      break;
    }
  }
  const std::size_t m = values[0].size();
  out.trials = static_cast<long>(m);
  for (int k = 0; k < 3; ++k) {
    const auto s = detail::summarise(values[k], 0, m, p);
    out.mean[k] = s.mean;
    out.low[k] = s.low;
    out.high[k] = s.high;
  }
  for (int k = 0; k < 3; ++k)
    for (int l = k; l < 3; ++l) {
      double c = 0.0;
      for (std::size_t t = 0; t < m; ++t) c += (values[k][t] - out.mean[k]) * (values[l][t] - out.mean[l]);
      out.covariance(k, l) = out.covariance(l, k) = c / static_cast<double>(m - 1);
    }
  out.status = Status::ok;
  return out;
}

/// JCGM 101 section 8: the GUM interval y +- k_p u(y) (k_p of the normal distribution) against
/// the Monte Carlo interval [low, high], per coordinate.
struct GumValidation {
  double u_gum = 0.0;        ///< u(y) by the law of propagation [mm]
  double gum_low = 0.0, gum_high = 0.0;  ///< y -+ k_p u(y) [mm]
  double d_low = 0.0, d_high = 0.0;      ///< |y - U_p - low|, |y + U_p - high| [mm]
  double delta = 0.0;        ///< numerical tolerance of u(y) with n_dig digits [mm]
  bool passed = false;       ///< d_low <= delta and d_high <= delta
};

inline std::array<GumValidation, 3> validate_gum(const MonteCarloResult& mc, const Eigen::Matrix3d& U_y_gum,
                                                 const MonteCarloOptions& options) noexcept {
  std::array<GumValidation, 3> v;
  const double k = normal_coverage_factor(options.probability);
  for (int i = 0; i < 3; ++i) {
    GumValidation& g = v[i];
    g.u_gum = std::sqrt(std::max(U_y_gum(i, i), 0.0));
    g.gum_low = mc.estimate[i] - k * g.u_gum;
    g.gum_high = mc.estimate[i] + k * g.u_gum;
    g.d_low = std::abs(g.gum_low - mc.low[i]);
    g.d_high = std::abs(g.gum_high - mc.high[i]);
    g.delta = numerical_tolerance(g.u_gum, options.significant_digits);
    g.passed = g.d_low <= g.delta && g.d_high <= g.delta;
  }
  return v;
}

}  // namespace tricept
