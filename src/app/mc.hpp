#pragma once
/// \file
/// `mc` as a typed result: Monte Carlo (JCGM 101) through the exact forward kinematics at one
/// point or at the cube's named points, and the validation of the GUM result against it (JCGM
/// 101 section 8); what the command line renders and the report lays out.

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "app/analyses.hpp"
#include "app/temperature.hpp"
#include "tricept/uncertainty/monte_carlo.hpp"

namespace tricept::app {

/// A point's run under the config's loads (docs/stiffness.md): each trial's end point is its drawn
/// machine's plus that machine's deflection under its drawn springs and loads; the estimate y is
/// Q plus the nominal deflection, the GUM's covariance U_y + U_d.
struct McUnderLoad {
  Eigen::Vector3d deflection = Eigen::Vector3d::Zero();             ///< d at Q, the nominal machine [mm]
  Eigen::Matrix3d deflection_covariance = Eigen::Matrix3d::Zero();  ///< U_d [mm^2]
  Eigen::Matrix3d geometric_covariance = Eigen::Matrix3d::Zero();   ///< U_y of the geometric inputs [mm^2]
  int inputs = 0;                                                   ///< the uncertain springs and loads drawn
};

/// One point's Monte Carlo run.
struct McPoint {
  std::string name;                        ///< the cube's point ("centre", "corner +x+y+z", ...), "" for X Y Z
  Eigen::Vector3d Q;                       ///< [mm], fixed frame
  MonteCarloResult mc;                     ///< the draws' mean, covariance, interval, trials
  Eigen::Matrix3d U_y;                     ///< the GUM's covariance there [mm^2] (eq. 21); under load U_y + U_d
  std::array<GumValidation, 3> validation; ///< per coordinate x, y, z
  std::optional<McUnderLoad> under_load;   ///< the config has loads
};

/// The whole run.
struct McSummary {
  std::string config_source;
  std::string input_model;                 ///< how the inputs are drawn (input_model_description)
  std::vector<TemperatureReading> temperatures;  ///< --temperature: the machine's as measured
  bool cube = false;                       ///< at the cube's points (--cube) rather than at one point
  MonteCarloOptions options;               ///< as run: seed, trials (0: adaptive), probability, digits
  std::vector<McPoint> points;             ///< one, or the cube's
};

/// The options checked, the cube checked (with `cube`), then each point's run (SIGINT or the
/// token stops it; exit 3 where a drawn machine's forward kinematics fails too often).
McSummary compute(const Config& config, const McOptions& o);
nlohmann::ordered_json to_json(const McSummary& s);
std::string to_text(const McSummary& s);

}  // namespace tricept::app
