#pragma once
/// \file
/// The YAML configuration of a machine and its input uncertainties (docs/config.md).

#include <array>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "tricept/model/error_model.hpp"
#include "tricept/model/geometry.hpp"
#include "tricept/stiffness/parameters.hpp"
#include "tricept/uncertainty/type_b.hpp"
#include "tricept/workspace/cube.hpp"

namespace tricept::app {

/// Limits of a config: size, nesting of flow collections, and the magnitude of every number
/// (1e9 mm is a million metres; 1e9 mm^2 a covariance of 30 m: beyond any machine).
inline constexpr std::size_t kMaxConfigBytes = 1 << 20;
inline constexpr int kMaxConfigNesting = 64;
inline constexpr double kMaxConfigMagnitude = 1e9;

/// A config that cannot be used. `what()` is one line: "FILE:LINE: KEY: REASON".
struct ConfigError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// One input's type-B description (GUM 4.3).
struct InputTolerance {
  double tolerance = 0.0;  ///< half-width a [mm]; 0 when given as a standard uncertainty
  Distribution distribution = Distribution::rectangular;
  double coverage_factor = 2.0;        ///< k, normal distribution only
  double standard_uncertainty = 0.0;   ///< u [mm]
};

/// How Monte Carlo draws an input of this type-B description: its distribution, scaled by the
/// half-width (the standard uncertainty for a normal one).
InputDistribution sampling_of(const InputTolerance& t);

/// An uncertain value of the `stiffness` or `loads` section (docs/config.md, "Stiffness and
/// loads"): its name, its value and its type-B description, in the unit the library takes (N/mm,
/// N/mm^2, mm^2, mm^4; N, N mm, kg).
struct StiffnessInput {
  std::string name;  ///< "stiffness.rods.A0.drive", ..., "loads.force.x", "loads.masses[0].mass"
  double value = 0.0;
  InputTolerance tolerance;  ///< in the library's unit
  std::string unit;          ///< the config's ("N/um", "N/mm^2", "mm^2", "mm^4", "N", "N mm", "kg")
  double scale = 1.0;        ///< the config's unit in the library's (a drive's N/um: 1000 N/mm)
  int index = -1;            ///< its entry in the stiffness inputs' list (stiffness_input_index, tricept/stiffness/loads.hpp)
};

/// The `stiffness` and `loads` sections: the springs of tricept/stiffness (their values), the
/// loads, and the inputs among them that carry an uncertainty.
struct StiffnessSection {
  StiffnessParameters springs;
  std::optional<Loads> loads;  ///< the `loads` section, when given
  std::vector<StiffnessInput> inputs;  ///< those given a tolerance or a standard uncertainty, in the config's order
};

/// A thermal input's reading at run time (`--temperature`, docs/config.md): the temperature at
/// which the config's geometry holds and, when the config gives it, the sensor's standard
/// uncertainty, which replaces the input's tolerance once the temperature is measured.
struct ThermalSensor {
  std::string name;                          ///< the input's, "thermal.shop"
  double reference_temperature = 20.0;       ///< [degC]: dT = T - it (ISO 1: 20 degC)
  std::optional<double> sensor_uncertainty;  ///< [K], a standard uncertainty
};

/// A calibrated config's fit (`calibration:` identified, values, fit_covariance, considered,
/// measurements, chi2, dof; written by `calibrate` since the history's first version): what
/// `history` compares between two calibrations (docs/history.md).
struct CalibrationFit {
  std::vector<std::string> identified;  ///< the identified deviations' names (parameter_name)
  Eigen::VectorXd values;               ///< theta of each [mm or mm/mm]: folded into `machine`
  Eigen::MatrixXd fit_covariance;       ///< their covariance from the fit alone (the noise)
  std::vector<std::string> considered;  ///< left out of the fit, with prior uncertainty
  int measurements = 0;
  double chi2 = 0.0;
  int dof = 0;
};

/// A loaded configuration.
struct Config {
  std::string source;  ///< file name, or "<built-in: data/tricept-paper.yaml>"
  std::string text;    ///< the YAML it was read from (the report's provenance prints it)
  /// The machine and every uncertain input: what all commands use.
  ErrorModel model;
  /// How Monte Carlo draws each input, in the order of `model.inputs` (its type-B description).
  std::vector<InputDistribution> distributions;
  /// True for the paper's form: a circular machine (base_radius, platform_radius, joint_angles)
  /// with the paper's five inputs (`inputs` a map); `tolerances` and `U_x` describe the inputs.
  /// The machine itself is `model.geometry` alone (`closed_form_design` recognises the paper's).
  bool paper_form = false;
  /// Paper form: type-B inputs of rods, platform_radius, base_radius; empty when a covariance is
  /// given alone.
  /// (rods: rod A0's when the rods are given one each.)
  std::optional<std::array<InputTolerance, 3>> tolerances;
  /// Each input's type-B description, in the order of `model.inputs` (the paper's form: A0, A1,
  /// A-1, r, R); empty where a covariance replaces them. What `budget --tighten` rescales.
  std::vector<InputTolerance> input_tolerances;
  bool covariance_given = false;
  /// Paper form: U_x [mm^2], order (A_0, A_1, A_-1, r, R) (eq. 22); model.U_x holds the same.
  Eigen::Matrix<double, 5, 5> U_x = Eigen::Matrix<double, 5, 5>::Zero();
  std::optional<Cube> cube;
  /// The `stiffness` section and its `loads` (none: the machine is rigid, as in the paper).
  std::optional<StiffnessSection> stiffness;
  /// The `repeatability` section: inputs redrawn at every move (encoder resolution, drive noise,
  /// small backlash), as opposed to `model`'s inputs, which are fixed for a machine. Same
  /// geometry as `model`; U_x diagonal; empty (no inputs) when the section is absent.
  ErrorModel repeatability;
  std::vector<InputDistribution> repeatability_distributions;
  /// A calibrated config's `calibration` section (written by `calibrate`): the nominal config it
  /// was calibrated from ("paper" for the built-in, else an absolute path) and that file's
  /// SHA-256 then; empty for other configs. `compensate` takes it as the controller's model.
  std::string calibration_nominal, calibration_nominal_sha256;
  std::optional<CalibrationFit> calibration_fit;  ///< absent in a calibrated config of an older tricept-unc
  /// The expansion coefficients of each thermal input (list form), by input name.
  std::vector<std::pair<std::string, ThermalExpansion>> expansions;
  /// The temperatures [degC] each thermal input states that the machine is measured and used at
  /// (`temperature_range: [T1, T2]`), by input name; `calibrate` refuses to write a calibration
  /// from temperatures outside it (`temperature_range_of`).
  std::vector<std::pair<std::string, std::array<double, 2>>> temperature_ranges;
  /// Each thermal input's reference temperature and sensor, in the order of `model.inputs`.
  std::vector<ThermalSensor> thermal_sensors;
};

/// The workshop temperatures assumed where a thermal input states none [degC].
inline constexpr std::array<double, 2> kDefaultTemperatureRange = {10.0, 40.0};

/// Thermal input `name`'s temperature range [degC]: the config's, or kDefaultTemperatureRange.
inline std::array<double, 2> temperature_range_of(const Config& config, const std::string& name, bool* stated = nullptr) {
  for (const auto& [input, range] : config.temperature_ranges)
    if (input == name) {
      if (stated) *stated = true;
      return range;
    }
  if (stated) *stated = false;
  return kDefaultTemperatureRange;
}

/// Thermal input `name`'s term in a calibration (its index in `thermal_sensors`: term k of
/// `CalibrationOptions::thermal_direction`), -1 for no thermal input of that name.
inline int thermal_term_of(const Config& config, const std::string& name) {
  for (std::size_t k = 0; k < config.thermal_sensors.size(); ++k)
    if (config.thermal_sensors[k].name == name) return static_cast<int>(k);
  return -1;
}

/// The paper's machine and inputs, when the closed-form routes (eqs. 7-20) apply: the paper's form
/// (its five inputs) on a geometry with the paper's joint layout (`paper_design_of`).
inline std::optional<CircularDesign> closed_form_design(const Config& config) {
  return config.paper_form ? paper_design_of(config.model.geometry) : std::nullopt;
}

/// How Monte Carlo draws a config's inputs, in words.
std::string input_model_description(const Config& config);

/// Parses YAML text; `source` names it in error messages. Throws ConfigError.
Config parse_config(std::string_view text, const std::string& source);

/// Reads and parses a file. Throws ConfigError (also for a file that cannot be read).
Config load_config_file(const std::string& path);

/// The paper's machine, built into the binary from data/tricept-paper.yaml.
Config paper_config();

/// The text of data/tricept-paper.yaml as built into the binary.
std::string_view paper_config_text();

}  // namespace tricept::app
