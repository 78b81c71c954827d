// tricept-unc sweep: extrema of U_y over the config's cube, by the paper's base-matrix method
// (eq. 24) and directly, with the rod-stroke check of the cube.
#include <cmath>
#include <numbers>

#include "commands.hpp"
#include "errors.hpp"
#include "options.hpp"
#include "model_glue.hpp"
#include "output.hpp"
#include "interrupt.hpp"
#include "tricept/sweep/sweep.hpp"

namespace tricept::cli {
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

}  // namespace

int run_sweep(const SweepCliOptions& o) {
  const Config config = load_config(o.common);
  require_cube(config, "sweep");
  // auto: both methods for the paper's five inputs; the direct one alone for a full model, whose
  // base matrices (one per nonzero of U_x) multiply the work.
  const std::string method = o.method != "auto" ? o.method : config.paper_form ? "both" : "direct";
  const bool want_direct = method != "base", want_base = method != "direct";
  const SweepModel model = sweep_model(config, want_base);
  const int rod = model.rod_offset();
  const std::vector<std::string> names = input_names(config);
  SweepOptions options;
  options.grid = o.grid;
  options.samples = o.samples;
  options.threads = o.threads;
  ProgressBar bar("sweep");
  options.progress = bar.callback();
  options.cancel = interrupt_flag();
  const Cube& cube = *config.cube;
  const SweepResult r = sweep_cube(model, cube, options);
  bar.finish();
  throw_if_interrupted();
  const std::string where = format("sweep: cube centre (%g, %g, %g) mm, side %g mm", cube.center[0], cube.center[1],
                                   cube.center[2], cube.side);
  require_status(r.status, where + ": a corner");

  // The stroke check of the whole cube: the extreme rod lengths over it.
  double margin = std::numeric_limits<double>::infinity();
  int worst_rod = 0;
  bool worst_is_max = false;
  for (int i = 0; i < 3; ++i) {
    const double low = r.min[rod + i].value - config.model.geometry.stroke_min;
    const double high = config.model.geometry.stroke_max - r.max[rod + i].value;
    if (low < margin) { margin = low; worst_rod = i; worst_is_max = false; }
    if (high < margin) { margin = high; worst_rod = i; worst_is_max = true; }
  }
  const Extremum& worst = (worst_is_max ? r.max : r.min)[rod + worst_rod];
  if (margin < 0.0) {
    throw KinematicsError(where + format(": the cube leaves the workspace: rod %s reaches %.6f mm at Q = (%.3f, %.3f, %.3f) mm, "
                                         "outside the stroke [%g, %g] mm",
                                         kInputNames[worst_rod], worst.value, worst.point[0], worst.point[1],
                                         worst.point[2], config.model.geometry.stroke_min, config.model.geometry.stroke_max));
  }
  Eigen::Matrix3d base_lo, base_hi, direct_lo, direct_hi;
  if (want_base) base_method_bounds(r, model, base_lo, base_hi);
  direct_method_bounds(r, direct_lo, direct_hi);
  for (const Extremum& e : r.min) require_finite(Eigen::Vector3d(e.value, e.point[0], e.pose.z), "sweep extremum");
  for (const Extremum& e : r.max) require_finite(Eigen::Vector3d(e.value, e.point[0], e.pose.z), "sweep extremum");

  if (o.common.json) {
    nlohmann::ordered_json j;
    j["command"] = "sweep";
    j["config"] = config.source;
    j["status"] = "ok";
    j["cube"] = {{"center", to_json_vector(cube.center)}, {"side", cube.side}};
    j["grid"] = o.grid;
    j["route"] = model.closed_form ? "closed form (eq. 20)" : "autodiff of the full model";
    j["inputs"] = names;
    j["samples_per_ray"] = o.samples;
    j["domain"] = {{"alpha", {r.domain.alpha_min, r.domain.alpha_max}}, {"beta", {r.domain.beta_min, r.domain.beta_max}}};
    j["grid_rays_crossing"] = r.grid_rays;
    j["ray_analyses"] = r.rays;
    j["evaluations"] = r.evaluations;
    nlohmann::ordered_json rods = nlohmann::ordered_json::array();
    for (int i = 0; i < 3; ++i)
      rods.push_back({{"rod", kInputNames[i]}, {"min", extremum_json(r.min[rod + i])},
                      {"max", extremum_json(r.max[rod + i])}});
    j["rods"] = rods;
    j["stroke"] = {config.model.geometry.stroke_min, config.model.geometry.stroke_max};
    j["worst_rod_margin"] = {{"margin", margin}, {"rod", kInputNames[worst_rod]}, {"at", extremum_json(worst)}};
    nlohmann::ordered_json methods;
    // min and max of U_y [mm^2] and the range of each standard uncertainty [mm].
    const auto bounds_json = [](const Eigen::Matrix3d& lo, const Eigen::Matrix3d& hi) {
      nlohmann::ordered_json m, u;
      m["min"] = to_json(lo);
      m["max"] = to_json(hi);
      for (int k = 0; k < 3; ++k) {
        u["min"].push_back(std::sqrt(std::max(lo(k, k), 0.0)));
        u["max"].push_back(std::sqrt(std::max(hi(k, k), 0.0)));
      }
      m["standard_uncertainty"] = u;
      return m;
    };
    if (want_direct) {
      nlohmann::ordered_json d = bounds_json(direct_lo, direct_hi);
      nlohmann::ordered_json loc = nlohmann::ordered_json::array();
      for (int e = 0; e < 6; ++e)
        loc.push_back({{"element", kElementNames[e]}, {"min", extremum_json(r.min[kDirectOffset + e])},
                       {"max", extremum_json(r.max[kDirectOffset + e])}});
      d["extrema"] = loc;
      methods["direct"] = d;
    }
    if (want_base) {
      nlohmann::ordered_json b = bounds_json(base_lo, base_hi);
      nlohmann::ordered_json bases = nlohmann::ordered_json::array();
      for (int k = 0; k < static_cast<int>(model.base.size()); ++k) {
        const auto [p, q] = model.base[static_cast<std::size_t>(k)];
        nlohmann::ordered_json elems = nlohmann::ordered_json::array();
        for (int e = 0; e < 6; ++e)
          elems.push_back({{"element", kElementNames[e]}, {"min", extremum_json(r.min[kBaseOffset + 6 * k + e])},
                           {"max", extremum_json(r.max[kBaseOffset + 6 * k + e])}});
        bases.push_back({{"base", names[static_cast<std::size_t>(p)] + "," + names[static_cast<std::size_t>(q)]},
                         {"weight", config.model.U_x(p, q)}, {"extrema", elems}});
      }
      b["base_matrices"] = bases;
      methods["base"] = b;
    }
    j["methods"] = methods;
    j["units"] = {{"length", "mm"}, {"angle", "rad"}, {"covariance", "mm^2"}, {"standard_uncertainty", "mm"}};
    write_stdout(j.dump(2) + "\n");
    return kExitOk;
  }

  std::string s = format("Workspace sweep of U_y over the cube centre (%g, %g, %g) mm, side %g mm, config %s\n",
                         cube.center[0], cube.center[1], cube.center[2], cube.side, config.source.c_str());
  const double deg = 180.0 / std::numbers::pi;
  s += format("rays: %dx%d grid over alpha [%.3f, %.3f] deg, beta [%.3f, %.3f] deg (%ld cross the cube), "
              "%ld ray analyses, %ld evaluations of A and dA/dz\n",
              o.grid, o.grid, r.domain.alpha_min * deg, r.domain.alpha_max * deg, r.domain.beta_min * deg,
              r.domain.beta_max * deg, r.grid_rays, r.rays, r.evaluations);
  s += "rod lengths over the cube [mm]:";
  for (int i = 0; i < 3; ++i)
    s += format("  %s [%.3f, %.3f]", kInputNames[i], r.min[rod + i].value, r.max[rod + i].value);
  s += format("\nthe whole cube is within the stroke [%g, %g] mm; worst margin %.3f mm (rod %s at Q = (%.3f, %.3f, %.3f) mm)\n",
              config.model.geometry.stroke_min, config.model.geometry.stroke_max, margin, kInputNames[worst_rod], worst.point[0],
              worst.point[1], worst.point[2]);
  if (want_base) {
    s += "\nMethod base (the paper's eq. 24): per base matrix E, the extrema over the cube of A E A^T,\n"
         "combined with the weights of U_x; a conservative enclosure of U_y [mm^2]\n";
    s += bounds_table(base_lo, base_hi);
  }
  if (want_direct) {
    s += "\nMethod direct: the true range of U_y = A U_x A^T over the cube [mm^2]\n";
    s += bounds_table(direct_lo, direct_hi);
    s += "where:\n";
    for (int e = 0; e < 6; ++e) {
      const Extremum &a = r.min[kDirectOffset + e], &b = r.max[kDirectOffset + e];
      s += format("  %-6s min at Q = (%8.3f, %8.3f, %8.3f) mm   max at Q = (%8.3f, %8.3f, %8.3f) mm\n", kElementNames[e],
                  a.point[0], a.point[1], a.point[2], b.point[0], b.point[1], b.point[2]);
    }
  }
  write_stdout(s);
  return kExitOk;
}

}  // namespace tricept::cli
