// --temperature: the config's machine at the temperatures measured at run time (issue 54).
#include "app/temperature.hpp"

#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "app/option_text.hpp"
#include "io/errors.hpp"
#include "io/output.hpp"
#include "io/text.hpp"
#include "tricept/model/parameters.hpp"

namespace tricept::app {

namespace {

/// Input `name`'s index in the model, -1 when absent.
int index_of(const Config& config, const std::string& name) {
  for (int j = 0; j < config.model.size(); ++j)
    if (config.model.inputs[static_cast<std::size_t>(j)].name == name) return j;
  return -1;
}

std::string names_of(const Config& config) {
  std::string s;
  for (const ThermalSensor& t : config.thermal_sensors) s += (s.empty() ? "" : ", ") + t.name;
  return s;
}

/// The temperature of each thermal input the text names, in the order of config.thermal_sensors
/// (NaN: not measured).
std::vector<double> read_temperatures(const Config& config, const std::string& text, const std::string& command) {
  std::vector<double> T(config.thermal_sensors.size(), std::numeric_limits<double>::quiet_NaN());
  if (text.find('=') == std::string::npos) {
    double v = 0.0;
    const NumberStatus st = read_number(text, v);
    if (st != NumberStatus::ok) throw UsageError(command + ": --temperature: '" + text + "' is " + number_problem(st));
    T.assign(T.size(), v);
    return T;
  }
  for (const auto& [key, value] : named_numbers_from_text(text, command, "--temperature", "shop=21.5,rods=22")) {
    const std::string name = key.rfind("thermal.", 0) == 0 ? key : "thermal." + key;
    std::size_t k = 0;
    while (k < config.thermal_sensors.size() && config.thermal_sensors[k].name != name) ++k;
    if (k == config.thermal_sensors.size())
      throw UsageError(command + ": --temperature: no thermal input \"" + name + "\" in the config (it has " + names_of(config) + ")");
    if (!std::isnan(T[k])) throw UsageError(command + ": --temperature: " + name + " given twice");
    T[k] = value;
  }
  return T;
}

}  // namespace

AtTemperature at_temperature(const Config& config, const std::string& text, const std::string& command) {
  AtTemperature out{config, {}};
  if (text.empty()) return out;
  if (config.thermal_sensors.empty())
    throw UsageError(command + ": --temperature: the config has no thermal input to apply it to (docs/config.md, \"thermal.NAME\")");
  const std::vector<double> T = read_temperatures(config, text, command);
  Config& c = out.config;
  ParameterVector<double> theta = ParameterVector<double>::Zero();
  for (std::size_t k = 0; k < T.size(); ++k) {
    if (std::isnan(T[k])) continue;
    const ThermalSensor& sensor = config.thermal_sensors[k];
    const std::string& name = sensor.name;
    const std::array<double, 2> range = temperature_range_of(config, name);
    if (!(T[k] >= range[0] && T[k] <= range[1]))
      throw UsageError(format("%s: --temperature: %s at %g degC is outside its temperature_range [%g, %g] degC", command.c_str(),
                              name.c_str(), T[k], range[0], range[1]));
    if (!sensor.sensor_uncertainty)
      throw UsageError(command + ": --temperature: " + name + " has no sensor_uncertainty in the config (the sensor's standard "
                       "uncertainty in K, which replaces the input's tolerance once the temperature is measured)");
    const int j = index_of(config, name);
    if (j < 0) throw std::logic_error("at_temperature: no input " + name);
    if (config.model.correlated(j))
      throw UsageError(command + ": --temperature: " + name + " is correlated with another input: a measured temperature needs it alone");
    const double u = *sensor.sensor_uncertainty, dT = T[k] - sensor.reference_temperature;
    theta += config.model.inputs[static_cast<std::size_t>(j)].direction * dT;
    c.model.U_x(j, j) = u * u;
    InputTolerance t;
    t.distribution = Distribution::normal;
    t.standard_uncertainty = u;
    if (static_cast<std::size_t>(j) < c.input_tolerances.size()) c.input_tolerances[static_cast<std::size_t>(j)] = t;
    c.distributions[static_cast<std::size_t>(j)] = sampling_of(t);
    out.readings.push_back({name, T[k], sensor.reference_temperature, u});
  }
  c.model.geometry = perturbed_geometry(config.model.geometry, theta);
  c.repeatability.geometry = c.model.geometry;
  return out;
}

nlohmann::ordered_json temperature_json(const std::vector<TemperatureReading>& readings) {
  nlohmann::ordered_json j = nlohmann::ordered_json::array();
  for (const TemperatureReading& r : readings)
    j.push_back({{"input", r.input}, {"temperature_C", r.temperature}, {"reference_C", r.reference},
                 {"dT_K", r.temperature - r.reference}, {"sensor_uncertainty_K", r.sensor_uncertainty}});
  return j;
}

std::string temperature_text(const std::vector<TemperatureReading>& readings) {
  if (readings.empty()) return "";
  std::string s = "at the measured temperature:";
  for (const TemperatureReading& r : readings)
    s += format(" %s %g degC (dT %+g K from %g degC, sensor u %g K)", r.input.c_str(), r.temperature, r.temperature - r.reference,
                r.reference, r.sensor_uncertainty);
  return s + "\n";
}

std::string temperature_note(const std::vector<TemperatureReading>& readings) {
  std::string s;
  for (const TemperatureReading& r : readings)
    s += format("%s %s %g degC (sensor u %g K)", s.empty() ? "; at" : ",", r.input.c_str(), r.temperature, r.sensor_uncertainty);
  return s;
}

}  // namespace tricept::app
