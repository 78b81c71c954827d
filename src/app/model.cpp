#include "app/model.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>

#include "tricept/uncertainty/model_propagation.hpp"

#include "io/errors.hpp"
#include "io/interrupt.hpp"
#include "io/output.hpp"
#include "tricept/autodiff/full_sensitivity.hpp"
#include "tricept/uncertainty/propagation.hpp"
#include "tricept/calibration/simulate.hpp"
#include "tricept/kinematics/inverse.hpp"
#include "app/options.hpp"

namespace tricept::app {

std::vector<std::pair<std::string, Eigen::Vector3d>> cube_points(const Cube& cube) {
  std::vector<std::pair<std::string, Eigen::Vector3d>> points;
  for (int k = 0; k < 8; ++k)
    points.emplace_back(format("corner %c%c%c", k & 1 ? '+' : '-', k & 2 ? '+' : '-', k & 4 ? '+' : '-'), cube.corner(k));
  const char* axis = "xyz";
  for (int f = 0; f < 6; ++f) {
    Eigen::Vector3d c = cube.center;
    c[f / 2] += (f % 2 == 0 ? -0.5 : 0.5) * cube.side;
    points.emplace_back(format("face %c%c", axis[f / 2], f % 2 == 0 ? '-' : '+'), c);
  }
  points.emplace_back("centre", cube.center);
  return points;
}

ModelSensitivity model_sensitivity(const Config& config, const PoseTrig<double>& trig, double z,
                                   const Eigen::Vector3d& rods, const std::string& where) {
  const FullSensitivity s = full_sensitivity(config.model.geometry, trig, z, rods);
  if (s.status == Status::ill_conditioned)
    throw KinematicsError(where + format(": near-singular pose: condition number %.3g of dQ/d(rods) exceeds %.0e",
                                         s.condition, kMaxCondition));
  require_status(s.status, where);
  ModelSensitivity out;
  out.condition = s.condition;
  // The batch kernel's propagation (the Python arrays equal these to the bit).
  const ModelPropagation propagation(config.model);
  out.A.resize(3, propagation.inputs());
  propagation.sensitivity(s.J_Q_theta, out.A);
  out.U_y = propagation.covariance(s.J_Q_theta, out.A);
  require_finite(out.A, "sensitivity");
  require_finite(out.U_y, "covariance");
  return out;
}

SweepModel sweep_model(const Config& config, bool base_matrices) {
  if (const std::optional<CircularDesign> d = closed_form_design(config)) return paper_sweep_model(*d, config.U_x);
  return general_sweep_model(config.model, base_matrices);
}

SweepOptions sweep_options(int grid, int samples, int threads, ProgressBar& bar, const std::atomic<bool>* cancel) {
  SweepOptions options;
  options.grid = grid;
  options.samples = samples;
  options.threads = threads;
  options.progress = bar.callback();
  options.cancel = cancel_flag(cancel);
  return options;
}

std::vector<std::string> input_names(const Config& config) {
  std::vector<std::string> names;
  for (const Input& x : config.model.inputs) names.push_back(x.name);
  return names;
}

std::string sensitivity_unit(const Config& config, int j) {
  const std::string& u = config.model.inputs[static_cast<std::size_t>(j)].unit;
  return u == "mm" ? "mm/mm" : "mm/" + u;
}

// The commanded lengths of `poses` random points of the cube (nominal inverse kinematics; every
// point must be reachable and in stroke).
std::vector<Eigen::Vector3d> commanded_in_cube(const Config& config, int poses, std::uint64_t seed, const std::string& command) {
  const Cube& cube = require_cube(config, command);
  std::vector<Eigen::Vector3d> out;
  for (const Eigen::Vector3d& Q : random_points_in_cube(cube, poses, seed)) {
    const InverseResult<double> ik = inverse_kinematics(config.model.geometry, Q);
    if (ik.status != Status::ok)
      throw KinematicsError(format("%s: point (%g, %g, %g) mm of the cube: %s", command.c_str(), Q[0], Q[1], Q[2],
                                   status_message(ik.status).c_str()));
    out.push_back(ik.commanded);
  }
  return out;
}

std::vector<ToleranceChange> tolerance_changes(const NamedNumbers& items, const std::string& flag) {
  std::vector<ToleranceChange> out;
  for (const auto& [name, value] : items) {
    if (!std::isfinite(value) || value < 0.0)
      throw UsageError(format("%s: %s: '%s' is not a non-negative number (the new tolerance, in the input's unit)", flag.c_str(),
                              name.c_str(), exact_number(value).c_str()));
    for (const ToleranceChange& o : out)
      if (o.name == name) throw UsageError(format("%s: %s given twice", flag.c_str(), name.c_str()));
    out.push_back({name, value});
  }
  return out;
}

Config with_tolerances(const Config& config, const std::vector<ToleranceChange>& changes, std::vector<std::string>* described) {
  Config c = config;
  const std::vector<std::string> names = input_names(config);
  const int n = config.model.size();
  for (const ToleranceChange& change : changes) {
    std::vector<int> which;
    if (config.paper_form && change.name == "rods") which = {0, 1, 2};
    else if (config.paper_form && change.name == "platform_radius") which = {3};
    else if (config.paper_form && change.name == "base_radius") which = {4};
    else
      for (int j = 0; j < n; ++j)
        if (names[static_cast<std::size_t>(j)] == change.name || config.model.inputs[static_cast<std::size_t>(j)].name == change.name)
          which.push_back(j);
    if (which.empty()) {
      std::string list = config.paper_form ? "rods, platform_radius, base_radius, " : "";
      for (int j = 0; j < n; ++j) list += (j ? ", " : "") + names[static_cast<std::size_t>(j)];
      throw UsageError(format("--tighten: %s is not an input of %s (its inputs: %s)", change.name.c_str(), config.source.c_str(), list.c_str()));
    }
    for (int j : which) {
      const std::size_t u = static_cast<std::size_t>(j);
      if (u >= c.input_tolerances.size())
        throw UsageError(format("--tighten: %s: %s gives a covariance, not tolerances: edit it there", change.name.c_str(), config.source.c_str()));
      InputTolerance t = c.input_tolerances[u];
      const double old_u = std::sqrt(std::max(c.model.U_x(j, j), 0.0));
      const bool by_tolerance = t.tolerance > 0.0 || t.coverage_factor != 1.0 || t.distribution != Distribution::normal;
      const double old_value = by_tolerance ? t.tolerance : t.standard_uncertainty;
      if (by_tolerance) {
        t.tolerance = change.value;
        t.standard_uncertainty = standard_uncertainty(t.tolerance, t.distribution, t.coverage_factor);
      } else {
        t.standard_uncertainty = change.value;
      }
      const double new_u = t.standard_uncertainty;
      if (old_u > 0.0) {
        const double ratio = new_u / old_u;
        c.model.U_x.row(j) *= ratio;
        c.model.U_x.col(j) *= ratio;
        c.model.U_x(j, j) = new_u * new_u;  // the config's own expression: the same doubles as an edited config's
      } else {
        c.model.U_x(j, j) = new_u * new_u;  // its row and column are zero (no variance, no correlation)
      }
      c.input_tolerances[u] = t;
      if (u < c.distributions.size()) c.distributions[u] = InputDistribution{t.distribution, t.distribution == Distribution::normal ? new_u : t.tolerance};
      if (described) {
        const std::string& unit = config.model.inputs[u].unit;
        const double to_micro = unit == "mm" ? 1e3 : 1.0;
        described->push_back(format("%s%s: %s %g -> %g %s (u %.4g -> %.4g %s)", change.name.c_str(),
                                    change.name == names[u] ? "" : (" -> " + names[u]).c_str(),
                                    by_tolerance ? "tolerance" : "standard uncertainty", old_value, change.value, unit.c_str(),
                                    to_micro * old_u, to_micro * new_u, unit == "mm" ? "um" : unit.c_str()));
      }
    }
  }
  if (c.paper_form) c.U_x = c.model.U_x;
  return c;
}

}  // namespace tricept::app
