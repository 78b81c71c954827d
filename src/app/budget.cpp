// tricept-unc budget X Y Z | budget --cube: the uncertainty budget ("uncertainty balance") at a
// point, or which input dominates where over the cube.
#include <algorithm>
#include <limits>
#include <numeric>
#include <tuple>

#include <Eigen/Eigenvalues>

#include "app/budget.hpp"
#include "app/temperature.hpp"
#include "app/analyses.hpp"
#include "io/errors.hpp"
#include "app/options.hpp"
#include "app/model.hpp"
#include "io/output.hpp"
#include "tricept/support/symmetric3.hpp"
#include "tricept/uncertainty/budget.hpp"

namespace tricept::app {
namespace {


UncertaintyBudget budget_at(const Config& config, const Eigen::Vector3d& Q, const std::string& where) {
  const InverseResult<double> ik = inverse_kinematics(config.model.geometry, Q);
  if (ik.status == Status::out_of_stroke)
    throw KinematicsError(where + ": rod out of stroke: " + out_of_stroke_rods(ik.rods, ik.in_stroke));
  require_status(ik.status, where, false, &ik.joint);
  const ModelSensitivity A = model_sensitivity(config, ik.trig, ik.pose.z, ik.rods, where);
  const UncertaintyBudget b = uncertainty_budget(A.A, config.model.U_x);
  require_finite(b.share, "budget share");
  return b;
}


/// Whether some inputs are correlated (a direction combines several).
bool has_groups(const std::vector<BudgetDirection>& dirs) {
  for (const BudgetDirection& d : dirs)
    if (d.inputs.size() > 1) return true;
  return false;
}

const char* const kTermsMethod =
    "non-negative terms that add up to each variance: every uncorrelated input alone, every group of correlated inputs by the "
    "principal directions of its correlation matrix (combinations of the inputs in units of their standard uncertainties, "
    "weights as given); the per-input shares of correlated inputs (inputs) and their covariance terms are kept beside them";

nlohmann::ordered_json direction_json(const BudgetDirection& d, const std::vector<std::string>& names) {
  nlohmann::ordered_json w = nlohmann::ordered_json::array();
  for (std::size_t a = 0; a < d.inputs.size(); ++a)
    w.push_back({{"input", names[static_cast<std::size_t>(d.inputs[a])]}, {"weight", d.weights[static_cast<Eigen::Index>(a)]}});
  return {{"name", direction_name(d, names)}, {"combination", w}, {"eigenvalue", d.eigenvalue}};
}

LambdaMaxBudget lambda_max_budget(const UncertaintyBudget& b, const Eigen::MatrixXd& U_x, const std::vector<BudgetDirection>& dirs) {
  const Eigen::Matrix3d U_y = b.sensitivity * U_x * b.sensitivity.transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(0.5 * (U_y + U_y.transpose()));
  LambdaMaxBudget out;
  out.lambda_max = std::max(es.eigenvalues()[2], 0.0);
  out.direction = es.eigenvectors().col(2);
  Eigen::Index big = 0;
  out.direction.cwiseAbs().maxCoeff(&big);
  if (out.direction[big] < 0.0) out.direction = -out.direction;
  const Eigen::RowVectorXd along = out.direction.transpose() * b.sensitivity;  // a_v
  Eigen::Matrix<double, 3, Eigen::Dynamic> A = Eigen::Matrix<double, 3, Eigen::Dynamic>::Zero(3, b.sensitivity.cols());
  A.row(0) = along;
  out.contribution = budget_direction_contributions(A, U_x, dirs).row(0).transpose();
  return out;
}

nlohmann::ordered_json lambda_max_json(const LambdaMaxBudget& l, const std::vector<BudgetDirection>& dirs, const std::vector<std::string>& names) {
  std::vector<std::size_t> order(dirs.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(), [&](std::size_t x, std::size_t y) { return l.contribution[static_cast<Eigen::Index>(x)] > l.contribution[static_cast<Eigen::Index>(y)]; });
  nlohmann::ordered_json terms = nlohmann::ordered_json::array();
  for (std::size_t m : order) {
    const double c = l.contribution[static_cast<Eigen::Index>(m)];
    nlohmann::ordered_json t = direction_json(dirs[m], names);
    t["contribution"] = c;
    t["share"] = l.lambda_max > 0.0 ? c * c / l.lambda_max : 0.0;
    terms.push_back(t);
  }
  return {{"output", "sqrt_lambda_max"}, {"value", std::sqrt(l.lambda_max)}, {"direction", to_json_vector(l.direction)}, {"terms", terms}};
}

std::string lambda_max_text(const LambdaMaxBudget& l, const std::vector<BudgetDirection>& dirs, const std::vector<std::string>& names) {
  std::string s = format("\nsqrt(lambda_max(U_y)) = %.4f um, along (%.4f, %.4f, %.4f): the variance v^T U_y v by term\n%-60s %14s %10s\n",
                         1e3 * std::sqrt(l.lambda_max), l.direction[0], l.direction[1], l.direction[2], "term", "[um]", "share");
  std::vector<std::size_t> order(dirs.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(), [&](std::size_t x, std::size_t y) { return l.contribution[static_cast<Eigen::Index>(x)] > l.contribution[static_cast<Eigen::Index>(y)]; });
  for (std::size_t m : order) {
    const double c = l.contribution[static_cast<Eigen::Index>(m)], share = l.lambda_max > 0.0 ? c * c / l.lambda_max : 0.0;
    if (share >= 1e-4) s += format("%-60s %14.4f %9.2f%%\n", direction_name(dirs[m], names).c_str(), 1e3 * c, 100 * share);
  }
  return s + "(terms below 0.01 % left out; their magnitudes add up in squares to sqrt(lambda_max))\n";
}

/// Inputs of coordinate k in decreasing order of contribution (ties by input order).
std::vector<int> sorted_inputs(const UncertaintyBudget& b, int k) {
  std::vector<int> order(static_cast<std::size_t>(b.share.cols()));
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int x, int y) { return b.contribution(k, x) > b.contribution(k, y); });
  return order;
}

