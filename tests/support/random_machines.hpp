#pragma once
// Random designs and random reachable poses for property tests, from a seeded generator.
#include <cmath>
#include <numbers>
#include <random>

#include "tricept/model/geometry.hpp"
#include "tricept/model/pose.hpp"

namespace tricept::test {

/// A random circular design: R in [150, 600] mm, r in [0.2, 0.8] R, a tool vector of up to
/// 80 mm sideways and [0, 150] mm along the rod, strokes that never bind.
inline CircularDesign random_design(std::mt19937_64& rng, bool paper_angles = true) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  CircularDesign d;
  d.base_radius = 150.0 + 450.0 * u(rng);
  d.platform_radius = d.base_radius * (0.2 + 0.6 * u(rng));
  d.tool = Eigen::Vector3d(-80.0 + 160.0 * u(rng), -80.0 + 160.0 * u(rng), 150.0 * u(rng));
  d.stroke_min = 1.0;
  d.stroke_max = 1e5;
  if (!paper_angles) {
    const double deg = std::numbers::pi / 180.0;
    d.joint_angles = {(-15.0 + 30.0 * u(rng)) * deg, (105.0 + 30.0 * u(rng)) * deg, (-135.0 + 30.0 * u(rng)) * deg};
  }
  return d;
}

/// A random pose: |alpha|, |beta| <= 25 deg, z in [0.8, 2.2] R.
inline Pose<double> random_pose(std::mt19937_64& rng, const CircularDesign& d) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const double deg = std::numbers::pi / 180.0;
  Pose<double> p;
  p.alpha = 25.0 * deg * u(rng);
  p.beta = 25.0 * deg * u(rng);
  p.z = d.base_radius * (1.5 + 0.7 * u(rng));
  return p;
}

/// A general machine: the joints of a random circular design moved by up to 30 mm in every
/// direction (off their circles and out of their planes), the central joint by up to 5 mm.
inline Geometry<double> random_general_geometry(std::mt19937_64& rng, CircularDesign& d) {
  d = random_design(rng, false);
  Geometry<double> g = make_geometry(d);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int i = 0; i < kRodCount; ++i) {
    for (int k = 0; k < 3; ++k) {
      g.base_joints[i][k] += 30.0 * u(rng);
      g.platform_joints[i][k] += 30.0 * u(rng);
    }
  }
  for (int k = 0; k < 3; ++k) g.central_joint[k] = 5.0 * u(rng);
  return g;
}

/// A calibrated general machine, as a calibration leaves it: `random_general_geometry`, the
/// tool moved by up to 2 mm, and every rod's zero offset (up to 0.5 mm) and scale (up to 1e-3).
inline Geometry<double> random_calibrated_geometry(std::mt19937_64& rng, CircularDesign& d) {
  Geometry<double> g = random_general_geometry(rng, d);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int k = 0; k < 3; ++k) g.tool[k] += 2.0 * u(rng);
  for (int i = 0; i < kRodCount; ++i) {
    g.rod_offset[i] = 0.5 * u(rng);
    g.rod_scale[i] = 1e-3 * u(rng);
  }
  return g;
}

}  // namespace tricept::test
