#pragma once
/// \file
/// `compensate` as a typed result: a program corrected for the calibrated machine whose
/// controller keeps its nominal kinematics (written to --out as it is corrected), or a volumetric
/// compensation table (--table); the result is what the run found (the corrections, what the
/// compensated machine still misses); what the command line renders.

#include <cmath>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "app/analyses.hpp"
#include "app/temperature.hpp"

namespace tricept::app {

/// What the run found.
struct CompensationCounts {
  long points = 0, lines = 0;
  double largest = 0.0, sum_sq = 0.0;  ///< |Q_c - Q| [mm]
  long largest_line = 0;
  double worst_u = 0.0;  ///< the largest sqrt(lambda_max) of the calibrated machine at a target [mm]
  long worst_u_line = 0;
  Eigen::Vector3d worst_u_at = Eigen::Vector3d::Zero();
  int max_iterations = 0;
  double largest_sag = 0.0;  ///< --deflection: the largest |d| corrected [mm] (--table: on its grid)
  long largest_sag_line = 0;
};

struct CompensateSummary {
  std::string calibration;          ///< the calibrated config's file
  std::string calibration_sha256;   ///< its SHA-256 (a program's header names it)
  std::string controller;           ///< the controller's nominal config
  double coverage_factor = 2.0;
  bool deflection = false;          ///< --deflection: the sag corrected too
  std::vector<TemperatureReading> temperatures;  ///< --temperature: the calibrated machine's as measured
  // A program:
  std::string program, out;
  CompensationCounts counts;
  // A table (--table):
  bool table = false;
  std::string table_file;
  int nodes_per_side = 0;
  double spacing_mm = 0.0, interpolation_error_mm = 0.0, largest_correction_mm = 0.0;
  /// --temperatures: the tables' temperatures [degC], the spatial interpolation's error at them
  /// (interpolation_error_mm is then the larger of it and the next) and linear interpolation's in
  /// T at each interval's middle, on the grid twice as fine [mm].
  std::vector<double> table_temperatures;
  double spatial_error_mm = 0.0, temperature_error_mm = 0.0;
  /// The corrections' RMS [mm].
  double rms() const { return std::sqrt(counts.sum_sq / static_cast<double>(counts.points)); }
};

/// The options checked, the calibration and the controller's config loaded and matched, the
/// program corrected line by line into --out (atomically), or the table computed and written.
CompensateSummary compute(const CompensateOptions& o);
nlohmann::ordered_json to_json(const CompensateSummary& s);
std::string to_text(const CompensateSummary& s);

}  // namespace tricept::app
