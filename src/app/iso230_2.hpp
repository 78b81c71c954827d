#pragma once
/// \file
/// `iso230-2` as a typed result: ISO 230-2:2014 positioning accuracy and repeatability along a
/// line parallel to an axis (E, M, R, A, B), predicted for machines built to the config, or
/// evaluated from a measured test's deviations; what the command line renders.

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "app/acceptance_input.hpp"
#include "app/analyses.hpp"
#include "tricept/acceptance/iso230_2.hpp"
#include "tricept/workspace/cube.hpp"

namespace tricept::app {

/// A measured test's figures (--evaluate).
struct Iso230Evaluation {
  Iso230Measured measured;        ///< the deviations as read, and their file
  Iso230Figures figures;
};

/// The prediction for machines built to the config.
struct Iso230PredictionSummary {
  std::optional<Cube> cube;       ///< the test cube, where the line or its length came from it
  std::string cube_from;          ///< --cube: largest, config
  std::string axis;               ///< x, y or z
  Eigen::Vector3d direction = Eigen::Vector3d::Zero();  ///< the axis' unit vector
  Eigen::Vector3d through = Eigen::Vector3d::Zero();    ///< the line's centre [mm]
  double length = 0.0;            ///< [mm]
  int cycles = 0, machines = 0;
  std::uint64_t seed = 1;
  long per_move_inputs = 0;       ///< the config's repeatability inputs
  std::vector<Eigen::Vector3d> targets;  ///< [mm]
  Iso230Prediction prediction;
  std::string loads;              ///< the predicted test's loads: "gravity", "all", or "" (rigid)
};

struct Iso230Summary {
  std::string config_source;
  std::optional<Iso230Evaluation> evaluated;       ///< with --evaluate
  std::optional<Iso230PredictionSummary> predicted;  ///< without
};

/// The options checked, then the evaluation of the measured file or the prediction (SIGINT or
/// the token stops it; exit 3 where a machine's forward kinematics fails at a target).
Iso230Summary compute(const Config& config, const Iso230Options& o);
nlohmann::ordered_json to_json(const Iso230Summary& s);
std::string to_text(const Iso230Summary& s);

}  // namespace tricept::app
