#pragma once
/// \file
/// What the analyses share about their inputs: the config's cube, and the checks of their options
/// (declared with the options in app/analyses.hpp).

#include <string>

#include "app/analyses.hpp"
#include "io/config.hpp"
#include "io/text.hpp"

namespace tricept::app {

/// The config's workspace.cube; throws ConfigError naming `command` when the config has none.
const Cube& require_cube(const Config& config, const std::string& command);

/// The config's workspace.cube, checked to lie inside the workspace before a command covers it
/// (sweep, maps, budget --cube, mc --cube, certify, report, plan, iso9283 --cube): every point
/// with a pose on the working branch, every rod within its stroke and every joint within its
/// limit (`rod_ranges_over_cube`, a few milliseconds). Throws KinematicsError (exit 3), worded
/// alike for every command: "<command>: cube centre (..) mm, side S mm: the cube leaves the
/// workspace: <which point, rod or joint, and by how much>".
const Cube& require_cube_in_workspace(const Config& config, const std::string& command);

/// An option's "KEY=VALUE[,KEY=VALUE...]" as (key, value) pairs in order (none for ""); throws
/// UsageError "FLAG: 'ITEM' is not KEY=VALUE (e.g. EXAMPLE)" for an item without a key or a value.
std::vector<std::pair<std::string, std::string>> key_value_list(const std::string& text, const std::string& flag,
                                                                const char* example);

/// Throws UsageError "COMMAND: FLAG: TEXT is not finite" for a typed option value with a NaN or
/// an infinity (a front that reads text cannot give one; Python and C++ callers can).
void check_finite_value(const Eigen::Ref<const Eigen::VectorXd>& v, const std::string& command, const char* flag);

/// ISO 9283's test cube: `which` "largest" (the largest cube in the stroke-limited workspace,
/// 6.2) or "config" (the config's workspace.cube); `where` names the command in errors; `cancel`
/// stops the search (io/interrupt.hpp's cancel_flag).
Cube iso9283_test_cube(const Config& config, const std::string& which, const std::string& where,
                       const std::atomic<bool>* cancel = nullptr);

}  // namespace tricept::app
