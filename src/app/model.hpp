#pragma once
/// \file
/// From a config to the library's analyses: the sensitivity at a pose, the model the sweep and
/// the maps extremise, the names and units of the inputs, the points `mc --cube` uses.

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "app/option_text.hpp"
#include "io/config.hpp"
#include "tricept/model/pose.hpp"
#include "tricept/sweep/functions.hpp"
#include "tricept/sweep/sweep.hpp"

namespace tricept::app {

/// The points of a cube that `mc --cube` uses: its 8 corners, 6 face centres and centre, named.
std::vector<std::pair<std::string, Eigen::Vector3d>> cube_points(const Cube& cube);

/// The sensitivity of a config's model at a pose of the inverse kinematics: A = dQ/dx (3 x n,
/// full model's autodiff route) and U_y = A U_x A^T. Throws KinematicsError (with `where`) for a
/// singular or ill-conditioned pose.
struct ModelSensitivity {
  double condition = 0.0;
  Eigen::Matrix<double, 3, Eigen::Dynamic> A;
  Eigen::Matrix3d U_y = Eigen::Matrix3d::Zero();
};
ModelSensitivity model_sensitivity(const Config& config, const PoseTrig<double>& trig, double z,
                                   const Eigen::Vector3d& rods, const std::string& where);

/// What the sweep and the maps extremise for a config: the paper's closed form for its five
/// inputs on the paper's joint angles (all 15 base matrices), else the full model's autodiff
/// route with the base matrices of U_x's nonzeros when `base_matrices`.
SweepModel sweep_model(const Config& config, bool base_matrices);

class ProgressBar;

/// The options of a sweep over the config's cube from the command line's, reporting to `bar`
/// and stopping when the flag `cancel` names is set (io/interrupt.hpp cancel_flag: nullptr is SIGINT, SIGTERM).
SweepOptions sweep_options(int grid, int samples, int threads, ProgressBar& bar, const std::atomic<bool>* cancel);

/// The names of a config's inputs, in the order of U_x.
std::vector<std::string> input_names(const Config& config);

/// The unit of input j's sensitivity coefficient: "mm/mm", "mm/1" or "mm/K".
std::string sensitivity_unit(const Config& config, int j);

/// The commanded lengths [mm] of `poses` random points of the config's cube (nominal inverse
/// kinematics, point k from stream (seed, k)); throws KinematicsError for a point that is not
/// reachable in stroke, ConfigError when the config has no cube.
std::vector<Eigen::Vector3d> commanded_in_cube(const Config& config, int poses, std::uint64_t seed, const std::string& command);

/// One change of a what-if (`budget --tighten NAME=VALUE`): an input's new tolerance [its unit].
struct ToleranceChange {
  std::string name;   ///< an input's name (A0, r, rod.A.offset, ...) or, in the paper's form, rods, platform_radius, base_radius
  double value = 0.0; ///< the new tolerance (half-width) where the input was given by one, else its new standard uncertainty
};

/// (name, value) pairs as changes; throws UsageError naming `flag` and the item for a value that
/// is not a non-negative number, or a name given twice.
std::vector<ToleranceChange> tolerance_changes(const NamedNumbers& items, const std::string& flag);

/// The config with the changed inputs' tolerances: each changed input's distribution kept, its
/// standard uncertainty that of the new tolerance, its row and column of U_x rescaled (its
/// correlations kept), Monte Carlo's sampling too. Throws UsageError for an unknown name, a
/// value that is not a non-negative number, or an input whose tolerance the config does not state
/// (a covariance in its place). `described`, when given, receives one line a changed input:
/// "rods -> A0: tolerance 0.005 -> 0.004 mm (u 2.887 -> 2.309 um)".
Config with_tolerances(const Config& config, const std::vector<ToleranceChange>& changes, std::vector<std::string>* described = nullptr);

/// The sweep's worst case over the config's cube: max sqrt(lambda_max(U_y)) [mm] and where [mm]
/// (the direct method at the default grid), for a cube the caller has checked
/// (`require_cube_in_workspace`).
std::pair<double, Eigen::Vector3d> sweep_worst_case(const Config& config);

}  // namespace tricept::app
