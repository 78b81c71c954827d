// tricept-unc mc X Y Z | mc --cube: Monte Carlo (JCGM 101) through the exact forward kinematics,
// and the validation of the GUM result against it.
#include "app/mc.hpp"
#include "app/temperature.hpp"
#include "app/stiffness.hpp"
#include "app/analyses.hpp"
#include "io/errors.hpp"
#include "app/options.hpp"
#include "app/model.hpp"
#include "io/output.hpp"
#include "io/interrupt.hpp"
#include "tricept/uncertainty/monte_carlo.hpp"
#include "tricept/uncertainty/propagation.hpp"

namespace tricept::app {
namespace {


McPoint run_point(const Config& config, const std::string& name, const Eigen::Vector3d& Q, const MonteCarloOptions& options) {
  McPoint p{name, Q, {}, Eigen::Matrix3d::Zero(), {}, std::nullopt};
  const std::string where = format("mc: point (%g, %g, %g) mm", Q[0], Q[1], Q[2]);
  const InverseResult<double> ik = inverse_kinematics(config.model.geometry, Q);
  if (ik.status == Status::out_of_stroke)
    throw KinematicsError(where + ": rod out of stroke: " + out_of_stroke_rods(ik.rods, ik.in_stroke));
  require_status(ik.status, where, false, &ik.joint);
  p.U_y = model_sensitivity(config, ik.trig, ik.pose.z, ik.rods, where).U_y;
  MonteCarloOptions drawn = options;
  drawn.distributions = config.distributions;
  const std::optional<UncertainLoad> load =
      config.stiffness && config.stiffness->loads ? std::optional(uncertain_load(*config.stiffness)) : std::nullopt;
  if (load) {
    const StiffnessAtPoint a = stiffness_at(config, Q);
    p.under_load = McUnderLoad{a.deflection, a.deflection_covariance, p.U_y, static_cast<int>(load->inputs.size())};
    p.U_y += a.deflection_covariance;
    drawn.load = &*load;
  }
  p.mc = monte_carlo_point(config.model, Q, drawn);
  throw_if_cancelled(options.cancel);
  if (p.mc.status == Status::not_converged)
    throw KinematicsError(where + format(": %s for %ld of %ld drawn machines, more than the %g %% left out at most (machines built "
                                         "to the config that cannot reach the point%s)",
                                         load ? "the forward kinematics or the stiffness found no end point" : "the forward kinematics found no pose",
                                         p.mc.failed_trials, p.mc.trials + p.mc.failed_trials, 100.0 * options.max_failed_fraction,
                                         load ? ", or whose drawn springs or masses are not positive or leave the platform free" : ""));
  require_status(p.mc.status, where);
  require_finite(p.mc.covariance, "Monte Carlo covariance");
  p.validation = validate_gum(p.mc, p.U_y, options);
  return p;
}

nlohmann::ordered_json point_json(const McPoint& p, const MonteCarloOptions& o) {
  nlohmann::ordered_json j;
  if (!p.name.empty()) j["name"] = p.name;
  j["point"] = to_json_vector(p.Q);
  j["trials"] = p.mc.trials;
  j["failed_trials"] = {{"count", p.mc.failed_trials}, {"first_indices", p.mc.failed_trial_indices},
                        {"rule", format("left out while at most %g %% of the trials drawn", 100.0 * o.max_failed_fraction)}};
  j["adaptive"] = o.trials == 0;
  if (o.trials == 0)
    j["stopping"] = {{"rule", "JCGM 101 7.9.4: every 2 s of the batch averages (mean, u, interval ends) at most delta"},
                     {"numerical_tolerance", p.mc.numerical_tolerance}, {"achieved_two_s", p.mc.achieved_two_s}};
  j["batches"] = p.mc.batches;
  j["stabilised"] = p.mc.stabilised;
  j["mean"] = to_json_vector(p.mc.mean);
  j["covariance"] = to_json(p.mc.covariance);
  j["standard_uncertainty"] = to_json_vector(p.mc.covariance.diagonal().cwiseSqrt());
  j["coverage_interval"] = {{"probability", o.probability}, {"low", p.mc.low}, {"high", p.mc.high}};
  j["gum_covariance"] = to_json(p.U_y);
  if (const auto& l = p.under_load)
    j["under_load"] = {{"estimate", to_json_vector(p.mc.estimate)},
                       {"deflection", to_json_vector(l->deflection)},
                       {"deflection_covariance", to_json(Eigen::MatrixXd(l->deflection_covariance))},
                       {"geometric_gum_covariance", to_json(Eigen::MatrixXd(l->geometric_covariance))},
                       {"stiffness_inputs", l->inputs},
                       {"model", "each trial: its drawn machine's forward kinematics plus that machine's deflection there under its "
                                 "drawn springs and loads; gum_covariance is U_y + U_d, the estimate Q + the nominal deflection"}};
  nlohmann::ordered_json v = nlohmann::ordered_json::array();
  for (int k = 0; k < 3; ++k) {
    const GumValidation& g = p.validation[k];
    v.push_back({{"coordinate", kAxisNames[k]}, {"u_gum", g.u_gum}, {"gum_interval", {g.gum_low, g.gum_high}},
                 {"mc_interval", {p.mc.low[k], p.mc.high[k]}}, {"d_low", g.d_low}, {"d_high", g.d_high},
                 {"delta", g.delta}, {"passed", g.passed}});
  }
  j["validation"] = v;
  return j;
}

std::string point_table(const McPoint& p, const MonteCarloOptions& o) {
  std::string s = format("%s Q = (%g, %g, %g) mm: %ld trials%s\n", p.name.empty() ? "At" : p.name.c_str(), p.Q[0],
                         p.Q[1], p.Q[2], p.mc.trials,
                         o.trials == 0 ? format(" (adaptive, %d batches of %ld%s)", p.mc.batches, p.mc.batch_size,
                                                p.mc.stabilised ? "" : ", NOT stabilised: max trials reached").c_str()
                                       : "");
  if (p.mc.failed_trials > 0)
    s += format("%ld of the %ld machines drawn found no pose at this point (their forward kinematics failed: first trial %ld): left out, "
                "as at most %g %% of them may be\n",
                p.mc.failed_trials, p.mc.trials + p.mc.failed_trials, p.mc.failed_trial_indices.front(), 100.0 * o.max_failed_fraction);
  if (const auto& l = p.under_load)
    s += format("estimate y = (%.6f, %.6f, %.6f) mm (Q under the config's loads: deflection (%.4f, %.4f, %.4f) um; every trial "
                "deflected with its drawn machine, %d springs and loads drawn; u GUM from U_y + U_d; MC mean - y below)\n",
                p.mc.estimate[0], p.mc.estimate[1], p.mc.estimate[2], 1e3 * l->deflection[0], 1e3 * l->deflection[1],
                1e3 * l->deflection[2], l->inputs);
  else
    s += format("estimate y = (%.6f, %.6f, %.6f) mm (the nominal Q: the model's value; MC mean - y below)\n", p.Q[0], p.Q[1], p.Q[2]);
  if (o.trials == 0)
    s += format("stopped (JCGM 101 7.9.4) with 2 s of the batch averages at most %.3g, %.3g, %.3g um against the tolerance delta %.3g, "
                "%.3g, %.3g um (x, y, z)\n",
                1e3 * p.mc.achieved_two_s[0], 1e3 * p.mc.achieved_two_s[1], 1e3 * p.mc.achieved_two_s[2], 1e3 * p.mc.numerical_tolerance[0],
                1e3 * p.mc.numerical_tolerance[1], 1e3 * p.mc.numerical_tolerance[2]);
  // One unit, um: the intervals as offsets from y (the estimate above), d and delta beside them.
  s += format("all in um; intervals from y; d_low, d_high: the distances between the two intervals' ends; delta: the "
              "tolerance of u's %d significant digits (JCGM 101 8.1)\n", o.significant_digits);
  s += format("%-4s %10s %10s %10s %22s %22s %8s %8s %8s  %s\n", "", "MC mean-y", "u MC", "u GUM",
              format("MC %g%% interval", 100 * o.probability).c_str(), "GUM -+ k_p u", "d_low", "d_high", "delta",
              "GUM validated");
  for (int k = 0; k < 3; ++k) {
    const GumValidation& g = p.validation[k];
    const double y = p.mc.estimate[k];
    // Not validated because the GUM interval holds the Monte Carlo one: the GUM is conservative.
    const bool wider = !g.passed && g.gum_low <= p.mc.low[k] && g.gum_high >= p.mc.high[k];
    s += format("%-4s %10.4f %10.4f %10.4f [%9.4f, %9.4f] [%9.4f, %9.4f] %8.4f %8.4f %8.4f  %s\n", kAxisNames[k],
                1e3 * (p.mc.mean[k] - y), 1e3 * std::sqrt(p.mc.covariance(k, k)), 1e3 * g.u_gum, 1e3 * (p.mc.low[k] - y),
                1e3 * (p.mc.high[k] - y), 1e3 * (g.gum_low - y), 1e3 * (g.gum_high - y), 1e3 * g.d_low, 1e3 * g.d_high,
                1e3 * g.delta, g.passed ? "yes" : wider ? "no: the GUM interval is the wider, conservative here" : "no");
  }
  return s;
}

}  // namespace

McSummary compute(const Config& given, const McOptions& o) {
  if (o.trials != 0) check_bounds("--trials", static_cast<double>(o.trials), bounds::mc_trials);
  const AtTemperature hot = at_temperature(given, o.temperature, "mc");
  const Config& config = hot.config;
  check_bounds("--probability", o.probability, bounds::probability);
  check_bounds("--digits", o.digits, bounds::mc_digits);
  check_bounds("--threads", o.threads, bounds::threads);
  McSummary s;
  s.config_source = config.source;
  s.temperatures = hot.readings;
  s.input_model = input_model_description(config);
  s.cube = o.cube;
  MonteCarloOptions& options = s.options;
  options.seed = o.seed;
  options.trials = o.trials;
  options.probability = o.probability;
  options.significant_digits = o.digits;
  options.threads = o.threads;
  options.cancel = cancel_flag(o.cancel);
  if (o.cube) {
    if (o.point) throw UsageError("mc: give either X Y Z or --cube, not both");
    require_cube_in_workspace(config, "mc --cube");
    for (const auto& [name, Q] : cube_points(*config.cube)) s.points.push_back(run_point(config, name, Q, options));
  } else {
    if (!o.point) throw UsageError("mc: expected 3 numbers");
    check_finite(*o.point, "mc", {"X", "Y", "Z"});
    s.points.push_back(run_point(config, "", *o.point, options));
  }
  options.cancel = nullptr;  // the run's token, not the result's
  return s;
}

nlohmann::ordered_json to_json(const McSummary& s) {
  nlohmann::ordered_json j;
  j["command"] = "mc";
  j["config"] = s.config_source;
  if (!s.temperatures.empty()) j["temperature"] = temperature_json(s.temperatures);
  j["status"] = "ok";
  j["method"] = "JCGM 101 Monte Carlo through the exact forward kinematics; GUM validation per JCGM 101 section 8";
  j["seed"] = s.options.seed;
  j["input_model"] = s.input_model;
  if (s.cube) {
    nlohmann::ordered_json a = nlohmann::ordered_json::array();
    for (const McPoint& p : s.points) a.push_back(point_json(p, s.options));
    j["points"] = a;
  } else {
    const nlohmann::ordered_json point = point_json(s.points[0], s.options);
    for (const auto& [k, v] : point.items()) j[k] = v;
  }
  j["units"] = {{"length", "mm"}, {"covariance", "mm^2"}};
  return j;
}

std::string to_text(const McSummary& s) {
  std::string t = format("Monte Carlo (JCGM 101) through the exact forward kinematics, seed %llu, inputs: %s, config %s\n"
                         "validation of the GUM interval per JCGM 101 section 8 with %d significant digits of u\n\n",
                         static_cast<unsigned long long>(s.options.seed), s.input_model.c_str(), s.config_source.c_str(),
                         s.options.significant_digits);
  t += temperature_text(s.temperatures);
  for (const McPoint& p : s.points) t += point_table(p, s.options) + "\n";
  return t;
}

Result mc(const Config& config, const McOptions& o) {
  const McSummary s = compute(config, o);
  Result result = rendered(s, o.json);
  return result;
}

}  // namespace tricept::app
