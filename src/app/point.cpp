// tricept-unc point X Y Z: sensitivity matrix and covariance of the end point (eqs. 20-21).
#include <numbers>

#include "app/analyses.hpp"
#include "io/errors.hpp"
#include "app/options.hpp"
#include "app/model.hpp"
#include "io/output.hpp"
#include "tricept/uncertainty/sensitivity.hpp"
#include "tricept/uncertainty/coverage.hpp"
#include "tricept/uncertainty/propagation.hpp"

namespace tricept::app {
namespace {

}  // namespace

Result point(const Config& config, const PointOptions& o) {
  Result result;
  check_finite(o.point, "point", {"X", "Y", "Z"});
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
  const Eigen::Matrix3d& U_y = A.U_y;
  const Eigen::Vector3d u = standard_uncertainties(U_y);
  const double k = o.coverage_probability > 0.0 ? normal_coverage_factor(o.coverage_probability) : o.coverage_factor;
  const CoverageEllipsoid ellipsoid = coverage_ellipsoid(U_y, o.ellipsoid_probability);
  const std::vector<std::string> names = input_names(config);
  std::vector<std::string> units;
  for (int j = 0; j < config.model.size(); ++j) units.push_back(sensitivity_unit(config, j));

  if (o.json) {
    nlohmann::ordered_json j;
    j["command"] = "point";
    j["config"] = config.source;
    j["status"] = "ok";
    j["point"] = to_json_vector(Q);
    j["pose"] = pose_json(ik.pose);
    j["rods"] = to_json_vector(ik.rods);
    if (has_rod_calibration(config.model.geometry))
      j["commanded"] = to_json_vector(ik.commanded);  // a calibrated machine's controller sends these
    j["in_stroke"] = {true, true, true};
    j["inputs"] = names;
    j["input_covariance"] = to_json(config.model.U_x);
    j["sensitivity"] = to_json(A.A);
    j["sensitivity_units"] = units;
    j["condition_number"] = A.condition;
    j["covariance"] = to_json(U_y);
    j["standard_uncertainty"] = to_json_vector(u);
    j["coverage_factor"] = k;
    if (o.coverage_probability > 0.0) j["coverage_probability"] = o.coverage_probability;
    j["expanded_uncertainty"] = to_json_vector(k * u);
    j["largest_standard_uncertainty"] = ellipsoid.largest_standard_uncertainty;
    nlohmann::ordered_json axes = nlohmann::ordered_json::array();
    for (int i = 0; i < 3; ++i)
      axes.push_back({{"semi_axis", ellipsoid.semi_axes[i]}, {"direction", to_json_vector(ellipsoid.directions.col(i))}});
    j["coverage_ellipsoid"] = {{"probability", ellipsoid.probability}, {"chi_square_3", ellipsoid.chi_square}, {"axes", axes}};
    bool all_mm = true;
    for (const std::string& x : units) all_mm = all_mm && x == "mm/mm";
    j["units"] = {{"length", "mm"}, {"angle", "rad"}, {"sensitivity", all_mm ? "mm/mm" : "per input: sensitivity_units"},
                  {"covariance", "mm^2"}};
    result.document = j;
    return finish(result, kExitOk);
  }
  const double deg = 180.0 / std::numbers::pi;
  std::string s = format("Positioning uncertainty at Q = (%g, %g, %g) mm, config %s\n", Q[0], Q[1], Q[2],
                         config.source.c_str());
  s += format("pose: alpha = %.6f deg, beta = %.6f deg, z = %.6f mm; rods A0 = %.6f, A1 = %.6f, A-1 = %.6f mm\n",
              ik.pose.alpha * deg, ik.pose.beta * deg, ik.pose.z, ik.rods[0], ik.rods[1], ik.rods[2]);
  if (config.model.size() <= 5) {
    s += format("\nSensitivity A = dQ/dx [mm/mm] (eq. 20); condition number of dQ/d(rods) %.4g (refused above %.0e):\n",
                A.condition, kMaxCondition);
    s += matrix_table(A.A, {"Qx", "Qy", "Qz"}, names, "%13.6e");
    s += "\nInput covariance U_x [mm^2] (eq. 22):\n";
    s += matrix_table(config.model.U_x, names, names, "%13.6e");
  } else {
    // Many inputs: one row each, with its unit and standard uncertainty (U_x in full with --json).
    s += format("\nSensitivity A = dQ/dx (eq. 20, by autodiff of the full model); condition number of dQ/d(rods) %.4g"
                " (refused above %.0e):\n", A.condition, kMaxCondition);
    s += format("%-22s %8s %13s %13s %13s %13s\n", "input", "unit", "u(x)", "dQx/dx", "dQy/dx", "dQz/dx");
    for (int j = 0; j < config.model.size(); ++j)
      s += format("%-22s %8s %13.6e %13.6e %13.6e %13.6e\n", names[static_cast<std::size_t>(j)].c_str(),
                  units[static_cast<std::size_t>(j)].c_str(), std::sqrt(std::max(config.model.U_x(j, j), 0.0)),
                  A.A(0, j), A.A(1, j), A.A(2, j));
    int pairs = 0;
    for (int i = 0; i < config.model.size(); ++i)
      for (int j = i + 1; j < config.model.size(); ++j) pairs += config.model.U_x(i, j) != 0.0 ? 1 : 0;
    s += format("(u(x) in the input's unit; %d correlated pairs in U_x)\n", pairs);
  }
  s += "\nCovariance of Q, U_y = A U_x A^T [mm^2] (eq. 21):\n";
  s += matrix_table(U_y, {"Qx", "Qy", "Qz"}, {"Qx", "Qy", "Qz"}, "%13.6e");
  s += format("\n%-6s %22s %30s\n", "", "standard u [um]", format("expanded U = %g u [um]", k).c_str());
  const char* axes[3] = {"Qx", "Qy", "Qz"};
  for (int i = 0; i < 3; ++i) s += format("%-6s %22.4f %30.4f\n", axes[i], 1e3 * u[i], 1e3 * k * u[i]);
  s += format("\nlargest standard uncertainty sqrt(lambda_max(U_y)) = %.4f um\n", 1e3 * ellipsoid.largest_standard_uncertainty);
  s += format("%g%% coverage ellipsoid (chi-square, 3 degrees of freedom, %.6f): semi-axes [um] and directions\n",
              100 * ellipsoid.probability, ellipsoid.chi_square);
  for (int i = 0; i < 3; ++i)
    s += format("  %10.4f  along (%9.6f, %9.6f, %9.6f)\n", 1e3 * ellipsoid.semi_axes[i], ellipsoid.directions(0, i) + 0.0,
                ellipsoid.directions(1, i) + 0.0, ellipsoid.directions(2, i) + 0.0);
  result.text += (s);
  return finish(result, kExitOk);
}

}  // namespace tricept::app