/// The terms of coordinate k, largest first.
std::vector<std::size_t> sorted_terms(const PointBudget& p, int k) {
  std::vector<std::size_t> order(static_cast<std::size_t>(p.terms.cols()));
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(), [&](std::size_t x, std::size_t y) {
    return p.terms(k, static_cast<Eigen::Index>(x)) > p.terms(k, static_cast<Eigen::Index>(y));
  });
  return order;
}

/// Term m's share of the variance of coordinate k.
double term_share(const PointBudget& p, int k, std::size_t m) {
  const double t = p.terms(k, static_cast<Eigen::Index>(m));
  return p.budget.variance[k] > 0.0 ? t * t / p.budget.variance[k] : 0.0;
}

bool all_mm(const BudgetSummary& s) {
  bool mm = true;
  for (const std::string& u : s.units) mm = mm && u == "mm";
  return mm;
}

PointBudget point_budget(const Config& config, const BudgetOptions& o, const std::vector<BudgetDirection>& dirs) {
  if (!o.point) throw UsageError("budget: expected 3 numbers");
  check_finite(*o.point, "budget", {"X", "Y", "Z"});
  const Eigen::Vector3d& Q = *o.point;
  PointBudget p;
  p.point = Q;
  p.budget = budget_at(config, Q, format("budget: point (%g, %g, %g) mm", Q[0], Q[1], Q[2]));
  p.terms = budget_direction_contributions(p.budget.sensitivity, config.model.U_x, dirs);
  p.lambda_max = lambda_max_budget(p.budget, config.model.U_x, dirs);
  return p;
}

nlohmann::ordered_json point_budget_json(const BudgetSummary& s, const PointBudget& p) {
  const UncertaintyBudget& b = p.budget;
  const std::vector<std::string>& names = s.inputs;
  const std::vector<BudgetDirection>& dirs = s.directions;
  const bool mm = all_mm(s);
  nlohmann::ordered_json j;
  j["command"] = "budget";
  j["config"] = s.config_source;
  j["status"] = "ok";
  j["point"] = to_json_vector(p.point);
  nlohmann::ordered_json coords = nlohmann::ordered_json::array();
  for (int k = 0; k < 3; ++k) {
    nlohmann::ordered_json rows = nlohmann::ordered_json::array();
    for (int i : sorted_inputs(b, k))
      rows.push_back({{"input", names[static_cast<std::size_t>(i)]}, {"unit", s.units[static_cast<std::size_t>(i)]},
                      {"sensitivity", b.sensitivity(k, i)}, {"u_input", b.input_uncertainty[i]}, {"contribution", b.contribution(k, i)},
                      {"share", b.share(k, i)}});
    nlohmann::ordered_json terms = nlohmann::ordered_json::array();
    for (std::size_t m : sorted_terms(p, k)) {
      nlohmann::ordered_json t = direction_json(dirs[m], names);
      t["contribution"] = p.terms(k, static_cast<Eigen::Index>(m));
      t["share"] = term_share(p, k, m);
      terms.push_back(t);
    }
    coords.push_back({{"coordinate", kAxisNames[k]}, {"variance", b.variance[k]}, {"standard_uncertainty", std::sqrt(b.variance[k])},
                      {"inputs", rows}, {"covariance_share", b.covariance_share[k]}, {"terms", terms}});
  }
  j["budget"] = coords;
  j["terms_method"] = kTermsMethod;
  j["sqrt_lambda_max"] = lambda_max_json(p.lambda_max, dirs, names);
  j["units"] = {{"sensitivity", mm ? "mm/mm" : "mm per unit of the input"},
                {"u_input", mm ? "mm" : "the input's unit"}, {"contribution", "mm"}, {"variance", "mm^2"}};
  return j;
}

