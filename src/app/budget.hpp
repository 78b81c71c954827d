#pragma once
/// \file
/// `budget` as a typed result: the uncertainty budget ("uncertainty balance", eq. 21 term by
/// term) at a point, or which input dominates where over the cube's grid, and with --tighten the
/// worst case before and after the changed tolerances; what the command line renders.

#include <array>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "app/analyses.hpp"
#include "app/temperature.hpp"
#include "app/stiffness.hpp"
#include "tricept/uncertainty/budget.hpp"
#include "tricept/workspace/cube.hpp"

namespace tricept::app {

/// The budget of sqrt(lambda_max(U_y)), the number the headline and a specification are written
/// against: the variance along U_y's worst direction v, v^T U_y v = lambda_max, split into the
/// non-negative terms (each a_v = v^T A against the directions of U_x).
struct LambdaMaxBudget {
  double lambda_max = 0.0;                       ///< [mm^2]
  Eigen::Vector3d direction = Eigen::Vector3d::Zero();  ///< v, its largest component positive
  Eigen::VectorXd contribution;                  ///< per direction of U_x [mm]
};

/// The budget at one point.
struct PointBudget {
  Eigen::Vector3d point;                         ///< Q [mm]
  UncertaintyBudget budget;                      ///< per input: c, u(x), |c| u(x), share; per coordinate: u^2
  Eigen::Matrix<double, 3, Eigen::Dynamic> terms;  ///< per direction of U_x: its contribution [mm]
  LambdaMaxBudget lambda_max;
};

/// The budget over the cube's n^3 grid: per coordinate, each input's share of u^2 (lowest,
/// highest, and at how many points it dominates), the same of the non-negative terms (the
/// directions of budget_directions), the covariance terms' share, and the grid's worst point.
struct CubeBalance {
  std::array<std::vector<double>, 3> lo, hi;
  std::array<std::vector<long>, 3> dominant;
  std::array<std::vector<double>, 3> tlo, thi;  ///< the terms' shares
  std::array<std::vector<long>, 3> tdominant;
  std::array<double, 3> cov_lo, cov_hi;
  Eigen::Vector3d worst_at;
  double worst_lambda = -1.0;  ///< lambda_max(U_y) there [mm^2]
};

/// The budget over the cube.
struct CubeBudget {
  Cube cube;
  int grid = 0;                                  ///< n points an edge
  CubeBalance balance;
  LambdaMaxBudget worst;                         ///< at balance.worst_at
};

/// --tighten: the worst case before and after (at the point, or the sweep's over the cube).
struct WhatIf {
  std::vector<std::string> changes;              ///< one line a changed input
  double before = 0.0, after = 0.0;              ///< sqrt(lambda_max(U_y)) [mm]
  Eigen::Vector3d before_at = Eigen::Vector3d::Zero(), after_at = Eigen::Vector3d::Zero();
};

/// At a point of a config with loads (docs/stiffness.md): the variance of U_y + U_d per
/// coordinate, the geometric inputs' share of it together, and each spring's and load's.
struct BudgetUnderLoad {
  Eigen::Vector3d variance = Eigen::Vector3d::Zero();          ///< diag(U_y + U_d) [mm^2]
  Eigen::Vector3d geometric_share = Eigen::Vector3d::Zero();   ///< diag(U_y) / that
  Eigen::Vector3d deflection = Eigen::Vector3d::Zero();        ///< the systematic error beside it [mm]
  std::vector<StiffnessInputShare> inputs;                      ///< name, unit, value, u, sensitivity
  std::vector<Eigen::Vector3d> shares;                          ///< per input: (c_k u)^2 / variance_k
};

/// Over the cube's grid, with the config's loads (docs/stiffness.md): per coordinate, every
/// input's share of the variance of U_y + U_d, the geometric ones (their share of U_y times
/// U_y's part of the whole) and then each spring's and load's; its lowest and highest over the
/// grid and at how many points it is the largest. The grid's worst sqrt(lambda_max(U_y + U_d)).
struct CubeBudgetUnderLoad {
  std::vector<std::string> inputs;               ///< the geometric inputs' names, then the stiffness inputs'
  std::vector<std::string> units;
  std::array<std::vector<double>, 3> lo, hi;
  std::array<std::vector<long>, 3> dominant;
  Eigen::Vector3d worst_at = Eigen::Vector3d::Zero();
  double worst = 0.0;                            ///< sqrt(lambda_max(U_y + U_d)) there [mm]
};

/// The whole result: at_point or over_cube.
struct BudgetSummary {
  std::string config_source;                     ///< the config's name (the changed one's with --tighten)
  std::vector<std::string> inputs;               ///< x's names
  std::vector<std::string> units;                ///< x's units ("mm", "1", "K", ...)
  std::vector<BudgetDirection> directions;       ///< of U_x (budget_directions)
  std::optional<PointBudget> at_point;
  std::optional<CubeBudget> over_cube;
  std::optional<WhatIf> what_if;
  std::optional<BudgetUnderLoad> under_load;      ///< at a point, with the config's loads
  std::optional<CubeBudgetUnderLoad> cube_under_load;  ///< over the cube, with the config's loads
  std::vector<TemperatureReading> temperatures;   ///< --temperature: the machine's as measured
};

/// A direction's name: the input's, or its largest weights with their inputs ("+0.71 r -0.71 R").
std::string direction_name(const BudgetDirection& d, const std::vector<std::string>& names);

/// The options checked, then the budget (exit 3 where a point has no pose, or the cube leaves
/// the workspace).
BudgetSummary compute(const Config& config, const BudgetOptions& o);
nlohmann::ordered_json to_json(const BudgetSummary& s);
std::string to_text(const BudgetSummary& s);

}  // namespace tricept::app
