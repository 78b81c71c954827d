// tricept-unc calibrate MEAS.csv: identify the machine's deviations from tool-point measurements.
#include <algorithm>
#include <cmath>
#include <cstdio>

#include "io/calibrated_config.hpp"
#include "app/measurement_input.hpp"
#include "app/calibrate.hpp"
#include "app/analyses.hpp"
#include "tricept/support/symmetric3.hpp"
#include "tricept/uncertainty/registration.hpp"
#include "io/errors.hpp"
#include "io/interrupt.hpp"
#include "io/measurements.hpp"
#include "app/model.hpp"
#include "app/options.hpp"
#include "io/output.hpp"
#include "io/staging.hpp"
#include "tricept/calibration/calibrate.hpp"
#include "tricept/kinematics/forward.hpp"
#include "tricept/kinematics/inverse.hpp"
#include "tricept/uncertainty/coverage.hpp"
#include "tricept/uncertainty/propagation.hpp"

namespace tricept::app {
namespace {

/// --params: "auto" (empty list) or names of deviations, comma separated; a thermal input's name
/// (`thermal.shop`, or one an element: `thermal.rods`, ...) identifies its expansion's relative
/// error, also after `auto` (`auto,thermal.shop`). `thermal` gets those names.
std::vector<int> parse_params(const std::string& text, std::vector<std::string>& thermal) {
  std::vector<int> out;
  if (text == "auto") return out;
  bool is_auto = false;
  for (const std::string& name : split_list(text)) {
    if (name == "auto" && out.empty() && thermal.empty() && !is_auto) {
      is_auto = true;
      continue;
    }
    if (name.rfind("thermal.", 0) == 0) {
      if (std::find(thermal.begin(), thermal.end(), name) != thermal.end())
        throw UsageError("calibrate: --params: '" + name + "' given twice");
      thermal.push_back(name);
      continue;
    }
    if (is_auto) throw UsageError("calibrate: --params: after auto only a thermal term (thermal.NAME) may follow, got '" + name + "'");
    int found = -1;
    for (int k = 0; k < kParameterCount; ++k)
      if (parameter_name(k) == name) found = k;
    if (found < 0) {
      throw UsageError("calibrate: --params: unknown parameter '" + name +
                       "' (expected auto, or deviations such as base.A.x, platform.C.z, central_joint.y, tool.z, rod.B.offset, rod.C.scale)");
    }
    if (std::find(out.begin(), out.end(), found) != out.end())
      throw UsageError("calibrate: --params: '" + name + "' given twice");
    out.push_back(found);
  }
  if (!is_auto && out.empty())
    throw UsageError("calibrate: --params: a thermal term alone: add the deviations, or auto (auto," + thermal.front() + ")");
  return out;
}

/// --loss none | huber:K | cauchy:K.
void parse_loss(const std::string& text, CalibrationOptions& o) {
  if (text == "none") return;
  const std::size_t colon = text.find(':');
  const std::string kind = text.substr(0, colon);
  if ((kind != "huber" && kind != "cauchy") || colon == std::string::npos)
    throw UsageError("calibrate: --loss: expected none, huber:K or cauchy:K, got '" + text + "'");
  const auto k = parse_numbers<1>({text.substr(colon + 1)}, {"K"}, "calibrate --loss");
  if (!(k[0] > 0.0)) throw UsageError("calibrate: --loss: the scale K must be positive, got " + text.substr(colon + 1));
  o.loss = kind == "huber" ? CalibrationLoss::huber : CalibrationLoss::cauchy;
  o.loss_scale = k[0];
}

std::string unit_of(int k) { return k >= parameter::rod_scale(0) ? "1" : "mm"; }

nlohmann::ordered_json names_json(const std::vector<int>& ks) {
  nlohmann::ordered_json j = nlohmann::ordered_json::array();
  for (int k : ks) j.push_back(calibration_parameter_name(k));
  return j;
}


CalibrationPointUncertainty uncertainty_at(const Config& config, const Eigen::Vector3d& Q, const std::string& where) {
  const InverseResult<double> ik = inverse_kinematics(config.model.geometry, Q);
  if (!has_pose(ik.status))
    throw KinematicsError(where + ": no inverse kinematics (" + std::string(to_string(ik.status)) + ")");
  const ModelSensitivity s = model_sensitivity(config, ik.trig, ik.pose.z, ik.rods, where);
  CalibrationPointUncertainty out;
  out.u = standard_uncertainties<3>(s.U_y);
  out.largest = coverage_ellipsoid(s.U_y, 0.95).largest_standard_uncertainty;
  return out;
}


CalibrationGridAccuracy registered_accuracy(const Config& config, const Cube& cube, const std::string& where) {
  std::vector<Eigen::Vector3d> points;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < 3; ++k) points.push_back(cube.lower() + 0.5 * cube.side * Eigen::Vector3d(i, j, k));
  const int N = static_cast<int>(points.size()), n = config.model.size();
  Eigen::MatrixXd J(3 * N, n);
  for (int i = 0; i < N; ++i) {
    const Eigen::Vector3d& Q = points[static_cast<std::size_t>(i)];
    const InverseResult<double> ik = inverse_kinematics(config.model.geometry, Q);
    if (!has_pose(ik.status))
      throw KinematicsError(where + format(": no inverse kinematics at (%g, %g, %g) mm (%s)", Q[0], Q[1], Q[2], std::string(to_string(ik.status)).c_str()));
    J.middleRows(3 * i, 3) = model_sensitivity(config, ik.trig, ik.pose.z, ik.rods, where).A;
  }
  const Eigen::MatrixXd C = J * config.model.U_x * J.transpose();
  const Eigen::MatrixXd R = registered_covariance(points, C);
  CalibrationGridAccuracy out;
  for (int i = 0; i < N; ++i) {
    out.raw = std::max(out.raw, std::sqrt(std::max(largest_eigenvalue_symmetric3(Eigen::Matrix3d(C.block<3, 3>(3 * i, 3 * i))), 0.0)));
    const double reg = std::sqrt(std::max(largest_eigenvalue_symmetric3(Eigen::Matrix3d(R.block<3, 3>(3 * i, 3 * i))), 0.0));
    if (reg > out.registered) {
      out.registered = reg;
      out.at = points[static_cast<std::size_t>(i)];
    }
  }
  return out;
}

nlohmann::ordered_json registered_json(const CalibrationGridAccuracy& a) {
  return {{"largest_standard_uncertainty_mm", a.raw}, {"registered_largest_standard_uncertainty_mm", a.registered},
          {"registered_largest_at_mm", to_json_vector(a.at)}};
}

nlohmann::ordered_json uncertainty_json(const CalibrationPointUncertainty& p) {
  return {{"standard_uncertainty_mm", to_json_vector(p.u)}, {"largest_standard_uncertainty_mm", p.largest}};
}

/// A unit mismatch (points in m or in read as mm, say) shows as a spread of the measured points
/// that is not that of the poses the controller commanded (the nominal machine's forward
/// kinematics; the spread is invariant to the instrument's registration): a ratio outside
/// [0.5, 2] is refused, with the unit that would fit. Returns how far the measured points lie
/// from the commanded ones on average [mm] (|mean(y - P(c))|: a frame mix-up shows there), 0
/// when no pose has a forward solution.
double check_points_unit(const Config& config, const std::vector<ToolPointMeasurement>& ms, LengthUnit unit) {
  std::vector<Eigen::Vector3d> nominal, measured;
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();
  for (const ToolPointMeasurement& m : ms) {
    const ForwardResult<double> fk = forward_kinematics_commanded(config.model.geometry, m.commanded);
    if (!has_pose(fk.status)) continue;  // calibrate names it
    nominal.push_back(fk.point);
    measured.push_back(m.point);
    offset += m.point - fk.point;
  }
  const double mean_offset = nominal.empty() ? 0.0 : (offset / static_cast<double>(nominal.size())).norm();
  if (nominal.size() < 3) return mean_offset;
  const auto spread = [](const std::vector<Eigen::Vector3d>& v) {
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    for (const auto& x : v) c += x;
    c /= static_cast<double>(v.size());
    double s = 0.0;
    for (const auto& x : v) s += (x - c).squaredNorm();
    return std::sqrt(s / static_cast<double>(v.size()));
  };
  const double sn = spread(nominal), sm = spread(measured);
  if (!(sn > 10.0)) return mean_offset;  // poses too close together to tell (against the noise, or a few um apart)
  const double ratio = sm / sn;
  if (ratio >= 0.5 && ratio <= 2.0) return mean_offset;
  const double given = length_unit_mm(unit);
  LengthUnit best = unit;
  double best_err = std::abs(std::log(ratio));
  for (LengthUnit u : kLengthUnits) {
    const double e = std::abs(std::log(ratio * length_unit_mm(u) / given));
    if (e < best_err) {
      best_err = e;
      best = u;
    }
  }
  throw UsageError(format("calibrate: the measured points spread over %.4g mm (read in %s), the commanded poses over %.4g mm: "
                          "a unit mismatch? (ratio %.4g%s)",
                          sm, name_of(unit), sn, ratio,
                          best != unit ? (std::string("; --points-unit ") + name_of(best) + " would fit").c_str() : ""));
}

MeasurementFiles measurement_files(const CalibrateOptions& o) {
  return {o.measurements, o.poses, o.points, o.points_unit, o.instrument, o.table, o.tracker};
}


CalibrationInput prepare(const Config& config, const CalibrateOptions& o) {
  CalibrationInput prep;
  CalibrationOptions& options = prep.options;
  std::vector<ToolPointMeasurement>& measurements = prep.measurements;
  std::vector<std::string> thermal_names;
  options.parameters = parse_params(o.params, thermal_names);
  parse_loss(o.loss, options);
  options.frame = o.frame;
  options.prior_covariance = prior_of_config(config);
  options.use_prior = o.prior;
  options.rank_tolerance = o.rank_tolerance;
  options.min_singular_value = o.min_singular_value;
  options.cancel = cancel_flag(o.cancel);
  LoadedMeasurements loaded = load_measurements(measurement_files(o), "calibrate");
  prep.separate = loaded.separate;
  prep.tracker = loaded.tracker;
  bool& temperatures = prep.temperatures = loaded.temperatures;
  // Per-line temperatures drive the config's thermal inputs (one, column T; or one an element,
  // columns T_NAME): the measurements are referred to the reference temperature, and with
  // thermal.NAME in --params that input's expansion is identified.
  if (!thermal_names.empty() && !temperatures)
    throw UsageError("calibrate: --params: '" + thermal_names.front() +
                     "': identifying a thermal term needs a temperature a line (column T, degC; or T_NAME an element)");
  const std::vector<const Input*> inputs = thermal_terms_of(config, loaded, "calibrate");  // reorders the temperatures
  measurements = std::move(loaded.measurements);
  for (const std::string& name : thermal_names) {
    std::size_t k = 0;
    while (k < inputs.size() && inputs[k]->name != name) ++k;
    if (k == inputs.size())
      throw UsageError("calibrate: --params: '" + name + "': the config's thermal input" + (inputs.size() == 1 ? " is " + inputs[0]->name : "s measured are " + [&] {
                         std::string s;
                         for (const Input* x : inputs) s += (s.empty() ? "" : ", ") + x->name;
                         return s;
                       }()));
    options.identify_thermal[k] = true;
  }
  for (std::size_t k = 0; k < inputs.size(); ++k) {
    options.thermal_direction[k] = inputs[k]->direction;
    CalibrationInput::ThermalTerm t;
    t.input = inputs[k];
    t.column = loaded.temperature_names.size() == 1 && loaded.temperature_names[0].empty() ? std::string("T") : "T_" + inputs[k]->name.substr(8);
    for (const auto& [name, e] : config.expansions)
      if (name == inputs[k]->name) t.expansion = e;  // after the calibration: (1 + kappa_k) times these
    for (std::size_t i = 0; i < measurements.size(); ++i) {
      const double T = measurements[i].temperature_deviation_K[k];
      t.t_low = i == 0 ? T : std::min(t.t_low, T);
      t.t_high = i == 0 ? T : std::max(t.t_high, T);
      measurements[i].temperature_deviation_K[k] -= o.reference_temperature;
    }
    prep.terms.push_back(t);
  }
  prep.mean_offset_mm = check_points_unit(config, measurements, o.points_unit);
  prep.source = loaded.source;
  return prep;
}


/// An identified value beyond this many standard deviations of its spread over machines built to
/// the config's prior (CalibrationResult::estimate_prior_sd: its own tolerance, what it absorbs
/// of the deviations left out, the noise) is not a machine's: for a normal spread a value as
/// far out has a probability of 6e-7.
constexpr double kPlausiblePriorMultiple = 5.0;

/// An identified kappa whose standard uncertainty exceeds this is not determined by the data (its
/// element's expansion known to less than half): reported so (warning; JSON `determined`).
constexpr double kKappaDetermined = 0.5;


/// The checks a fit must pass to be written as the machine's calibration: its chi-square test with
/// the left-out deviations' prior (chi2_consider, at most its upper bound), every identified
/// value within kPlausiblePriorMultiple standard deviations of its spread over the prior (where
/// the prior gives it one), and the temperatures inside the thermal input's
/// `temperature_range` (kDefaultTemperatureRange where none is stated); then the likely causes:
/// temperatures in degF or K, a tracker station in another unit than the points, points in the
/// instrument's frame read as the machine's.
CalibrationDoubts check_fit(const Config& config, const CalibrateOptions& o, const CalibrationInput& prep, const CalibrationResult& r) {
  CalibrationDoubts d;
  // The residuals against the noise and the left-out deviations at their prior (chi2_consider:
  // what the calibrated machine's stated uncertainty assumes), above the upper bound: the model
  // or the stated uncertainties do not explain the data. Below the lower one the stated noise is
  // larger than the residuals: the uncertainties are conservative, a warning only.
  if (r.chi2_consider > r.chi2_high)
    d.reasons.push_back(format("the chi-square test failed (chi2 = %.6g for %d degrees of freedom, %.6g with the left-out deviations' "
                               "prior, above the 95 %% bounds [%.6g, %.6g])",
                               r.chi2, r.dof, r.chi2_consider, r.chi2_low, r.chi2_high));
  struct Far {
    int k;
    double u, ratio;
  };
  std::vector<Far> far;
  for (std::size_t a = 0; a < r.parameters.size(); ++a) {
    const int k = r.parameters[a];
    const double u = a < static_cast<std::size_t>(r.estimate_prior_sd.size()) ? r.estimate_prior_sd[static_cast<Eigen::Index>(a)] : 0.0;
    if (u > 0.0 && std::abs(r.theta[k]) > kPlausiblePriorMultiple * u) far.push_back({k, u, std::abs(r.theta[k]) / u});
  }
  std::sort(far.begin(), far.end(), [](const Far& a, const Far& b) { return a.ratio > b.ratio; });
  if (!far.empty()) {
    std::string s = format("%zu identified deviation%s beyond %g standard deviations of what the config's prior allows:", far.size(),
                           far.size() == 1 ? "" : "s", kPlausiblePriorMultiple);
    for (std::size_t i = 0; i < std::min<std::size_t>(far.size(), 3); ++i)
      s += format("%s %s = %.4g %s (%.3g sd, sd = %.3g %s)", i ? "," : "", parameter_name(far[i].k).c_str(), r.theta[far[i].k],
                  unit_of(far[i].k).c_str(), far[i].ratio, far[i].u, unit_of(far[i].k).c_str());
    if (far.size() > 3) s += format(", and %zu more", far.size() - 3);
    d.reasons.push_back(s);
  }
  for (const CalibrationInput::ThermalTerm& t : prep.terms) {
    bool stated = false;
    const std::string& name = t.input->name;
    const std::array<double, 2> range = temperature_range_of(config, name, &stated);
    if (t.t_low < range[0] || t.t_high > range[1]) {
      d.reasons.push_back(format("the temperatures %s%.4g to %.4g degC leave the range %.4g to %.4g degC %s",
                                 prep.terms.size() > 1 ? (t.column + " ").c_str() : "", t.t_low, t.t_high, range[0], range[1],
                                 stated ? ("that the config states for " + name).c_str()
                                        : ("assumed where the config states none (" + name + "'s temperature_range)").c_str()));
      const auto inside = [&](double a, double b) { return a >= range[0] && b <= range[1]; };
      const double f0 = (t.t_low - 32.0) / 1.8, f1 = (t.t_high - 32.0) / 1.8;
      if (inside(f0, f1))
        d.causes.push_back(format("temperatures in degF: column %s is in degC (%.4g to %.4g degF are %.4g to %.4g degC)", t.column.c_str(),
                                  t.t_low, t.t_high, f0, f1));
      else if (inside(t.t_low - 273.15, t.t_high - 273.15))
        d.causes.push_back(format("temperatures in kelvin: column %s is in degC (%.4g to %.4g K are %.4g to %.4g degC)", t.column.c_str(),
                                  t.t_low, t.t_high, t.t_low - 273.15, t.t_high - 273.15));
    }
  }
  if (!d.any()) return d;
  // A station near the fixed frame's origin sits inside the machine's base: given in metres?
  if (prep.tracker && prep.tracker->station.cwiseAbs().maxCoeff() < 20.0)
    d.causes.push_back(format("the tracker station (%.4g, %.4g, %.4g) mm lies within 20 mm of the fixed frame's origin, inside the "
                              "machine's base: in another unit than the points? (--tracker takes the points' unit, --points-unit %s)",
                              prep.tracker->station[0], prep.tracker->station[1], prep.tracker->station[2], name_of(o.points_unit)));
  // Points in the machine frame that sit far from where the commanded poses put them.
  if (!prep.instrument_frame() && prep.mean_offset_mm > 1.0)
    d.causes.push_back(format("the measured points lie %.4g mm from the commanded poses on average: measured in the instrument's "
                              "frame? (--frame instrument identifies its registration)",
                              prep.mean_offset_mm));
  return d;
}



CalibrationFindings summarise(const Config& config, const CalibrateOptions& o, const CalibrationInput& prep, const CalibrationResult& r) {
  CalibrationFindings f;
  const int p = static_cast<int>(r.parameters.size());
  // The calibrated machine's standard uncertainty of deviation a of `machine_parameters` (the
  // fit's alone when there is none: a rank-deficient fit).
  const Eigen::MatrixXd& C = r.machine_covariance.size() > 0 ? r.machine_covariance : r.covariance;
  for (Eigen::Index a = 0; a < C.rows(); ++a) f.machine_sd.push_back(std::sqrt(std::max(C(a, a), 0.0)));
  // Correlations of the identified deviations above 0.9 in magnitude.
  for (int a = 0; a < p; ++a)
    for (int b = a + 1; b < p; ++b) {
      const double d = std::sqrt(r.covariance(a, a) * r.covariance(b, b));
      const double rho = d > 0.0 ? r.covariance(a, b) / d : 0.0;
      if (std::abs(rho) > 0.9) f.strong.push_back({r.parameters[static_cast<std::size_t>(a)], r.parameters[static_cast<std::size_t>(b)], rho});
    }
  // The largest normalised residuals.
  std::vector<int>& order = f.order;
  order.resize(r.residuals.size());
  for (std::size_t k = 0; k < order.size(); ++k) order[k] = static_cast<int>(k);
  std::sort(order.begin(), order.end(), [&](int a, int b) { return r.residuals[static_cast<std::size_t>(a)].normalised > r.residuals[static_cast<std::size_t>(b)].normalised; });
  f.shown = std::min<std::size_t>(5, order.size());

  // The calibrated config, written atomically, only from a full-rank fit.
  std::string& calibrated_yaml = f.calibrated_yaml;
  if (r.status == CalibrationStatus::ok) {
    const std::string header = format(
        "Calibrated machine, written by tricept-unc calibrate from %s (%d measurements, %s frame)\n"
        "nominal config: %s\n"
        "fit: chi2 = %.6g for %d degrees of freedom (95 %% bounds [%.6g, %.6g]: %s), s0^2 = %.6g, RMS residual %.6g mm\n"
        "Every command takes this file; ik returns, and fk takes, the commanded lengths.",
        prep.source.c_str(), r.measurements, name_of(o.frame), config.source.c_str(), r.chi2, r.dof, r.chi2_low, r.chi2_high,
        r.chi2_passed ? "passed" : "FAILED", r.s0_squared, r.rms_residual_mm);
    // The calibrated geometry is the machine's at --reference-temperature: its thermal inputs say so.
    Config nominal = config;
    for (ThermalSensor& t : nominal.thermal_sensors) t.reference_temperature = o.reference_temperature;
    calibrated_yaml = calibrated_config_yaml(nominal, r, header);
    f.calibrated = parse_config(calibrated_yaml, "calibrated config");
  }
  // Before and after: what `point` states at the cube's centre on the nominal config and on the
  // calibrated one (as written, read back).
  if (f.calibrated && config.cube) {
    f.centre = config.cube->center;
    f.before = uncertainty_at(config, *f.centre, "calibrate: the nominal machine at the cube's centre");
    const Config& calibrated = *f.calibrated;
    f.after = uncertainty_at(calibrated, *f.centre, "calibrate: the calibrated machine at the cube's centre");
    f.grid_before = registered_accuracy(config, *config.cube, "calibrate: the nominal machine on the cube's grid");
    f.grid_after = registered_accuracy(calibrated, *config.cube, "calibrate: the calibrated machine on the cube's grid");
  }
  return f;
}

/// calibrate's document (--json).
nlohmann::ordered_json calibration_document(const std::string& config_source, const CalibrateOptions& o, const CalibrationInput& prep,
                                            const CalibrationResult& r, const CalibrationFindings& f, const CalibrationDoubts& doubts, bool written) {
  const int p = static_cast<int>(r.parameters.size());
  nlohmann::ordered_json j;
  j["command"] = "calibrate";
  j["config"] = config_source;
  if (prep.separate) {
    j["poses_file"] = o.poses;
    j["points_file"] = o.points;
    j["points_unit"] = name_of(o.points_unit);
  } else if (o.table) {
    j["measurements_from"] = "arrays";  // Python's (CalibrateOptions::table)
  } else {
    j["measurements_file"] = o.measurements;
  }
  j["status"] = to_string(r.status);
  if (r.status != CalibrationStatus::ok) j["message"] = r.message;
  j["frame"] = name_of(o.frame);
  j["prior"] = o.prior;
  j["loss"] = o.loss;
  nlohmann::ordered_json params = nlohmann::ordered_json::array();
  for (int a = 0; a < p; ++a) {
    const int k = r.parameters[static_cast<std::size_t>(a)];
    params.push_back({{"name", parameter_name(k)}, {"unit", unit_of(k)}, {"value", r.theta[k]},
                      {"standard_uncertainty", f.machine_u(a)},
                      {"standard_uncertainty_fit", std::sqrt(std::max(r.covariance(a, a), 0.0))}});
  }
  j["parameters"] = params;
  nlohmann::ordered_json considered = nlohmann::ordered_json::array();
  for (std::size_t c = 0; c < r.considered.size(); ++c) {
    const int k = r.considered[c];
    considered.push_back({{"name", parameter_name(k)}, {"unit", unit_of(k)},
                          {"standard_uncertainty", f.machine_u(p + static_cast<int>(c))}});
  }
  j["considered"] = considered;
  if (prep.temperatures) {
    // One object for the single sensor (column T), one a term in an array for several.
    nlohmann::ordered_json all = nlohmann::ordered_json::array();
    for (std::size_t k = 0; k < prep.terms.size(); ++k) {
      const CalibrationInput::ThermalTerm& t = prep.terms[k];
      nlohmann::ordered_json th = {{"input", t.input->name}, {"reference_temperature_C", o.reference_temperature},
                                   {"temperature_range_C", {t.t_low, t.t_high}}, {"identified", r.thermal_identified[k]}};
      if (prep.terms.size() > 1) th["column"] = t.column;
      if (r.thermal_identified[k]) {
        const ThermalExpansion e = t.expansion.scaled(1.0 + r.thermal_scale[k]);
        th["scale"] = r.thermal_scale[k];
        th["standard_uncertainty"] = std::sqrt(std::max(r.thermal_scale_variance[k], 0.0));
        if (prep.terms.size() > 1) th["determined"] = std::sqrt(std::max(r.thermal_scale_variance[k], 0.0)) <= kKappaDetermined;
        th["expansion_calibrated"] = {{"rods", e.rods}, {"base", e.base}, {"platform", e.platform}, {"tool", e.tool}};
      }
      all.push_back(th);
    }
    j["thermal"] = all.size() == 1 ? all[0] : all;
  }
  j["covariance"] = to_json(r.covariance);
  if (r.machine_covariance.size() > 0)
    j["machine_covariance"] = {{"parameters", names_json(r.machine_parameters)}, {"matrix", to_json(r.machine_covariance)}};
  if (f.centre)
    j["uncertainty_at_cube_centre"] = {{"point_mm", to_json_vector(*f.centre)}, {"before", uncertainty_json(f.before)}, {"after", uncertainty_json(f.after)}};
  if (f.centre)
    j["uncertainty_over_cube_grid"] = {{"grid", "3x3x3 of the config's cube"},
                                       {"registration", "least squares, 6 rigid degrees of freedom over the grid's points"},
                                       {"before", registered_json(f.grid_before)},
                                       {"after", registered_json(f.grid_after)}};
  nlohmann::ordered_json cor = nlohmann::ordered_json::array();
  for (const CalibrationFindings::Pair& s : f.strong) cor.push_back({{"a", parameter_name(s.a)}, {"b", parameter_name(s.b)}, {"correlation", s.rho}});
  j["correlations_above_0_9"] = cor;
  if (prep.instrument_frame()) {
    j["registration"] = {{"rotation_vector_rad", to_json_vector(r.registration.head<3>())},
                         {"translation_mm", to_json_vector(r.registration.tail<3>())},
                         {"covariance", to_json(r.registration_covariance)}};
  }
  j["fit"] = {{"measurements", r.measurements}, {"residuals", r.residual_count}, {"unknowns", r.unknowns}, {"dof", r.dof},
              {"chi2", r.chi2}, {"chi2_low", r.chi2_low}, {"chi2_high", r.chi2_high}, {"chi2_passed", r.chi2_passed},
              {"chi2_consider", r.chi2_consider}, {"chi2_consider_passed", r.chi2_consider_passed},
              {"s0_squared", r.s0_squared}, {"rms_residual_mm", r.rms_residual_mm}, {"iterations", r.iterations}};
  nlohmann::ordered_json largest = nlohmann::ordered_json::array(), down = nlohmann::ordered_json::array();
  for (std::size_t i = 0; i < f.shown; ++i) {
    const auto& m = prep.measurements[static_cast<std::size_t>(f.order[i])];
    largest.push_back({{"id", m.id}, {"line", m.line}, {"normalised", r.residuals[static_cast<std::size_t>(f.order[i])].normalised},
                       {"residual_mm", to_json_vector(r.residuals[static_cast<std::size_t>(f.order[i])].residual_mm)}});
  }
  for (std::size_t k = 0; k < r.residuals.size(); ++k)
    if (r.residuals[k].down_weighted)
      down.push_back({{"id", prep.measurements[k].id}, {"line", prep.measurements[k].line}, {"normalised", r.residuals[k].normalised},
                      {"weight", r.residuals[k].weight}});
  j["largest_residuals"] = largest;
  j["down_weighted"] = down;
  const Identifiability& id = r.identifiability;
  nlohmann::ordered_json nulls = nlohmann::ordered_json::array();
  for (const NullDirection& d : id.null_space) {
    nlohmann::ordered_json comps = nlohmann::ordered_json::array();
    for (const auto& [k, c] : d.components) comps.push_back({{"name", calibration_parameter_name(k)}, {"coefficient", c}});
    nulls.push_back({{"singular_value", d.singular_value}, {"scaled_singular_value", d.scaled_singular_value}, {"components", comps}});
  }
  j["identifiability"] = {{"rank", id.rank}, {"candidates", names_json(id.candidates)}, {"identifiable", names_json(id.identifiable)},
                          {"not_identifiable", names_json(id.not_identifiable)}, {"no_prior", names_json(id.no_prior)},
                          {"null_space", nulls}, {"condition", r.condition},
                          {"observability", {{"O1", r.observability[0]}, {"O2", r.observability[1]}, {"O3", r.observability[2]}, {"O4", r.observability[3]}}}};
  j["seconds"] = {{"solve", r.solve_seconds}, {"covariance", r.covariance_seconds}};
  if (o.holdout > 0.0) {
    j["holdout"] = {{"fraction", o.holdout}, {"rule", "line k held out when floor((k + 1) h) > floor(k h)"},
                    {"fitted", r.measurements}, {"held_out", f.held_out}};
    if (f.holdout) j["holdout"]["validation"] = validation_json(*f.holdout);
  }
  if (r.status == CalibrationStatus::ok) {
    nlohmann::ordered_json failed = nlohmann::ordered_json::array(), causes = nlohmann::ordered_json::array();
    for (const std::string& x : doubts.reasons) failed.push_back(x);
    for (const std::string& x : doubts.causes) causes.push_back(x);
    j["checks"] = {{"passed", !doubts.any()}, {"failed", failed}, {"likely_causes", causes},
                   {"plausible_prior_multiple", kPlausiblePriorMultiple}, {"forced", written && doubts.any()}};
  }
  if (written) j["out"] = o.out;
  return j;
}

/// calibrate's table.
std::string calibration_text(const std::string& config_source, const CalibrateOptions& o, const CalibrationInput& prep, const CalibrationResult& r,
                             const CalibrationFindings& f, const CalibrationDoubts& doubts, bool written) {
  const int p = static_cast<int>(r.parameters.size());
  std::string s = format("Calibration from %s: %d measurements, %s frame, config %s\n", prep.source.c_str(), r.measurements,
                         name_of(o.frame), config_source.c_str());
  s += format("status: %s%s%s\n", to_string(r.status), r.message.empty() ? "" : ": ", r.message.c_str());
  if (p > 0)
    s += format("fit: chi2 = %.6g for %d degrees of freedom (95 %% bounds [%.6g, %.6g]): %s;  s0^2 = %.6g;  RMS residual %.3g um\n",
                r.chi2, r.dof, r.chi2_low, r.chi2_high, r.chi2_passed ? "passed" : "FAILED", r.s0_squared, 1e3 * r.rms_residual_mm);
  if (p > 0 && !r.considered.empty())
    s += format("     with the %zu left-out deviations at their prior (what u below assumes): chi2 = %.6g: %s\n", r.considered.size(),
                r.chi2_consider, r.chi2_consider_passed ? "passed" : "FAILED");
  s += format("identified %d deviations (rank %d of %zu candidates), condition number %.3g, O1 %.3g\n", p,
              r.identifiability.rank, r.identifiability.candidates.size(), r.condition, r.observability[0]);
  s += format("%-22s %16s %14s %14s %5s\n", "parameter", "value", "u", "u (fit alone)", "unit");
  for (int a = 0; a < p; ++a) {
    const int k = r.parameters[static_cast<std::size_t>(a)];
    s += format("%-22s %16.6e %14.3e %14.3e %5s\n", parameter_name(k).c_str(), r.theta[k], f.machine_u(a),
                std::sqrt(std::max(r.covariance(a, a), 0.0)), unit_of(k).c_str());
  }
  for (std::size_t k = 0; k < prep.terms.size(); ++k) {
    const CalibrationInput::ThermalTerm& t = prep.terms[k];
    s += format("temperatures %s%.4g to %.4g degC, referred to %.4g degC through %s%s\n", prep.terms.size() > 1 ? (t.column + " ").c_str() : "",
                t.t_low, t.t_high, o.reference_temperature, t.input->name.c_str(),
                r.thermal_identified[k] ? "" : " (its expansion as the config states it)");
  }
  for (std::size_t k = 0; k < prep.terms.size(); ++k) {
    if (!r.thermal_identified[k]) continue;
    const ThermalExpansion e = prep.terms[k].expansion.scaled(1.0 + r.thermal_scale[k]);
    std::string coefficients;  // the single sensor's: its rods'; an element's: its own parts'
    if (prep.terms.size() == 1) coefficients = format("rods %.4g/K", e.rods);
    for (const auto& [part, value] : {std::pair{"rods", e.rods}, {"base", e.base}, {"platform", e.platform}, {"tool", e.tool}})
      if (prep.terms.size() > 1 && value != 0.0) coefficients += format("%s%s %.4g/K", coefficients.empty() ? "" : ", ", part, value);
    const double u = std::sqrt(std::max(r.thermal_scale_variance[k], 0.0));
    s += format("%-22s %16.6e %14.3e %14s %5s  (the expansion: (1 + kappa) times the config's; %s)\n",
                (prep.terms[k].input->name + " kappa").c_str(), r.thermal_scale[k], u, "", "1", coefficients.c_str());
    if (!(u <= kKappaDetermined))
      s += format("warning: %s's kappa is not determined by these data (u = %.3g: its expansion known to less than half); its "
                  "temperatures spread too little, or its element moves the tool point too little beside the noise: hold it (leave it "
                  "out of --params)\n", prep.terms[k].input->name.c_str(), u);
  }
  if (!r.considered.empty())
    s += format("u: the calibrated machine's, with the %zu deviations left out (held at nominal, their prior considered); "
                "u (fit alone): if they were zero\n", r.considered.size());
  if (f.centre)
    s += format("at the cube's centre (%.4g, %.4g, %.4g) mm, sqrt(lambda_max(U_y)): %.4f um before calibration, %.4f um after "
                "(u(Qx, Qy, Qz) = %.4f, %.4f, %.4f um)\n",
                (*f.centre)[0], (*f.centre)[1], (*f.centre)[2], 1e3 * f.before.largest, 1e3 * f.after.largest, 1e3 * f.after.u[0],
                1e3 * f.after.u[1], 1e3 * f.after.u[2]);
  if (f.centre)
    s += format("over a 3x3x3 grid of the cube, the largest sqrt(lambda_max(U_y)): %.4f um before calibration, %.4f um after; "
                "after a rigid registration over the grid (what an instrument registered to the machine by a best fit sees): "
                "%.4f um before, %.4f um after (largest at (%.4g, %.4g, %.4g) mm)\n",
                1e3 * f.grid_before.raw, 1e3 * f.grid_after.raw, 1e3 * f.grid_before.registered, 1e3 * f.grid_after.registered,
                f.grid_after.at[0], f.grid_after.at[1], f.grid_after.at[2]);
  if (prep.instrument_frame()) {
    s += format("registration: rotation vector (%.6g, %.6g, %.6g) rad, translation (%.6f, %.6f, %.6f) mm\n", r.registration[0],
                r.registration[1], r.registration[2], r.registration[3], r.registration[4], r.registration[5]);
    s += "instrument frame: the deviations are those the registration cannot explain, so their values depend on how the frame "
         "is fixed (a gauge freedom: a deviation alone is not physical, its effect on the tool point is); compare calibrations "
         "by the points they predict (point, path), not deviation by deviation\n";
  }
  if (!r.identifiability.not_identifiable.empty() || !r.identifiability.no_prior.empty()) {
    s += "left out:";
    for (int k : r.identifiability.not_identifiable) s.append(" ").append(parameter_name(k));
    s += r.identifiability.not_identifiable.empty() ? "" : " (not identifiable, or known less well than their prior)";
    for (int k : r.identifiability.no_prior) s.append(" ").append(parameter_name(k));
    s += r.identifiability.no_prior.empty() ? "" : " (no prior uncertainty in the config)";
    s += "\n";
  }
  const std::size_t null_count = r.identifiability.null_space.size();
  for (std::size_t i = 0; i < null_count; ++i) {
    // The weakest few and the strongest few; all of them in --json.
    if (null_count > 6 && i == 3) s += format("  ... %zu more (all of them in --json)\n", null_count - 6);
    if (null_count > 6 && i >= 3 && i < null_count - 3) continue;
    const NullDirection& d = r.identifiability.null_space[i];
    s += format("  %s (s = %.2g, %.2g of the largest):", d.scaled_singular_value > 0.0 && d.singular_value > o.rank_tolerance ? "weak" : "not determined",
                d.scaled_singular_value, d.singular_value);
    for (std::size_t c = 0; c < std::min<std::size_t>(d.components.size(), 6); ++c)
      s += format(" %+.3f %s", d.components[c].second, calibration_parameter_name(d.components[c].first).c_str());
    s += "\n";
  }
  for (const CalibrationFindings::Pair& q : f.strong) s += format("correlation %+.4f: %s, %s\n", q.rho, parameter_name(q.a).c_str(), parameter_name(q.b).c_str());
  if (!r.residuals.empty()) s += "largest residuals:";
  for (std::size_t i = 0; i < f.shown; ++i)
    s += format(" %s %.2f", prep.measurements[static_cast<std::size_t>(f.order[i])].id.c_str(), r.residuals[static_cast<std::size_t>(f.order[i])].normalised);
  if (!r.residuals.empty()) s += " (normalised)\n";
  for (std::size_t k = 0; k < r.residuals.size(); ++k)
    if (r.residuals[k].down_weighted)
      s += format("down-weighted: %s (line %d), normalised residual %.2f, weight %.3f\n", prep.measurements[k].id.c_str(),
                  prep.measurements[k].line, r.residuals[k].normalised, r.residuals[k].weight);
  s += format("solve %.3f s, covariance %.3f s\n", r.solve_seconds, r.covariance_seconds);
  if (o.holdout > 0.0) {
    s += format("held out: %d of %d measurements (every %.4g-th), fitted on the other %d\n", f.held_out, f.held_out + r.measurements,
                1.0 / o.holdout, r.measurements);
    if (f.holdout) s += validation_text(*f.holdout);
  }
  if (r.status == CalibrationStatus::ok && doubts.any()) s += "checks FAILED: " + doubts.line() + "\n";
  if (written) s += "calibrated config written to " + o.out + (doubts.any() ? " (forced)\n" : "\n");
  return s;
}

/// What the command line says of a fit beside its result: the refusal, the failed checks, a
/// rank-deficient fit; and the exit code.
Result calibrate_verdict(const CalibrateSummary& s, Result& result) {
  const CalibrationResult& r = s.fit;
  const CalibrationDoubts& doubts = s.doubts;
  const CalibrateOptions& o = s.options;
  const bool refused = s.refused, written = s.written;
  if (refused) {
    result.warnings.push_back("calibrate: not written to " + o.out + ": " + doubts.line() + "; --force writes it anyway");
    return finish(result, kExitKinematics);
  }
  if (!r.chi2_passed && r.status == CalibrationStatus::ok)
    result.warnings.push_back(format("calibrate: the chi-square test failed (chi2 = %.6g, 95 %% bounds [%.6g, %.6g]): the model or the stated uncertainties do not fit the data%s",
                 r.chi2, r.chi2_low, r.chi2_high,
                 r.chi2_consider_passed ? format("; with the left-out deviations' prior (chi2 = %.6g) they do, as the calibrated machine's uncertainty assumes", r.chi2_consider).c_str() : ""));
  if (doubts.any()) {
    CalibrationDoubts rest = doubts;  // the other checks: the chi-square test has its line above
    if (r.chi2_consider > r.chi2_high) rest.reasons.erase(rest.reasons.begin());
    if (rest.any()) result.warnings.push_back("calibrate: " + rest.line());
    else if (!rest.causes.empty()) result.warnings.push_back("calibrate: likely cause of the failed chi-square test: " + CalibrationDoubts::joined(rest.causes));
    if (written) result.warnings.push_back("calibrate: " + o.out + " written with --force although the fit failed its checks");
  }
  if (r.status == CalibrationStatus::rank_deficient) {
    result.warnings.push_back(format("calibrate: %s%s", r.message.c_str(),
                 o.out.empty() ? "" : "; no calibrated config written"));
    return finish(result, kExitCalibration);
  }
  return finish(result, kExitOk);
}

}  // namespace

