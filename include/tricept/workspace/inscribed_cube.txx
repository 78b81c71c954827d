#pragma once
/// \file
/// Definitions of `tricept/workspace/inscribed_cube.hpp`: included by that header in header-only mode,
/// compiled once into `tricept::compiled` otherwise (`tricept/support/compiled.hpp`).

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <limits>

#include "tricept/kinematics/forward.hpp"
#include "tricept/kinematics/inverse.hpp"
#include "tricept/kinematics/joints.hpp"
#include "tricept/support/compass.hpp"
#include "tricept/workspace/inscribed_cube.hpp"

namespace tricept {

TRICEPT_INLINE RodRanges rod_ranges_over_cube(const Geometry<double>& geometry, const Cube& cube,
                                              const RodRangeOptions& options) noexcept {
  RodRanges out;
  if (!(cube.side >= 0.0) || !cube.center.allFinite() || options.grid < 2) return out;
  const Eigen::Vector3d lo = cube.lower(), hi = cube.upper();
  Status failure = Status::ok;
  // Objective of task t < 6: rod t / 2, minimised (t even) or maximised (t odd); of task 6 + k,
  // for a limited joint kind k (base, platform, central), its smallest tilt cosine (the largest
  // tilt over the cube), minimised.
  constexpr int kTasks = 2 * kRodCount + 3;
  const auto task_wanted = [&](int t) {
    return t < 2 * kRodCount || geometry.joint_limits.cos_max_tilt[static_cast<std::size_t>(t - 2 * kRodCount)] > -2.0;
  };
  InverseResult<double> last;
  JointCosines last_cosines;  // of `last`, computed once a point for a machine with joint limits
  const bool limited = geometry.joint_limits.any();
  const auto task_value = [&](int t) {
    if (t < 2 * kRodCount) return t % 2 == 0 ? last.rods[t / 2] : -last.rods[t / 2];
    const JointCosines& c = last_cosines;
    switch (t - 2 * kRodCount) {
      case 0: return std::min({c.base[0], c.base[1], c.base[2]});
      case 1: return std::min({c.platform[0], c.platform[1], c.platform[2]});
      default: return c.central;
    }
  };
  const auto pose_at = [&](const Eigen::Vector3d& Q) {
    ++out.evaluations;
    last = inverse_kinematics_lengths(geometry, Q);
    if (!has_pose(last.status)) {
      failure = last.status;
      out.failed_at = Q;
      return false;
    }
    if (limited) last_cosines = joint_cosines(geometry, last.trig, last.pose.z, last.rods);
    return true;
  };
  std::array<double, kTasks> best;
  std::array<Eigen::Vector3d, kTasks> best_at, best_corner_at;
  best.fill(std::numeric_limits<double>::infinity());
  std::array<double, kTasks> corner_best;
  corner_best.fill(std::numeric_limits<double>::infinity());
  const int n = options.grid;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int k = 0; k < n; ++k) {
        const Eigen::Vector3d Q = lo + (hi - lo).cwiseProduct(Eigen::Vector3d(i, j, k) / (n - 1));
        if (!pose_at(Q)) {
          out.status = failure;
          return out;
        }
        const bool corner = (i == 0 || i == n - 1) && (j == 0 || j == n - 1) && (k == 0 || k == n - 1);
        for (int t = 0; t < kTasks; ++t) {
          if (!task_wanted(t)) continue;
          const double h = task_value(t);
          if (h < best[static_cast<std::size_t>(t)]) { best[static_cast<std::size_t>(t)] = h; best_at[static_cast<std::size_t>(t)] = Q; }
          if (corner && h < corner_best[static_cast<std::size_t>(t)]) {
            corner_best[static_cast<std::size_t>(t)] = h;
            best_corner_at[static_cast<std::size_t>(t)] = Q;
          }
        }
      }
  // From the grid's best point and from the best corner, a compass search along the axes
  // clamped to the cube; a point without a pose ends the search with that status.
  const auto objective = [&](int t) {
    return [&, t](const Eigen::Vector3d& Q, char&) {
      if (failure != Status::ok || !pose_at(Q)) return std::numeric_limits<double>::infinity();
      return task_value(t);
    };
  };
  for (int t = 0; t < kTasks; ++t) {
    if (!task_wanted(t)) continue;
    const std::size_t ts = static_cast<std::size_t>(t);
    double task_best = std::numeric_limits<double>::infinity();
    Eigen::Vector3d task_at = best_at[ts];
    for (const Eigen::Vector3d& start : {best_at[ts], best_corner_at[ts]}) {
      Eigen::Vector3d Q = start;
      char unused = 0;
      double h = objective(t)(Q, unused);
      compass_search(Q, h, unused, Eigen::Vector3d::Constant(cube.side / (n - 1)).eval(), options.tolerance_mm,
                     std::numeric_limits<int>::max(), objective(t), ClampToBox{lo, hi}, [&] { return failure == Status::ok; });
      if (failure != Status::ok) {
        out.status = failure;
        return out;
      }
      if (h < task_best) { task_best = h; task_at = Q; }
    }
    if (t >= 2 * kRodCount) {
      out.max_tilt[ts - 2 * kRodCount] = tilt_of_cosine(task_best);
      out.argmax_tilt[ts - 2 * kRodCount] = task_at;
    } else if (t % 2 == 0) { out.min[ts / 2] = task_best; out.argmin[ts / 2] = task_at; }
    else { out.max[ts / 2] = -task_best; out.argmax[ts / 2] = task_at; }
  }
  out.status = Status::ok;
  return out;
}

