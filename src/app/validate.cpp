// tricept-unc validate CAL.yaml MEAS.csv: a calibration checked on measurements it was not fitted to.
#include "app/validate.hpp"
#include "app/analyses.hpp"
#include "app/measurement_input.hpp"
#include "app/options.hpp"
#include "io/config.hpp"
#include "io/errors.hpp"
#include "io/output.hpp"
#include "io/text.hpp"

namespace tricept::app {

ValidateSummary compute(const ValidateOptions& o) {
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
  LoadedMeasurements loaded = load_measurements({o.measurements, o.poses, o.points, o.points_unit, o.instrument, o.table, o.tracker}, "validate");
  (void)thermal_terms_of(cal, loaded, "validate");  // the temperatures in the calibration's terms' order
  ValidateSummary s;
  s.calibration = o.calibration;
  s.measurements = loaded.source;
  s.frame = o.frame;
  s.registration = o.registration;
  s.temperatures = loaded.temperatures;
  s.validation = validate_calibration(cal, loaded.measurements, loaded.temperatures, o.reference_temperature, s.registration, "validate");
  return s;
}

nlohmann::ordered_json to_json(const ValidateSummary& s) {
  nlohmann::ordered_json j;
  j["command"] = "validate";
  j["calibration"] = s.calibration;
  j["measurements"] = s.measurements;
  j["frame"] = name_of(s.frame);
  if (s.registration) j["registration"] = text_of(*s.registration);
  j["temperatures"] = s.temperatures;
  j["validation"] = validation_json(s.validation);
  return j;
}

std::string to_text(const ValidateSummary& s) {
  return format("Validation of %s on %s (%s frame%s)\n", s.calibration.c_str(), s.measurements.c_str(), name_of(s.frame),
                s.temperatures ? ", each point at its temperature" : "") +
         validation_text(s.validation);
}

Result validate(const ValidateOptions& o) {
  const ValidateSummary s = compute(o);
  Result result = rendered(s, o.json);
  const Validation& v = s.validation;
  if (!s.passed())
    result.warnings.push_back(format("validate: the calibration's stated uncertainty does not hold on these points: mean d^2 = %.3f, above "
                                     "3 + 2 x its standard error %.3f",
                                     v.mean_d2, v.mean_d2_se));
  return finish(result, s.passed() ? kExitOk : kExitKinematics);
}

}  // namespace tricept::app
