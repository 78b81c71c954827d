// tricept-unc budget X Y Z | budget --cube: the uncertainty budget ("uncertainty balance") at a
// point, or which input dominates where over the cube.
#include <algorithm>
#include <numeric>

#include "app/analyses.hpp"
#include "io/errors.hpp"
#include "app/options.hpp"
#include "app/model.hpp"
#include "io/output.hpp"
#include "tricept/uncertainty/budget.hpp"

namespace tricept::app {
namespace {


UncertaintyBudget budget_at(const Config& config, const Eigen::Vector3d& Q, const std::string& where) {
  const InverseResult<double> ik = inverse_kinematics(config.model.geometry, Q);
  if (ik.status == Status::out_of_stroke)
    throw KinematicsError(where + ": rod out of stroke: " + out_of_stroke_rods(ik.rods, ik.in_stroke));
  require_status(ik.status, where);
  const ModelSensitivity A = model_sensitivity(config, ik.trig, ik.pose.z, ik.rods, where);
  const UncertaintyBudget b = uncertainty_budget(A.A, config.model.U_x);
  require_finite(b.share, "budget share");
  return b;
}

/// Inputs of coordinate k in decreasing order of contribution (ties by input order).
std::vector<int> sorted_inputs(const UncertaintyBudget& b, int k) {
  std::vector<int> order(static_cast<std::size_t>(b.share.cols()));
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int x, int y) { return b.contribution(k, x) > b.contribution(k, y); });
  return order;
}

Result point_budget(const Config& config, const BudgetOptions& o) {
  Result result;
  if (!o.point) throw UsageError("budget: expected 3 numbers");
  check_finite(*o.point, "budget", {"X", "Y", "Z"});
  const Eigen::Vector3d& Q = *o.point;
  const UncertaintyBudget b = budget_at(config, Q, format("budget: point (%g, %g, %g) mm", Q[0], Q[1], Q[2]));
  const std::vector<std::string> names = input_names(config);
  const auto name = [&](int i) { return names[static_cast<std::size_t>(i)]; };
  const auto unit = [&](int i) { return config.model.inputs[static_cast<std::size_t>(i)].unit; };
  bool all_mm = true;
  for (const Input& x : config.model.inputs) all_mm = all_mm && x.unit == "mm";
  if (o.json) {
    nlohmann::ordered_json j;
    j["command"] = "budget";
    j["config"] = config.source;
    j["status"] = "ok";
    j["point"] = to_json_vector(Q);
    nlohmann::ordered_json coords = nlohmann::ordered_json::array();
    for (int k = 0; k < 3; ++k) {
      nlohmann::ordered_json rows = nlohmann::ordered_json::array();
      for (int i : sorted_inputs(b, k))
        rows.push_back({{"input", name(i)}, {"unit", unit(i)}, {"sensitivity", b.sensitivity(k, i)},
                        {"u_input", b.input_uncertainty[i]}, {"contribution", b.contribution(k, i)}, {"share", b.share(k, i)}});
      coords.push_back({{"coordinate", kAxisNames[k]}, {"variance", b.variance[k]}, {"standard_uncertainty", std::sqrt(b.variance[k])},
                        {"inputs", rows}, {"covariance_share", b.covariance_share[k]}});
    }
    j["budget"] = coords;
    j["units"] = {{"sensitivity", all_mm ? "mm/mm" : "mm per unit of the input"},
                  {"u_input", all_mm ? "mm" : "the input's unit"}, {"contribution", "mm"}, {"variance", "mm^2"}};
    result.document = j;
    return finish(result, kExitOk);
  }
  std::string s = format("Uncertainty budget at Q = (%g, %g, %g) mm, config %s\n", Q[0], Q[1], Q[2], config.source.c_str());
  for (int k = 0; k < 3; ++k) {
    if (all_mm) {
      s += format("\n%s: u = %.4f um\n%-6s %14s %12s %18s %10s\n", kAxisNames[k], 1e3 * std::sqrt(b.variance[k]), "input",
                  "c [mm/mm]", "u(x) [um]", "|c| u(x) [um]", "share");
      for (int i : sorted_inputs(b, k))
        s += format("%-6s %14.6e %12.4f %18.4f %9.2f%%\n", name(i).c_str(), b.sensitivity(k, i) + 0.0,
                    1e3 * b.input_uncertainty[i], 1e3 * b.contribution(k, i), 100 * b.share(k, i));
      s += format("%-6s %14s %12s %18s %9.2f%%\n", "covar.", "", "", "", 100 * b.covariance_share[k]);
      continue;
    }
    // The full model: units differ per input (mm, 1, K).
    s += format("\n%s: u = %.4f um\n%-22s %5s %14s %14s %14s %10s\n", kAxisNames[k], 1e3 * std::sqrt(b.variance[k]), "input",
                "unit", "c [mm/unit]", "u(x) [unit]", "|c| u(x) [um]", "share");
    for (int i : sorted_inputs(b, k))
      s += format("%-22s %5s %14.6e %14.6e %14.4f %9.2f%%\n", name(i).c_str(), unit(i).c_str(), b.sensitivity(k, i) + 0.0,
                  b.input_uncertainty[i], 1e3 * b.contribution(k, i), 100 * b.share(k, i));
    s += format("%-22s %5s %14s %14s %14s %9.2f%%\n", "covariance terms", "", "", "", "", 100 * b.covariance_share[k]);
  }
  result.text += (s);
  return finish(result, kExitOk);
}

