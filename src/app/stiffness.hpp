#pragma once
/// \file
/// `stiffness` as a typed result (issue 53, docs/stiffness.md): the stiffness of the machine at a
/// point and its deflection under the config's loads with the uncertainty of the springs' and
/// loads' tolerances (GUM, linear: the exact derivatives of tricept/stiffness/loads.hpp), or over
/// the config's cube the smallest translational stiffness and the largest deflection.

#include <array>
#include <atomic>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "app/analyses.hpp"
#include "tricept/model/pose.hpp"
#include "tricept/stiffness/loads.hpp"
#include "tricept/stiffness/uncertain_load.hpp"
#include "tricept/workspace/cube.hpp"

namespace tricept::app {

/// One uncertain spring or load, in the config's unit (a drive's N/um, E's N/mm^2, a force's N, a
/// mass's kg, ...), and what it contributes to the deflection's uncertainty.
struct StiffnessInputShare {
  std::string name;  ///< "stiffness.rods.A0.drive", "loads.force.x", "loads.masses[0].mass", ...
  std::string unit;
  double value = 0.0, standard_uncertainty = 0.0;
  Eigen::Vector3d sensitivity = Eigen::Vector3d::Zero();  ///< d(deflection)/d(input) [mm per unit]
  double share = 0.0;  ///< its part of trace(U_d): (|c| u)^2 / sum over the inputs
};

/// The stiffness at one point, and the deflection there under the config's loads.
struct StiffnessAtPoint {
  Eigen::Vector3d point = Eigen::Vector3d::Zero();  ///< Q [mm], fixed frame
  Pose<double> pose;
  Eigen::Vector3d rods = Eigen::Vector3d::Zero();   ///< joint-to-joint lengths [mm]
  /// The Cartesian stiffness at the tool point: the generalized force on (dQ [mm], dtheta [rad]),
  /// [N/mm, N/rad; N, N mm/rad], fixed frame.
  Eigen::Matrix<double, 6, 6> K_tool = Eigen::Matrix<double, 6, 6>::Zero();
  Eigen::Matrix3d compliance = Eigen::Matrix3d::Zero();  ///< C [mm/N]: a force at the tool point, the platform free to turn
  TranslationalStiffness translational;                  ///< C^-1's eigenvalues [N/mm] and directions
  Eigen::Vector3d rod_stiffness = Eigen::Vector3d::Zero();      ///< k_i [N/mm]
  Eigen::Vector3d central_stiffness = Eigen::Vector3d::Zero();  ///< k_b, k_b, k_t [N mm/rad]
  bool loaded = false;  ///< the config has loads: the rest is theirs
  Eigen::Matrix<double, 6, 1> wrench = Eigen::Matrix<double, 6, 1>::Zero();  ///< on the platform (F [N], M about P0 [N mm])
  Eigen::Vector3d deflection = Eigen::Vector3d::Zero();  ///< dQ [mm]
  Eigen::Vector3d rod_force = Eigen::Vector3d::Zero();   ///< [N], tension positive
  Eigen::Vector3d central_moment = Eigen::Vector3d::Zero();  ///< bending x, y, torsion z [N mm], platform axes
  Eigen::Matrix3d deflection_covariance = Eigen::Matrix3d::Zero();  ///< from the inputs' tolerances [mm^2]
  Eigen::Vector3d deflection_standard_uncertainty = Eigen::Vector3d::Zero();  ///< sqrt(diag) [mm]
  std::vector<StiffnessInputShare> inputs;
};

/// An extremum over the cube: where, its value, and how it was found (a grid, then a compass
/// search from its best points until every step is at most `tolerance`).
struct StiffnessExtremum {
  StiffnessAtPoint at;
  double value = 0.0;       ///< the smallest translational stiffness [N/mm], or the largest |deflection| [mm]
  double grid_value = 0.0;  ///< the same on the grid alone
  bool converged = false;
  double tolerance = 0.0;   ///< [mm]
  long evaluations = 0;
};

struct StiffnessSummary {
  std::string config_source;
  std::optional<StiffnessAtPoint> at_point;   ///< a point was asked for
  std::optional<Cube> cube;                   ///< --cube: the config's
  int grid = 0;
  std::optional<StiffnessExtremum> weakest;   ///< --cube: the smallest translational stiffness
  std::optional<StiffnessExtremum> largest_deflection;  ///< --cube with loads
};

/// The options checked, the inverse kinematics (exit 3 out of stroke, unreachable, singular),
/// the stiffness and deflection at o.point, or the search over the config's cube.
StiffnessSummary compute(const Config& config, const StiffnessOptions& o);
/// The largest deflection under the config's loads over its cube (as `stiffness --cube` finds it,
/// o's grid, threads and token); the config has a stiffness section with loads and a cube.
StiffnessExtremum largest_deflection_over_cube(const Config& config, const StiffnessOptions& o);
/// The largest sqrt(lambda_max(U_y + U_d)) [mm] over the config's cube (`value`), U_y the
/// geometric inputs' covariance (the full model's route, as the faces' map) and U_d the
/// deflection's from the springs' and loads' tolerances (point's under_load covariance); the
/// config's loads. The same search as stiffness --cube's.
StiffnessExtremum largest_uncertainty_under_load_over_cube(const Config& config, const StiffnessOptions& o);
/// The stiffness at Q of the config's springs and loads (its uncertainty when `uncertainty`).
StiffnessAtPoint stiffness_at(const Config& config, const Eigen::Vector3d& Q, bool uncertainty = true);
/// Which of the config's loads an analysis takes: all of them, or the masses under gravity alone
/// (the machine's own weight and its payload, without the tool's force and moment: what acts in
/// an acceptance test, where nothing cuts).
enum class LoadSelection { all, gravity };
/// The section's springs and loads, and its uncertain entries, as the library propagates and
/// draws them (tricept/stiffness/uncertain_load.hpp); `gravity` drops the force and the moment
/// and their inputs. Without loads: the springs alone, no load.
UncertainLoad uncertain_load(const StiffnessSection& section, LoadSelection which = LoadSelection::all);
/// An acceptance test's loads (iso9283's and iso230-2's --loads: gravity, all or none): none for
/// `none`, for a config without loads, or for `gravity` when the config has no masses.
std::optional<UncertainLoad> acceptance_load(const Config& config, const std::string& which);
/// The covariance [mm^2] of the deflection at Q of `machine` under the section's loads from its
/// springs' and loads' tolerances (StiffnessAtPoint::deflection_covariance); zero without a pose.
Eigen::Matrix3d deflection_covariance(const StiffnessSection& section, const Geometry<double>& machine, const Eigen::Vector3d& Q);

/// The stiffness on the cube's faces (`maps`, the report): an n x n grid a face, laid out as
/// FaceGrid's (tricept/sweep/face_map.hpp: face f has axis f / 2 at its lower (f even) or upper
/// value, point iu * n + iv over its other two axes, corners included), the same points.
struct StiffnessFaces {
  int n = 0;
  bool loaded = false;  ///< the config has loads: `deflection` is theirs (else zero)
  std::array<std::vector<Eigen::Vector3d>, 6> point;          ///< Q [mm]
  std::array<std::vector<double>, 6> min_stiffness;           ///< the smallest translational stiffness [N/mm]
  std::array<std::vector<Eigen::Vector3d>, 6> deflection;     ///< dQ under the config's loads [mm]
  std::array<std::vector<char>, 6> valid;                     ///< a pose and a stiffness there
};
/// The config's springs (and loads) at every point of the faces' grid; `cancel` stops it early,
/// leaving the grid incomplete (the caller checks).
StiffnessFaces stiffness_on_faces(const Config& config, const Cube& cube, int n, int threads, const std::atomic<bool>* cancel);

nlohmann::ordered_json to_json(const StiffnessSummary& s);
std::string to_text(const StiffnessSummary& s);

}  // namespace tricept::app
