// The tool in force at run time: the config's machine with its tool lengthened (issue 54).
#include "app/tool_length.hpp"

#include <stdexcept>

#include "app/temperature.hpp"
#include "tricept/model/error_model.hpp"

namespace tricept::app {

Config config_with_tool(const Config& config, double length) {
  Config c = config;
  const Eigen::Vector3d axis = tool_axis(config.model.geometry);
  c.model.geometry = with_tool_length(config.model.geometry, length, axis);
  c.repeatability.geometry = with_tool_length(config.repeatability.geometry, length, axis);
  for (const auto& [name, expansion] : c.expansions) {
    bool found = false;
    for (Input& input : c.model.inputs)
      if (input.name == name) input.direction = thermal_direction(c.model.geometry, expansion), found = true;
    if (!found) throw std::logic_error("config_with_tool: no input " + name);
  }
  return c;
}

const Config& ToolConfigs::at(double length) {
  if (length == 0.0) return as_given_;
  for (const auto& [l, c] : made_)
    if (l == length) return *c;
  made_.emplace_back(length, std::make_unique<Config>(at_temperature(config_with_tool(reference_, length), temperature_, command_).config));
  return *made_.back().second;
}

std::unique_ptr<ToolTable> tool_table_of(const std::string& file, const std::string& command) {
  if (file.empty()) return nullptr;
  return std::make_unique<ToolTable>(read_tool_table(file, command + ": "));
}

}  // namespace tricept::app
