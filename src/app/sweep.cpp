// tricept-unc sweep: extrema of U_y over the config's cube, by the paper's base-matrix method
// (eq. 24) and directly, with the rod-stroke check of the cube.
#include <cmath>
#include <numbers>

#include "app/sweep.hpp"
#include "app/analyses.hpp"
#include "io/errors.hpp"
#include "app/options.hpp"
#include "app/model.hpp"
#include "io/output.hpp"
#include "io/interrupt.hpp"
#include "tricept/support/symmetric3.hpp"
#include "tricept/sweep/sweep.hpp"
#include "tricept/workspace/inscribed_cube.hpp"

namespace tricept::app {
namespace {

const char* const kElementNames[6] = {"Qx,Qx", "Qx,Qy", "Qx,Qz", "Qy,Qy", "Qy,Qz", "Qz,Qz"};
const char* const kInputNames[5] = {"A0", "A1", "A-1", "r", "R"};

nlohmann::ordered_json extremum_json(const Extremum& e) {
  return {{"value", e.value}, {"point", to_json_vector(e.point)}, {"pose", pose_json(e.pose)}};
}

std::string bounds_table(const Eigen::Matrix3d& lo, const Eigen::Matrix3d& hi) {
  std::string s = format("%-6s %13s %13s %13s   %13s %13s %13s\n", "", "min Qx", "min Qy", "min Qz", "max Qx", "max Qy",
                         "max Qz");
  const char* rows[3] = {"Qx", "Qy", "Qz"};
  for (int k = 0; k < 3; ++k) {
    s += format("%-6s", rows[k]);
    for (int l = 0; l < 3; ++l) s += format(" %13.5e", lo(k, l) + 0.0);
    s += "  ";
    for (int l = 0; l < 3; ++l) s += format(" %13.5e", hi(k, l) + 0.0);
    s += '\n';
  }
  s += "standard uncertainty over the cube [um]:";
  for (int k = 0; k < 3; ++k)
    s += format("  u(%s) in [%.4f, %.4f]", rows[k], 1e3 * std::sqrt(std::max(lo(k, k), 0.0)),
                1e3 * std::sqrt(std::max(hi(k, k), 0.0)));
  return s + "\n";
}

/// The sweep of the config's cube, the stroke check of the whole cube (the extreme rod lengths
/// over it), and the bounds of both methods. Throws KinematicsError for a cube that leaves the
/// workspace.
SweepSummary compute_sweep(const SweepAnalysisOptions& o, const Config& config) {
  SweepSummary run;
  run.config_source = config.source;
  run.cube = *config.cube;
  run.grid = o.grid;
  run.samples = o.samples;
  run.coverage_factor = o.coverage_factor;
  run.spec_um = o.spec_um;
  run.inputs = input_names(config);
  run.stroke_min = config.model.geometry.stroke_min;
  run.stroke_max = config.model.geometry.stroke_max;
  // auto: both methods for the paper's five inputs; the direct one alone for a full model, whose
  // base matrices (one per nonzero of U_x) multiply the work.
  const std::string method = o.method != "auto" ? o.method : config.paper_form ? "both" : "direct";
  run.want_direct = method != "base";
  run.want_base = method != "direct";
  run.model = sweep_model(config, run.want_base);
  ProgressBar bar("sweep");
  const SweepOptions options = sweep_options(o.grid, o.samples, o.threads, bar, o.cancel);
  const Cube& cube = *config.cube;
  run.result = sweep_cube(run.model, cube, options);
  bar.finish();
  throw_if_cancelled(o.cancel);
  const SweepResult& r = run.result;
  const std::string where = format("sweep: cube centre (%g, %g, %g) mm, side %g mm", cube.center[0], cube.center[1],
                                   cube.center[2], cube.side);
  require_status(r.status, where + ": a corner");
  RodRanges rods;
  for (int i = 0; i < 3; ++i) {
    rods.min[static_cast<std::size_t>(i)] = r.min[run.model.rod_offset() + i].value;
    rods.max[static_cast<std::size_t>(i)] = r.max[run.model.rod_offset() + i].value;
  }
  run.margin = stroke_margin(config.model.geometry, rods, &run.worst_rod, &run.worst_is_max);
  if (run.margin < 0.0) {
    const Extremum& worst = run.worst_rod_extremum();
    throw KinematicsError(where + format(": the cube leaves the workspace: rod %s reaches %.6f mm at Q = (%.3f, %.3f, %.3f) mm, "
                                         "outside the stroke [%g, %g] mm",
                                         kInputNames[run.worst_rod], worst.value, worst.point[0], worst.point[1],
                                         worst.point[2], config.model.geometry.stroke_min, config.model.geometry.stroke_max));
  }
  if (run.want_base) {
    base_method_bounds(r, run.model, run.base_lo, run.base_hi);
    run.base_lambda_bound = enclosure_largest_eigenvalue(run.base_lo, run.base_hi);
    for (const auto& [p, q] : run.model.base) run.base_weights.push_back(config.model.U_x(p, q));
  }
  direct_method_bounds(r, run.direct_lo, run.direct_hi);
  for (const Extremum& e : r.min) require_finite(Eigen::Vector3d(e.value, e.point[0], e.pose.z), "sweep extremum");
  for (const Extremum& e : r.max) require_finite(Eigen::Vector3d(e.value, e.point[0], e.pose.z), "sweep extremum");
  return run;
}

/// min and max of U_y [mm^2] and the range of each standard uncertainty [mm].
nlohmann::ordered_json bounds_json(const Eigen::Matrix3d& lo, const Eigen::Matrix3d& hi) {
  nlohmann::ordered_json m, u;
  m["min"] = to_json(lo);
  m["max"] = to_json(hi);
  for (int k = 0; k < 3; ++k) {
    u["min"].push_back(std::sqrt(std::max(lo(k, k), 0.0)));
    u["max"].push_back(std::sqrt(std::max(hi(k, k), 0.0)));
  }
  m["standard_uncertainty"] = u;
  return m;
}

}  // namespace

double SweepSummary::expanded_um() const { return 1e3 * coverage_factor * std::sqrt(worst_case().value); }

nlohmann::ordered_json to_json(const SweepSummary& run) {
  const SweepResult& r = run.result;
  const int rod = run.model.rod_offset();
  const Cube& cube = run.cube;
  const std::vector<std::string>& names = run.inputs;
  nlohmann::ordered_json j;
  j["command"] = "sweep";
  j["config"] = run.config_source;
  j["status"] = "ok";
  j["cube"] = {{"center", to_json_vector(cube.center)}, {"side", cube.side}};
  if (!run.temperatures.empty()) j["temperature"] = temperature_json(run.temperatures);
  j["grid"] = run.grid;
  j["route"] = run.model.closed_form ? "closed form (eq. 20)" : "autodiff of the full model";
  j["inputs"] = names;
  j["samples_per_ray"] = run.samples;
  j["domain"] = {{"alpha", {r.domain.alpha_min, r.domain.alpha_max}}, {"beta", {r.domain.beta_min, r.domain.beta_max}}};
  j["grid_rays_crossing"] = r.grid_rays;
  j["ray_analyses"] = r.rays;
  j["evaluations"] = r.evaluations;
  nlohmann::ordered_json rods = nlohmann::ordered_json::array();
  for (int i = 0; i < 3; ++i)
    rods.push_back({{"rod", kInputNames[i]}, {"min", extremum_json(r.min[rod + i])}, {"max", extremum_json(r.max[rod + i])}});
  j["rods"] = rods;
  j["stroke"] = {run.stroke_min, run.stroke_max};
  j["worst_rod_margin"] = {{"margin", run.margin}, {"rod", kInputNames[run.worst_rod]}, {"at", extremum_json(run.worst_rod_extremum())}};
  const Extremum& top = run.worst_case();
  const double coverage = run.coverage_factor;
  nlohmann::ordered_json largest = {{"coverage_factor", coverage},
                                    {"direct", {{"sqrt_lambda_max", std::sqrt(top.value)},
                                                {"expanded", coverage * std::sqrt(top.value)},
                                                {"at", extremum_json(top)}}}};
  if (run.want_base)
    largest["base_bound"] = {{"sqrt_lambda_max", std::sqrt(run.base_lambda_bound)},
                             {"expanded", coverage * std::sqrt(run.base_lambda_bound)}};
  j["largest_standard_uncertainty"] = largest;
  nlohmann::ordered_json methods;
  if (run.want_direct) {
    nlohmann::ordered_json d = bounds_json(run.direct_lo, run.direct_hi);
    nlohmann::ordered_json loc = nlohmann::ordered_json::array();
    for (int e = 0; e < 6; ++e)
      loc.push_back({{"element", kElementNames[e]}, {"min", extremum_json(r.min[kDirectOffset + e])},
                     {"max", extremum_json(r.max[kDirectOffset + e])}});
    d["extrema"] = loc;
    methods["direct"] = d;
  }
  if (run.want_base) {
    nlohmann::ordered_json b = bounds_json(run.base_lo, run.base_hi);
    nlohmann::ordered_json bases = nlohmann::ordered_json::array();
    for (int k = 0; k < static_cast<int>(run.model.base.size()); ++k) {
      const auto [p, q] = run.model.base[static_cast<std::size_t>(k)];
      nlohmann::ordered_json elems = nlohmann::ordered_json::array();
      for (int e = 0; e < 6; ++e)
        elems.push_back({{"element", kElementNames[e]}, {"min", extremum_json(r.min[kBaseOffset + 6 * k + e])},
                         {"max", extremum_json(r.max[kBaseOffset + 6 * k + e])}});
      bases.push_back({{"base", names[static_cast<std::size_t>(p)] + "," + names[static_cast<std::size_t>(q)]},
                       {"weight", run.base_weights[static_cast<std::size_t>(k)]}, {"extrema", elems}});
    }
    b["base_matrices"] = bases;
    methods["base"] = b;
  }
  j["methods"] = methods;
  j["units"] = {{"length", "mm"}, {"angle", "rad"}, {"covariance", "mm^2"}, {"standard_uncertainty", "mm"}};
  if (run.spec_um > 0.0)
    j["spec"] = {{"criterion", run.worst_under_load ? "U = k sqrt(lambda_max(U_y)) at the cube's worst point (attained), and under the "
                                                      "config's loads U of U_y + U_d at its worst (under_load.worst)"
                                                    : "U = k sqrt(lambda_max(U_y)) at the cube's worst point (attained)"},
                 {"limit_um", run.spec_um}, {"U_um", run.expanded_um()}, {"k", coverage}, {"passed", run.passed()}};
  if (const auto& d = run.largest_deflection)
    j["under_load"] = {{"largest_deflection", {{"value", d->value}, {"at", to_json_vector(d->at.point)},
                                               {"deflection", to_json_vector(d->at.deflection)},
                                               {"deflection_standard_uncertainty", to_json_vector(d->at.deflection_standard_uncertainty)},
                                               {"converged", d->converged}}},
                       {"compensated", false}};
  if (const auto& w = run.worst_under_load) {
    j["under_load"]["worst"] = {{"largest_standard_uncertainty", w->value}, {"U_um", run.expanded_under_load_um()}, {"k", coverage},
                                {"at", to_json_vector(w->at.point)}, {"converged", w->converged}};
    if (run.spec_um > 0.0) j["under_load"]["worst"]["passed"] = run.expanded_under_load_um() <= run.spec_um;
  }
  return j;
}

std::string to_text(const SweepSummary& run) {
  const SweepResult& r = run.result;
  const int rod = run.model.rod_offset();
  const Cube& cube = run.cube;
  const Extremum& worst = run.worst_rod_extremum();
  std::string s = format("Workspace sweep of U_y over the cube centre (%g, %g, %g) mm, side %g mm, config %s\n",
                         cube.center[0], cube.center[1], cube.center[2], cube.side, run.config_source.c_str());
  s += temperature_text(run.temperatures);
  const double deg = 180.0 / std::numbers::pi;
  s += format("rays: %dx%d grid over alpha [%.3f, %.3f] deg, beta [%.3f, %.3f] deg (%ld cross the cube), "
              "%ld ray analyses, %ld evaluations of A and dA/dz\n",
              run.grid, run.grid, r.domain.alpha_min * deg, r.domain.alpha_max * deg, r.domain.beta_min * deg,
              r.domain.beta_max * deg, r.grid_rays, r.rays, r.evaluations);
  s += "rod lengths over the cube [mm]:";
  for (int i = 0; i < 3; ++i) s += format("  %s [%.3f, %.3f]", kInputNames[i], r.min[rod + i].value, r.max[rod + i].value);
  s += format("\nthe whole cube is within the stroke [%g, %g] mm; worst margin %.3f mm (rod %s at Q = (%.3f, %.3f, %.3f) mm)\n",
              run.stroke_min, run.stroke_max, run.margin, kInputNames[run.worst_rod],
              worst.point[0], worst.point[1], worst.point[2]);
  const Extremum& top = run.worst_case();
  const double k = run.coverage_factor;
  s += format("worst case over the cube: sqrt(lambda_max(U_y)) = %.4f um, U = %.4f um (k = %g), at Q = (%.3f, %.3f, %.3f) mm "
              "(direct: attained)\n",
              1e3 * std::sqrt(top.value), 1e3 * k * std::sqrt(top.value), k, top.point[0], top.point[1], top.point[2]);
  if (run.want_base)
    s += format("                          sqrt(lambda_max(U_y)) <= %.4f um, U <= %.4f um (the paper's base method: an "
                "enclosure of that method's eq. 24, not a bound on the machine; certify proves one)\n",
                1e3 * std::sqrt(run.base_lambda_bound), 1e3 * k * std::sqrt(run.base_lambda_bound));
  if (run.spec_um > 0.0) {
    const double U = 1e3 * k * std::sqrt(top.value);
    s += format("specification U = k sqrt(lambda_max) <= %g um over the cube: %s (U = %.4f um, %s %.4f um; the sweep's "
                "worst case is attained, not proved: certify --spec-um proves it)\n",
                run.spec_um, U <= run.spec_um ? "PASS" : "FAIL", U, U <= run.spec_um ? "margin" : "over by",
                std::abs(run.spec_um - U));
  }
  if (const auto& d = run.largest_deflection) {
    const Eigen::Vector3d& u = d->at.deflection_standard_uncertainty;
    s += format("under the config's loads the tool point deflects by up to %.4f um at Q = (%.3f, %.3f, %.3f) mm (u = %.4f, %.4f, "
                "%.4f um): a systematic error beside U_y, not in it and not compensated (stiffness --cube; compensate --deflection)\n",
                1e3 * d->value, d->at.point[0], d->at.point[1], d->at.point[2], 1e3 * u[0], 1e3 * u[1], 1e3 * u[2]);
  }
  if (const auto& w = run.worst_under_load) {
    s += format("worst case under the loads: sqrt(lambda_max(U_y + U_d)) = %.4f um, U = %.4f um (k = %g), at Q = (%.3f, %.3f, %.3f) mm "
                "(U_d from the springs' and loads' tolerances)",
                1e3 * w->value, run.expanded_under_load_um(), k, w->at.point[0], w->at.point[1], w->at.point[2]);
    if (run.spec_um > 0.0) s += format(": %s against %g um", run.expanded_under_load_um() <= run.spec_um ? "PASS" : "FAIL", run.spec_um);
    s += "\n";
  }
  if (run.want_base) {
    s += "\nMethod base (the paper's eq. 24): per base matrix E, the extrema over the cube of A E A^T,\n"
         "combined with the weights of U_x; a conservative enclosure of U_y [mm^2]\n";
    s += bounds_table(run.base_lo, run.base_hi);
  }
  if (run.want_direct) {
    s += "\nMethod direct: the true range of U_y = A U_x A^T over the cube [mm^2]\n";
    s += bounds_table(run.direct_lo, run.direct_hi);
    s += "where:\n";
    for (int e = 0; e < 6; ++e) {
      const Extremum &a = r.min[kDirectOffset + e], &b = r.max[kDirectOffset + e];
      s += format("  %-6s min at Q = (%8.3f, %8.3f, %8.3f) mm   max at Q = (%8.3f, %8.3f, %8.3f) mm\n", kElementNames[e],
                  a.point[0], a.point[1], a.point[2], b.point[0], b.point[1], b.point[2]);
    }
  }
  return s;
}

std::pair<double, Eigen::Vector3d> sweep_worst_case(const Config& config) {
  SweepAnalysisOptions o;
  o.method = "direct";
  const SweepSummary run = compute_sweep(o, config);
  const Extremum& top = run.worst_case();
  return {std::sqrt(std::max(top.value, 0.0)), top.point};
}

SweepSummary compute(const Config& given, const SweepAnalysisOptions& o) {
  check_member("--method", o.method, members::sweep_methods);
  const AtTemperature hot = at_temperature(given, o.temperature, "sweep");
  const Config& config = hot.config;
  check_bounds("--grid", o.grid, bounds::rays);
  check_bounds("--samples", o.samples, bounds::ray_samples);
  check_bounds("--coverage-factor", o.coverage_factor, bounds::coverage_factor);
  check_bounds("--threads", o.threads, bounds::threads);
  require_cube_in_workspace(config, "sweep");
  check_bounds("--spec-um", o.spec_um, bounds::iso_spec);
  SweepSummary s = compute_sweep(o, config);
  s.temperatures = hot.readings;
  if (config.stiffness && config.stiffness->loads) {
    StiffnessOptions so;
    so.cube = true;
    so.threads = o.threads;
    so.cancel = o.cancel;
    s.largest_deflection = largest_deflection_over_cube(config, so);
    s.worst_under_load = largest_uncertainty_under_load_over_cube(config, so);
  }
  return s;
}

Result sweep(const Config& config, const SweepAnalysisOptions& o) {
  const SweepSummary s = compute(config, o);
  Result result = rendered(s, o.json);
  if (!s.passed()) {
    result.warnings.push_back(format("sweep: U = %.4f um%s exceeds the specification %g um (k = %g)",
                                     std::max(s.expanded_um(), s.expanded_under_load_um()),
                                     s.expanded_under_load_um() > s.expanded_um() ? " (under the config's loads, U_y + U_d)" : "",
                                     s.spec_um, s.coverage_factor));
    return finish(result, kExitKinematics);
  }
  return finish(result, kExitOk);
}

}  // namespace tricept::app
