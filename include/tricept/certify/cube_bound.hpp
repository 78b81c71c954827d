#pragma once
/// \file
/// A certified upper bound on the side of the largest axis-aligned cube inside the
/// stroke-limited workspace: no cube of a larger side, anywhere, lies inside it. With the cube
/// that `largest_inscribed_cube` finds (a lower bound: it is inside), the largest cube's side is
/// known to within their difference. For any joint positions. The definitions are in
/// `cube_bound.txx` (header-only mode includes it, compiled mode links it).
///
/// The proof for a side s is an interval branch and bound over the cube's centre c. A centre box
/// B is ruled out when for some relative position sigma in [-1, 1]^3 every point of the box
/// B + s/2 sigma (each a point of the cube of some centre in B) is certified outside the
/// workspace: one rod's length enclosure beyond a stroke end, or a square of the inverse
/// kinematics below zero (no pose). The sigma tried are the cube's 8 corners and the point where
/// the cube at B's centre leaves the stroke furthest (`rod_ranges_over_cube`); a box not ruled
/// out is bisected. The centres start in the ball that holds every workspace point:
/// |Q - c_central| <= |q| + stroke_max + min_i(|b_i - c_central| + |p_i|). A larger side needs
/// no proof of its own (a cube inside the workspace holds cubes of every smaller side), so the
/// bound is found by bisection on s between the attained side and a proved one.

#include <atomic>
#include <functional>
#include <limits>

#include <Eigen/Core>

#include "tricept/kinematics/status.hpp"
#include "tricept/model/geometry.hpp"
#include "tricept/support/compiled.hpp"
#include "tricept/workspace/cube.hpp"

namespace tricept {

/// Settings of the certified largest-cube bound.
struct CubeBoundOptions {
  double tolerance_mm = 0.01;           ///< the bisection on the side stops when bound - attained <= this [mm]
  long max_boxes = 5'000'000;           ///< centre boxes in all; beyond, the last proved bound stands
  int threads = 0;                      ///< 0: all cores; the result is the same for any count
  const std::atomic<bool>* cancel = nullptr;
  /// Called after each proof attempt, from the calling thread, with the boxes so far and the
  /// current attained side and certified bound [mm]; for a progress line.
  std::function<void(long, double, double)> progress;
};

/// The certified bound and what it rests on.
struct CubeBound {
  /// `ok`; `invalid_input` for an attained cube of side <= 0 or not finite; `cancelled`.
  Status status = Status::invalid_input;
  /// No axis-aligned cube of a side above this lies inside the workspace [mm].
  double side_upper = std::numeric_limits<double>::quiet_NaN();
  /// The largest side known to fit [mm]: the given cube's, or a larger one met during the proof
  /// (at `attained`, which then holds its centre).
  double side_attained = std::numeric_limits<double>::quiet_NaN();
  Cube attained;
  bool converged = false;  ///< side_upper - side_attained <= tolerance_mm
  long boxes = 0;          ///< centre boxes in all proof attempts
  int attempts = 0;        ///< sides tried
  double seconds = 0.0;
};

/// The certified upper bound on the largest cube's side, starting from `attained`, a cube known
/// to lie inside the workspace (e.g. `largest_inscribed_cube(geometry).cube`).
TRICEPT_INLINE CubeBound bound_largest_cube(const Geometry<double>& geometry, const Cube& attained,
                                            const CubeBoundOptions& options = {});

}  // namespace tricept

#if !defined(TRICEPT_COMPILED)
#include "tricept/certify/cube_bound.txx"
#endif