std::string point_budget_text(const BudgetSummary& s, const PointBudget& p) {
  const UncertaintyBudget& b = p.budget;
  const std::vector<std::string>& names = s.inputs;
  const std::vector<BudgetDirection>& dirs = s.directions;
  const bool groups = has_groups(dirs);
  std::vector<bool> grouped(names.size(), false);
  for (const BudgetDirection& d : dirs)
    if (d.inputs.size() > 1)
      for (int i : d.inputs) grouped[static_cast<std::size_t>(i)] = true;
  const auto name = [&](int i) { return names[static_cast<std::size_t>(i)]; };
  const auto unit = [&](int i) { return s.units[static_cast<std::size_t>(i)]; };
  const Eigen::Vector3d& Q = p.point;
  std::string t = format("Uncertainty budget at Q = (%g, %g, %g) mm, config %s\n", Q[0], Q[1], Q[2], s.config_source.c_str());
  for (int k = 0; k < 3; ++k) {
    if (all_mm(s)) {
      t += format("\n%s: u = %.4f um\n%-6s %14s %12s %18s %10s\n", kAxisNames[k], 1e3 * std::sqrt(b.variance[k]), "input",
                  "c [mm/mm]", "u(x) [um]", "|c| u(x) [um]", "share");
      for (int i : sorted_inputs(b, k))
        t += format("%-6s %14.6e %12.4f %18.4f %9.2f%%\n", name(i).c_str(), b.sensitivity(k, i) + 0.0,
                    1e3 * b.input_uncertainty[i], 1e3 * b.contribution(k, i), 100 * b.share(k, i));
      t += format("%-6s %14s %12s %18s %9.2f%%\n", "covar.", "", "", "", 100 * b.covariance_share[k]);
      continue;
    }
    // The full model: units differ per input (mm, 1, K).
    t += format("\n%s: u = %.4f um\n%-22s %5s %14s %14s %14s %10s\n", kAxisNames[k], 1e3 * std::sqrt(b.variance[k]), "input",
                "unit", "c [mm/unit]", "u(x) [unit]", "|c| u(x) [um]", "share");
    for (int i : sorted_inputs(b, k)) {
      // A correlated input's own c^2 u^2 is no share of the variance: its group's terms below are.
      const std::string share = groups && grouped[static_cast<std::size_t>(i)] ? "(group)" : format("%.2f%%", 100 * b.share(k, i));
      t += format("%-22s %5s %14.6e %14.6e %14.4f %10s\n", name(i).c_str(), unit(i).c_str(), b.sensitivity(k, i) + 0.0,
                  b.input_uncertainty[i], 1e3 * b.contribution(k, i), share.c_str());
    }
    if (!groups) {
      t += format("%-22s %5s %14s %14s %14s %9.2f%%\n", "covariance terms", "", "", "", "", 100 * b.covariance_share[k]);
      continue;
    }
    t += "the correlated groups' terms (principal directions, in units of each input's u; with the inputs alone above they add up "
         "to 100 %; the raw per-input terms in --json):\n";
    for (std::size_t m : sorted_terms(p, k))
      if (dirs[m].inputs.size() > 1 && term_share(p, k, m) >= 1e-4)
        t += format("  %-60s %14.4f %9.2f%%\n", direction_name(dirs[m], names).c_str(), 1e3 * p.terms(k, static_cast<Eigen::Index>(m)),
                    100 * term_share(p, k, m));
  }
  t += lambda_max_text(p.lambda_max, dirs, names);
  return t;
}