CalibrateSummary compute(const Config& config, const CalibrateOptions& o) {
  check_bounds("--reference-temperature", o.reference_temperature, bounds::temperature);
  check_bounds("--tracker-k", o.tracker.k, bounds::tracker_k);
  check_bounds("--rank-tol", o.rank_tolerance, bounds::rank_tolerance);
  check_bounds("--min-sv", o.min_singular_value, bounds::min_singular_value);
  check_bounds("--holdout", o.holdout, bounds::holdout);
  CalibrationInput prep = prepare(config, o);
  std::vector<ToolPointMeasurement> held;
  if (o.holdout > 0.0) {
    std::vector<ToolPointMeasurement> fit;
    for (std::size_t k = 0; k < prep.measurements.size(); ++k) {
      const bool out = std::floor(static_cast<double>(k + 1) * o.holdout) > std::floor(static_cast<double>(k) * o.holdout);
      (out ? held : fit).push_back(std::move(prep.measurements[k]));
    }
    if (held.empty())
      throw UsageError(format("calibrate: --holdout %g of %zu measurements holds none out", o.holdout, fit.size()));
    prep.measurements = std::move(fit);
  }
  const CalibrationResult r = calibrate(config.model.geometry, prep.measurements, prep.options);
  throw_if_cancelled(o.cancel);
  switch (r.status) {
    case CalibrationStatus::invalid_input: throw UsageError("calibrate: " + r.message);
    case CalibrationStatus::no_forward_solution: throw KinematicsError("calibrate: " + r.message);
    case CalibrationStatus::not_converged: throw KinematicsError("calibrate: " + r.message);
    case CalibrationStatus::cancelled: throw_if_cancelled(o.cancel); throw KinematicsError("calibrate: cancelled");
    default: break;
  }
  CalibrationDoubts doubts = r.status == CalibrationStatus::ok ? check_fit(config, o, prep, r) : CalibrationDoubts{};
  CalibrationFindings f = summarise(config, o, prep, r);
  f.held_out = static_cast<int>(held.size());
  if (!held.empty() && f.calibrated) {
    // The written calibration (read back) on the measurements it did not see, in the machine
    // frame (instrument-frame points through the fit's registration); temperatures as referred.
    std::optional<Eigen::Matrix<double, 6, 1>> registration;
    if (prep.instrument_frame()) registration = r.registration;
    f.holdout = validate_calibration(*f.calibrated, held, prep.temperatures, 0.0, registration, "calibrate --holdout");
    if (f.holdout->verdict == "understated")
      doubts.reasons.push_back(format("the held-out check failed: mean d^2 = %.3f on %d points, above 3 + 2 x its standard error %.3f",
                                      f.holdout->mean_d2, f.holdout->points, f.holdout->mean_d2_se));
  }
  // A fit that fails its checks is not written (exit 3) unless forced; a forced one says so in
  // its header's first line.
  CalibrateSummary s;
  s.config_source = config.source;
  s.options = o;
  s.options.cancel = nullptr;
  s.refused = !o.out.empty() && !f.calibrated_yaml.empty() && doubts.any() && !o.force;
  s.written = !o.out.empty() && !f.calibrated_yaml.empty() && !s.refused;
  s.input = std::move(prep);
  s.fit = r;
  s.doubts = std::move(doubts);
  s.findings = std::move(f);
  return s;
}

std::string CalibrateSummary::out_text() const {
  return (doubts.any() ? "# FORCED: written with --force although the fit failed its checks: " + doubts.line() + "\n" : "") +
         findings.calibrated_yaml;
}

nlohmann::ordered_json to_json(const CalibrateSummary& s) {
  return calibration_document(s.config_source, s.options, s.input, s.fit, s.findings, s.doubts, s.written);
}

std::string to_text(const CalibrateSummary& s) {
  return calibration_text(s.config_source, s.options, s.input, s.fit, s.findings, s.doubts, s.written);
}

Result calibrate(const Config& config, const CalibrateOptions& o) {
  const CalibrateSummary s = compute(config, o);
  if (s.written) write_file_atomic(o.out, s.out_text());
  Result result = rendered(s, o.json);
  return calibrate_verdict(s, result);
}

}  // namespace tricept::app
