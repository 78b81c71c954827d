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
#include "tricept/model/pose.hpp"
#include "tricept/uncertainty/coverage.hpp"

namespace tricept::app {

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
};

/// The options checked, the inverse kinematics (exit 3 out of stroke, unreachable, ...) and the
/// propagation at o.point.
PointSummary compute(const Config& config, const PointOptions& o);
/// The command line's --json document.
nlohmann::ordered_json to_json(const PointSummary& s);
/// The command line's table.
std::string to_text(const PointSummary& s);

}  // namespace tricept::app
