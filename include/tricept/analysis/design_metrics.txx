#pragma once
/// \file
/// Definitions of `tricept/analysis/design_metrics.hpp`: included by that header in header-only
/// mode, compiled once into `tricept::compiled` otherwise (src/lib/design.cpp).

#include <algorithm>
#include <array>
#include <chrono>
#include <limits>
#include <utility>
#include <vector>

#include "tricept/analysis/design_metrics.hpp"
#include "tricept/batch.hpp"
#include "tricept/support/compass.hpp"

namespace tricept {
namespace detail {

/// Per-call scratch of the accuracy search: points and results of the batch kernels.
struct DesignScratch {
  std::vector<double> x, y, z;
  UncertaintyBatch out;
  void resize(std::size_t n, int inputs) {
    x.resize(n);
    y.resize(n);
    z.resize(n);
    out.resize(n, inputs);
  }
  UncertaintyBatchView view() {
    UncertaintyBatchView v;
    v.status = out.status;
    for (int i = 0; i < kRodCount; ++i) v.rods[i] = out.rods[i];
    v.in_stroke = out.in_stroke;
    for (int e = 0; e < 6; ++e) v.covariance[e] = out.covariance[e];
    for (int i = 0; i < 3; ++i) v.u[i] = out.u[i];
    v.largest = out.largest;
    v.condition = out.condition;
    v.sensitivity = out.sensitivity;
    return v;
  }
};

inline void design_uncertainty(const DesignModel& m, DesignScratch& s, std::size_t n) {
  const PointsSoA P{std::span<const double>(s.x.data(), n), std::span<const double>(s.y.data(), n),
                    std::span<const double>(s.z.data(), n)};
  UncertaintyBatchView v = s.view();
  if (m.closed_form)
    paper_uncertainty_batch(m.design, m.model.U_x.topLeftCorner<5, 5>(), P, v);
  else
    model_uncertainty_batch(m.model, P, v);
}

/// The design's cube: the largest inscribed (with `largest_cube`) and the one judged (the given
/// cube, checked within the strokes and the joint limits, else the largest); false, with
/// `out.status`, where the design fails there. `out.cube_seconds` is its time.
inline bool design_cube(const DesignModel& m, const DesignMetricOptions& options, DesignMetrics& out) {
  using clock = std::chrono::steady_clock;
  const auto seconds = [](clock::time_point a) { return std::chrono::duration<double>(clock::now() - a).count(); };
  const Geometry<double>& g = m.model.geometry;
  const auto t0 = clock::now();
  if (options.largest_cube) {
    const InscribedCube c = largest_inscribed_cube(g, options.inscribed);
    if (c.status != Status::ok) {
      out.status = c.status;
      out.cube_seconds = seconds(t0);
      return false;
    }
    out.largest = c.cube;
    out.margin = c.margin;
  }
  if (options.cube) {
    out.judged = *options.cube;
    const RodRanges r = rod_ranges_over_cube(g, out.judged, options.inscribed.rods);
    if (r.status != Status::ok) {
      out.status = r.status;
      out.cube_seconds = seconds(t0);
      return false;
    }
    out.margin = stroke_margin(g, r);
    // The given cube within the machine's joint limits too (the largest cube keeps them already).
    out.joint_margin = joint_margin(g, r);
    if (out.margin >= options.inscribed.min_margin_mm && out.joint_margin < 0.0) {
      out.status = Status::joint_limit;
      out.cube_seconds = seconds(t0);
      return false;
    }
  } else {
    out.judged = out.largest;
  }
  out.cube_seconds = seconds(t0);
  if (out.margin < options.inscribed.min_margin_mm ||
      (options.largest_cube && out.largest.side < options.abandon_below_side_mm) || !(out.judged.side > 0.0)) {
    out.status = Status::out_of_stroke;
    return false;
  }
  return true;
}

/// The accuracy over the judged cube: a grid, then compass searches from its best points of
/// sqrt(lambda_max) and of u(Q_z); false, with `out.status`, where a point has no pose.
inline bool design_accuracy(const DesignModel& m, const DesignMetricOptions& options, DesignMetrics& out) {
  using clock = std::chrono::steady_clock;
  const auto seconds = [](clock::time_point a) { return std::chrono::duration<double>(clock::now() - a).count(); };
  const auto t1 = clock::now();
  const int G = options.grid;
  const std::size_t n = static_cast<std::size_t>(G) * G * G;
  detail::DesignScratch s;
  s.resize(n, m.model.size());
  const Eigen::Vector3d lo = out.judged.lower(), hi = out.judged.upper();
  std::size_t k = 0;
  for (int i = 0; i < G; ++i)
    for (int j = 0; j < G; ++j)
      for (int l = 0; l < G; ++l, ++k) {
        const Eigen::Vector3d Q = lo + (hi - lo).cwiseProduct(Eigen::Vector3d(i, j, l) / (G - 1));
        s.x[k] = Q[0];
        s.y[k] = Q[1];
        s.z[k] = Q[2];
      }
  detail::design_uncertainty(m, s, n);
  for (k = 0; k < n; ++k) {
    const Status st = s.out.status[k];
    if (!has_pose(st)) {
      out.status = st;
      out.accuracy_seconds = seconds(t1);
      return false;
    }
  }
  // Quantity 0: sqrt(lambda_max); 1: u(Q_z). The best `starts` grid points of each.
  const std::array<const std::vector<double>*, 2> values = {&s.out.largest, &s.out.u[2]};
  std::array<double, 2> best{};
  std::array<Eigen::Vector3d, 2> best_at;
  Status failure = Status::ok;
  detail::DesignScratch one;
  one.resize(1, m.model.size());
  const auto at = [&](int q) {
    return [&, q](const Eigen::Vector3d& Q, char&) {
      if (failure != Status::ok) return std::numeric_limits<double>::infinity();
      one.x[0] = Q[0];
      one.y[0] = Q[1];
      one.z[0] = Q[2];
      detail::design_uncertainty(m, one, 1);
      const Status st = one.out.status[0];
      if (!has_pose(st)) {
        failure = st;
        return std::numeric_limits<double>::infinity();
      }
      return -(q == 0 ? one.out.largest[0] : one.out.u[2][0]);
    };
  };
  for (int q = 0; q < 2; ++q) {
    const std::vector<double>& v = *values[q];
    std::vector<std::size_t> order(n);
    for (k = 0; k < n; ++k) order[k] = k;
    const std::size_t starts = std::min<std::size_t>(static_cast<std::size_t>(options.starts), n);
    // Largest first; equal values by index, so the result does not depend on the sort.
    std::partial_sort(order.begin(), order.begin() + static_cast<std::ptrdiff_t>(starts), order.end(),
                      [&](std::size_t a, std::size_t b) { return v[a] > v[b] || (v[a] == v[b] && a < b); });
    best[q] = -std::numeric_limits<double>::infinity();
    for (std::size_t r = 0; r < starts; ++r) {
      Eigen::Vector3d Q(s.x[order[r]], s.y[order[r]], s.z[order[r]]);
      double h = -v[order[r]];
      char unused = 0;
      compass_search(Q, h, unused, Eigen::Vector3d::Constant(out.judged.side / (G - 1)).eval(), options.tolerance_mm,
                     std::numeric_limits<int>::max(), at(q), ClampToBox{lo, hi}, [&] { return failure == Status::ok; });
      if (failure != Status::ok) {
        out.status = failure;
        out.accuracy_seconds = seconds(t1);
        return false;
      }
      if (-h > best[q]) {
        best[q] = -h;
        best_at[q] = Q;
      }
    }
  }
  out.largest_sd = best[0];
  out.largest_sd_at = best_at[0];
  out.u_z = best[1];
  out.u_z_at = best_at[1];
  out.judged_accuracy = true;
  out.accuracy_seconds = seconds(t1);
  return true;
}

}  // namespace detail

TRICEPT_INLINE DesignMetrics design_metrics(const DesignModel& m, const DesignMetricOptions& options) {
  DesignMetrics out;
  const Geometry<double>& g = m.model.geometry;
  out.stroke = g.stroke_max - g.stroke_min;
  if ((m.closed_form && (!has_paper_joint_angles(m.design) || m.model.size() != kPaperInputCount)) ||
      options.grid < 2 || options.starts < 1) {
    out.status = Status::invalid_input;
    return out;
  }
  if (!detail::design_cube(m, options, out) || !detail::design_accuracy(m, options, out)) return out;
  out.status = Status::ok;
  return out;
}

}  // namespace tricept