CubeBalance cube_balance(const Config& config, int n, const std::vector<BudgetDirection>& dirs) {
  const int T = static_cast<int>(dirs.size()), m = config.model.size();
  const Cube& cube = *config.cube;
  CubeBalance s;
  auto &lo = s.lo, &hi = s.hi, &tlo = s.tlo, &thi = s.thi;
  auto &dominant = s.dominant, &tdominant = s.tdominant;
  auto &cov_lo = s.cov_lo, &cov_hi = s.cov_hi;
  Eigen::Vector3d& worst_at = s.worst_at;
  double& worst_lambda = s.worst_lambda;
  for (auto& r : tlo) r.assign(static_cast<std::size_t>(T), std::numeric_limits<double>::infinity());
  for (auto& r : thi) r.assign(static_cast<std::size_t>(T), -std::numeric_limits<double>::infinity());
  for (auto& r : tdominant) r.assign(static_cast<std::size_t>(T), 0);
  for (auto& r : lo) r.assign(static_cast<std::size_t>(m), std::numeric_limits<double>::infinity());
  for (auto& r : hi) r.assign(static_cast<std::size_t>(m), -std::numeric_limits<double>::infinity());
  for (auto& r : dominant) r.assign(static_cast<std::size_t>(m), 0);
  worst_at = cube.center;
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
        const Eigen::Matrix3d U_y = b.sensitivity * config.model.U_x * b.sensitivity.transpose();
        if (const double l = largest_eigenvalue_symmetric3(U_y); l > worst_lambda) worst_lambda = l, worst_at = Q;
        const Eigen::Matrix<double, 3, Eigen::Dynamic> term = budget_direction_contributions(b.sensitivity, config.model.U_x, dirs);
        for (int k = 0; k < 3; ++k) {
          int best = 0;
          for (int t = 0; t < T; ++t) {
            const double share = b.variance[k] > 0.0 ? term(k, t) * term(k, t) / b.variance[k] : 0.0;
            tlo[k][static_cast<std::size_t>(t)] = std::min(tlo[k][static_cast<std::size_t>(t)], share);
            thi[k][static_cast<std::size_t>(t)] = std::max(thi[k][static_cast<std::size_t>(t)], share);
            if (term(k, t) > term(k, best)) best = t;
          }
          ++tdominant[k][static_cast<std::size_t>(best)];
        }
      }
  return s;
}

CubeBudget cube_budget(const Config& config, const BudgetOptions& o, const std::vector<BudgetDirection>& dirs) {
  if (o.point) throw UsageError("budget: give either X Y Z or --cube, not both");
  require_cube_in_workspace(config, "budget --cube");
  CubeBudget c;
  c.cube = *config.cube;
  c.grid = o.grid;
  c.balance = cube_balance(config, c.grid, dirs);
  // The budget of sqrt(lambda_max) at the grid's worst point (where the headline is).
  c.worst = lambda_max_budget(budget_at(config, c.balance.worst_at, "budget --cube: the worst point"), config.model.U_x, dirs);
  return c;
}

nlohmann::ordered_json cube_budget_json(const BudgetSummary& s, const CubeBudget& c) {
  const std::vector<std::string>& names = s.inputs;
  const std::vector<BudgetDirection>& dirs = s.directions;
  const CubeBalance& balance = c.balance;
  const auto &lo = balance.lo, &hi = balance.hi, &tlo = balance.tlo, &thi = balance.thi;
  const auto &dominant = balance.dominant, &tdominant = balance.tdominant;
  const int T = static_cast<int>(dirs.size());
  const double points = static_cast<double>(c.grid) * c.grid * c.grid;
  nlohmann::ordered_json j;
  j["command"] = "budget";
  j["config"] = s.config_source;
  j["status"] = "ok";
  j["cube"] = {{"center", to_json_vector(c.cube.center)}, {"side", c.cube.side}};
  j["grid"] = c.grid;
  nlohmann::ordered_json coords = nlohmann::ordered_json::array();
  for (int k = 0; k < 3; ++k) {
    nlohmann::ordered_json rows = nlohmann::ordered_json::array();
    for (std::size_t i = 0; i < names.size(); ++i)
      rows.push_back({{"input", names[i]}, {"share_min", lo[k][i]}, {"share_max", hi[k][i]},
                      {"dominant_fraction", static_cast<double>(dominant[k][i]) / points}});
    nlohmann::ordered_json terms = nlohmann::ordered_json::array();
    for (int t = 0; t < T; ++t) {
      nlohmann::ordered_json r = direction_json(dirs[static_cast<std::size_t>(t)], names);
      r["share_min"] = tlo[k][static_cast<std::size_t>(t)];
      r["share_max"] = thi[k][static_cast<std::size_t>(t)];
      r["dominant_fraction"] = static_cast<double>(tdominant[k][static_cast<std::size_t>(t)]) / points;
      terms.push_back(r);
    }
    coords.push_back({{"coordinate", kAxisNames[k]}, {"inputs", rows}, {"covariance_share", {balance.cov_lo[k], balance.cov_hi[k]}},
                      {"terms", terms}});
  }
  j["budget"] = coords;
  j["terms_method"] = kTermsMethod;
  j["worst_point"] = {{"point", to_json_vector(balance.worst_at)}, {"sqrt_lambda_max", lambda_max_json(c.worst, dirs, names)}};
  return j;
}

