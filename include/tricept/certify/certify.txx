#pragma once
/// \file
/// Definitions of `tricept/certify/certify.hpp`: the interval evaluation and the branch and
/// bound. Included by that header in header-only mode, compiled once by src/lib/certify.cpp
/// otherwise.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "tricept/certify/context.hpp"
#include "tricept/support/parallel.hpp"

namespace tricept {
namespace detail {

TRICEPT_INLINE CertifyQuantities<double> CertifyContext::at(const Eigen::Vector3d& Q) const {
  return full ? certify_quantities(model, geometry_d, Q) : certify_quantities(design, geometry_d, U_x, Q);
}
TRICEPT_INLINE BoxEnclosure CertifyContext::over(const Box& box) const {
  if (!full) return enclose(design, geometry_j, geometry_jj, U_x, box);
  return enclose_with(
      [&](const auto& Q, CertifyMidpoint* midpoint) {
        using S = typename std::decay_t<decltype(Q)>::Scalar;
        if constexpr (std::is_same_v<S, IntervalJet>) {
          return certify_quantities(model, geometry_j, Q, midpoint);
        } else {
          return certify_quantities(model, geometry_jj, Q, midpoint);
        }
      },
      box);
}

/// The axis to bisect a box along: the widest, or with `options.smart_split` the one whose
/// half-width times the width of the open targets' gradient enclosures (each over its tolerance)
/// is largest, the axis that contributes most to the overestimate of their mean-value forms.
inline int split_axis(const BoxWork& w, const std::vector<TargetState>& targets, const CertifyOptions& options) {
  const std::size_t T = targets.size();
  const Eigen::Vector3d width = w.box.hi - w.box.lo;
  Eigen::Vector3d score = width;
  if (options.smart_split) {
    score.setZero();
    for (std::size_t ti = 0; ti < T; ++ti) {
      const TargetState& t = targets[ti];
      if (!t.open(w.upper[ti])) continue;
      const auto add = [&](int q, double scale) {
        for (int k = 0; k < 3; ++k) {
          const double g = w.enclosure.gradient[static_cast<std::size_t>(q)][static_cast<std::size_t>(k)].width();
          score[k] += std::isfinite(g) ? g * width[k] * scale : width[k] * 1e300;
        }
      };
      if (t.target.quantity >= 0) {
        add(t.target.quantity, 1.0 / t.tolerance);
      } else {
        for (int e = 0; e < 6; ++e) add(kCertifyUyOffset + e, 1.0 / t.tolerance);
      }
    }
    if (!(score.maxCoeff() > 0.0) || !score.allFinite()) score = width;
  }
  int axis = 0;
  for (int k = 1; k < 3; ++k)
    if (score[k] > score[axis]) axis = k;
  return axis;
}

/// Breadth-first branch and bound of all targets at once: every box is enclosed once for all of
/// them, and bisected while some target's upper bound over it exceeds that target's attained
/// value by more than its tolerance. A box given up for a target has its upper bound recorded, so
/// the certified bound is max(attained, the largest recorded) <= attained + tolerance. The boxes
/// of a level are enclosed in parallel and merged in order: the result is the same for any
/// thread count.
inline long bound_targets(const CertifyContext& ctx, const Box& cube, std::vector<TargetState>& targets,
                          const CertifyOptions& options, bool& complete) {
  const std::size_t T = targets.size();
  for (int k = 0; k < 8; ++k) {
    const Eigen::Vector3d c = cube.corner({(k & 1) != 0, (k & 2) != 0, (k & 4) != 0});
    const CertifyQuantities<double> v = ctx.at(c);
    for (TargetState& t : targets) {
      const double x = point_value(t.target, v);
      if (x > t.attained) {
        t.attained = x;
        t.where = c;
      }
    }
  }
  std::vector<Box> level{cube};
  long boxes = 0;
  complete = false;
  while (!level.empty()) {
    if (cancelled(options.cancel)) return boxes;
    if (boxes + static_cast<long>(level.size()) > options.max_boxes) break;
    // Which targets are open, with the attained values known before this level.
    const std::vector<TargetState> open_at_start = targets;
    std::vector<BoxWork> work(level.size());
    parallel_for(static_cast<int>(level.size()), options.threads, [&](int i) {
      BoxWork& w = work[static_cast<std::size_t>(i)];
      w.box = level[static_cast<std::size_t>(i)];
      w.enclosure = ctx.over(w.box);
      // Each target's upper bound over the box, once (lambda_max's costs 17 eigenvalue
      // certificates): the corners below, the merge and the split axis use it.
      w.upper.resize(T);
      for (std::size_t t = 0; t < T; ++t) w.upper[t] = upper_bound(targets[t].target, w.enclosure);
      w.points.emplace_back(w.box.mid(), ctx.at(w.box.mid()));
      // The corners the open targets grow towards (the extrema of U_y sit on the cube's faces,
      // edges and corners), each once.
      unsigned char done = 0;
      for (std::size_t t = 0; t < T; ++t) {
        const BoundTarget& g = targets[t].target;
        if (g.quantity < 0 || !open_at_start[t].open(w.upper[t])) continue;
        std::array<bool, 3> side = w.enclosure.grows_towards_upper[static_cast<std::size_t>(g.quantity)];
        if (!g.maximum)
          for (bool& b : side) b = !b;
        const int bit = (side[0] ? 1 : 0) | (side[1] ? 2 : 0) | (side[2] ? 4 : 0);
        if (done & (1u << bit)) continue;
        done = static_cast<unsigned char>(done | (1u << bit));
        const Eigen::Vector3d c = w.box.corner(side);
        w.points.emplace_back(c, ctx.at(c));
      }
    }, options.cancel);
    if (cancelled(options.cancel)) return boxes;
    boxes += static_cast<long>(level.size());
    for (const BoxWork& w : work)
      for (const auto& [Q, v] : w.points)
        for (TargetState& t : targets) {
          const double x = point_value(t.target, v);
          if (x > t.attained) {
            t.attained = x;
            t.where = Q;
          }
        }
    std::vector<Box> next;
    std::vector<double> open_upper(T, -std::numeric_limits<double>::infinity());
    for (const BoxWork& w : work) {
      bool open = false;
      for (std::size_t ti = 0; ti < T; ++ti) {
        TargetState& t = targets[ti];
        const double u = w.upper[ti];
        if (t.open(u)) {
          open = true;
          ++t.boxes;
          open_upper[ti] = std::max(open_upper[ti], u);
        } else {
          t.discarded = std::max(t.discarded, u);
        }
      }
      if (!open) continue;
      const int axis = split_axis(w, targets, options);
      Box a = w.box, b = w.box;
      a.hi[axis] = b.lo[axis] = w.box.mid()[axis];
      next.push_back(a);
      next.push_back(b);
    }
    level.swap(next);
    if (options.progress) {
      // The largest gap still open as a fraction of its range (lambda_max's in lambda_max).
      double worst = 0.0;
      for (std::size_t ti = 0; ti < T; ++ti) {
        const TargetState& t = targets[ti];
        const double bound = std::max({t.attained, t.discarded, open_upper[ti]});
        const double range = options.tolerance > 0.0 ? t.tolerance / options.tolerance : 1.0;
        if (std::isfinite(bound) && range > 0.0) worst = std::max(worst, (bound - t.attained) / range);
        else if (!std::isfinite(bound)) worst = std::numeric_limits<double>::infinity();
      }
      options.progress(boxes, worst);
    }
  }
  if (level.empty()) {
    complete = true;
    return boxes;
  }
  // Out of boxes: the remaining ones keep their (loose) upper bounds.
  for (const Box& box : level) {
    const BoxEnclosure e = ctx.over(box);
    for (TargetState& t : targets) t.discarded = std::max(t.discarded, upper_bound(t.target, e));
  }
  return boxes;
}

/// The premise subdivision: every box decided, or a failing point.
inline PremiseCertificate certify_premises(const CertifyContext& ctx, const Box& cube, const CertifyOptions& options) {
  PremiseCertificate out;
  const CertifyQuantities<double> centre = ctx.at(cube.mid());
  const double sign_w = centre[kCertifyDetW] >= 0.0 ? 1.0 : -1.0;  // det W_3x3, or det J_f_pose
  const double sign_f = centre[kCertifyDetF] >= 0.0 ? 1.0 : -1.0;
  static const char* const names[6] = {"w^2 (reach)", "v^2 (reach)", "h^2 (beta determined)", "d^2 (alpha determined)",
                                       "det W_3x3 (singular rod equations)", "det F (singular eq. 1)"};
  const auto failing = [&](const CertifyQuantities<double>& v) {
    for (int i = 0; i < 4; ++i)
      if (!(v[static_cast<std::size_t>(kCertifySquaresOffset + i)] > 0.0)) return i;
    if (!(sign_w * v[kCertifyDetW] > 0.0)) return 4;
    if (!(sign_f * v[kCertifyDetF] > 0.0)) return 5;
    return -1;
  };
  if (const int f = failing(centre); f >= 0) {
    out.where = cube.mid();
    out.what = names[f];
    out.violated = true;
    return out;
  }
  std::vector<std::pair<Box, int>> stack{{cube, 0}};
  const double min_side = (cube.hi - cube.lo).maxCoeff() / std::ldexp(1.0, options.premise_depth);
  while (!stack.empty()) {
    if (cancelled(options.cancel)) return out;
    const auto [box, depth] = stack.back();
    stack.pop_back();
    const BoxEnclosure e = ctx.over(box);
    ++out.boxes;
    int undecided = -1;
    for (int i = 0; i < 4 && undecided < 0; ++i)
      if (!(e.value[static_cast<std::size_t>(kCertifySquaresOffset + i)].lo() > 0.0)) undecided = i;
    const Interval dw = e.value[kCertifyDetW], df = e.value[kCertifyDetF];
    if (undecided < 0 && !(sign_w > 0 ? dw.lo() > 0.0 : dw.hi() < 0.0)) undecided = 4;
    if (undecided < 0 && !(sign_f > 0 ? df.lo() > 0.0 : df.hi() < 0.0)) undecided = 5;
    if (undecided < 0) continue;
    const Eigen::Vector3d m = box.mid();
    if (const int f = failing(ctx.at(m)); f >= 0) {
      out.where = m;
      out.what = names[f];
      out.violated = true;
      return out;
    }
    if ((box.hi - box.lo).maxCoeff() <= min_side) {
      out.where = m;
      out.what = std::string(names[undecided]) + " undecided at the depth limit";
      return out;
    }
    int axis = 0;
    const Eigen::Vector3d w = box.hi - box.lo;
    for (int k = 1; k < 3; ++k)
      if (w[k] > w[axis]) axis = k;
    Box a = box, b = box;
    a.hi[axis] = b.lo[axis] = m[axis];
    stack.push_back({b, depth + 1});
    stack.push_back({a, depth + 1});
  }
  out.certified = true;
  return out;
}

/// The premises, then every bound, for a prepared context.
inline CertifyResult certify_with(const CertifyContext& ctx, const Cube& cube, const CertifyOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  CertifyResult result;
  if (!(cube.side > 0.0) || !(options.tolerance > 0.0)) return result;
  const Box box{cube.lower(), cube.upper()};
  result.premises = detail::certify_premises(ctx, box, options);
  result.boxes += result.premises.boxes;
  if (cancelled(options.cancel)) {
    result.status = Status::cancelled;
    return result;
  }
  if (!result.premises.certified) {
    result.status = Status::singular;
    return result;
  }
  // The range of each quantity, from a 9^3 grid, scales its tolerance (it only grows with the
  // search, so the tolerance used is the stricter one).
  std::array<double, kCertifyQuantityCount> lo, hi;
  lo.fill(std::numeric_limits<double>::infinity());
  hi.fill(-std::numeric_limits<double>::infinity());
  double lam_lo = std::numeric_limits<double>::infinity(), lam_hi = -lam_lo;
  constexpr int n = 9;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int k = 0; k < n; ++k) {
        const Eigen::Vector3d Q = box.lo + (box.hi - box.lo).cwiseProduct(Eigen::Vector3d(i, j, k) / (n - 1));
        const CertifyQuantities<double> v = ctx.at(Q);
        for (std::size_t f = 0; f < lo.size(); ++f) {
          lo[f] = std::min(lo[f], v[f]);
          hi[f] = std::max(hi[f], v[f]);
        }
        const double s = detail::largest_uncertainty_at(v);
        lam_lo = std::min(lam_lo, s * s);
        lam_hi = std::max(lam_hi, s * s);
      }
  std::vector<detail::BoundTarget> targets;
  for (int e = 0; e < 6; ++e) {
    targets.push_back({kCertifyUyOffset + e, false});
    targets.push_back({kCertifyUyOffset + e, true});
  }
  for (int i = 0; i < 3; ++i) {
    targets.push_back({kCertifyRodOffset + i, false});
    targets.push_back({kCertifyRodOffset + i, true});
  }
  targets.push_back({-1, true});
  std::vector<detail::TargetState> states;
  for (const detail::BoundTarget& target : targets) {
    const double range = target.quantity < 0 ? lam_hi - lam_lo
                                             : hi[static_cast<std::size_t>(target.quantity)] - lo[static_cast<std::size_t>(target.quantity)];
    detail::TargetState st;
    st.target = target;
    st.tolerance = options.tolerance * (range > 0.0 ? range : 1.0);
    if (target.quantity >= kCertifyRodOffset && target.quantity < kCertifyRodOffset + 3)
      st.limit = target.maximum ? ctx.geometry_d.stroke_max : -ctx.geometry_d.stroke_min;
    states.push_back(st);
  }
  bool complete = false;
  result.boxes += detail::bound_targets(ctx, box, states, options, complete);
  if (cancelled(options.cancel)) {
    result.status = Status::cancelled;
    return result;
  }
  std::vector<CertifiedBound> bounds;
  for (const detail::TargetState& st : states) {
    CertifiedBound b;
    const double sign = st.target.maximum ? 1.0 : -1.0;
    const double bound = std::max(st.attained, st.discarded);
    b.converged = complete;
    b.boxes = st.boxes;
    b.where = st.where;
    if (st.target.quantity < 0) {  // lambda_max was bounded; report square roots
      b.bound = Interval::up(std::sqrt(bound));
      b.attained = std::sqrt(st.attained);
    } else {
      b.bound = sign * bound;
      b.attained = sign * st.attained;
    }
    b.gap = std::abs(b.bound - b.attained);
    bounds.push_back(b);
  }
  for (int e = 0; e < 6; ++e) {
    result.min[static_cast<std::size_t>(e)] = bounds[static_cast<std::size_t>(2 * e)];
    result.max[static_cast<std::size_t>(e)] = bounds[static_cast<std::size_t>(2 * e + 1)];
  }
  for (int i = 0; i < 3; ++i) {
    result.rod_min[static_cast<std::size_t>(i)] = bounds[static_cast<std::size_t>(12 + 2 * i)];
    result.rod_max[static_cast<std::size_t>(i)] = bounds[static_cast<std::size_t>(13 + 2 * i)];
  }
  result.largest_uncertainty = bounds.back();
  result.in_stroke = true;
  for (int i = 0; i < 3; ++i) {
    result.in_stroke = result.in_stroke && result.rod_min[static_cast<std::size_t>(i)].bound >= ctx.geometry_d.stroke_min &&
                       result.rod_max[static_cast<std::size_t>(i)].bound <= ctx.geometry_d.stroke_max;
  }
  result.status = Status::ok;
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return result;
}

}  // namespace detail

TRICEPT_INLINE CertifyResult certify_cube(const CircularDesign& design, const Eigen::Matrix<double, 5, 5>& U_x,
                                          const Cube& cube, const CertifyOptions& options) {
  if (!has_paper_joint_angles(design)) return CertifyResult{};
  detail::CertifyContext ctx;
  ctx.design = design;
  ctx.U_x = U_x;
  ctx.set_geometry(make_geometry(design));
  return detail::certify_with(ctx, cube, options);
}

TRICEPT_INLINE CertifyResult certify_cube(const ErrorModel& model, const Cube& cube, const CertifyOptions& options) {
  detail::CertifyContext ctx;
  ctx.full = true;
  ctx.model = certify_model(model);
  ctx.set_geometry(model.geometry);
  return detail::certify_with(ctx, cube, options);
}

}  // namespace tricept
