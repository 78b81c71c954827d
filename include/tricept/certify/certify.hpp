#pragma once
/// \file
/// Certified bounds over the cube by interval branch and bound (after Merlet's ALIAS and Tannous,
/// Caro and Goldsztejn 2014): for each element of U_y, its minimum and maximum over the cube are
/// enclosed between a certified bound (no point of the cube goes beyond it) and a value attained
/// at a point; boxes are bisected only while they can still move the bound, until the gap is at
/// most `tolerance` times the element's range. The same for the rod lengths (the stroke premise),
/// for sqrt(lambda_max(U_y)), and a subdivision that certifies the other premises on the whole
/// cube: the inverse kinematics is defined (w^2, v^2, h^2, d^2 > 0) and det W_3x3, det F exclude
/// zero (no singular pose). For the paper's model (its five inputs, closed-form eq. 20) or a full
/// error model (the autodiff IFT).

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <limits>
#include <queue>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Eigenvalues>

#include "tricept/certify/enclosure.hpp"
#include "tricept/certify/interval.hpp"
#include "tricept/kinematics/status.hpp"
#include "tricept/sweep/parallel.hpp"
#include "tricept/workspace/cube.hpp"

namespace tricept {

/// Settings of the certification.
struct CertifyOptions {
  /// Stop a bound when bound - attained <= tolerance * range, the range being the element's
  /// attained max - min over the cube (for the rods and lambda_max: of the rod or quantity).
  double tolerance = 1e-3;
  int threads = 0;                  ///< 0: all cores; the result is identical for any count
  long max_boxes = 20'000'000;      ///< boxes in all; beyond it the bounds are reported not converged
  int premise_depth = 30;           ///< the premise subdivision stops below side / 2^depth
  const std::atomic<bool>* cancel = nullptr;
};

/// One certified extremum.
struct CertifiedBound {
  /// For a maximum: no point of the cube exceeds `bound`, and `attained` is reached at `where`
  /// (bound >= attained); for a minimum the same with the inequalities reversed.
  double bound = std::numeric_limits<double>::quiet_NaN();
  double attained = std::numeric_limits<double>::quiet_NaN();
  Eigen::Vector3d where = Eigen::Vector3d::Zero();
  double gap = std::numeric_limits<double>::quiet_NaN();  ///< |bound - attained|
  long boxes = 0;          ///< boxes enclosed while this bound was still open
  bool converged = false;  ///< the gap reached the tolerance (false: out of boxes)
};

/// The premise certificate.
struct PremiseCertificate {
  /// True when every box of the subdivision has w^2, v^2, h^2, d^2 > 0 and det W_3x3, det F of
  /// one sign each: the inverse kinematics and eq. (20) are defined on the whole cube.
  bool certified = false;
  /// When not certified: a point where it failed (a violating point, or the centre of a box that
  /// could not be decided at the depth limit), and which quantity.
  Eigen::Vector3d where = Eigen::Vector3d::Zero();
  std::string what;
  bool violated = false;  ///< true: the premise fails at `where` (not only undecided)
  long boxes = 0;
};

/// Everything `certify_cube` proves.
struct CertifyResult {
  /// `ok`; `invalid_input` for joint angles other than the paper's or a cube of side <= 0;
  /// `singular` when the premises are not certified (see `premises`); `cancelled`.
  Status status = Status::invalid_input;
  PremiseCertificate premises;
  /// Per element of U_y (`kUyElements` order) [mm^2].
  std::array<CertifiedBound, 6> min, max;
  /// Rod lengths A_0, A_1, A_-1 [mm]: the stroke premise holds when min.bound >= stroke_min and
  /// max.bound <= stroke_max.
  std::array<CertifiedBound, 3> rod_min, rod_max;
  bool in_stroke = false;
  /// sqrt(lambda_max(U_y)) [mm], the largest standard uncertainty: its maximum over the cube.
  CertifiedBound largest_uncertainty;
  long boxes = 0;
  double seconds = 0.0;
};

namespace detail {

/// What a bound maximises over a box: an upper bound, and attained values at points.
struct BoundTarget {
  int quantity = 0;           ///< index in the quantity vector, or -1 for sqrt(lambda_max)
  bool maximum = true;
};

/// An upper bound of lambda_max over all U in the interval matrix (elements `u`, kUyElements
/// order): Weyl's inequality around the midpoint matrix C, lambda_max(U) <= lambda_max(C) + r
/// with r the largest row sum of the radii, and lambda_max(C) < t certified by the positive
/// definiteness of t I - C (its leading principal minors in interval arithmetic).
inline double lambda_max_upper(const std::array<Interval, 6>& u) noexcept {
  Eigen::Matrix3d C, radius;
  for (int e = 0; e < 6; ++e) {
    const int k = e < 3 ? 0 : e < 5 ? 1 : 2;
    const int l = e < 3 ? e : e < 5 ? e - 2 : 2;
    const Interval& x = u[static_cast<std::size_t>(e)];
    if (!x.valid()) return std::numeric_limits<double>::infinity();
    const double c = x.mid();
    C(k, l) = C(l, k) = c;
    radius(k, l) = radius(l, k) = Interval::up(std::max(Interval::up(x.hi() - c), Interval::up(c - x.lo())));
  }
  double r = 0.0;
  for (int k = 0; k < 3; ++k) r = std::max(r, (Interval(radius(k, 0)) + Interval(radius(k, 1)) + Interval(radius(k, 2))).hi());
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig;
  eig.computeDirect(C, Eigen::EigenvaluesOnly);
  const double scale = C.cwiseAbs().maxCoeff();
  double margin = 1e-13 * scale + std::numeric_limits<double>::denorm_min();
  for (int attempt = 0; attempt < 8; ++attempt, margin *= 16.0) {
    const Interval t(eig.eigenvalues()[2] + margin);
    const Interval a = t - Interval(C(0, 0)), b = t - Interval(C(1, 1)), c = t - Interval(C(2, 2));
    const Interval p = -Interval(C(0, 1)), q = -Interval(C(0, 2)), s = -Interval(C(1, 2));
    const Interval m1 = a;
    const Interval m2 = a * b - p * p;
    const Interval m3 = a * (b * c - s * s) - p * (p * c - s * q) + q * (p * s - b * q);
    if (m1.lo() > 0.0 && m2.lo() > 0.0 && m3.lo() > 0.0) return (t + Interval(r)).hi();
  }
  return std::numeric_limits<double>::infinity();
}

/// sqrt(lambda_max) at a point (floating point: the attained value).
inline double largest_uncertainty_at(const CertifyQuantities<double>& v) noexcept {
  Eigen::Matrix3d U;
  for (int e = 0; e < 6; ++e) {
    const int k = e < 3 ? 0 : e < 5 ? 1 : 2;
    const int l = e < 3 ? e : e < 5 ? e - 2 : 2;
    U(k, l) = U(l, k) = v[static_cast<std::size_t>(e)];
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig;
  eig.computeDirect(U, Eigen::EigenvaluesOnly);
  return std::sqrt(std::max(eig.eigenvalues()[2], 0.0));
}

/// Everything a bound needs about the machine, shared read-only by the tasks: the paper's model
/// (closed form) or a full error model (autodiff IFT).
struct CertifyContext {
  bool full = false;
  CircularDesign design;
  Eigen::Matrix<double, 5, 5> U_x = Eigen::Matrix<double, 5, 5>::Zero();
  CertifyModel model;
  Geometry<double> geometry_d;
  Geometry<Interval> geometry_i;
  Geometry<ceres::Jet<Interval, 3>> geometry_j;

  CertifyQuantities<double> at(const Eigen::Vector3d& Q) const {
    return full ? certify_quantities(model, geometry_d, Q) : certify_quantities(design, geometry_d, U_x, Q);
  }
  BoxEnclosure over(const Box& box) const {
    if (!full) return enclose(design, geometry_i, geometry_j, U_x, box);
    return enclose_with(
        [&](const auto& Q) {
          using S = typename std::decay_t<decltype(Q)>::Scalar;
          if constexpr (std::is_same_v<S, Interval>) {
            return certify_quantities(model, geometry_i, Q);
          } else {
            return certify_quantities(model, geometry_j, Q);
          }
        },
        box);
  }
};

/// One bound being certified: its target, tolerance and progress.
struct TargetState {
  BoundTarget target;
  double tolerance = 0.0;  ///< absolute: options.tolerance times the range
  double attained = -std::numeric_limits<double>::infinity();  ///< of sign * f (lambda_max for -1)
  Eigen::Vector3d where = Eigen::Vector3d::Zero();
  double discarded = -std::numeric_limits<double>::infinity();  ///< largest upper bound given up
  long boxes = 0;  ///< boxes in which this bound was still open
  /// A limit of sign * f to decide as well (the stroke, for the rods): a box stays open while its
  /// upper bound exceeds the limit and no point has been found beyond it.
  double limit = std::numeric_limits<double>::infinity();
  bool open(double upper) const noexcept {
    return upper > attained + tolerance || (upper > limit && !(attained > limit));
  }
};

/// What one box contributes: its enclosure and the values at its midpoint and at corners.
struct BoxWork {
  Box box;
  BoxEnclosure enclosure;
  std::vector<std::pair<Eigen::Vector3d, CertifyQuantities<double>>> points;
};

/// The upper bound of sign * f (of lambda_max for the -1 target) over a box.
inline double upper_bound(const BoundTarget& t, const BoxEnclosure& e) noexcept {
  if (t.quantity < 0) return lambda_max_upper({e.value[0], e.value[1], e.value[2], e.value[3], e.value[4], e.value[5]});
  const Interval& x = e.value[static_cast<std::size_t>(t.quantity)];
  return t.maximum ? x.hi() : -x.lo();
}

/// sign * f (lambda_max for the -1 target) at a point.
inline double point_value(const BoundTarget& t, const CertifyQuantities<double>& v) noexcept {
  if (t.quantity < 0) {
    const double l = largest_uncertainty_at(v);
    return l * l;
  }
  const double x = v[static_cast<std::size_t>(t.quantity)];
  return t.maximum ? x : -x;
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
      w.points.emplace_back(w.box.mid(), ctx.at(w.box.mid()));
      // The corners the open targets grow towards (the extrema of U_y sit on the cube's faces,
      // edges and corners), each once.
      unsigned char done = 0;
      for (std::size_t t = 0; t < T; ++t) {
        const BoundTarget& g = targets[t].target;
        if (g.quantity < 0 || !open_at_start[t].open(upper_bound(g, w.enclosure))) continue;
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
    for (const BoxWork& w : work) {
      bool open = false;
      for (TargetState& t : targets) {
        const double u = upper_bound(t.target, w.enclosure);
        if (t.open(u)) {
          open = true;
          ++t.boxes;
        } else {
          t.discarded = std::max(t.discarded, u);
        }
      }
      if (!open) continue;
      int axis = 0;
      const Eigen::Vector3d width = w.box.hi - w.box.lo;
      for (int k = 1; k < 3; ++k)
        if (width[k] > width[axis]) axis = k;
      Box a = w.box, b = w.box;
      a.hi[axis] = b.lo[axis] = w.box.mid()[axis];
      next.push_back(a);
      next.push_back(b);
    }
    level.swap(next);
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

/// Certifies the premises, then bounds every element of U_y (min and max), the rod lengths and
/// sqrt(lambda_max(U_y)) over `cube` for the paper's model (`design` with its joint angles,
/// input covariance U_x [mm^2], the closed-form eq. 20). The boxes of each level are enclosed in
/// parallel; the result is the same for any thread count.
inline CertifyResult certify_cube(const CircularDesign& design, const Eigen::Matrix<double, 5, 5>& U_x, const Cube& cube,
                                  const CertifyOptions& options = {}) {
  if (!has_paper_joint_angles(design)) return CertifyResult{};
  detail::CertifyContext ctx;
  ctx.design = design;
  ctx.U_x = U_x;
  ctx.geometry_d = make_geometry(design);
  ctx.geometry_i = certify_geometry<Interval>(design);
  ctx.geometry_j = certify_geometry<ceres::Jet<Interval, 3>>(design);
  return detail::certify_with(ctx, cube, options);
}

/// The same for a full error model (any geometry, any inputs): U_y by the autodiff IFT of the
/// general rod equations, over boxes with `ceres::Jet<ceres::Jet<Interval, 3>, N>`; the premise
/// det W_3x3 is det J_f_pose there.
inline CertifyResult certify_cube(const ErrorModel& model, const Cube& cube, const CertifyOptions& options = {}) {
  detail::CertifyContext ctx;
  ctx.full = true;
  ctx.model = certify_model(model);
  ctx.geometry_d = model.geometry;
  ctx.geometry_i = certify_geometry<Interval>(model.geometry);
  ctx.geometry_j = certify_geometry<ceres::Jet<Interval, 3>>(model.geometry);
  return detail::certify_with(ctx, cube, options);
}

}  // namespace tricept
