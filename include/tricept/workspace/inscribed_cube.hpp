#pragma once
/// \file
/// Rod lengths over a cube (is the cube inside the stroke-limited workspace?) and the largest
/// axis-aligned cube inside that workspace. Works for any joint positions (inverse kinematics).

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <limits>

#include <Eigen/Core>

#include "tricept/kinematics/status.hpp"
#include "tricept/model/geometry.hpp"
#include "tricept/support/compiled.hpp"
#include "tricept/workspace/cube.hpp"

namespace tricept {

/// Extremes of the rod lengths over a cube and where they occur.
struct RodRanges {
  /// `ok`, or the inverse kinematics' status at a point of the cube that has no pose
  /// (`unreachable`, `singular`, `invalid_input`).
  Status status = Status::invalid_input;
  std::array<double, kRodCount> min{}, max{};              ///< [mm]
  std::array<Eigen::Vector3d, kRodCount> argmin{}, argmax{};  ///< Q [mm]
  /// For a machine with joint limits (`JointLimits::any`): the largest tilt over the cube of the
  /// base joints, the platform joints and the central joint [rad] (the order of
  /// `JointLimits::max_tilt`) and where; only for the limited kinds (0 for an open one).
  std::array<double, 3> max_tilt{};
  std::array<Eigen::Vector3d, 3> argmax_tilt{};
  /// Where the search met a point without a pose (status not `ok`) [mm].
  Eigen::Vector3d failed_at = Eigen::Vector3d::Zero();
  long evaluations = 0;                                    ///< inverse kinematics calls
};

/// Settings of the rod-length search over a cube.
struct RodRangeOptions {
  int grid = 5;                  ///< points per side of the start grid, corners included
  double tolerance_mm = 1e-7;    ///< the compass search in Q stops below this step [mm]
};

/// For each rod, its min and max length over the cube: a grid, then from its best point and from
/// the best corner a compass search along the axes clamped to the cube (faces, edges and corners
/// are axis-aligned, so extremes there are reached exactly).
TRICEPT_INLINE RodRanges rod_ranges_over_cube(const Geometry<double>& geometry, const Cube& cube,
                                              const RodRangeOptions& options = {}) noexcept;

/// Rod i's distance to the nearer stroke end over the cube [mm]: min(min_i - stroke_min,
/// stroke_max - max_i), negative when it leaves the stroke.
inline double rod_stroke_margin(const Geometry<double>& geometry, const RodRanges& rods, int i) noexcept {
  const std::size_t k = static_cast<std::size_t>(i);
  return std::min(rods.min[k] - geometry.stroke_min, geometry.stroke_max - rods.max[k]);
}

/// The smallest distance of the rod lengths over the cube to the stroke ends [mm]: negative when
/// the cube leaves the stroke-limited workspace. `rod` and `at_max` say which rod (the first of
/// equal margins) and which end.
TRICEPT_INLINE double stroke_margin(const Geometry<double>& geometry, const RodRanges& rods, int* rod = nullptr,
                                    bool* at_max = nullptr) noexcept;

/// The smallest distance of the joints' largest tilts over the cube to their limits [rad]:
/// min over the limited kinds of max_tilt - tilt, negative when the cube leaves the joint limits;
/// +infinity for open joints. `kind` says which (0 base, 1 platform, 2 central).
inline double joint_margin(const Geometry<double>& geometry, const RodRanges& rods, int* kind = nullptr) noexcept {
  double margin = std::numeric_limits<double>::infinity();
  for (int k = 0; k < 3; ++k) {
    const std::size_t i = static_cast<std::size_t>(k);
    if (!(geometry.joint_limits.cos_max_tilt[i] > -2.0)) continue;
    const double m = geometry.joint_limits.max_tilt[i] - rods.max_tilt[i];
    if (m < margin) {
      margin = m;
      if (kind) *kind = k;
    }
  }
  return margin;
}

/// Settings of the largest-cube search.
struct InscribedCubeOptions {
  RodRangeOptions rods;
  double side_tolerance_mm = 1e-6;    ///< bisection on the side stops below this [mm]
  double center_tolerance_mm = 1e-4;  ///< pattern search on the centre stops below this step [mm]
  /// The stroke margin every rod must keep over the cube [mm] (0: the rods may reach their
  /// stroke ends); `design`'s `min_stroke_margin` constraint.
  double min_margin_mm = 0.0;
  /// Polled before each candidate centre of the pattern search (a few feasibility tests
  /// apart): when it reads true the search ends with `cancelled`. nullptr: never.
  const std::atomic<bool>* cancel = nullptr;
};

/// The largest axis-aligned cube found inside the workspace: within the strokes and, for a
/// machine that states them, the joint limits.
struct InscribedCube {
  /// `ok`; `unreachable` when the rods at mid-stroke have no forward solution to start from;
  /// `cancelled` when `InscribedCubeOptions::cancel` was set (the cube is then not meaningful).
  Status status = Status::invalid_input;
  Cube cube;
  RodRanges rods;
  double margin = 0.0;  ///< the cube's stroke margin [mm], >= min_margin_mm (equal up to the side tolerance)
  long evaluations = 0;
};

/// For each centre, the largest side with a non-negative stroke margin (bisection; the margin
/// shrinks as the cube grows), maximised over the centre by a pattern search along the 6 axis
/// and 8 diagonal directions, starting at the end point of the rods at mid-stroke. A local
/// optimum of a max-min problem: the result is a valid cube inside the workspace, the largest
/// that search finds, not a certified maximum. Each feasibility test first checks the cube's 8
/// corners (the rod-range grid's own corner points): a corner out of stroke or without a pose
/// rejects the cube at once, with the answer the full test would give.
TRICEPT_INLINE InscribedCube largest_inscribed_cube(const Geometry<double>& geometry,
                                                    const InscribedCubeOptions& options = {}) noexcept;

}  // namespace tricept

#if !defined(TRICEPT_COMPILED)
#include "tricept/workspace/inscribed_cube.txx"
#endif