std::string cube_budget_text(const BudgetSummary& s, const CubeBudget& c) {
  const std::vector<std::string>& names = s.inputs;
  const std::vector<BudgetDirection>& dirs = s.directions;
  const bool groups = has_groups(dirs);
  const CubeBalance& balance = c.balance;
  const auto &lo = balance.lo, &hi = balance.hi, &tlo = balance.tlo, &thi = balance.thi;
  const auto &dominant = balance.dominant, &tdominant = balance.tdominant;
  const Eigen::Vector3d& worst_at = balance.worst_at;
  const Cube& cube = c.cube;
  const int n = c.grid, m = static_cast<int>(names.size()), T = static_cast<int>(dirs.size());
  const double points = static_cast<double>(n) * n * n;
  std::string t = format("Uncertainty balance over the cube centre (%g, %g, %g) mm, side %g mm (a %d^3 grid), config %s\n",
                         cube.center[0], cube.center[1], cube.center[2], cube.side, n, s.config_source.c_str());
  for (int k = 0; k < 3; ++k) {
    const int w = m <= 5 ? 6 : 22;
    t += format("\n%s: share of each input in u^2(%s) over the cube, and where it dominates\n%-*s %22s %20s\n", kAxisNames[k],
                kAxisNames[k], w, "input", "share min .. max", "dominant at");
    // Largest first (by the maximum share), so the inputs that matter lead the list.
    std::vector<std::size_t> order(names.size());
    std::iota(order.begin(), order.end(), std::size_t{0});
    if (m > 5) std::stable_sort(order.begin(), order.end(), [&](std::size_t x, std::size_t y) { return hi[k][x] > hi[k][y]; });
    if (groups) {
      // Correlated inputs: the non-negative terms (each uncorrelated input, each group's principal directions).
      std::vector<std::size_t> tord(static_cast<std::size_t>(T));
      std::iota(tord.begin(), tord.end(), std::size_t{0});
      std::stable_sort(tord.begin(), tord.end(), [&](std::size_t x, std::size_t y) { return thi[k][x] > thi[k][y]; });
      for (std::size_t d : tord)
        if (thi[k][d] >= 1e-4)
          t += format("%-*s %9.2f%% .. %7.2f%% %19.1f%%\n", std::max(w, 60), direction_name(dirs[d], names).c_str(), 100 * tlo[k][d],
                      100 * thi[k][d], 100 * static_cast<double>(tdominant[k][d]) / points);
      t += "(correlated inputs by their groups' principal directions, in units of each input's u: every term's share is "
           "non-negative and they add up to 100 % at each point; terms below 0.01 % left out; the per-input terms in --json)\n";
      continue;
    }
    for (std::size_t i : order)
      t += format("%-*s %9.2f%% .. %7.2f%% %19.1f%%\n", w, names[i].c_str(), 100 * lo[k][i], 100 * hi[k][i],
                  100 * static_cast<double>(dominant[k][i]) / points);
    t += format("%-*s %9.2f%% .. %7.2f%%\n", w, m <= 5 ? "covar." : "covariance terms", 100 * balance.cov_lo[k], 100 * balance.cov_hi[k]);
  }
  t += format("\nat the grid's worst point (%g, %g, %g) mm:", worst_at[0], worst_at[1], worst_at[2]) + lambda_max_text(c.worst, dirs, names);
  return t;
}

