#pragma once
/// \file
/// Compass search (Kolda, Lewis, Torczon 2003): the derivative-free local minimiser that the
/// sweep (over ray angles, then over end points) and the rod ranges use. Each iteration tries
/// x +- step_k e_k along every axis k, in that order, moves to the best candidate that lowers the
/// objective, and halves every step when none does.

#include <limits>

#include <Eigen/Core>

namespace tricept {

/// Minimises `objective(x, payload)` from x, whose value is h (and whose payload, what the
/// objective reports beside the value, e.g. a pose, is `payload`), until every step is at most
/// `tolerance`, `max_iterations` have run, or `keep_going()` turns false. `clamp(x)` maps each
/// candidate into the domain (the identity where there is none). On return x, h and payload
/// are the best point found. Payload must be default-constructible; each candidate starts from
/// a default payload.
template <int N, class Payload, class Objective, class Clamp, class KeepGoing>
void compass_search(Eigen::Matrix<double, N, 1>& x, double& h, Payload& payload, Eigen::Matrix<double, N, 1> step,
                    double tolerance, int max_iterations, Objective&& objective, Clamp&& clamp, KeepGoing&& keep_going) {
  using Vec = Eigen::Matrix<double, N, 1>;
  for (int it = 0; it < max_iterations && step.maxCoeff() > tolerance && keep_going(); ++it) {
    double h_best = h;
    Vec x_best = x;
    Payload payload_best = payload;
    for (int k = 0; k < 2 * N; ++k) {
      Vec c = x;
      c[k / 2] += k % 2 == 0 ? step[k / 2] : -step[k / 2];
      c = clamp(c);
      Payload pc{};
      const double hc = objective(c, pc);
      if (hc < h_best) {
        h_best = hc;
        x_best = c;
        payload_best = pc;
      }
    }
    if (h_best < h) {
      h = h_best;
      x = x_best;
      payload = payload_best;
    } else {
      step *= 0.5;
    }
  }
}

/// No domain: the identity clamp of `compass_search`.
struct Unbounded {
  template <class V>
  const V& operator()(const V& x) const noexcept {
    return x;
  }
};

/// The box [lo, hi]: each candidate clamped into it.
struct ClampToBox {
  Eigen::Vector3d lo, hi;
  Eigen::Vector3d operator()(const Eigen::Vector3d& x) const { return x.cwiseMax(lo).cwiseMin(hi); }
};

}  // namespace tricept
