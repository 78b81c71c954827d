// tricept-unc point X Y Z: sensitivity matrix and covariance of the end point (eqs. 20-21).
#include <numbers>

#include "app/point.hpp"
#include "app/temperature.hpp"
#include "app/stiffness.hpp"
#include "app/analyses.hpp"
#include "io/errors.hpp"
#include "app/options.hpp"
#include "app/model.hpp"
#include "io/output.hpp"
#include "tricept/uncertainty/sensitivity.hpp"
#include "tricept/uncertainty/coverage.hpp"
#include "tricept/uncertainty/propagation.hpp"

namespace tricept::app {

PointSummary compute(const Config& given, const PointOptions& o) {
  check_finite(o.point, "point", {"X", "Y", "Z"});
  const AtTemperature hot = at_temperature(given, o.temperature, "point");
  const Config& config = hot.config;
  check_bounds("--coverage-factor", o.coverage_factor, bounds::coverage_factor);
  if (o.coverage_probability != 0.0) check_bounds("--coverage-probability", o.coverage_probability, bounds::probability);
  check_bounds("--ellipsoid-probability", o.ellipsoid_probability, bounds::probability);
  const Eigen::Vector3d& Q = o.point;
  const std::string where = format("point: (%g, %g, %g) mm", Q[0], Q[1], Q[2]);
  const InverseResult<double> ik = inverse_kinematics(config.model.geometry, Q);
  if (ik.status == Status::out_of_stroke) {
    const std::string which = out_of_stroke_rods(ik.rods, ik.in_stroke);
    throw KinematicsError(where + format(": rod out of stroke [%g, %g] mm: ", config.model.geometry.stroke_min,
                                         config.model.geometry.stroke_max) + which);
  }
  require_status(ik.status, where, false, &ik.joint);
  const ModelSensitivity A = model_sensitivity(config, ik.trig, ik.pose.z, ik.rods, where);
  PointSummary s;
  s.config_source = config.source;
  s.temperatures = hot.readings;
  s.point = Q;
  s.pose = ik.pose;
  s.rods = ik.rods;
  if (has_rod_calibration(config.model.geometry)) s.commanded = ik.commanded;  // a calibrated machine's controller sends these
  s.inputs = input_names(config);
  for (int j = 0; j < config.model.size(); ++j) s.sensitivity_units.push_back(sensitivity_unit(config, j));
  s.input_covariance = config.model.U_x;
  s.sensitivity = A.A;
  s.condition_number = A.condition;
  s.covariance = A.U_y;
  s.standard_uncertainty = standard_uncertainties(A.U_y);
  s.coverage_probability = o.coverage_probability > 0.0 ? o.coverage_probability : 0.0;
  s.coverage_factor = o.coverage_probability > 0.0 ? normal_coverage_factor(o.coverage_probability) : o.coverage_factor;
  s.ellipsoid = coverage_ellipsoid(A.U_y, o.ellipsoid_probability);
  if (config.stiffness && config.stiffness->loads) {
    const StiffnessAtPoint a = stiffness_at(config, Q);
    PointUnderLoad l;
    l.deflection = a.deflection;
    l.deflection_covariance = a.deflection_covariance;
    l.covariance = A.U_y + a.deflection_covariance;
    l.standard_uncertainty = standard_uncertainties(l.covariance);
    l.largest_standard_uncertainty = coverage_ellipsoid(l.covariance, o.ellipsoid_probability).largest_standard_uncertainty;
    s.under_load = l;
  }
  return s;
}

nlohmann::ordered_json to_json(const PointSummary& s) {
  const CoverageEllipsoid& ellipsoid = s.ellipsoid;
  const double k = s.coverage_factor;
  nlohmann::ordered_json j;
  j["command"] = "point";
  j["config"] = s.config_source;
  j["status"] = "ok";
  j["point"] = to_json_vector(s.point);
  if (!s.temperatures.empty()) j["temperature"] = temperature_json(s.temperatures);
  j["pose"] = pose_json(s.pose);
  j["rods"] = to_json_vector(s.rods);
  if (s.commanded) j["commanded"] = to_json_vector(*s.commanded);
  j["in_stroke"] = {true, true, true};
  j["inputs"] = s.inputs;
  j["input_covariance"] = to_json(s.input_covariance);
  j["sensitivity"] = to_json(s.sensitivity);
  j["sensitivity_units"] = s.sensitivity_units;
  j["condition_number"] = s.condition_number;
  j["covariance"] = to_json(s.covariance);
  j["standard_uncertainty"] = to_json_vector(s.standard_uncertainty);
  j["coverage_factor"] = k;
  if (s.coverage_probability > 0.0) j["coverage_probability"] = s.coverage_probability;
  j["expanded_uncertainty"] = to_json_vector(k * s.standard_uncertainty);
  j["largest_standard_uncertainty"] = ellipsoid.largest_standard_uncertainty;
  nlohmann::ordered_json axes = nlohmann::ordered_json::array();
  for (int i = 0; i < 3; ++i)
    axes.push_back({{"semi_axis", ellipsoid.semi_axes[i]}, {"direction", to_json_vector(ellipsoid.directions.col(i))}});
  j["coverage_ellipsoid"] = {{"probability", ellipsoid.probability}, {"chi_square_3", ellipsoid.chi_square}, {"axes", axes}};
  if (const auto& l = s.under_load) {
    j["under_load"] = {{"deflection", to_json_vector(l->deflection)},
                       {"deflection_covariance", to_json(Eigen::MatrixXd(l->deflection_covariance))},
                       {"covariance", to_json(Eigen::MatrixXd(l->covariance))},
                       {"standard_uncertainty", to_json_vector(l->standard_uncertainty)},
                       {"expanded_uncertainty", to_json_vector(k * l->standard_uncertainty)},
                       {"largest_standard_uncertainty", l->largest_standard_uncertainty},
                       {"compensated", false}};
  }
  bool all_mm = true;
  for (const std::string& x : s.sensitivity_units) all_mm = all_mm && x == "mm/mm";
  j["units"] = {{"length", "mm"}, {"angle", "rad"}, {"sensitivity", all_mm ? "mm/mm" : "per input: sensitivity_units"},
                {"covariance", "mm^2"}};
  return j;
}

std::string to_text(const PointSummary& s) {
  const Eigen::Vector3d& Q = s.point;
  const CoverageEllipsoid& ellipsoid = s.ellipsoid;
  const double k = s.coverage_factor;
  const Eigen::Vector3d& u = s.standard_uncertainty;
  const int n = static_cast<int>(s.inputs.size());
  const double deg = 180.0 / std::numbers::pi;
  std::string t = format("Positioning uncertainty at Q = (%g, %g, %g) mm, config %s\n", Q[0], Q[1], Q[2], s.config_source.c_str());
  t += temperature_text(s.temperatures);
  t += format("pose: alpha = %.6f deg, beta = %.6f deg, z = %.6f mm; rods A0 = %.6f, A1 = %.6f, A-1 = %.6f mm\n",
              s.pose.alpha * deg, s.pose.beta * deg, s.pose.z, s.rods[0], s.rods[1], s.rods[2]);
  if (n <= 5) {
    t += format("\nSensitivity A = dQ/dx [mm/mm] (eq. 20); condition number of dQ/d(rods) %.4g (refused above %.0e):\n",
                s.condition_number, kMaxCondition);
    t += matrix_table(s.sensitivity, {"Qx", "Qy", "Qz"}, s.inputs, "%13.6e");
    t += "\nInput covariance U_x [mm^2] (eq. 22):\n";
    t += matrix_table(s.input_covariance, s.inputs, s.inputs, "%13.6e");
  } else {
    // Many inputs: one row each, with its unit and standard uncertainty (U_x in full with --json).
    t += format("\nSensitivity A = dQ/dx (eq. 20, by autodiff of the full model); condition number of dQ/d(rods) %.4g"
                " (refused above %.0e):\n", s.condition_number, kMaxCondition);
    t += format("%-22s %8s %13s %13s %13s %13s\n", "input", "unit", "u(x)", "dQx/dx", "dQy/dx", "dQz/dx");
    for (int j = 0; j < n; ++j)
      t += format("%-22s %8s %13.6e %13.6e %13.6e %13.6e\n", s.inputs[static_cast<std::size_t>(j)].c_str(),
                  s.sensitivity_units[static_cast<std::size_t>(j)].c_str(), std::sqrt(std::max(s.input_covariance(j, j), 0.0)),
                  s.sensitivity(0, j), s.sensitivity(1, j), s.sensitivity(2, j));
    int pairs = 0;
    for (int i = 0; i < n; ++i)
      for (int j = i + 1; j < n; ++j) pairs += s.input_covariance(i, j) != 0.0 ? 1 : 0;
    t += format("(u(x) in the input's unit; %d correlated pairs in U_x)\n", pairs);
  }
  t += "\nCovariance of Q, U_y = A U_x A^T [mm^2] (eq. 21):\n";
  t += matrix_table(s.covariance, {"Qx", "Qy", "Qz"}, {"Qx", "Qy", "Qz"}, "%13.6e");
  t += format("\n%-6s %22s %30s\n", "", "standard u [um]", format("expanded U = %g u [um]", k).c_str());
  const char* axes[3] = {"Qx", "Qy", "Qz"};
  for (int i = 0; i < 3; ++i) t += format("%-6s %22.4f %30.4f\n", axes[i], 1e3 * u[i], 1e3 * k * u[i]);
  t += format("\nlargest standard uncertainty sqrt(lambda_max(U_y)) = %.4f um\n", 1e3 * ellipsoid.largest_standard_uncertainty);
  t += format("%g%% coverage ellipsoid (chi-square, 3 degrees of freedom, %.6f): semi-axes [um] and directions\n",
              100 * ellipsoid.probability, ellipsoid.chi_square);
  for (int i = 0; i < 3; ++i)
    t += format("  %10.4f  along (%9.6f, %9.6f, %9.6f)\n", 1e3 * ellipsoid.semi_axes[i], ellipsoid.directions(0, i) + 0.0,
                ellipsoid.directions(1, i) + 0.0, ellipsoid.directions(2, i) + 0.0);
  if (const auto& l = s.under_load) {
    t += format("\nunder the config's loads (docs/stiffness.md): deflection (%.4f, %.4f, %.4f) um, a systematic error not compensated here\n",
                1e3 * l->deflection[0], 1e3 * l->deflection[1], 1e3 * l->deflection[2]);
    t += format("with its uncertainty in U_y: standard u (%.4f, %.4f, %.4f) um, expanded U = %g u (%.4f, %.4f, %.4f) um, sqrt(lambda_max) %.4f um\n",
                1e3 * l->standard_uncertainty[0], 1e3 * l->standard_uncertainty[1], 1e3 * l->standard_uncertainty[2], k,
                1e3 * k * l->standard_uncertainty[0], 1e3 * k * l->standard_uncertainty[1], 1e3 * k * l->standard_uncertainty[2],
                1e3 * l->largest_standard_uncertainty);
  }
  return t;
}

Result point(const Config& config, const PointOptions& o) {
  const PointSummary s = compute(config, o);
  Result result = rendered(s, o.json);
  return result;
}

}  // namespace tricept::app
