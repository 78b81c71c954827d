#pragma once
/// \file
/// The calibrated machine as a config that every command accepts (docs/calibration.md).

#include <string>
#include <vector>

#include <Eigen/Core>

#include "io/config.hpp"
#include "tricept/calibration/calibrate.hpp"

namespace tricept::app {

/// The prior covariance of theta from a config's geometric inputs, D U_x D^T (thermal inputs,
/// unit K, left out: a temperature is not a tolerance of the machine's geometry).
Eigen::Matrix<double, kParameterCount, kParameterCount> prior_of_config(const Config& config);

/// Which of the nominal config's inputs the calibrated config keeps: the thermal ones, and those
/// that move no identified deviation. The others are replaced by the identified deviations.
std::vector<int> kept_inputs(const Config& config, const std::vector<int>& identified);

/// The YAML text of the calibrated machine: the identified values folded into the geometry
/// (joints, central joint, tool, rod offsets and scales), the identified deviations as inputs
/// with their covariance as a `correlations` covariance block, then the kept nominal inputs, and
/// the nominal cube; an identified thermal term scales its input's expansion coefficients by
/// (1 + kappa). `header` is written first as comment lines.
std::string calibrated_config_yaml(const Config& nominal, const CalibrationResult& result, const std::string& header);

}  // namespace tricept::app
