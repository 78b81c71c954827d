#pragma once
/// \file
/// `validate` as a typed result: a calibrated config checked on measurements it was not fitted
/// to (the mean squared Mahalanobis distance against 3, the share inside the 95 % ellipsoid, the
/// verdict); what the command line renders.

#include <optional>
#include <string>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "app/analyses.hpp"
#include "app/measurement_input.hpp"

namespace tricept::app {

struct ValidateSummary {
  std::string calibration;        ///< the calibrated config's file
  std::string measurements;       ///< where the points came from (a file, two joined files, "arrays")
  MeasurementFrame frame = MeasurementFrame::machine;
  std::optional<Eigen::Matrix<double, 6, 1>> registration;  ///< wx, wy, wz [rad], tx, ty, tz [mm] (instrument frame)
  bool temperatures = false;      ///< each point at its own temperature
  Validation validation;
  /// The stated uncertainty holds (or is conservative) on these points.
  bool passed() const { return validation.verdict != "understated"; }
};

/// The options checked, the calibration and the measurements read, the check (exit 2 for a bad
/// file, 3 where no pose reaches a point).
ValidateSummary compute(const ValidateOptions& o);
nlohmann::ordered_json to_json(const ValidateSummary& s);
std::string to_text(const ValidateSummary& s);

}  // namespace tricept::app
