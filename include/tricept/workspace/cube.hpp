#pragma once
/// \file
/// The axis-aligned cube of the paper's section 4, and the rays of fixed (alpha, beta) through it.

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <optional>

#include <Eigen/Core>

#include "tricept/kinematics/inverse.hpp"
#include "tricept/model/geometry.hpp"
#include "tricept/model/pose.hpp"

namespace tricept {

/// An axis-aligned cube in the fixed frame.
struct Cube {
  Eigen::Vector3d center = Eigen::Vector3d::Zero();  ///< [mm]
  double side = 0.0;                                 ///< edge length [mm]

  Eigen::Vector3d lower() const noexcept { return center.array() - 0.5 * side; }
  Eigen::Vector3d upper() const noexcept { return center.array() + 0.5 * side; }
  /// Corner k (bits of k select the upper face on x, y, z).
  Eigen::Vector3d corner(int k) const noexcept {
    const Eigen::Vector3d lo = lower(), hi = upper();
    return {(k & 1) ? hi[0] : lo[0], (k & 2) ? hi[1] : lo[1], (k & 4) ? hi[2] : lo[2]};
  }
};

/// The z interval [z_begin, z_end] [mm] of the ray Q(z) = O_y(beta) O_x(alpha) (q + z e3) inside
/// the cube (slab method), or nothing when the ray misses it. A ray that only touches the cube
/// gives z_begin == z_end.
inline std::optional<std::array<double, 2>> ray_cube_interval(const Cube& cube, const PoseTrig<double>& t,
                                                              const Eigen::Vector3d& tool) noexcept {
  const Eigen::Matrix3d R = rotation_fixed_platform(t);
  const Eigen::Vector3d origin = R * tool;
  const Eigen::Vector3d d = R.col(2);
  const Eigen::Vector3d lo = cube.lower(), hi = cube.upper();
  double z0 = -std::numeric_limits<double>::infinity();
  double z1 = std::numeric_limits<double>::infinity();
  for (int k = 0; k < 3; ++k) {
    if (d[k] == 0.0) {
      if (origin[k] < lo[k] || origin[k] > hi[k]) return std::nullopt;
      continue;
    }
    double a = (lo[k] - origin[k]) / d[k];
    double b = (hi[k] - origin[k]) / d[k];
    if (a > b) std::swap(a, b);
    z0 = std::max(z0, a);
    z1 = std::min(z1, b);
  }
  if (!(z0 <= z1)) return std::nullopt;
  return std::array<double, 2>{z0, z1};
}

/// A box [alpha_min, alpha_max] x [beta_min, beta_max] [rad] that holds every (alpha, beta) whose
/// ray crosses the cube: the range over the cube's corners, widened by `pad` of its size on each
/// side (the edges between corners can bulge a little beyond the corners' range). Empty when a
/// corner is not reachable.
struct AngleBox {
  double alpha_min, alpha_max, beta_min, beta_max;
};
inline std::optional<AngleBox> ray_domain(const Geometry<double>& geometry, const Cube& cube, double pad = 0.05) noexcept {
  AngleBox box{std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity(),
               std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity()};
  for (int k = 0; k < 8; ++k) {
    const InverseResult<double> ik = inverse_kinematics(geometry, cube.corner(k));
    if (!has_pose(ik.status)) return std::nullopt;
    box.alpha_min = std::min(box.alpha_min, ik.pose.alpha);
    box.alpha_max = std::max(box.alpha_max, ik.pose.alpha);
    box.beta_min = std::min(box.beta_min, ik.pose.beta);
    box.beta_max = std::max(box.beta_max, ik.pose.beta);
  }
  const double da = pad * (box.alpha_max - box.alpha_min), db = pad * (box.beta_max - box.beta_min);
  box.alpha_min -= da;
  box.alpha_max += da;
  box.beta_min -= db;
  box.beta_max += db;
  return box;
}

}  // namespace tricept