/// budget --cube under the config's loads: the shares of U_y + U_d over the same grid.
CubeBudgetUnderLoad cube_budget_under_load(const Config& config, int n) {
  const Cube& cube = *config.cube;
  const int m = config.model.size();
  CubeBudgetUnderLoad c;
  c.inputs = input_names(config);
  for (const Input& x : config.model.inputs) c.units.push_back(x.unit);
  bool named = false;
  for (int a = 0; a < n; ++a)
    for (int b2 = 0; b2 < n; ++b2)
      for (int cc = 0; cc < n; ++cc) {
        const Eigen::Vector3d Q = cube.lower() + cube.side * Eigen::Vector3d(a, b2, cc) / (n - 1);
        const UncertaintyBudget b = budget_at(config, Q, format("budget --cube: point (%g, %g, %g) mm", Q[0], Q[1], Q[2]));
        const StiffnessAtPoint l = stiffness_at(config, Q);
        if (!named) {
          for (const StiffnessInputShare& x : l.inputs) c.inputs.push_back(x.name), c.units.push_back(x.unit);
          for (int k = 0; k < 3; ++k) {
            c.lo[k].assign(c.inputs.size(), std::numeric_limits<double>::infinity());
            c.hi[k].assign(c.inputs.size(), -std::numeric_limits<double>::infinity());
            c.dominant[k].assign(c.inputs.size(), 0);
          }
          named = true;
        }
        const Eigen::Vector3d total = b.variance + l.deflection_covariance.diagonal();
        for (int k = 0; k < 3; ++k) {
          std::size_t best = 0;
          std::vector<double> share(c.inputs.size());
          for (int i = 0; i < m; ++i) share[static_cast<std::size_t>(i)] = b.share(k, i) * b.variance[k] / total[k];
          for (std::size_t j = 0; j < l.inputs.size(); ++j) {
            const double cu = l.inputs[j].sensitivity[k] * l.inputs[j].standard_uncertainty;
            share[static_cast<std::size_t>(m) + j] = cu * cu / total[k];
          }
          for (std::size_t i = 0; i < share.size(); ++i) {
            c.lo[k][i] = std::min(c.lo[k][i], share[i]);
            c.hi[k][i] = std::max(c.hi[k][i], share[i]);
            if (share[i] > share[best]) best = i;
          }
          ++c.dominant[k][best];
        }
        const Eigen::Matrix3d U = b.sensitivity * config.model.U_x * b.sensitivity.transpose() + l.deflection_covariance;
        if (const double u = std::sqrt(std::max(largest_eigenvalue_symmetric3(U), 0.0)); u > c.worst) c.worst = u, c.worst_at = Q;
      }
  return c;
}

/// The budget (at the point or over the cube) of `config`, without what-if.
BudgetSummary budget_of(const Config& config, const BudgetOptions& o) {
  BudgetSummary s;
  s.config_source = config.source;
  s.inputs = input_names(config);
  for (const Input& x : config.model.inputs) s.units.push_back(x.unit);
  s.directions = budget_directions(config.model.U_x);
  if (o.cube) {
    s.over_cube = cube_budget(config, o, s.directions);
    if (config.stiffness && config.stiffness->loads) s.cube_under_load = cube_budget_under_load(config, o.grid);
  } else
    s.at_point = point_budget(config, o, s.directions);
  if (s.at_point && config.stiffness && config.stiffness->loads) {
    const StiffnessAtPoint a = stiffness_at(config, s.at_point->point);
    BudgetUnderLoad l;
    l.variance = s.at_point->budget.variance + a.deflection_covariance.diagonal();
    l.geometric_share = s.at_point->budget.variance.cwiseQuotient(l.variance);
    l.deflection = a.deflection;
    l.inputs = a.inputs;
    for (const StiffnessInputShare& x : a.inputs)
      l.shares.push_back((x.sensitivity * x.standard_uncertainty).cwiseAbs2().cwiseQuotient(l.variance));
    s.under_load = std::move(l);
  }
  return s;
}

}  // namespace

