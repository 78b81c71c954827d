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

}  // namespace tricept::app
