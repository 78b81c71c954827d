#pragma once
/// \file
/// What every subcommand's options share: --config and --json, strict number parsing, and the
/// config they name.

#include <array>
#include <functional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "config.hpp"

namespace tricept::cli {

/// Options that every subcommand takes.
struct CommonOptions {
  std::string config_path;  ///< empty: the built-in paper machine
  bool json = false;
};

/// The action chosen on the command line, run after parsing.
using Action = std::function<int()>;

/// Adds --config and --json to a subcommand.
void add_common_options(CLI::App& sub, CommonOptions& options);

/// The config named by --config, or the built-in paper machine. Throws ConfigError.
Config load_config(const CommonOptions& options);

/// The config's workspace.cube; throws ConfigError naming `command` when the config has none.
const Cube& require_cube(const Config& config, const std::string& command);

/// Parses N positional numbers strictly (whole string, finite). Throws UsageError naming the
/// command, the argument and why.
template <std::size_t N>
std::array<double, N> parse_numbers(const std::vector<std::string>& args, const std::array<const char*, N>& names,
                                    const std::string& command);

}  // namespace tricept::cli