std::string direction_name(const BudgetDirection& d, const std::vector<std::string>& names) {
  if (d.inputs.size() == 1) return names[static_cast<std::size_t>(d.inputs[0])];
  std::vector<std::size_t> order(d.inputs.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return std::abs(d.weights[static_cast<Eigen::Index>(a)]) > std::abs(d.weights[static_cast<Eigen::Index>(b)]);
  });
  std::string s;
  for (std::size_t i = 0; i < std::min<std::size_t>(3, order.size()); ++i)
    s += format("%s%+.2f %s", i ? " " : "", d.weights[static_cast<Eigen::Index>(order[i])], names[static_cast<std::size_t>(d.inputs[order[i]])].c_str());
  if (order.size() > 3) s += format(" ... (%zu inputs)", order.size());
  return s;
}

BudgetSummary compute(const Config& given, const BudgetOptions& o) {
  check_bounds("--grid", o.grid, bounds::budget_grid);
  const AtTemperature hot = at_temperature(given, o.temperature, "budget");
  const Config& config = hot.config;
  if (o.tighten.empty()) {
    BudgetSummary s = budget_of(config, o);
    s.temperatures = hot.readings;
    return s;
  }
  // What if: the budget of the changed config, headed by the worst case before and after.
  WhatIf w;
  const Config after = with_tolerances(config, tolerance_changes(o.tighten, "--tighten"), &w.changes);
  BudgetSummary s = budget_of(after, o);
  s.temperatures = hot.readings;
  if (o.cube) {
    // The budget checked the cube: the tolerances do not move the workspace.
    std::tie(w.before, w.before_at) = sweep_worst_case(config);
    std::tie(w.after, w.after_at) = sweep_worst_case(after);
  } else {
    const Eigen::Vector3d& Q = *o.point;
    const std::string where = format("budget: point (%g, %g, %g) mm", Q[0], Q[1], Q[2]);
    const UncertaintyBudget b = budget_at(config, Q, where);
    w.before = std::sqrt(std::max(largest_eigenvalue_symmetric3(Eigen::Matrix3d(b.sensitivity * config.model.U_x * b.sensitivity.transpose())), 0.0));
    w.after = std::sqrt(std::max(largest_eigenvalue_symmetric3(Eigen::Matrix3d(b.sensitivity * after.model.U_x * b.sensitivity.transpose())), 0.0));
    w.before_at = w.after_at = Q;
  }
  s.what_if = std::move(w);
  return s;
}

nlohmann::ordered_json to_json(const BudgetSummary& s) {
  nlohmann::ordered_json j = s.over_cube ? cube_budget_json(s, *s.over_cube) : point_budget_json(s, *s.at_point);
  if (!s.temperatures.empty()) j["temperature"] = temperature_json(s.temperatures);
  if (s.what_if) {
    const WhatIf& w = *s.what_if;
    nlohmann::ordered_json d;
    d["changes"] = w.changes;
    d["scope"] = s.over_cube ? "cube" : "point";
    d["sqrt_lambda_max"] = {{"before", w.before}, {"after", w.after}};
    d["at"] = {{"before", to_json_vector(w.before_at)}, {"after", to_json_vector(w.after_at)}};
    d["units"] = "mm";
    j["what_if"] = d;
  }
  if (const auto& l = s.under_load) {
    nlohmann::ordered_json inputs = nlohmann::ordered_json::array();
    for (std::size_t i = 0; i < l->inputs.size(); ++i) {
      const StiffnessInputShare& x = l->inputs[i];
      inputs.push_back({{"input", x.name}, {"unit", x.unit}, {"u_input", x.standard_uncertainty},
                        {"sensitivity", to_json_vector(x.sensitivity)},
                        {"contribution", to_json_vector((x.sensitivity * x.standard_uncertainty).cwiseAbs())},
                        {"share", to_json_vector(l->shares[i])}});
    }
    j["under_load"] = {{"variance", to_json_vector(l->variance)}, {"standard_uncertainty", to_json_vector(l->variance.cwiseSqrt())},
                       {"geometric_share", to_json_vector(l->geometric_share)}, {"inputs", inputs},
                       {"deflection", to_json_vector(l->deflection)}, {"compensated", false}};
  }
  if (const auto& c = s.cube_under_load) {
    const double points = static_cast<double>(s.over_cube->grid) * s.over_cube->grid * s.over_cube->grid;
    nlohmann::ordered_json coords = nlohmann::ordered_json::array();
    for (int k = 0; k < 3; ++k) {
      nlohmann::ordered_json rows = nlohmann::ordered_json::array();
      for (std::size_t i = 0; i < c->inputs.size(); ++i)
        rows.push_back({{"input", c->inputs[i]}, {"unit", c->units[i]}, {"share_min", c->lo[k][i]}, {"share_max", c->hi[k][i]},
                        {"dominant_fraction", static_cast<double>(c->dominant[k][i]) / points}});
      coords.push_back({{"coordinate", kAxisNames[k]}, {"inputs", rows}});
    }
    j["under_load"] = {{"budget", coords},
                       {"worst_point", {{"point", to_json_vector(c->worst_at)}, {"largest_standard_uncertainty", c->worst}}},
                       {"model", "shares of the variance of U_y + U_d: the geometric inputs', then each spring's and load's "
                                 "(docs/stiffness.md); the deflection itself is a systematic error beside it"}};
  }
  return j;
}

