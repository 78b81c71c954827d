#pragma once
/// \file
/// `--temperature` (issue 54, docs/config.md, "Temperature at run time"): the config's machine
/// at the temperatures measured at run time. Each measured thermal input moves the geometry by
/// its expansion times dT = T - its reference temperature, and its tolerance (the shop's range)
/// gives way to its sensor's standard uncertainty, so that U_y says what is left once the
/// temperature is known.

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "io/config.hpp"

namespace tricept::app {

/// One thermal input as measured.
struct TemperatureReading {
  std::string input;               ///< "thermal.shop"
  double temperature = 0.0;        ///< T [degC]
  double reference = 20.0;         ///< the config's reference temperature [degC]
  double sensor_uncertainty = 0.0; ///< [K], standard uncertainty: the input's u from now on
};

/// The config at the readings, and the readings (none: the config as given).
struct AtTemperature {
  Config config;
  std::vector<TemperatureReading> readings;
};

/// `text`: empty (the config unchanged), "T" (every thermal input at T degC) or "NAME=T,..."
/// (NAME a thermal input's, with or without "thermal."; the others keep their tolerance).
/// Refused with one line naming `command` (exit 2): no thermal input, an unknown name, a value
/// that is not a finite number or lies outside the input's temperature_range, an input without
/// `sensor_uncertainty` or correlated with another. The geometry moves to first order in
/// alpha dT: the inputs' directions stay the reference machine's (a relative 1e-5 K^-1 change).
AtTemperature at_temperature(const Config& config, const std::string& text, const std::string& command);

/// The readings as JSON ([{input, temperature_C, reference_C, dT_K, sensor_uncertainty_K}]) and
/// as one line of text ("" without readings).
nlohmann::ordered_json temperature_json(const std::vector<TemperatureReading>& readings);
std::string temperature_text(const std::vector<TemperatureReading>& readings);
/// The readings in words for a file's header: "; at thermal.shop 21.3 degC (sensor u 0.1 K)"
/// ("" without readings).
std::string temperature_note(const std::vector<TemperatureReading>& readings);

}  // namespace tricept::app
