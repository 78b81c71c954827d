#pragma once
/// \file
/// `cube` as a typed result: the largest axis-aligned cube inside the stroke- (and joint-)
/// limited workspace, or with --check whether the config's cube lies inside it, and with
/// --certify a proved upper bound on the largest cube's side; what the command line renders.

#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "app/analyses.hpp"
#include "tricept/certify/cube_bound.hpp"
#include "tricept/model/geometry.hpp"
#include "tricept/workspace/inscribed_cube.hpp"

namespace tricept::app {

/// What `cube` found: the cube (the largest, or the config's with --check), the rods' ranges and
/// the joints' tilts over it, its margins, and the certified bound with --certify.
struct CubeSummary {
  std::string config_source;
  bool check = false;             ///< the config's cube checked, not the largest searched
  double certify_tolerance = 0.0; ///< --certify-tol [mm]
  Geometry<double> geometry;      ///< the machine (strokes, joint limits, rod calibration)
  Cube cube;
  RodRanges rods;
  double margin = 0.0;  ///< the worst rod's stroke margin [mm] (negative: outside)
  std::optional<CubeBound> bound;
  bool limited = false;  ///< the machine has joint limits
  int joint_kind = 0;    ///< the joint kind of the worst tilt margin
  double joint_margin = 0.0;  ///< [rad]
  bool within_joints = true;
  bool inside() const { return margin >= 0.0 && within_joints; }
};

/// The options checked, then the search or the check (and the proof with --certify; SIGINT or
/// the token stops it).
CubeSummary compute(const Config& config, const CubeOptions& o);
nlohmann::ordered_json to_json(const CubeSummary& s);
std::string to_text(const CubeSummary& s);

}  // namespace tricept::app
