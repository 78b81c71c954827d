#pragma once
/// \file
/// The tool in force at run time (G43 Hn with `--tool-table`, issue 54): the config's machine
/// with its tool vector lengthened along its axis, as the LinuxCNC module does it
/// (`tricept::with_tool_length`, docs/controller.md "Tool length along the tool axis").

#include <memory>
#include <string>
#include <vector>

#include "io/config.hpp"
#include "io/tool_table.hpp"

namespace tricept::app {

/// `config` with its tool lengthened by `length` [mm] along `tool_axis` of its machine (the
/// geometry and the repeatability's), and each thermal input's direction that of the longer tool
/// (its `expansion.tool` acts on the whole tool, as on a config written with that tool).
Config config_with_tool(const Config& config, double length);

/// The configs of the tool lengths a program uses, made once each (few tools, many points):
/// each the reference config with the longer tool, then at the measured temperature
/// (`at_temperature` of `temperature`, as the LinuxCNC module: lengthen, then expand).
class ToolConfigs {
 public:
  /// `as_given`: the reference config at the temperature (what tool length 0 uses).
  ToolConfigs(const Config& as_given, const Config& reference, std::string temperature, std::string command)
      : as_given_(as_given), reference_(reference), temperature_(std::move(temperature)), command_(std::move(command)) {}
  /// The config for tool length `length` [mm] (`as_given` for 0).
  const Config& at(double length);

 private:
  const Config& as_given_;
  const Config& reference_;
  std::string temperature_, command_;
  std::vector<std::pair<double, std::unique_ptr<Config>>> made_;
};

/// `--tool-table FILE` read for `command` (none for an empty name).
std::unique_ptr<ToolTable> tool_table_of(const std::string& file, const std::string& command);

}  // namespace tricept::app
