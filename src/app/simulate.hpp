#pragma once
/// \file
/// `simulate` as a typed result: synthetic tool-point measurements of a true machine (a config
/// with known deviations), at random poses of the nominal machine's cube or at a plan's commanded
/// lengths, or ISO 9283 cycles at the test poses; what the command line writes as the CSV that
/// `calibrate` (or `iso9283 --evaluate`) reads. It has no --json: the CSV is its rendering.

#include <array>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "app/analyses.hpp"
#include "tricept/acceptance/iso230_4.hpp"
#include "tricept/calibration/calibrate.hpp"

namespace tricept::app {

/// One point of an ISO 9283 cycle.
struct SimulatedCycle {
  int pose = 0, cycle = 0;                  ///< 1-5, 1-n
  Eigen::Vector3d point = Eigen::Vector3d::Zero();  ///< measured [mm], in the measurements' frame
};

/// One approach of an ISO 230-2 test.
struct SimulatedApproach {
  int target = 0, cycle = 0;                ///< 1-m, 1-n
  bool up = true;                           ///< the positive direction
  double deviation = 0.0;                   ///< [mm], along the line
};

struct SimulateSummary {
  std::string comment;                      ///< the file's first line ("# tricept-unc simulate: ..."), its provenance
  bool iso9283 = false;                     ///< ISO 9283 cycles (`cycles`) rather than calibration poses
  std::vector<SimulatedCycle> cycles;
  bool tracker = false;                     ///< each point with its covariance (a laser tracker's), else sigma
  std::vector<ToolPointMeasurement> measurements;
  /// [degC] a measurement, one a thermal input of the truth (its term's order), or none
  std::vector<std::array<double, kMaxThermalTerms>> temperature;
  std::vector<std::string> temperature_columns;  ///< "T" for one thermal input, else "T_NAME" each
  bool line = false;                        ///< an ISO 230-2 test (`approaches`) instead
  std::vector<SimulatedApproach> approaches;
  bool ballbar = false;                     ///< an ISO 230-4 circular test (`ccw`, `cw`) instead
  BallbarPath ccw, cw;                      ///< [rad, mm]
};

/// The options checked, the truth loaded, the poses chosen, the true machine measured.
SimulateSummary compute(const Config& nominal, const SimulateOptions& o);
/// The measurement CSV.
std::string to_text(const SimulateSummary& s);

}  // namespace tricept::app
