#pragma once
/// \file
/// Definitions of `tricept/acceptance/iso9283.hpp`.

#include <algorithm>
#include <cmath>
#include <numbers>

#include <Eigen/Eigenvalues>

#include "tricept/acceptance/iso9283.hpp"
#include "tricept/autodiff/full_sensitivity.hpp"
#include "tricept/kinematics/forward.hpp"
#include "tricept/kinematics/inverse.hpp"
#include "tricept/model/parameters.hpp"
#include "tricept/support/parallel.hpp"
#include "tricept/uncertainty/input_sampler.hpp"

namespace tricept {

TRICEPT_INLINE IsoPoseFigures iso9283_pose_figures(const std::vector<Eigen::Vector3d>& x, const Eigen::Vector3d& commanded) {
  IsoPoseFigures f;
  const double n = static_cast<double>(x.size());
  // The mean about the first point (shifted data: exact when all points coincide, so that a
  // machine without per-move errors has RP = 0 exactly, and no cancellation at 700 mm).
  Eigen::Vector3d shift = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& p : x) shift += p - x.front();
  const Eigen::Vector3d mean = x.front() + shift / n;
  f.AP = mean - commanded;
  f.AP_P = f.AP.norm();
  std::vector<double> l;
  for (const Eigen::Vector3d& p : x) l.push_back((p - mean).norm());
  double l_shift = 0.0;
  for (double v : l) l_shift += v - l.front();
  f.l_bar = l.front() + l_shift / n;
  double ss = 0.0;
  for (double v : l) ss += (v - f.l_bar) * (v - f.l_bar);
  f.S_l = std::sqrt(ss / (n - 1.0));
  f.RP = f.l_bar + 3.0 * f.S_l;
  return f;
}

TRICEPT_INLINE IsoDistanceFigures iso9283_distance_figures(const std::vector<Eigen::Vector3d>& xa, const std::vector<Eigen::Vector3d>& xb,
                                                           const Eigen::Vector3d& ca, const Eigen::Vector3d& cb) {
  IsoDistanceFigures f;
  const std::size_t n = std::min(xa.size(), xb.size());
  f.D_c = (ca - cb).norm();
  std::vector<double> D;
  for (std::size_t j = 0; j < n; ++j) D.push_back((xa[j] - xb[j]).norm());
  double shift = 0.0;  // about the first distance, as the poses' mean
  for (double d : D) shift += d - D.front();
  const double mean = D.front() + shift / static_cast<double>(n);
  double ss = 0.0;
  for (double d : D) ss += (d - mean) * (d - mean);
  f.AD = mean - f.D_c;
  f.S_D = std::sqrt(ss / (static_cast<double>(n) - 1.0));
  f.RD = 3.0 * f.S_D;
  return f;
}

TRICEPT_INLINE double expected_norm_of_gaussian(const Eigen::Matrix3d& C) {
  const Eigen::Vector3d lambda = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(0.5 * (C + C.transpose())).eigenvalues().cwiseMax(0.0);
  const double scale = lambda.maxCoeff();
  if (!(scale > 0.0)) return 0.0;
  const Eigen::Vector3d mu = lambda / scale;  // E|y| scales as sqrt(scale)
  // g(u) = 2 (1 - prod (1 + 2 mu_i u^2)^(-1/2)) / u^2, finite at 0 (2 sum mu), ~ 2 / u^2 at infinity.
  const auto g = [&](double u) {
    const double u2 = u * u;
    if (u2 < 1e-300) return 2.0 * mu.sum();
    double log_p = 0.0;
    for (int i = 0; i < 3; ++i) log_p -= 0.5 * std::log1p(2.0 * mu[i] * u2);
    return -2.0 * std::expm1(log_p) / u2;
  };
  // u = e^x: the trapezoidal rule on the real line, exponentially convergent for an integrand
  // analytic in the strip |Im x| < pi/2 (g's branch points sit at Im x = pi/2) that decays like
  // e^(-|x|) at both ends: step 0.1 errs by about exp(-2 pi (pi/2) / 0.1) = 1e-43, and the tails
  // beyond |x| = 40 hold 2 e^-40 of an integral of order 1 (mu is scaled to a largest of 1).
  constexpr double kStep = 0.1, kEnd = 40.0;
  double integral = 0.0;
  for (double x = -kEnd; x <= kEnd + 0.5 * kStep; x += kStep) {
    const double u = std::exp(x);
    integral += g(u) * u;
  }
  integral *= kStep;
  return std::sqrt(scale) * integral / (2.0 * std::sqrt(std::numbers::pi));
}

