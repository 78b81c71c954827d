#pragma once
/// \file
/// Tool-point measurements as calibrate and validate read them (one file, or the controller's
/// poses and the instrument's points joined on their ids; the instrument's or a tracker's model
/// where the files give no uncertainty), and the held-out check of a calibration: the measured
/// points against the calibrated machine's predicted points and stated uncertainty.

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "io/config.hpp"
#include "io/measurements.hpp"
#include "tricept/calibration/measurement.hpp"

namespace tricept::app {

/// Where the measurements come from (the options calibrate and validate share).
struct MeasurementFiles {
  std::string measurements;        ///< one CSV, or "-" for stdin
  std::string poses, points;       ///< or two, joined on their ids
  LengthUnit points_unit = LengthUnit::mm;    ///< the points', their uncertainties' and the tracker station's unit
  std::optional<InstrumentModel> instrument;  ///< a + b * distance [um, um/m]
  /// Instead of files: the measurements as a table of numbers with a file's columns (Python's
  /// arrays: A0, A1, A-1, x, y, z, and sxx..szz, sx, sy, sz or sigma, and T).
  std::optional<CsvTable> table;
  TrackerOptions tracker;
};

struct LoadedMeasurements {
  std::vector<ToolPointMeasurement> measurements;
  bool separate = false;                ///< poses and points in two files
  bool temperatures = false;            ///< a temperature a line (column T, or T_NAME per element) [degC, as read]
  /// The temperature columns' names, in the order of `temperature_deviation_K` as read: {""} for
  /// the single column T, else each T_NAME's NAME (`temperature_columns`).
  std::vector<std::string> temperature_names;
  std::optional<TrackerModel> tracker;  ///< its station in mm
  std::string source;                   ///< the files, as the outputs name them
};

/// Reads them; UsageError "COMMAND: ..." for bad options or files.
LoadedMeasurements load_measurements(const MeasurementFiles& f, const std::string& command);

/// The config's one thermal input (unit K), or none; UsageError "COMMAND: ..." where there are
/// several and `temperatures` asks for one.
const Input* thermal_input_of(const Config& config, bool temperatures, const std::string& command);

/// The config's thermal inputs (unit K) in the order of `thermal_sensors`: term k of a calibration
/// and of `simulate`'s draws is the k-th.
std::vector<const Input*> thermal_inputs_of(const Config& config);

/// The thermal terms the measurements' temperatures drive, term k the config's thermal input
/// `thermal_sensors[k]` (`thermal_term_of`): with the single column T the config's one thermal
/// input; with T_NAME columns each thermal.NAME, every one of the config's with its column. The
/// measurements' `temperature_deviation_K` reordered so that index k is term k's. Empty without
/// temperatures. UsageError "COMMAND: ...": a column no thermal input has, a thermal input without
/// its column, T with several thermal inputs, temperatures and no thermal input.
std::vector<const Input*> thermal_terms_of(const Config& config, LoadedMeasurements& loaded, const std::string& command);

/// A held-out check of a calibrated config on measurements it was not fitted to, machine frame
/// (instrument-frame points taken into it first): each point's residual d = y - P(c), the
/// measured point less the calibrated machine's forward kinematics of its commanded lengths (at
/// its temperature, where the file gives one), against C = U_y + Sigma_y, the calibrated config's
/// U_y there (as `point` states it; its thermal input left out where the temperature is known)
/// plus the measurement's covariance: d^2 = d^T C^-1 d ~ chi-square(3) if the stated
/// uncertainty holds. The points share the calibration's errors, so the mean's standard error is
/// the exact one of the joint covariance J U_x J^T + Sigma (Gaussian inputs), not sd / sqrt(N).
struct Validation {
  int points = 0;
  double mean_d2 = 0.0;         ///< expected 3
  double mean_d2_se = 0.0;      ///< its standard error over the machine's shared errors and the noise
  double inside_95 = 0.0;       ///< the share with d^2 <= chi-square(3)'s 95 % quantile (expected 0.95)
  double rms_residual_mm = 0.0;
  /// holds: |mean - 3| <= 2 se; conservative: below; understated: above (the stated uncertainty
  /// is too small for these points).
  std::string verdict;
  struct Point {
    std::string id;
    int line = 0;
    double d2 = 0.0;
    Eigen::Vector3d residual_mm = Eigen::Vector3d::Zero();
    double stated_largest_mm = 0.0;  ///< sqrt(lambda_max(C)) there
  };
  std::vector<Point> worst;  ///< the 5 largest d^2
};

/// `reference_temperature` [degC]: a line's T less it is its dT. `registration`, when given,
/// takes instrument-frame points into the machine frame (y = R(w) Q + t). Throws
/// KinematicsError for a commanded pose the calibrated machine has no forward solution for.
Validation validate_calibration(const Config& calibrated, const std::vector<ToolPointMeasurement>& measurements, bool temperatures,
                                double reference_temperature, const std::optional<Eigen::Matrix<double, 6, 1>>& registration,
                                const std::string& command);

nlohmann::ordered_json validation_json(const Validation& v);
std::string validation_text(const Validation& v);

}  // namespace tricept::app
