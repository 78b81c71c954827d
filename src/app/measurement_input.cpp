// Tool-point measurements as calibrate and validate read them, and the held-out check of a
// calibration (app/measurement_input.hpp).
#include "app/measurement_input.hpp"

#include <algorithm>
#include <cmath>

#include "app/model.hpp"
#include "io/errors.hpp"
#include "io/output.hpp"
#include "io/text.hpp"
#include "tricept/calibration/simulate.hpp"  // rotation_of_vector
#include "tricept/kinematics/forward.hpp"
#include "tricept/kinematics/inverse.hpp"
#include "tricept/model/parameters.hpp"
#include "tricept/support/symmetric3.hpp"

namespace tricept::app {

LoadedMeasurements load_measurements(const MeasurementFiles& f, const std::string& command) {
  LoadedMeasurements out;
  const std::optional<InstrumentModel>& instrument = f.instrument;
  if (instrument && (!(instrument->a_um > 0.0) || !(instrument->b_um_per_m >= 0.0) || !std::isfinite(instrument->a_um) ||
                     !std::isfinite(instrument->b_um_per_m)))
    throw UsageError(command + ": --instrument: A must be positive and B not negative");
  if (f.table) {
    if (!f.measurements.empty() || !f.poses.empty() || !f.points.empty())
      throw UsageError(command + ": give the measurements as arrays or as files, not both");
    const double unit_mm = length_unit_mm(f.points_unit);
    out.tracker = tracker_from_options(f.tracker, command);
    if (out.tracker) out.tracker->station *= unit_mm;
    for (const auto& [name, column] : temperature_columns(*f.table)) out.temperature_names.push_back(name);
    out.temperatures = !out.temperature_names.empty();
    out.measurements = measurements_from_csv(*f.table, instrument, out.tracker, unit_mm);
    out.source = f.table->source;
    return out;
  }
  const bool separate = out.separate = !f.poses.empty() || !f.points.empty();
  if (separate == !f.measurements.empty())
    throw UsageError(command + ": give the measurements as one file MEAS.csv or as --poses POSES.csv --points POINTS.csv");
  if (separate && (f.poses.empty() || f.points.empty()))
    throw UsageError(command + ": " + (f.poses.empty() ? "--points needs --poses POSES.csv" : "--poses needs --points POINTS.csv"));
  const double unit_mm = length_unit_mm(f.points_unit);
  // The station in the points' unit, as the instrument's software gives both.
  out.tracker = tracker_from_options(f.tracker, command);
  if (out.tracker) out.tracker->station *= unit_mm;
  if (separate) {
    const CsvTable points = read_csv_file(f.points);
    for (const auto& [name, column] : temperature_columns(points)) out.temperature_names.push_back(name);
    out.temperatures = !out.temperature_names.empty();
    out.measurements = measurements_from_files(read_csv_file(f.poses), points, instrument, out.tracker, unit_mm);
  } else {
    const CsvTable table = read_csv_file(f.measurements);
    for (const auto& [name, column] : temperature_columns(table)) out.temperature_names.push_back(name);
    out.temperatures = !out.temperature_names.empty();
    out.measurements = measurements_from_csv(table, instrument, out.tracker, unit_mm);
  }
  out.source = separate ? f.poses + " and " + f.points : f.measurements;
  return out;
}

const Input* thermal_input_of(const Config& config, bool temperatures, const std::string& command) {
  const Input* found = nullptr;
  int count = 0;
  for (const Input& x : config.model.inputs)
    if (x.unit == "K") {
      found = &x;
      ++count;
    }
  if (temperatures && count == 0)
    throw UsageError(command + ": the measurements have temperatures (column T) but the config has no thermal input (thermal.NAME with its expansion coefficients)");
  if (temperatures && count > 1)
    throw UsageError(format("%s: the measurements have one temperature a line (column T) but the config has %d thermal inputs", command.c_str(), count));
  return found;
}

std::vector<const Input*> thermal_inputs_of(const Config& config) {
  std::vector<const Input*> out;
  for (const ThermalSensor& t : config.thermal_sensors)
    for (const Input& x : config.model.inputs)
      if (x.name == t.name && x.unit == "K") out.push_back(&x);
  return out;
}

std::vector<const Input*> thermal_terms_of(const Config& config, LoadedMeasurements& loaded, const std::string& command) {
  std::vector<const Input*> terms;
  if (!loaded.temperatures) return terms;
  const std::vector<std::string>& names = loaded.temperature_names;
  if (names.size() == 1 && names[0].empty()) {  // the single sensor's T
    const Input* one = thermal_input_of(config, true, command);
    terms.push_back(one);
    return terms;  // term 0 as read
  }
  if (config.thermal_sensors.empty())
    throw UsageError(command + ": the measurements have temperature columns T_NAME but the config has no thermal input (thermal.NAME with its expansion coefficients)");
  std::vector<int> term_of_column;
  for (const std::string& name : names) {
    const int k = thermal_term_of(config, "thermal." + name);
    if (k < 0 || k >= kMaxThermalTerms) {
      std::string have;
      for (const ThermalSensor& t : config.thermal_sensors) have += (have.empty() ? "" : ", ") + t.name;
      throw UsageError(command + ": column T_" + name + ": the config has no thermal input thermal." + name + " (it has " + have + ")");
    }
    term_of_column.push_back(k);
  }
  for (std::size_t k = 0; k < config.thermal_sensors.size(); ++k)
    if (std::find(term_of_column.begin(), term_of_column.end(), static_cast<int>(k)) == term_of_column.end())
      throw UsageError(command + ": the config's " + config.thermal_sensors[k].name + " has no temperature column (T_" +
                       config.thermal_sensors[k].name.substr(8) + "): each element's temperature a line, or the config without it");
  terms = thermal_inputs_of(config);  // a sensor is a thermal input's: one each, in order
  for (ToolPointMeasurement& m : loaded.measurements) {
    std::array<double, kMaxThermalTerms> by_term{};
    for (std::size_t j = 0; j < term_of_column.size(); ++j) by_term[static_cast<std::size_t>(term_of_column[j])] = m.temperature_deviation_K[j];
    m.temperature_deviation_K = by_term;
  }
  return terms;
}

Validation validate_calibration(const Config& calibrated, const std::vector<ToolPointMeasurement>& measurements, bool temperatures,
                                double reference_temperature, const std::optional<Eigen::Matrix<double, 6, 1>>& registration,
                                const std::string& command) {
  // The thermal terms in the measurements' order (thermal_terms_of): term k the k-th thermal input.
  std::vector<const Input*> thermal;
  if (temperatures) {
    if (calibrated.thermal_sensors.empty()) (void)thermal_input_of(calibrated, true, command);  // its message
    thermal = thermal_inputs_of(calibrated);
  }
  // Where each line's temperature is known, the thermal input's uncertainty (the shop's
  // temperature) is not part of the point's: its effect is in the prediction.
  Config model = calibrated;
  if (temperatures)
    for (int j = 0; j < model.model.size(); ++j)
      if (model.model.inputs[static_cast<std::size_t>(j)].unit == "K") {
        model.model.U_x.row(j).setZero();
        model.model.U_x.col(j).setZero();
      }
  const Eigen::MatrixXd& U = model.model.U_x;
  const int n = model.model.size();
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
  if (registration) {
    R = rotation_of_vector(registration->head<3>());
    t = registration->tail<3>();
  }
  Validation v;
  v.points = static_cast<int>(measurements.size());
  if (v.points == 0) throw UsageError(command + ": no measurements to validate");
  // For the mean's variance 2 tr((W C)^2), C = J U J^T + Sigma, W = blockdiag(C_i^-1):
  // tr((U M)^2) + 2 tr(U M2) + sum_i tr((W_i Sigma_i)^2), M = J^T W J, M2 = J^T W Sigma W J.
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(n, n), M2 = Eigen::MatrixXd::Zero(n, n);
  double s3 = 0.0, sum_d2 = 0.0, sum_mm2 = 0.0;
  int inside = 0;
  std::vector<Validation::Point> all;
  all.reserve(measurements.size());
  for (const ToolPointMeasurement& m : measurements) {
    const std::string where = format("%s: %s (line %d)", command.c_str(), m.id.c_str(), m.line);
    ParameterVector<double> theta = ParameterVector<double>::Zero();
    for (std::size_t k = 0; k < thermal.size() && k < static_cast<std::size_t>(kMaxThermalTerms); ++k)
      theta += thermal[k]->direction * (m.temperature_deviation_K[k] - reference_temperature);
    const Geometry<double> g = perturbed_geometry(calibrated.model.geometry, theta);
    const ForwardResult<double> fk = forward_kinematics_commanded(g, m.commanded);
    if (!has_pose(fk.status))
      throw KinematicsError(where + ": no forward solution on the calibrated machine (" + std::string(to_string(fk.status)) + ")");
    const InverseResult<double> ik = inverse_kinematics(model.model.geometry, fk.point);
    if (!has_pose(ik.status))
      throw KinematicsError(where + ": no inverse kinematics at the predicted point (" + std::string(to_string(ik.status)) + ")");
    const ModelSensitivity s = model_sensitivity(model, ik.trig, ik.pose.z, ik.rods, where);
    // The measured point and its covariance in the machine frame.
    const Eigen::Vector3d y = R.transpose() * (m.point - t);
    const Eigen::Matrix3d Sy0 = m.has_covariance ? m.covariance : Eigen::Matrix3d(m.sigma.cwiseProduct(m.sigma).asDiagonal());
    const Eigen::Matrix3d Sy = R.transpose() * Sy0 * R;
    const Eigen::Matrix3d C = s.U_y + Sy;
    const Eigen::LLT<Eigen::Matrix3d> llt(C);
    if (llt.info() != Eigen::Success) throw KinematicsError(where + ": the stated covariance there is not positive definite");
    const Eigen::Matrix3d W = llt.solve(Eigen::Matrix3d::Identity());
    const Eigen::Vector3d d = y - fk.point;
    const double d2 = d.dot(W * d);
    sum_d2 += d2;
    sum_mm2 += d.squaredNorm();
    inside += d2 <= 7.814727903251178 ? 1 : 0;  // chi-square(3)'s 95 % quantile
    const Eigen::MatrixXd WJ = W * s.A;         // 3 x n
    M += s.A.transpose() * WJ;
    M2 += WJ.transpose() * Sy * WJ;
    s3 += (W * Sy * W * Sy).trace();
    all.push_back({m.id, m.line, d2, d, std::sqrt(std::max(largest_eigenvalue_symmetric3(C), 0.0))});
  }
  const double N = static_cast<double>(v.points);
  v.mean_d2 = sum_d2 / N;
  const Eigen::MatrixXd UM = U * M;
  const double var_sum = 2.0 * ((UM * UM).trace() + 2.0 * (U * M2).trace() + s3);
  v.mean_d2_se = std::sqrt(std::max(var_sum, 0.0)) / N;
  v.inside_95 = inside / N;
  v.rms_residual_mm = std::sqrt(sum_mm2 / (3.0 * N));
  v.verdict = v.mean_d2 > 3.0 + 2.0 * v.mean_d2_se ? "understated" : v.mean_d2 < 3.0 - 2.0 * v.mean_d2_se ? "conservative" : "holds";
  std::sort(all.begin(), all.end(), [](const Validation::Point& a, const Validation::Point& b) { return a.d2 > b.d2; });
  all.resize(std::min<std::size_t>(all.size(), 5));
  v.worst = std::move(all);
  return v;
}

nlohmann::ordered_json validation_json(const Validation& v) {
  nlohmann::ordered_json worst = nlohmann::ordered_json::array();
  for (const Validation::Point& p : v.worst)
    worst.push_back({{"id", p.id}, {"line", p.line}, {"d2", p.d2}, {"residual_mm", to_json_vector(p.residual_mm)},
                     {"stated_largest_standard_uncertainty_mm", p.stated_largest_mm}});
  return {{"points", v.points},
          {"mean_d2", v.mean_d2},
          {"mean_d2_expected", 3.0},
          {"mean_d2_standard_error", v.mean_d2_se},
          {"inside_95", v.inside_95},
          {"rms_residual_mm", v.rms_residual_mm},
          {"verdict", v.verdict},
          {"worst", worst}};
}

std::string validation_text(const Validation& v) {
  std::string s = format("held-out check on %d points: mean squared Mahalanobis distance %.3f (expected 3, standard error %.3f over the "
                         "machine's shared errors and the noise), %.1f %% inside the 95 %% ellipsoid, RMS residual %.3g um: the stated "
                         "uncertainty %s\n",
                         v.points, v.mean_d2, v.mean_d2_se, 100.0 * v.inside_95, 1e3 * v.rms_residual_mm,
                         v.verdict == "holds" ? "holds" : v.verdict == "conservative" ? "is conservative (larger than the residuals ask)"
                                                                                      : "is UNDERSTATED (smaller than the residuals show)");
  if (!v.worst.empty()) s += "largest:";
  for (const Validation::Point& p : v.worst)
    s += format(" %s d^2 = %.3g (|d| %.3g um, stated sqrt(lambda_max) %.3g um)%s", p.id.c_str(), p.d2, 1e3 * p.residual_mm.norm(),
                1e3 * p.stated_largest_mm, &p == &v.worst.back() ? "" : ";");
  if (!v.worst.empty()) s += "\n";
  return s;
}

}  // namespace tricept::app