namespace detail {

inline IsoSpread spread_of(std::vector<double> v) {
  IsoSpread s;
  if (v.empty()) return s;
  std::sort(v.begin(), v.end());
  for (double x : v) s.mean += x;
  s.mean /= static_cast<double>(v.size());
  s.median = sorted_quantile(v, 0.5);
  s.p95 = sorted_quantile(v, 0.95);
  s.low = sorted_quantile(v, 0.025);
  s.high = sorted_quantile(v, 0.975);
  return s;
}

}  // namespace detail

TRICEPT_INLINE Iso9283Prediction iso9283_predict(const ErrorModel& fixed, const std::vector<InputDistribution>& fixed_distributions,
                                                 const ErrorModel& per_move, const std::vector<InputDistribution>& move_distributions,
                                                 const std::array<Eigen::Vector3d, kIsoPoses>& P, const Iso9283PredictionOptions& options) {
  Iso9283Prediction out;
  const Geometry<double>& nominal = fixed.geometry;
  if (options.cycles < 2 || options.machines < 1 || static_cast<int>(fixed_distributions.size()) != fixed.size() ||
      static_cast<int>(move_distributions.size()) != per_move.size())
    return out;
  std::array<Pose<double>, kIsoPoses> start;
  const int n = options.cycles;
  // The commanded lengths of each pose, and the linear values there.
  for (int k = 0; k < kIsoPoses; ++k) {
    const InverseResult<double> ik = inverse_kinematics(nominal, P[static_cast<std::size_t>(k)]);
    if (!has_pose(ik.status)) {
      out.status = ik.status;
      return out;
    }
    out.commanded_lengths[static_cast<std::size_t>(k)] = ik.commanded;
    start[static_cast<std::size_t>(k)] = ik.pose;
    const FullSensitivity s = full_sensitivity(nominal, ik.trig, ik.pose.z, ik.rods);
    if (s.status != Status::ok) {
      out.status = s.status;
      return out;
    }
    const Eigen::Matrix3d C_fixed = fixed.size() > 0 ? Eigen::Matrix3d(s.J_Q_theta * fixed.directions() * fixed.U_x *
                                                                       (s.J_Q_theta * fixed.directions()).transpose())
                                                     : Eigen::Matrix3d::Zero();
    const Eigen::Matrix3d C_move = per_move.size() > 0 ? Eigen::Matrix3d(s.J_Q_theta * per_move.directions() * per_move.U_x *
                                                                         (s.J_Q_theta * per_move.directions()).transpose())
                                                       : Eigen::Matrix3d::Zero();
    out.AP_P_linear[static_cast<std::size_t>(k)] = expected_norm_of_gaussian(C_fixed + C_move / n);
    const Eigen::Matrix3d C_l = C_move * (n - 1.0) / n;
    const double El = expected_norm_of_gaussian(C_l);
    out.RP_linear[static_cast<std::size_t>(k)] = El + 3.0 * std::sqrt(std::max(C_l.trace() - El * El, 0.0));
  }
  const detail::InputSampler fixed_sampler(fixed, fixed_distributions), move_sampler(per_move, move_distributions);
  const auto D = fixed.directions();
  const auto D_move = per_move.directions();
  const int M = options.machines;
  std::vector<std::array<IsoPoseFigures, kIsoPoses>> figures(static_cast<std::size_t>(M));
  std::vector<IsoDistanceFigures> distances(static_cast<std::size_t>(M));
  std::vector<char> failed(static_cast<std::size_t>(M), 0);
  parallel_for(M, options.threads, [&](int m) {
    // One stream a machine: its inputs first, then its moves in the order of the test (cycle by
    // cycle, P1 to P5), so the numbers do not depend on the thread that runs it.
    TrialRng rng(options.seed, static_cast<std::uint64_t>(m));
    const ParameterVector<double> theta_machine = fixed.size() > 0 ? ParameterVector<double>(D * fixed_sampler.draw_inputs(rng))
                                                                    : ParameterVector<double>(ParameterVector<double>::Zero());
    std::array<std::vector<Eigen::Vector3d>, kIsoPoses> x;
    for (int j = 0; j < n; ++j)
      for (int k = 0; k < kIsoPoses; ++k) {
        ParameterVector<double> theta = theta_machine;
        if (per_move.size() > 0) theta += D_move * move_sampler.draw_inputs(rng);
        const Geometry<double> g = perturbed_geometry(nominal, theta);
        const ForwardResult<double> fk = forward_kinematics(g, joint_lengths_of_commanded(g, out.commanded_lengths[static_cast<std::size_t>(k)]),
                                                            start[static_cast<std::size_t>(k)]);
        if (!has_pose(fk.status)) {
          failed[static_cast<std::size_t>(m)] = 1;
          return;
        }
        x[static_cast<std::size_t>(k)].push_back(fk.point);
      }
    for (int k = 0; k < kIsoPoses; ++k)
      figures[static_cast<std::size_t>(m)][static_cast<std::size_t>(k)] = iso9283_pose_figures(x[static_cast<std::size_t>(k)], P[static_cast<std::size_t>(k)]);
    distances[static_cast<std::size_t>(m)] =
        iso9283_distance_figures(x[static_cast<std::size_t>(options.distance_a)], x[static_cast<std::size_t>(options.distance_b)],
                                 P[static_cast<std::size_t>(options.distance_a)], P[static_cast<std::size_t>(options.distance_b)]);
  }, options.cancel);
  if (options.cancel && options.cancel->load()) {
    out.status = Status::cancelled;
    return out;
  }
  for (char f : failed) out.failed += f;
  for (int k = 0; k < kIsoPoses; ++k) {
    std::vector<double> ap, rp;
    Eigen::Vector3d sum = Eigen::Vector3d::Zero(), sum2 = Eigen::Vector3d::Zero();
    long used = 0;
    for (int m = 0; m < M; ++m) {
      if (failed[static_cast<std::size_t>(m)]) continue;
      const IsoPoseFigures& f = figures[static_cast<std::size_t>(m)][static_cast<std::size_t>(k)];
      ap.push_back(f.AP_P);
      rp.push_back(f.RP);
      sum += f.AP;
      sum2 += f.AP.cwiseProduct(f.AP);
      ++used;
    }
    out.AP_P[static_cast<std::size_t>(k)] = detail::spread_of(ap);
    out.RP[static_cast<std::size_t>(k)] = detail::spread_of(rp);
    if (used > 0) {
      out.AP_mean[static_cast<std::size_t>(k)] = sum / static_cast<double>(used);
      const Eigen::Vector3d var = (sum2 - sum.cwiseProduct(sum) / static_cast<double>(used)) / std::max(1.0, static_cast<double>(used - 1));
      out.AP_sd[static_cast<std::size_t>(k)] = var.cwiseMax(0.0).cwiseSqrt();
    }
  }
  std::vector<double> ad, rd;
  for (int m = 0; m < M; ++m)
    if (!failed[static_cast<std::size_t>(m)]) ad.push_back(distances[static_cast<std::size_t>(m)].AD), rd.push_back(distances[static_cast<std::size_t>(m)].RD);
  out.AD = detail::spread_of(ad);
  out.RD = detail::spread_of(rd);
  out.status = out.failed > 0 ? Status::not_converged : Status::ok;
  return out;
}

}  // namespace tricept
