#pragma once
/// \file
/// `calibrate` as a typed result: the machine's deviations identified from tool-point
/// measurements (the library's CalibrationResult), with what the command reads before the fit,
/// the checks a fit must pass to be written as the machine's calibration, and what its outputs
/// state about it (the calibrated machine's uncertainty, the held-out check, before and after);
/// what the command line renders.

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "app/analyses.hpp"
#include "app/measurement_input.hpp"
#include "io/measurements.hpp"
#include "tricept/calibration/calibrate.hpp"

namespace tricept::app {

/// What `point` states at one point of a config: the standard uncertainties of Qx, Qy, Qz and
/// sqrt(lambda_max(U_y)) [mm].
struct CalibrationPointUncertainty {
  Eigen::Vector3d u = Eigen::Vector3d::Zero();
  double largest = 0.0;
};

/// Over a 3x3x3 grid of the cube: the largest sqrt(lambda_max) of a point's error [mm], as the
/// config states it (`raw`) and after the least-squares rigid registration over the grid
/// (`registered`: an instrument registered to the machine by a best fit sees only that), and
/// where the registered one is largest.
struct CalibrationGridAccuracy {
  double raw = 0.0, registered = 0.0;
  Eigen::Vector3d at = Eigen::Vector3d::Zero();
};

/// What calibrate reads and decides before the fit: the library's options, the measurements (one
/// file, or poses and points joined), the temperatures and the thermal input they drive.
struct CalibrationInput {
  CalibrationOptions options;
  std::vector<ToolPointMeasurement> measurements;
  bool separate = false;      ///< poses and points in two files
  bool temperatures = false;  ///< a temperature a line (column T, or T_NAME an element)
  /// A thermal term the temperatures drive (term k: the options' thermal_direction[k]).
  struct ThermalTerm {
    const Input* input = nullptr;  ///< the config's thermal input (into the config computed from)
    double t_low = 0.0, t_high = 0.0;  ///< the range of its temperatures [degC]
    ThermalExpansion expansion;        ///< its coefficients as the config states them
    std::string column;                ///< its temperatures' column: "T", or "T_NAME"
  };
  std::vector<ThermalTerm> terms;
  std::optional<TrackerModel> tracker;  ///< the tracker's model, its station in mm
  double mean_offset_mm = 0.0;          ///< |mean(y - P(c))| over the measurements (check_points_unit)
  std::string source;                ///< the files, as the outputs name them
  bool instrument_frame() const { return options.frame == MeasurementFrame::instrument; }
};

/// What stands against writing a fit as the machine's calibration (`calibrate --out`): each
/// failed check in a phrase, and the likely causes where the data point to one.
struct CalibrationDoubts {
  std::vector<std::string> reasons;
  std::vector<std::string> causes;
  bool any() const { return !reasons.empty(); }
  static std::string joined(const std::vector<std::string>& v) {
    std::string s;
    for (const std::string& x : v) s += (s.empty() ? "" : "; ") + x;
    return s;
  }
  /// "R1; R2 (likely cause: C1; C2)".
  std::string line() const { return joined(reasons) + (causes.empty() ? "" : " (likely cause: " + joined(causes) + ")"); }
};

/// What the outputs state about a fit: the calibrated machine's uncertainties, the strong
/// correlations, the largest residuals, the calibrated config and the uncertainty before and after.
struct CalibrationFindings {
  std::vector<double> machine_sd;  ///< the calibrated machine's standard uncertainty of each deviation of machine_parameters
  /// machine_sd[a], 0 beyond it.
  double machine_u(int a) const { return a < static_cast<int>(machine_sd.size()) ? machine_sd[static_cast<std::size_t>(a)] : 0.0; }
  struct Pair {
    int a, b;
    double rho;
  };
  std::vector<Pair> strong;  ///< correlations of the identified deviations above 0.9 in magnitude
  std::vector<int> order;    ///< the measurements by decreasing normalised residual
  std::size_t shown = 0;     ///< how many of them the outputs list
  std::string calibrated_yaml;  ///< the calibrated config (a full-rank fit only)
  std::optional<Config> calibrated;   ///< it, read back (as every command reads it)
  std::optional<Validation> holdout;  ///< --holdout: the check on the measurements held out
  int held_out = 0;
  std::optional<Eigen::Vector3d> centre;
  CalibrationPointUncertainty before, after;  ///< `point` at the cube's centre, nominal and calibrated
  CalibrationGridAccuracy grid_before, grid_after;  ///< over the cube's 3x3x3 grid, raw and registered
};

/// The whole result.
struct CalibrateSummary {
  std::string config_source;
  CalibrateOptions options;        ///< as given (its token cleared): what the renderings name
  CalibrationInput input;          ///< the measurements, temperatures, tracker, as read
  CalibrationResult fit;           ///< the identification (calibration/calibrate.hpp)
  CalibrationDoubts doubts;        ///< what stands against writing it
  CalibrationFindings findings;    ///< the calibrated machine, its uncertainty, the held-out check
  bool refused = false;            ///< --out asked, the checks failed, not --force: not written (exit 3)
  bool written = false;            ///< --out is to be written (forced or not)
  /// What --out is to hold (the calibrated config, with its FORCED line where forced).
  std::string out_text() const;
};

/// The options checked, the measurements read, the fit (SIGINT or the token stops it), its
/// checks and its findings; nothing written.
CalibrateSummary compute(const Config& config, const CalibrateOptions& o);
nlohmann::ordered_json to_json(const CalibrateSummary& s);
std::string to_text(const CalibrateSummary& s);

}  // namespace tricept::app
