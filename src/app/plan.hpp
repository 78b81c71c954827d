#pragma once
/// \file
/// `plan` as a typed result: the poses to measure for a calibration, chosen from random
/// candidates in the cube by an optimal-design criterion, against random plans; what the command
/// line renders (and writes to --out).

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "app/analyses.hpp"

namespace tricept::app {

struct PlanSummary {
  std::string config_source;
  int poses = 0, candidates = 0;
  std::string criterion;                 ///< D, A, E or G
  bool minimise = false;                 ///< smaller is better (A, G)
  MeasurementFrame frame = MeasurementFrame::machine;
  double sigma = 0.0;                    ///< the planned measurements' noise [mm]
  std::vector<std::string> parameters;   ///< the deviations planned for
  double value = 0.0;                    ///< the plan's criterion
  std::size_t random_plans = 0;
  double random_median = 0.0, random_best = 0.0;
  int exchanges = 0;
  double seconds = 0.0;
  std::vector<int> chosen;               ///< indices into the candidates
  std::string csv;                       ///< the poses as the CSV that calibrate's --poses reads
  std::string out;                       ///< where it is written ("": not)
};

/// The options checked, the candidates drawn, the deviations chosen, the exchange algorithm.
PlanSummary compute(const Config& config, const PlanAnalysisOptions& o);
nlohmann::ordered_json to_json(const PlanSummary& s);
std::string to_text(const PlanSummary& s);

}  // namespace tricept::app
