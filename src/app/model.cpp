#include "app/model.hpp"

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

SweepOptions sweep_options(int grid, int samples, int threads, ProgressBar& bar) {
  SweepOptions options;
  options.grid = grid;
  options.samples = samples;
  options.threads = threads;
  options.progress = bar.callback();
  options.cancel = interrupt_flag();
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

}  // namespace tricept::app
