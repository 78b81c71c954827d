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

#include "tricept/kinematics/status.hpp"
#include "tricept/model/error_model.hpp"
#include "tricept/stiffness/uncertain_load.hpp"
#include "tricept/support/compiled.hpp"
#include "tricept/uncertainty/coverage.hpp"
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
  /// How each input is drawn, in the order of the model's inputs (an input correlated with
  /// another is drawn jointly normal from U_x whatever its entry). Empty: every input normal
  /// with the standard deviation sqrt(U_x(j, j)). Any other size: `Status::invalid_input`.
  std::vector<InputDistribution> distributions;
  /// A drawn machine whose forward kinematics finds no pose (none reaches the point on the
  /// branch of the nominal pose: singular, or no convergence) has no error there: its trial is
  /// left out of the results while at most this share of the trials drawn fails (its bias on
  /// the coverage interval is at most that share of probability); beyond it the run stops with
  /// `Status::not_converged`.
  double max_failed_fraction = 1e-3;
  const std::atomic<bool>* cancel = nullptr;  ///< when set, stop soon with Status::cancelled
  /// When set, the end points are taken under load (issue 53, docs/stiffness.md): each trial's
  /// is its drawn machine's forward kinematics plus that machine's deflection there under the
  /// trial's springs and loads (draw_load, after the geometric inputs from the same random
  /// stream: the geometric draws are the rigid run's). A drawn spring or mass at or below zero,
  /// or a stiffness left singular, fails its trial (`max_failed_fraction`). The estimate is Q
  /// plus the nominal machine's deflection at Q. An input outside the list: `Status::invalid_input`.
  const UncertainLoad* load = nullptr;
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
  /// `ok`; the inverse kinematics' status at the point; or `not_converged` when more than
  /// `MonteCarloOptions::max_failed_fraction` of the trials' forward kinematics failed.
  Status status = Status::invalid_input;
  long trials = 0;         ///< the trials the results stand on
  long failed_trials = 0;  ///< the trials drawn beside them whose forward kinematics failed (left out)
  std::vector<long> failed_trial_indices;  ///< the first 10 of them, by trial index (its random stream)
  int batches = 0;               ///< adaptive: batches of `batch_size` trials; fixed: 1
  long batch_size = 0;
  bool stabilised = true;        ///< adaptive: the JCGM 101 7.9 criterion was met before max_trials
  /// Adaptive: per coordinate, JCGM 101 7.9's numerical tolerance delta of the last check and the
  /// largest 2 s of its four batch averages (mean, u, interval ends) then [mm]; zero for fixed trials.
  std::array<double, 3> numerical_tolerance{}, achieved_two_s{};
  Eigen::Vector3d estimate = Eigen::Vector3d::Zero();   ///< the nominal Q [mm]; under load Q + its deflection
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();       ///< average of the trials' Q [mm]
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero(); ///< [mm^2]
  std::array<double, 3> low{}, high{};  ///< probabilistically symmetric coverage interval [mm] (JCGM 101 7.7)
};

/// Monte Carlo at the end point Q [mm] for a model (JCGM 101): the nominal rod lengths come from
/// the inverse kinematics of the nominal machine. Each trial draws the input errors x, builds the
/// perturbed machine theta = D x (`perturbed_geometry`, `joint_lengths_of_commanded`: exact, since every
/// input acts linearly on theta) and takes its exact forward kinematics from the nominal pose.
/// Inputs correlated with another input (a nonzero off-diagonal of U_x) are drawn jointly normal,
/// N(0, U_x) restricted to them (JCGM 101 6.4.8), from the eigendecomposition V Lambda V^T (a
/// positive semi-definite block allowed); every other input independently from its own
/// distribution (`Input::distribution`, `Input::scale`). The results are the same for any thread
/// count (each trial has its own random stream, reductions are in order). With
/// `options.load`, each trial's end point is then deflected under its drawn springs and loads.
TRICEPT_INLINE MonteCarloResult monte_carlo_point(const ErrorModel& model, const Eigen::Vector3d& Q,
                                                  const MonteCarloOptions& options = {});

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

#if !defined(TRICEPT_COMPILED)
#include "tricept/uncertainty/monte_carlo.txx"
#endif
