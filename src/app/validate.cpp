// tricept-unc validate CAL.yaml MEAS.csv: a calibration checked on measurements it was not fitted to.
#include "app/analyses.hpp"
#include "app/measurement_input.hpp"
#include "app/options.hpp"
#include "io/config.hpp"
#include "io/errors.hpp"
#include "io/output.hpp"
#include "io/text.hpp"

namespace tricept::app {

Result validate(const ValidateOptions& o) {
  Result result;
  check_bounds("--reference-temperature", o.reference_temperature, bounds::temperature);
  check_bounds("--tracker-k", o.tracker.k, bounds::tracker_k);
  if (o.calibration.empty()) throw UsageError("validate: give the calibrated config CAL.yaml (written by calibrate --out) and the measurements");
  const bool instrument = o.frame == MeasurementFrame::instrument;
  if (instrument && !o.registration)
    throw UsageError("validate: --frame instrument needs --registration wx,wy,wz,tx,ty,tz (the instrument's pose, e.g. from calibrate "
                     "--frame instrument --json: a registration fitted to the checked points would take part of their error into itself)");
  if (o.registration && !instrument) throw UsageError("validate: --registration needs --frame instrument");
  if (o.registration) check_finite_value(*o.registration, "validate", "--registration");
  const Config cal = load_config_file(o.calibration);
  const LoadedMeasurements loaded = load_measurements({o.measurements, o.poses, o.points, o.points_unit, o.instrument, o.table, o.tracker}, "validate");
  const std::optional<Eigen::Matrix<double, 6, 1>> registration = o.registration;
  const Validation v = validate_calibration(cal, loaded.measurements, loaded.temperatures, o.reference_temperature, registration, "validate");
  if (o.json) {
    nlohmann::ordered_json j;
    j["command"] = "validate";
    j["calibration"] = o.calibration;
    j["measurements"] = loaded.source;
    j["frame"] = name_of(o.frame);
    if (registration) j["registration"] = text_of(*registration);
    j["temperatures"] = loaded.temperatures;
    j["validation"] = validation_json(v);
    result.document = j;
  } else {
    result.text = format("Validation of %s on %s (%s frame%s)\n", o.calibration.c_str(), loaded.source.c_str(), name_of(o.frame),
                         loaded.temperatures ? ", each point at its temperature" : "") +
                  validation_text(v);
  }
  if (v.verdict == "understated")
    result.warnings.push_back(format("validate: the calibration's stated uncertainty does not hold on these points: mean d^2 = %.3f, above "
                                     "3 + 2 x its standard error %.3f",
                                     v.mean_d2, v.mean_d2_se));
  return finish(result, v.verdict == "understated" ? kExitKinematics : kExitOk);
}

}  // namespace tricept::app
