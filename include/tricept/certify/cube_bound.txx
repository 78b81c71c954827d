#pragma once
/// \file
/// Definitions of `tricept/certify/cube_bound.hpp`: included by that header in header-only mode,
/// compiled once by src/lib/certify.cpp otherwise.

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <vector>

#include "tricept/certify/cube_bound.hpp"
#include "tricept/certify/enclosure.hpp"
#include "tricept/kinematics/inverse.hpp"
#include "tricept/kinematics/rods.hpp"
#include "tricept/support/parallel.hpp"
#include "tricept/workspace/inscribed_cube.hpp"

namespace tricept {
namespace detail {

/// The machine for the proofs: its geometry as doubles, intervals and interval Jets.
struct CubeBoundContext {
  Geometry<double> g;
  Geometry<Interval> gi;
  Geometry<IntervalJet> gj;
};

/// The rod lengths [mm] and the squares w^2, v^2 of the inverse kinematics [mm^2] at end points Q
/// (fixed frame) of scalar S.
template <class S>
void rods_and_squares(const Geometry<S>& g, const Eigen::Matrix<S, 3, 1>& Q_fixed, std::array<S, 5>& out) noexcept {
  const Eigen::Matrix<S, 3, 1> Q = Q_fixed - g.central_joint;
  const InverseSquares<S> sq = inverse_squares(g.tool, Q);
  PoseTrig<S> t;
  S z;
  inverse_trig(g.tool, Q, sq, t, z);
  const Eigen::Matrix<S, 3, 1> rods = rod_lengths(g, t, z);
  for (int i = 0; i < 3; ++i) out[static_cast<std::size_t>(i)] = rods[i];
  out[3] = sq.w2;
  out[4] = sq.v2;
}

/// True when every point of `box` is certified outside the stroke-limited workspace: one rod's
/// enclosure (natural and mean-value forms) beyond a stroke end, or w^2 or v^2 below zero (no
/// pose). Where w^2 or v^2 reach below zero, the rods are enclosed over the points with a pose
/// (the square roots' real part), and the others are outside anyway.
inline bool certified_outside(const CubeBoundContext& c, const Box& box) noexcept {
  Eigen::Matrix<IntervalJet, 3, 1> Qj;
  Eigen::Matrix<Interval, 3, 1> Qm;
  const Eigen::Vector3d m = box.mid();
  for (int k = 0; k < 3; ++k) {
    Qj[k] = seed<IntervalJet>(Interval(box.lo[k], box.hi[k]), k);
    Qm[k] = Interval(m[k]);
  }
  std::array<IntervalJet, 5> over;
  std::array<Interval, 5> at_mid;
  rods_and_squares(c.gj, Qj, over);
  if (over[3].a.hi() < 0.0 || over[4].a.hi() < 0.0) return true;
  rods_and_squares(c.gi, Qm, at_mid);
  for (int i = 0; i < 3; ++i) {
    const IntervalJet& f = over[static_cast<std::size_t>(i)];
    Interval mv = at_mid[static_cast<std::size_t>(i)];
    for (int k = 0; k < 3; ++k) mv += f.v[k] * (Interval(box.lo[k], box.hi[k]) - Interval(m[k]));
    const bool a_ok = f.a.valid(), mv_ok = mv.valid();
    if (!a_ok && !mv_ok) continue;
    const Interval rod = a_ok && mv_ok ? intersect(f.a, mv) : a_ok ? f.a : mv;
    if (rod.lo() > c.g.stroke_max || rod.hi() < c.g.stroke_min) return true;
  }
  return false;
}

/// What one centre box gave: ruled out, a cube of the side that fits (at its centre), or neither.
struct CentreBoxWork {
  Box box;
  bool ruled_out = false;
  bool fits = false;
};

inline void examine_centre_box(const CubeBoundContext& c, double side, CentreBoxWork& w) noexcept {
  const Eigen::Vector3d m = w.box.mid();
  const double h = 0.5 * side;
  std::vector<Eigen::Vector3d> sigmas;
  // The cube at the box's centre: inside (a cube of this side fits), or where it leaves the
  // stroke furthest, as a relative position. Searched only once the box is smaller than the
  // cube (before, the corners and the centre rule out the far boxes at a fraction of the cost).
  // A coarse search finds the point; a cube that seems to fit is checked as `cube --check`
  // checks one (the default search) before it counts.
  const bool small = (w.box.hi - w.box.lo).maxCoeff() <= side;
  RodRangeOptions coarse;
  coarse.grid = 3;
  coarse.tolerance_mm = 1e-3 * (w.box.hi - w.box.lo).maxCoeff() + 1e-9;
  const RodRanges r = small ? rod_ranges_over_cube(c.g, Cube{m, side}, coarse) : RodRanges{};
  if (small && r.status == Status::ok) {
    int rod = 0;
    bool at_max = false;
    if (stroke_margin(c.g, r, &rod, &at_max) >= 0.0) {
      const RodRanges full = rod_ranges_over_cube(c.g, Cube{m, side});
      if (full.status == Status::ok && stroke_margin(c.g, full) >= 0.0) {
        w.fits = true;
        return;
      }
    }
    const Eigen::Vector3d Q = at_max ? r.argmax[static_cast<std::size_t>(rod)] : r.argmin[static_cast<std::size_t>(rod)];
    sigmas.push_back(((Q - m) / h).cwiseMax(-1.0).cwiseMin(1.0));
  }
  for (int k = 0; k < 8; ++k) sigmas.emplace_back((k & 1) ? 1.0 : -1.0, (k & 2) ? 1.0 : -1.0, (k & 4) ? 1.0 : -1.0);
  sigmas.emplace_back(0.0, 0.0, 0.0);
  for (const Eigen::Vector3d& s : sigmas) {
    const Box P{w.box.lo + h * s, w.box.hi + h * s};
    if (certified_outside(c, P)) {
      w.ruled_out = true;
      return;
    }
  }
}

struct ProofAttempt {
  bool proven = false;
  bool fits = false;
  bool stopped = false;  ///< cancelled or out of boxes
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  long boxes = 0;
};

/// The box of cube centres to start from: the ball that holds every workspace point, less the
/// room a cube of side `side` needs (every corner of a cube inside the workspace lies in the ball:
/// |x|^2 + 3 s^2 / 4 <= rho^2 for its centre x, relative to the ball's). Empty when no cube of
/// that side fits in the ball.
inline std::vector<Box> centre_region(const CubeBoundContext& c, double side) {
  const Eigen::Vector3d centre = c.g.central_joint;
  double reach = std::numeric_limits<double>::infinity();
  for (int i = 0; i < kRodCount; ++i)
    reach = std::min(reach, (c.g.base_joints[i] - centre).norm() + c.g.platform_joints[i].norm());
  const double rho = c.g.tool.norm() + c.g.stroke_max + reach;
  const double room = rho * rho - 0.75 * side * side;
  if (!(room > 0.0)) return {};
  const double half = std::sqrt(room);
  return {Box{centre - Eigen::Vector3d::Constant(half), centre + Eigen::Vector3d::Constant(half)}};
}

/// Tries to prove that no cube of side `side` lies inside the workspace (see the header), level
/// by level from the centre boxes `level`; the boxes of a level are examined in parallel and
/// merged in order. With `frontier`, boxes narrower than `frontier_width` that are not ruled
/// out (a cube may fit there) are collected in it instead of being refined, as are boxes of any
/// width where a cube of this side fits: every other centre is then ruled out for this side and
/// for every larger one (a cube that holds a cube outside the workspace is outside too), so
/// later attempts at larger sides start from the frontier.
inline ProofAttempt prove_no_cube(const CubeBoundContext& c, double side, std::vector<Box> level, const CubeBoundOptions& options,
                                  long boxes_left, std::vector<Box>* frontier = nullptr, double frontier_width = 0.0,
                                  bool keep_fitting = false) {
  ProofAttempt out;
  double extent = 1.0;
  for (const Box& b : level) extent = std::max(extent, (b.hi - b.lo).maxCoeff());
  const double min_width = 1e-12 * extent;
  while (!level.empty()) {
    if (cancelled(options.cancel) || out.boxes + static_cast<long>(level.size()) > boxes_left) {
      out.stopped = true;
      return out;
    }
    std::vector<CentreBoxWork> work(level.size());
    parallel_for(static_cast<int>(level.size()), options.threads, [&](int i) {
      CentreBoxWork& w = work[static_cast<std::size_t>(i)];
      w.box = level[static_cast<std::size_t>(i)];
      examine_centre_box(c, side, w);
    }, options.cancel);
    if (cancelled(options.cancel)) {
      out.stopped = true;
      return out;
    }
    out.boxes += static_cast<long>(level.size());
    std::vector<Box> next;
    for (const CentreBoxWork& w : work) {
      if (w.ruled_out) continue;
      const Eigen::Vector3d width = w.box.hi - w.box.lo;
      // Collecting the frontier with `keep_fitting`, a box where a cube of this side fits at the
      // centre belongs to it as it is: a larger cube may fit there too. Without, such a box ends
      // the pass with `fits` and the frontier is partial: the caller must not use it (it did,
      // and from a cube well below the largest "proved" a side below one that fits).
      if (frontier && (width.maxCoeff() <= frontier_width || (w.fits && keep_fitting))) {
        frontier->push_back(w.box);
        continue;
      }
      if (w.fits) {
        out.fits = true;
        out.centre = w.box.mid();
        return out;
      }
      int axis = 0;
      for (int k = 1; k < 3; ++k)
        if (width[k] > width[axis]) axis = k;
      if (width[axis] < min_width) return out;  // undecided at the resolution limit: no proof for this side
      Box a = w.box, b = w.box;
      a.hi[axis] = b.lo[axis] = w.box.mid()[axis];
      next.push_back(a);
      next.push_back(b);
    }
    level.swap(next);
  }
  out.proven = !frontier || frontier->empty();
  return out;
}

}  // namespace detail

TRICEPT_INLINE CubeBound bound_largest_cube(const Geometry<double>& geometry, const Cube& attained,
                                            const CubeBoundOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  CubeBound out;
  if (!(attained.side > 0.0) || !std::isfinite(attained.side) || !attained.center.allFinite() || !(options.tolerance_mm > 0.0))
    return out;
  detail::CubeBoundContext c{geometry, geometry_cast<Interval>(geometry), geometry_cast<IntervalJet>(geometry)};
  out.attained = attained;
  // Every centre ruled out at the attained side is ruled out at every larger one: the region
  // where a cube of about that side may still fit, to a resolution of 1/1000 of the side, is
  // found once, and every attempt starts from it. Where a cube of the attained side fits at the
  // centre of a wider box, the given cube is well below the largest: the pass stops, and the
  // search's largest cube (`cube`'s) is taken where it is larger and fits; then, or where it is
  // not, the pass is made again keeping the boxes where a cube fits (correct, and slower the
  // further the attained side is below the largest).
  std::vector<Box> frontier;
  bool searched = false;
  for (;;) {
    frontier.clear();
    const detail::ProofAttempt p = detail::prove_no_cube(c, out.attained.side, detail::centre_region(c, out.attained.side), options,
                                                         options.max_boxes - out.boxes, &frontier, 1e-3 * out.attained.side, searched);
    out.boxes += p.boxes;
    if (p.stopped) {
      out.status = cancelled(options.cancel) ? Status::cancelled : Status::ok;
      out.side_attained = out.attained.side;
      out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      return out;
    }
    if (!p.fits) break;
    searched = true;
    InscribedCubeOptions search;
    search.cancel = options.cancel;
    const InscribedCube found = largest_inscribed_cube(geometry, search);
    if (found.status == Status::ok && found.cube.side > out.attained.side) {
      const RodRanges r = rod_ranges_over_cube(geometry, found.cube);
      if (r.status == Status::ok && stroke_margin(geometry, r) >= 0.0) out.attained = found.cube;
    }
  }
  double lo = out.attained.side;
  double hi = std::numeric_limits<double>::infinity();
  // A first proved side: 2 % above the attained one, then steps that double.
  double step = std::max(0.02 * lo, options.tolerance_mm);
  bool stopped = false;
  const auto attempt = [&](double s) {
    const detail::ProofAttempt p = detail::prove_no_cube(c, s, frontier, options, options.max_boxes - out.boxes);
    out.boxes += p.boxes;
    ++out.attempts;
    stopped = p.stopped;
    if (p.proven) hi = std::min(hi, s);
    if (p.fits && s > out.attained.side) out.attained = Cube{p.centre, s};
    if (options.progress) options.progress(out.boxes, std::max(lo, out.attained.side), hi);
    return p.proven;
  };
  while (!std::isfinite(hi) && !stopped) {
    if (!attempt(lo + step)) {
      lo += step;  // fits, or not proved: the bound lies above
      step *= 2.0;
    }
  }
  while (!stopped && std::isfinite(hi) && hi - std::max(lo, out.attained.side) > options.tolerance_mm) {
    const double s = 0.5 * (std::max(lo, out.attained.side) + hi);
    if (!attempt(s)) lo = s;
  }
  out.side_attained = out.attained.side;
  out.side_upper = hi;
  out.converged = std::isfinite(hi) && hi - out.side_attained <= options.tolerance_mm;
  out.status = cancelled(options.cancel) ? Status::cancelled : Status::ok;
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

}  // namespace tricept
