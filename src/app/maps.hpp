#pragma once
/// \file
/// `maps` as a computation apart from its files: what the command writes as CSV and PNG (the
/// per-ray extremes of every sweep function, the largest standard uncertainty on the cube's faces
/// and slices) held in memory, so that the report lays out the same numbers without a folder.

#include <limits>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "app/analyses.hpp"
#include "app/stiffness.hpp"
#include "tricept/sweep/face_map.hpp"
#include "tricept/sweep/sweep.hpp"

namespace tricept::app {

/// The maps of a config's cube, before anything is written.
struct MapsComputation {
  SweepModel model;      ///< the paper's five inputs: the direct maps and the 15 base matrices'; else the direct maps
  SweepSetup setup;      ///< the (alpha, beta) grid
  RayGrid grid;          ///< each ray's extremes of every function
  FaceGrid faces;        ///< sqrt(lambda_max(U_y)) [mm] on the six faces, face_grid^2 points each
  std::vector<std::pair<int, double>> slice_planes;  ///< --slice: (axis, value [mm])
  std::vector<SliceGrid> slices;                     ///< one a plane
  /// With the config's `stiffness` section: the smallest translational stiffness and, with its
  /// loads, the deflection on the faces, at the faces' points (docs/stiffness.md).
  std::optional<StiffnessFaces> stiffness;
};

/// The options checked, the cube checked to lie in the workspace, the slices read, the model
/// chosen (exit 2 or 3 before any computing, as `maps`).
MapsComputation maps_prepare(const Config& config, const MapsOptions& o);
/// The sweep over the rays, the faces and the slices (a progress bar "maps"; SIGINT stops it).
void maps_compute(const Config& config, const MapsOptions& o, MapsComputation& c);

/// The extremes of the largest standard uncertainty on the faces (or a slice) [um], and where
/// the largest is.
struct FaceSummary {
  double lo = std::numeric_limits<double>::infinity(), hi = -std::numeric_limits<double>::infinity();
  Eigen::Vector3d at_max = Eigen::Vector3d::Zero();
};
/// The faces' extremes over their valid points, in the faces' order (the first of equal largest);
/// a value that is not finite is an internal error.
FaceSummary face_extremes(const FaceGrid& faces);

/// One ray's point of a map: alpha, beta [deg] and the function's extreme along the ray.
struct RayMapPoint {
  double alpha_deg, beta_deg, value;
};
/// The per-ray maximum of sweep function `function` (kDirectOffset + element, or kBaseOffset +
/// 6 b + element), over the rays that cross the cube, in the grid's order.
std::vector<RayMapPoint> ray_map_max(const MapsComputation& c, int function);
/// The function of the base matrix (input, input) for element `element` (0..5 as kUyElements),
/// or -1 where the model has no base matrices or `input` is not one of the paper's five.
int base_map_function(const MapsComputation& c, const std::string& input, int element);

/// `maps` as a typed result: the computation and what the files show of it, and, once written
/// (write_maps), the files.
struct MapsSummary {
  std::string config_source;
  Cube cube;                               ///< [mm]
  std::string out;                         ///< the folder
  bool plots = true;                       ///< PNG files too (gnuplot)
  std::string gnuplot;                     ///< its path, with plots
  int face_grid = 0;                       ///< points an edge of each face and slice
  MapsComputation maps;
  std::size_t map_count = 0;               ///< per-ray maps (CSV files of the per-ray min and max)
  FaceSummary faces;                       ///< the faces' extremes [um]
  std::vector<FaceSummary> slice_extremes; ///< each slice's [um]
  std::vector<std::string> slice_names;    ///< each slice's file name without its extension
  /// With a stiffness section: the smallest translational stiffness on the faces [N/um] (lo the
  /// smallest, at_min where; hi the largest), and with loads |deflection| [um] (at_max where).
  struct StiffnessExtremes {
    double k_lo = 0, k_hi = 0, d_lo = 0, d_hi = 0;
    Eigen::Vector3d k_at_min = Eigen::Vector3d::Zero(), d_at_max = Eigen::Vector3d::Zero();
  };
  std::optional<StiffnessExtremes> stiffness;
  std::vector<std::string> files;          ///< the folder's files, as write_maps committed them
};

/// The options checked (--out required; gnuplot on PATH unless --no-plots), the cube checked,
/// the computation (SIGINT or the token stops it); a slice with a point without a usable pose is
/// refused (exit 3). Nothing written.
MapsSummary compute(const Config& config, const MapsOptions& o);
/// The CSV files (and the PNG plots by gnuplot) into s.out, staged and committed whole; s.files.
void write_maps(MapsSummary& s);
nlohmann::ordered_json to_json(const MapsSummary& s);
std::string to_text(const MapsSummary& s);

}  // namespace tricept::app
