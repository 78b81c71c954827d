#pragma once
/// \file
/// What the commands share about their inputs: the config that --config names, its cube, and
/// strict parsing of positional numbers.

#include <array>
#include <string>
#include <vector>

#include "cli/commands.hpp"
#include "io/config.hpp"

namespace tricept::cli {

/// `s` with ASCII upper-case letters in lower case (column names, G-code words).
std::string lower_case(std::string s);

/// The config named by --config, or the built-in paper machine; while a `ConfigOverride` is
/// alive on this thread, its config. Throws ConfigError.
Config load_config(const CommonOptions& options);

/// While alive, `load_config` on this thread returns `config` (the Python module's Machine: a
/// config already loaded, perhaps from a dict, run through the commands).
class ConfigOverride {
 public:
  explicit ConfigOverride(const Config& config);
  ~ConfigOverride();
  ConfigOverride(const ConfigOverride&) = delete;
  ConfigOverride& operator=(const ConfigOverride&) = delete;
  const Config& config;

 private:
  const ConfigOverride* previous_;
};

/// The config's workspace.cube; throws ConfigError naming `command` when the config has none.
const Cube& require_cube(const Config& config, const std::string& command);

/// The command line as given (`run_cli` records it; the report's provenance prints it), or
/// "(in process)" for a command run by another caller.
const std::string& invocation();
void set_invocation(std::string command_line);

/// Splits an option's list at `separator` ("a,b,,c": four items, the third empty).
std::vector<std::string> split_list(const std::string& text, char separator = ',');

/// Parses N positional numbers strictly (whole string, finite). Throws UsageError naming the
/// command, the argument and why.
template <std::size_t N>
std::array<double, N> parse_numbers(const std::vector<std::string>& args, const std::array<const char*, N>& names,
                                    const std::string& command);

}  // namespace tricept::cli
