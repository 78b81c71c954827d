#pragma once
/// \file
/// `point` as a typed result: the uncertainty of the end point at one point Q (eqs. 20-22), what
/// the command line renders as its --json document or its table, and what the report lays out.

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "app/analyses.hpp"
#include "app/temperature.hpp"
#include "tricept/model/pose.hpp"
#include "tricept/uncertainty/coverage.hpp"

namespace tricept::app {

/// The point under the config's loads (its `stiffness` and `loads` sections, docs/stiffness.md):
/// the deflection, a systematic error that nothing here compensates, reported beside U_y; its
/// uncertainty (from the springs' and loads' tolerances) joins U_y.
struct PointUnderLoad {
  Eigen::Vector3d deflection = Eigen::Vector3d::Zero();             ///< dQ [mm]
  Eigen::Matrix3d deflection_covariance = Eigen::Matrix3d::Zero();  ///< U_d [mm^2]
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();             ///< U_y + U_d [mm^2]
  Eigen::Vector3d standard_uncertainty = Eigen::Vector3d::Zero();   ///< sqrt(diag(U_y + U_d)) [mm]
  double largest_standard_uncertainty = 0.0;                        ///< sqrt(lambda_max(U_y + U_d)) [mm]
};

/// The uncertainty at one point (Ceres' `Summary`: everything the renderings show).
struct PointSummary {
  std::string config_source;              ///< the config's name (a file, or the built-in paper's)
  Eigen::Vector3d point;                  ///< Q [mm], fixed frame
  Pose<double> pose;                      ///< alpha, beta [rad], z [mm]
  Eigen::Vector3d rods;                   ///< joint-to-joint lengths A0, A1, A-1 [mm]
  std::optional<Eigen::Vector3d> commanded;  ///< the lengths to command [mm], with a rod calibration
  std::vector<std::string> inputs;        ///< x's names (input_names)
  std::vector<std::string> sensitivity_units;  ///< dQ/dx's unit per input ("mm/mm", "mm/rad", ...)
  Eigen::MatrixXd input_covariance;       ///< U_x (eq. 22), in the inputs' units squared
  Eigen::Matrix<double, 3, Eigen::Dynamic> sensitivity;  ///< A = dQ/dx (eq. 20)
  double condition_number = 0.0;          ///< of dQ/d(rods)
  Eigen::Matrix3d covariance;             ///< U_y = A U_x A^T [mm^2] (eq. 21)
  Eigen::Vector3d standard_uncertainty;   ///< sqrt(diag U_y) [mm]
  double coverage_factor = 2.0;           ///< k: given, or from coverage_probability
  double coverage_probability = 0.0;      ///< p for k (a normal's), 0 when k was given
  CoverageEllipsoid ellipsoid;            ///< at the options' ellipsoid probability
  std::optional<PointUnderLoad> under_load;  ///< the config has loads
  std::vector<TemperatureReading> temperatures;  ///< --temperature: the machine's as measured
};

/// The options checked, the inverse kinematics (exit 3 out of stroke, unreachable, ...) and the
/// propagation at o.point.
PointSummary compute(const Config& config, const PointOptions& o);
/// The command line's --json document.
nlohmann::ordered_json to_json(const PointSummary& s);
/// The command line's table.
std::string to_text(const PointSummary& s);

}  // namespace tricept::app