TRICEPT_INLINE double stroke_margin(const Geometry<double>& geometry, const RodRanges& rods, int* rod,
                                    bool* at_max) noexcept {
  double margin = std::numeric_limits<double>::infinity();
  for (int i = 0; i < kRodCount; ++i) {
    const double low = rods.min[i] - geometry.stroke_min, high = geometry.stroke_max - rods.max[i];
    if (low < margin) { margin = low; if (rod) *rod = i; if (at_max) *at_max = false; }
    if (high < margin) { margin = high; if (rod) *rod = i; if (at_max) *at_max = true; }
  }
  return margin;
}



TRICEPT_INLINE InscribedCube largest_inscribed_cube(const Geometry<double>& geometry,
                                                    const InscribedCubeOptions& options) noexcept {
  InscribedCube out;
  const double mid = 0.5 * (geometry.stroke_min + geometry.stroke_max);
  const ForwardResult<double> fk = forward_kinematics(geometry, Eigen::Vector3d(mid, mid, mid));
  if (fk.status != Status::ok) {
    out.status = Status::unreachable;
    return out;
  }
  const double m = options.min_margin_mm;
  const auto feasible = [&](const Eigen::Vector3d& c, double s) {
    // The corners first, computed as rod_ranges_over_cube's grid computes them: the grid's
    // extremes are at least as far out as its corners' values (and the margins below are
    // rod_stroke_margin's own expressions, monotone in the length), so a corner with a margin
    // below m (or without a pose) makes the full test fail too.
    const Cube cube{c, s};
    const Eigen::Vector3d lo = cube.lower(), hi = cube.upper();
    const double last = options.rods.grid - 1;
    for (int k = 0; k < 8; ++k) {
      const Eigen::Vector3d ijk((k & 1) ? last : 0.0, (k & 2) ? last : 0.0, (k & 4) ? last : 0.0);
      const Eigen::Vector3d Q = lo + (hi - lo).cwiseProduct(ijk / last);
      ++out.evaluations;
      const InverseResult<double> ik = inverse_kinematics_lengths(geometry, Q);
      if (!has_pose(ik.status) || ik.joint.joint != Joint::none) return false;
      for (int i = 0; i < kRodCount; ++i)
        if (!(ik.rods[i] - geometry.stroke_min >= m && geometry.stroke_max - ik.rods[i] >= m)) return false;
    }
    const RodRanges r = rod_ranges_over_cube(geometry, cube, options.rods);
    out.evaluations += r.evaluations;
    return r.status == Status::ok && stroke_margin(geometry, r) >= m && joint_margin(geometry, r) >= 0.0;
  };
  // The largest side at centre c, or -1 when it is not above `at_least` (one check decides that,
  // so most candidates of the pattern search cost a single feasibility test).
  const auto largest_side = [&](const Eigen::Vector3d& c, double at_least) {
    if (!feasible(c, at_least)) return -1.0;
    double a = at_least, b = std::max(2.0 * at_least, 0.1 * (geometry.stroke_max - geometry.stroke_min));
    while (feasible(c, b) && b < 1e9) { a = b; b *= 2.0; }
    while (b - a > options.side_tolerance_mm) {
      const double m = 0.5 * (a + b);
      (feasible(c, m) ? a : b) = m;
    }
    return a;
  };
  const auto cancelled = [&] { return options.cancel != nullptr && options.cancel->load(std::memory_order_relaxed); };
  Eigen::Vector3d c = fk.point;
  double s = std::max(largest_side(c, 0.0), 0.0);
  std::array<Eigen::Vector3d, 14> dirs;
  for (int k = 0; k < 6; ++k) {
    dirs[k] = Eigen::Vector3d::Zero();
    dirs[k][k / 2] = k % 2 == 0 ? 1.0 : -1.0;
  }
  for (int k = 0; k < 8; ++k)
    dirs[6 + k] = Eigen::Vector3d(k & 1 ? 1 : -1, k & 2 ? 1 : -1, k & 4 ? 1 : -1) / std::sqrt(3.0);
  for (double step = std::max(0.25 * s, 1.0); step > options.center_tolerance_mm;) {
    double s_new = s;
    Eigen::Vector3d c_new = c;
    for (const Eigen::Vector3d& d : dirs) {
      if (cancelled()) {
        out.status = Status::cancelled;
        return out;
      }
      const Eigen::Vector3d cand = c + step * d;
      const double sc = largest_side(cand, s_new + options.side_tolerance_mm);
      if (sc > s_new) { s_new = sc; c_new = cand; }
    }
    if (s_new > s) { s = s_new; c = c_new; } else { step *= 0.5; }
  }
  out.cube = Cube{c, s};
  out.rods = rod_ranges_over_cube(geometry, out.cube, options.rods);
  out.evaluations += out.rods.evaluations;
  out.margin = stroke_margin(geometry, out.rods);
  out.status = out.rods.status;
  return out;
}

}  // namespace tricept