Result cube_budget(const Config& config, const BudgetOptions& o) {
  Result result;
  if (o.point) throw UsageError("budget: give either X Y Z or --cube, not both");
  require_cube(config, "budget --cube");
  const Cube& cube = *config.cube;
  const int n = o.grid;
  const int m = config.model.size();
  const std::vector<std::string> names = input_names(config);
  std::array<std::vector<double>, 3> lo, hi;
  std::array<std::vector<long>, 3> dominant;
  for (auto& r : lo) r.assign(static_cast<std::size_t>(m), std::numeric_limits<double>::infinity());
  for (auto& r : hi) r.assign(static_cast<std::size_t>(m), -std::numeric_limits<double>::infinity());
  for (auto& r : dominant) r.assign(static_cast<std::size_t>(m), 0);
  std::array<double, 3> cov_lo, cov_hi;
  cov_lo.fill(std::numeric_limits<double>::infinity());
  cov_hi.fill(-std::numeric_limits<double>::infinity());
  for (int a = 0; a < n; ++a)
    for (int b2 = 0; b2 < n; ++b2)
      for (int c = 0; c < n; ++c) {
        const Eigen::Vector3d Q = cube.lower() + cube.side * Eigen::Vector3d(a, b2, c) / (n - 1);
        const UncertaintyBudget b = budget_at(config, Q, format("budget --cube: point (%g, %g, %g) mm", Q[0], Q[1], Q[2]));
        for (int k = 0; k < 3; ++k) {
          int best = 0;
          for (int i = 0; i < m; ++i) {
            const std::size_t u = static_cast<std::size_t>(i);
            lo[k][u] = std::min(lo[k][u], b.share(k, i));
            hi[k][u] = std::max(hi[k][u], b.share(k, i));
            if (b.share(k, i) > b.share(k, best)) best = i;
          }
          ++dominant[k][static_cast<std::size_t>(best)];
          cov_lo[k] = std::min(cov_lo[k], b.covariance_share[k]);
          cov_hi[k] = std::max(cov_hi[k], b.covariance_share[k]);
        }
      }
  const double points = static_cast<double>(n) * n * n;
  if (o.json) {
    nlohmann::ordered_json j;
    j["command"] = "budget";
    j["config"] = config.source;
    j["status"] = "ok";
    j["cube"] = {{"center", to_json_vector(cube.center)}, {"side", cube.side}};
    j["grid"] = n;
    nlohmann::ordered_json coords = nlohmann::ordered_json::array();
    for (int k = 0; k < 3; ++k) {
      nlohmann::ordered_json rows = nlohmann::ordered_json::array();
      for (std::size_t i = 0; i < names.size(); ++i)
        rows.push_back({{"input", names[i]}, {"share_min", lo[k][i]}, {"share_max", hi[k][i]},
                        {"dominant_fraction", static_cast<double>(dominant[k][i]) / points}});
      coords.push_back({{"coordinate", kAxisNames[k]}, {"inputs", rows}, {"covariance_share", {cov_lo[k], cov_hi[k]}}});
    }
    j["budget"] = coords;
    result.document = j;
    return finish(result, kExitOk);
  }
  std::string s = format("Uncertainty balance over the cube centre (%g, %g, %g) mm, side %g mm (a %d^3 grid), config %s\n",
                         cube.center[0], cube.center[1], cube.center[2], cube.side, n, config.source.c_str());
  for (int k = 0; k < 3; ++k) {
    const int w = m <= 5 ? 6 : 22;
    s += format("\n%s: share of each input in u^2(%s) over the cube, and where it dominates\n%-*s %22s %20s\n", kAxisNames[k],
                kAxisNames[k], w, "input", "share min .. max", "dominant at");
    // Largest first (by the maximum share), so the inputs that matter lead the list.
    std::vector<std::size_t> order(names.size());
    std::iota(order.begin(), order.end(), std::size_t{0});
    if (m > 5) std::stable_sort(order.begin(), order.end(), [&](std::size_t x, std::size_t y) { return hi[k][x] > hi[k][y]; });
    for (std::size_t i : order)
      s += format("%-*s %9.2f%% .. %7.2f%% %19.1f%%\n", w, names[i].c_str(), 100 * lo[k][i], 100 * hi[k][i],
                  100 * static_cast<double>(dominant[k][i]) / points);
    s += format("%-*s %9.2f%% .. %7.2f%%\n", w, m <= 5 ? "covar." : "covariance terms", 100 * cov_lo[k], 100 * cov_hi[k]);
  }
  result.text += (s);
  return finish(result, kExitOk);
}

}  // namespace

Result budget(const Config& config, const BudgetOptions& o) {
  check_bounds("--grid", o.grid, bounds::budget_grid);
  return o.cube ? cube_budget(config, o) : point_budget(config, o);
}

}  // namespace tricept::app
