// tricept-unc stiffness X Y Z | --cube: the machine's stiffness and its deflection under the
// config's loads (issue 53, docs/stiffness.md).
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

#include "app/stiffness.hpp"
#include "app/analyses.hpp"
#include "app/options.hpp"
#include "io/errors.hpp"
#include "io/interrupt.hpp"
#include "io/output.hpp"
#include "tricept/autodiff/full_sensitivity.hpp"
#include "tricept/kinematics/inverse.hpp"
#include "tricept/uncertainty/propagation.hpp"
#include "tricept/stiffness/extremum.hpp"
#include "tricept/support/parallel.hpp"
#include "tricept/sweep/face_map.hpp"

namespace tricept::app {
namespace {

std::string where_of(const Eigen::Vector3d& Q) { return format("stiffness: (%g, %g, %g) mm", Q[0], Q[1], Q[2]); }

/// The GUM's propagation of the inputs' standard uncertainties into the deflection's covariance
/// at Q of `machine` (the library's deflection_under_load), and each input's sensitivity and
/// share of its trace.
void propagate(const StiffnessSection& section, const Geometry<double>& machine, const Eigen::Vector3d& Q, const PoseStiffness& k,
               const Deflection& d, StiffnessAtPoint& out) {
  const Loads& loads = *section.loads;
  const Eigen::Matrix<double, 3, Eigen::Dynamic> S = deflection_input_sensitivity(section.springs, k, d, loads);
  double total = 0.0;
  for (const StiffnessInput& x : section.inputs) {
    StiffnessInputShare share;
    share.name = x.name;
    share.unit = x.unit;
    share.value = x.value / x.scale;
    share.standard_uncertainty = x.tolerance.standard_uncertainty / x.scale;
    const int index = x.index;
    if (index < 0) throw std::logic_error("stiffness: no sensitivity for input " + x.name);
    share.sensitivity = x.scale * S.col(index);
    share.share = (S.col(index) * x.tolerance.standard_uncertainty).squaredNorm();
    total += share.share;
    out.inputs.push_back(share);
  }
  for (StiffnessInputShare& x : out.inputs) x.share = total > 0.0 ? x.share / total : 0.0;
  out.deflection_covariance = deflection_under_load(uncertain_load(section), machine, Q).covariance;
  out.deflection_standard_uncertainty = out.deflection_covariance.diagonal().cwiseSqrt();
}

/// The stiffness at Q with its status (no exception: the search's objective).
PoseStiffness pose_of(const Config& config, const Eigen::Vector3d& Q) {
  return pose_stiffness(config.model.geometry, config.stiffness->springs, Q);
}

/// A search over the cube (tricept/stiffness/extremum.hpp): `objective(k)` is minimised, or with
/// `negated` it is minus the quantity reported (whose largest is sought). A grid point without a
/// usable stiffness is refused (exit 3, as the other cube analyses do).
template <class Objective>
StiffnessExtremum search_cube(const Config& config, const StiffnessOptions& o, Objective&& objective, bool negated = false) {
  const Cube& cube = *config.cube;
  constexpr double kTolerance = 1e-4;  // [mm]: the stiffness moves by parts in 1e8 over it
  const StiffnessSearch r = minimise_stiffness_over_box(config.model.geometry, config.stiffness->springs, cube.lower(), cube.upper(),
                                                        o.grid, o.threads, objective, kTolerance, cancel_flag(o.cancel));
  throw_if_cancelled(o.cancel);
  if (r.status != Status::ok)
    require_status(r.status, format("stiffness --cube: the cube's point (%g, %g, %g) mm", r.failed_at[0], r.failed_at[1], r.failed_at[2]));
  StiffnessExtremum e;
  e.at = stiffness_at(config, r.at);
  e.value = negated ? -r.value : r.value;
  e.grid_value = negated ? -r.grid_value : r.grid_value;
  e.converged = r.converged;
  e.tolerance = kTolerance;
  e.evaluations = r.evaluations;
  return e;
}

}  // namespace

StiffnessAtPoint stiffness_at(const Config& config, const Eigen::Vector3d& Q, bool uncertainty) {
  const std::string where = where_of(Q);
  const InverseResult<double> ik = inverse_kinematics(config.model.geometry, Q);
  if (ik.status == Status::out_of_stroke)
    throw KinematicsError(where + format(": rod out of stroke [%g, %g] mm: ", config.model.geometry.stroke_min,
                                         config.model.geometry.stroke_max) + out_of_stroke_rods(ik.rods, ik.in_stroke));
  require_status(ik.status, where, false, &ik.joint);
  const PoseStiffness k = pose_of(config, Q);
  if (k.status == Status::singular)
    throw KinematicsError(where + ": the springs leave the platform free (a singular stiffness: the central rod horizontal or too short)");
  require_status(k.status, where);
  StiffnessAtPoint out;
  out.point = Q;
  out.pose = ik.pose;
  out.rods = ik.rods;
  // xi = T (dQ, dtheta) with dP0 = dQ + (R q) x dtheta: K at the tool point is T^T K T.
  Eigen::Matrix<double, 6, 6> T = Eigen::Matrix<double, 6, 6>::Identity();
  T.topRightCorner<3, 3>() = -k.G_tool_xi.rightCols<3>();
  out.K_tool = T.transpose() * k.K_xi * T;
  out.compliance = k.compliance;
  out.translational = translational_stiffness(k.compliance);
  out.rod_stiffness = k.rod_stiffness;
  out.central_stiffness = k.central_stiffness;
  if (!config.stiffness->loads) return out;
  out.loaded = true;
  out.wrench = load_wrench(k, config.model.geometry.tool, *config.stiffness->loads);
  const Deflection d = deflection(k, out.wrench);
  out.deflection = d.tool;
  out.rod_force = d.rod_force;
  out.central_moment = d.central_moment;
  if (uncertainty) propagate(*config.stiffness, config.model.geometry, Q, k, d, out);
  return out;
}

UncertainLoad uncertain_load(const StiffnessSection& section, LoadSelection which) {
  UncertainLoad load{section.springs, section.loads.value_or(Loads{}), {}};
  if (which == LoadSelection::gravity) load.loads.force.setZero(), load.loads.moment.setZero();
  for (const StiffnessInput& x : section.inputs) {
    if (x.index < 0) throw std::logic_error("stiffness: no entry for the input " + x.name);
    const bool force_or_moment = x.index >= kSpringParameterCount && x.index < kSpringParameterCount + 6;
    if (which == LoadSelection::gravity && force_or_moment) continue;
    load.inputs.push_back({x.index, x.tolerance.standard_uncertainty, sampling_of(x.tolerance)});
  }
  return load;
}

std::optional<UncertainLoad> acceptance_load(const Config& config, const std::string& which) {
  check_member("--loads", which, members::iso_loads);
  if (which == "none" || !config.stiffness || !config.stiffness->loads) return std::nullopt;
  if (which == "gravity" && (config.stiffness->loads->masses.empty() || config.stiffness->loads->gravity.isZero(0.0))) return std::nullopt;
  return uncertain_load(*config.stiffness, which == "gravity" ? LoadSelection::gravity : LoadSelection::all);
}

StiffnessFaces stiffness_on_faces(const Config& config, const Cube& cube, int n, int threads, const std::atomic<bool>* cancel) {
  if (!config.stiffness) throw std::logic_error("stiffness_on_faces: a config without a stiffness section");
  StiffnessFaces out;
  out.n = n;
  out.loaded = config.stiffness->loads.has_value();
  const std::size_t count = static_cast<std::size_t>(n) * static_cast<std::size_t>(n);
  for (int f = 0; f < 6; ++f) {
    out.point[f].resize(count);
    out.min_stiffness[f].assign(count, 0.0);
    out.deflection[f].assign(count, Eigen::Vector3d::Zero());
    out.valid[f].assign(count, 0);
  }
  const Eigen::Vector3d lo = cube.lower(), hi = cube.upper();
  parallel_for(6 * n, threads, [&](int row) {
    const int f = row / n, iu = row % n;
    const auto [u, v] = FaceGrid::face_axes(f);
    for (int iv = 0; iv < n; ++iv) {
      // The points exactly as largest_uncertainty_on_faces places them.
      Eigen::Vector3d Q;
      Q[f / 2] = f % 2 == 0 ? lo[f / 2] : hi[f / 2];
      Q[u] = lo[u] + (hi[u] - lo[u]) * iu / (n - 1);
      Q[v] = lo[v] + (hi[v] - lo[v]) * iv / (n - 1);
      const std::size_t k = static_cast<std::size_t>(iu * n + iv);
      out.point[f][k] = Q;
      const PoseStiffness p = pose_of(config, Q);
      if (!has_pose(p.status)) continue;
      out.min_stiffness[f][k] = translational_stiffness(p.compliance).min();
      if (out.loaded) out.deflection[f][k] = deflection(p, load_wrench(p, config.model.geometry.tool, *config.stiffness->loads)).tool;
      out.valid[f][k] = 1;
    }
  }, cancel);
  return out;
}

Eigen::Matrix3d deflection_covariance(const StiffnessSection& section, const Geometry<double>& machine, const Eigen::Vector3d& Q) {
  return deflection_under_load(uncertain_load(section), machine, Q).covariance;
}

StiffnessSummary compute(const Config& config, const StiffnessOptions& o) {
  if (!config.stiffness)
    throw UsageError("stiffness: the config " + config.source + " has no stiffness section (docs/config.md, \"Stiffness and loads\")");
  if (o.cube == o.point.has_value()) throw UsageError("stiffness: give either X Y Z or --cube");
  StiffnessSummary s;
  s.config_source = config.source;
  if (o.point) {
    check_finite(*o.point, "stiffness", {"X", "Y", "Z"});
    s.at_point = stiffness_at(config, *o.point);
    return s;
  }
  check_bounds("--grid", o.grid, bounds::stiffness_grid);
  check_bounds("--threads", o.threads, bounds::threads);
  if (!config.cube) throw UsageError("stiffness --cube: the config " + config.source + " has no workspace.cube");
  s.cube = config.cube;
  s.grid = o.grid;
  s.weakest = search_cube(config, o, [](const PoseStiffness& k) { return translational_stiffness(k.compliance).min(); });
  if (config.stiffness->loads) s.largest_deflection = largest_deflection_over_cube(config, o);
  return s;
}

StiffnessExtremum largest_deflection_over_cube(const Config& config, const StiffnessOptions& o) {
  const Loads& loads = *config.stiffness->loads;
  const Eigen::Vector3d& tool = config.model.geometry.tool;
  return search_cube(config, o, [&](const PoseStiffness& k) { return -deflection(k, load_wrench(k, tool, loads)).tool.norm(); }, true);
}

StiffnessExtremum largest_uncertainty_under_load_over_cube(const Config& config, const StiffnessOptions& o) {
  const UncertainLoad load = uncertain_load(*config.stiffness);
  const ErrorModel& model = config.model;
  const Eigen::Matrix<double, kParameterCount, Eigen::Dynamic> D = model.directions();
  const Eigen::Matrix<double, kParameterCount, kParameterCount> U_theta = D * model.U_x * D.transpose();
  return search_cube(
      config, o,
      [&](const PoseStiffness&, const Eigen::Vector3d& Q) {
        const FullSensitivity s = full_sensitivity_at_point(model.geometry, Q);
        const DeflectionUnderLoad d = deflection_under_load(load, model.geometry, Q);
        if (!has_pose(s.status) || d.status != Status::ok) return std::numeric_limits<double>::infinity();
        return -largest_standard_uncertainty(Eigen::Matrix3d(tricept::propagate(s.J_Q_theta, U_theta) + d.covariance));
      },
      true);
}

namespace {

nlohmann::ordered_json directions_json(const TranslationalStiffness& t, int j) {
  return {{"value", 1e-3 * t.values[j]}, {"direction", to_json_vector(t.directions.col(j))}};
}

nlohmann::ordered_json at_point_json(const StiffnessAtPoint& a) {
  nlohmann::ordered_json j;
  j["point"] = to_json_vector(a.point);
  j["pose"] = pose_json(a.pose);
  j["rods"] = to_json_vector(a.rods);
  j["stiffness_tool"] = to_json(Eigen::MatrixXd(a.K_tool));
  j["compliance"] = to_json(Eigen::MatrixXd(a.compliance));
  j["translational_stiffness"] = {{"min", directions_json(a.translational, 0)}, {"mid", directions_json(a.translational, 1)},
                                  {"max", directions_json(a.translational, 2)}};
  j["rod_stiffness"] = to_json_vector(1e-3 * a.rod_stiffness);
  j["central_stiffness"] = {{"bending", a.central_stiffness[0]}, {"torsion", a.central_stiffness[2]}};
  if (!a.loaded) return j;
  j["wrench"] = to_json_vector(a.wrench);
  j["deflection"] = to_json_vector(a.deflection);
  j["deflection_norm"] = a.deflection.norm();
  j["deflection_covariance"] = to_json(Eigen::MatrixXd(a.deflection_covariance));
  j["deflection_standard_uncertainty"] = to_json_vector(a.deflection_standard_uncertainty);
  j["rod_force"] = to_json_vector(a.rod_force);
  j["central_moment"] = to_json_vector(a.central_moment);
  nlohmann::ordered_json inputs = nlohmann::ordered_json::array();
  for (const StiffnessInputShare& x : a.inputs)
    inputs.push_back({{"name", x.name}, {"unit", x.unit}, {"value", x.value}, {"standard_uncertainty", x.standard_uncertainty},
                      {"sensitivity", to_json_vector(x.sensitivity)}, {"share", x.share}});
  j["inputs"] = inputs;
  return j;
}

nlohmann::ordered_json extremum_json(const StiffnessExtremum& e, double scale) {
  return {{"value", scale * e.value}, {"at", to_json_vector(e.at.point)}, {"grid_value", scale * e.grid_value},
          {"converged", e.converged}, {"tolerance", e.tolerance}, {"evaluations", e.evaluations}, {"there", at_point_json(e.at)}};
}

std::string at_point_text(const StiffnessAtPoint& a) {
  const double deg = 180.0 / std::numbers::pi;
  std::string t = format("pose: alpha = %.6f deg, beta = %.6f deg, z = %.6f mm; rods A0 = %.6f, A1 = %.6f, A-1 = %.6f mm\n",
                         a.pose.alpha * deg, a.pose.beta * deg, a.pose.z, a.rods[0], a.rods[1], a.rods[2]);
  t += format("rod stiffness [N/um]: A0 %.3f, A1 %.3f, A-1 %.3f; central rod: bending %.4g, torsion %.4g N mm/rad\n",
              1e-3 * a.rod_stiffness[0], 1e-3 * a.rod_stiffness[1], 1e-3 * a.rod_stiffness[2], a.central_stiffness[0],
              a.central_stiffness[2]);
  t += "translational stiffness at the tool point (the platform free to turn) [N/um] and directions:\n";
  const char* names[3] = {"min", "mid", "max"};
  for (int j = 0; j < 3; ++j)
    t += format("  %-4s %10.3f  along (%9.6f, %9.6f, %9.6f)\n", names[j], 1e-3 * a.translational.values[j],
                a.translational.directions(0, j) + 0.0, a.translational.directions(1, j) + 0.0, a.translational.directions(2, j) + 0.0);
  t += "compliance C [um/N]:\n" + matrix_table(1e3 * a.compliance, {"x", "y", "z"}, {"Fx", "Fy", "Fz"}, "%13.6e");
  if (!a.loaded) return t + "no loads in the config: no deflection\n";
  t += format("\ndeflection under the config's loads [um]: (%.4f, %.4f, %.4f), |d| = %.4f um\n", 1e3 * a.deflection[0],
              1e3 * a.deflection[1], 1e3 * a.deflection[2], 1e3 * a.deflection.norm());
  t += format("its standard uncertainty [um]: (%.4f, %.4f, %.4f), from %zu uncertain springs and loads\n",
              1e3 * a.deflection_standard_uncertainty[0], 1e3 * a.deflection_standard_uncertainty[1],
              1e3 * a.deflection_standard_uncertainty[2], a.inputs.size());
  t += format("rod forces [N] (tension positive): A0 %.2f, A1 %.2f, A-1 %.2f\n", a.rod_force[0], a.rod_force[1], a.rod_force[2]);
  if (!a.inputs.empty()) {
    t += format("%-28s %8s %14s %14s %9s\n", "input", "unit", "value", "u", "share");
    for (const StiffnessInputShare& x : a.inputs)
      t += format("%-28s %8s %14.6g %14.6g %8.2f%%\n", x.name.c_str(), x.unit.c_str(), x.value, x.standard_uncertainty, 100 * x.share);
  }
  return t;
}

}  // namespace

nlohmann::ordered_json to_json(const StiffnessSummary& s) {
  nlohmann::ordered_json j;
  j["command"] = "stiffness";
  j["config"] = s.config_source;
  j["status"] = "ok";
  if (s.at_point) {
    const nlohmann::ordered_json at = at_point_json(*s.at_point);  // kept: items() refers into it
    for (const auto& [key, value] : at.items()) j[key] = value;
  } else {
    j["cube"] = {{"center", to_json_vector(s.cube->center)}, {"side", s.cube->side}};
    j["grid"] = s.grid;
    j["min_translational_stiffness"] = extremum_json(*s.weakest, 1e-3);
    if (s.largest_deflection) j["largest_deflection"] = extremum_json(*s.largest_deflection, 1.0);
  }
  j["units"] = {{"length", "mm"}, {"angle", "rad"}, {"translational_stiffness", "N/um"}, {"rod_stiffness", "N/um"},
                {"compliance", "mm/N"}, {"stiffness_tool", "N/mm, N/rad, N mm/rad (dQ, dtheta)"}, {"central_stiffness", "N mm/rad"},
                {"force", "N"}, {"moment", "N mm"}, {"deflection", "mm"}};
  return j;
}

std::string to_text(const StiffnessSummary& s) {
  if (s.at_point) {
    const Eigen::Vector3d& Q = s.at_point->point;
    return format("Stiffness at Q = (%g, %g, %g) mm, config %s\n", Q[0], Q[1], Q[2], s.config_source.c_str()) + at_point_text(*s.at_point);
  }
  std::string t = format("Stiffness over the cube centred at (%g, %g, %g) mm, side %g mm, config %s\n", s.cube->center[0],
                         s.cube->center[1], s.cube->center[2], s.cube->side, s.config_source.c_str());
  const StiffnessExtremum& w = *s.weakest;
  t += format("smallest translational stiffness %.4f N/um at (%.4f, %.4f, %.4f) mm (the %d^3 grid's %.4f; %s to %g mm, %ld evaluations)\n",
              1e-3 * w.value, w.at.point[0], w.at.point[1], w.at.point[2], s.grid, 1e-3 * w.grid_value,
              w.converged ? "converged" : "NOT converged", w.tolerance, w.evaluations);
  t += at_point_text(w.at);
  if (s.largest_deflection) {
    const StiffnessExtremum& d = *s.largest_deflection;
    t += format("\nlargest deflection under the loads %.4f um at (%.4f, %.4f, %.4f) mm (the grid's %.4f; %s to %g mm, %ld evaluations)\n",
                1e3 * d.value, d.at.point[0], d.at.point[1], d.at.point[2], 1e3 * d.grid_value,
                d.converged ? "converged" : "NOT converged", d.tolerance, d.evaluations);
    t += at_point_text(d.at);
  }
  return t;
}

Result stiffness(const Config& config, const StiffnessOptions& o) {
  const StiffnessSummary s = compute(config, o);
  return rendered(s, o.json);
}

}  // namespace tricept::app