std::string to_text(const BudgetSummary& s) {
  std::string t = temperature_text(s.temperatures) + (s.over_cube ? cube_budget_text(s, *s.over_cube) : point_budget_text(s, *s.at_point));
  if (const auto& l = s.under_load) {
    const Eigen::Vector3d u = l->variance.cwiseSqrt();
    t += format("\nUnder the config's loads (docs/stiffness.md): u of U_y + U_d = (%.4f, %.4f, %.4f) um, beside a deflection of "
                "(%.4f, %.4f, %.4f) um (systematic, not compensated)\n",
                1e3 * u[0], 1e3 * u[1], 1e3 * u[2], 1e3 * l->deflection[0], 1e3 * l->deflection[1], 1e3 * l->deflection[2]);
    t += format("%-28s %8s %12s %9s %9s %9s\n", "share of u^2", "unit", "u(x)", "Qx", "Qy", "Qz");
    t += format("%-28s %8s %12s %8.2f%% %8.2f%% %8.2f%%\n", "the geometric inputs", "", "", 100 * l->geometric_share[0],
                100 * l->geometric_share[1], 100 * l->geometric_share[2]);
    for (std::size_t i = 0; i < l->inputs.size(); ++i)
      t += format("%-28s %8s %12.6g %8.2f%% %8.2f%% %8.2f%%\n", l->inputs[i].name.c_str(), l->inputs[i].unit.c_str(),
                  l->inputs[i].standard_uncertainty, 100 * l->shares[i][0], 100 * l->shares[i][1], 100 * l->shares[i][2]);
  }
  if (const auto& c = s.cube_under_load) {
    t += format("\nUnder the config's loads (docs/stiffness.md), shares of the variance of U_y + U_d over the grid; the grid's worst "
                "sqrt(lambda_max(U_y + U_d)) %.4f um at (%g, %g, %g) mm\n",
                1e3 * c->worst, c->worst_at[0], c->worst_at[1], c->worst_at[2]);
    for (int k = 0; k < 3; ++k) {
      t += format("%s: %-28s %8s %20s %10s\n", kAxisNames[k], "input", "unit", "share [min, max]", "dominant");
      for (std::size_t i = 0; i < c->inputs.size(); ++i)
        t += format("   %-28s %8s   [%6.2f%%, %6.2f%%] %10ld\n", c->inputs[i].c_str(), c->units[i].c_str(), 100 * c->lo[k][i],
                    100 * c->hi[k][i], c->dominant[k][i]);
    }
  }
  if (!s.what_if) return t;
  const WhatIf& w = *s.what_if;
  const bool cube = s.over_cube.has_value();
  const char* scope = cube ? "the worst case over the cube (sweep, direct method)" : "at the point";
  std::string head = "What if (--tighten; the config itself unchanged):\n";
  for (const std::string& line : w.changes) head += "  " + line + "\n";
  head += format("  sqrt(lambda_max(U_y)) %s: %.4f -> %.4f um (%+.1f %%), U = 2 u: %.4f -> %.4f um", scope, 1e3 * w.before,
                 1e3 * w.after, w.before > 0.0 ? 100.0 * (w.after / w.before - 1.0) : 0.0, 2e3 * w.before, 2e3 * w.after);
  if (cube)
    head += format(", at (%.3f, %.3f, %.3f) -> (%.3f, %.3f, %.3f) mm", w.before_at[0], w.before_at[1], w.before_at[2], w.after_at[0],
                   w.after_at[1], w.after_at[2]);
  return head + "\nThe budget with the changed tolerances:\n" + t;
}

Result budget(const Config& config, const BudgetOptions& o) {
  const BudgetSummary s = compute(config, o);
  Result result = rendered(s, o.json);
  return result;
}

}  // namespace tricept::app
