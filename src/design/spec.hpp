#pragma once
/// \file
/// The design spec of `tricept-unc design` (docs/design.md): a base config, the parameters to
/// vary and their ranges, constraints, objectives and the search's settings; and the config of
/// one candidate design (the base with the parameters set).

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "io/config.hpp"
#include "tricept/workspace/cube.hpp"

namespace tricept::app {

/// What a design is judged by. Each is minimised by the search (`side` as its negative).
/// `cost` is the tolerance cost plus the spec's geometry costs (`costs`: per unit of a
/// parameter), so that a larger machine is not free.
/// `min_stiffness` is the smallest translational stiffness at the tool point over the judged cube
/// [N/um] (the base config's `stiffness` section, docs/stiffness.md), larger better.
enum class Objective { side, sqrt_lambda_max, u_z, stroke, tolerance_cost, cost, min_stiffness };

/// The spec's name of an objective ("side", ...), and whether larger is better.
const char* objective_name(Objective o);
bool objective_maximised(Objective o);
/// Its unit in the outputs: "mm", "1" or "N/um".
const char* objective_unit(Objective o);

/// One varied parameter: a numeric value of the base config, by its dotted path.
struct DesignParameter {
  std::string path;  ///< as written in the spec, e.g. "machine.base_radius"
  double lower = 0.0, upper = 0.0;
  /// The spec's `costs` entry: the cost of one unit of the parameter (per mm for a length), in
  /// the tolerance cost's unit (each input of the base costs 1); 0 when not given.
  double cost_per_unit = 0.0;
  /// The spec's `costs` entry as a price by grade ({0.002: 40, 0.005: 10, 0.010: 4}): the price of
  /// the parameter's value, interpolated linearly between grades (sorted by value; they cover
  /// [lower, upper], no price extrapolated). It replaces the default 1/u-price of the inputs this
  /// parameter sets (`priced_inputs`) in the tolerance cost.
  std::vector<std::pair<double, double>> grades;
  int line = 0;      ///< the spec line (messages)
};

/// A parsed spec. Lengths [mm].
struct DesignSpec {
  std::string source;       ///< the spec file's name
  std::string text;         ///< the spec's text (its hash identifies a checkpoint)
  std::string base_source;  ///< the base config's file name, or the built-in's
  std::string base_text;    ///< the base config's text
  Config base;              ///< the base config, parsed
  std::vector<DesignParameter> parameters;
  // Constraints (absent: not constrained).
  std::optional<Cube> required_cube;       ///< must lie inside the workspace; accuracy judged on it
  std::optional<double> min_side;          ///< largest cube side >= [mm]
  std::optional<double> max_sqrt_lambda_max;  ///< worst sqrt(lambda_max) over the judged cube <= [mm]
  std::optional<double> max_u_z;           ///< worst u(Q_z) over the judged cube <= [mm]
  double min_stroke_margin = 0.0;          ///< every rod keeps this margin to its ends [mm]
  std::optional<double> min_stiffness;     ///< the smallest translational stiffness over the judged cube >= [N/um]
  std::vector<Objective> objectives;       ///< 2 or 3, distinct
  // Search.
  long screening = 64;        ///< quasi-random designs before the optimiser
  std::string sampling = "sobol";  ///< "sobol" or "lhs"
  int population = 32;        ///< NSGA-II population, a multiple of 4, >= 8
  int generations = 8;        ///< NSGA-II generations
  unsigned seed = 1;
  int grid = 9;               ///< accuracy search grid per side (DesignMetricOptions::grid)
  /// The base design's parameter values (its own config's values), when inside every range.
  std::optional<std::vector<double>> base_point;
  /// The standard uncertainties of the base config's inputs [input units] (tolerance cost).
  std::vector<double> base_u;
  /// Per input of the base config: true when a parameter with a price by grade sets it (its
  /// default price base_u / u is then left out of the tolerance cost).
  std::vector<bool> priced_inputs;
  /// The objectives or the constraints need the stiffness (min_stiffness).
  bool needs_stiffness() const;
};

/// Parses a spec; `source` names it in messages, `folder` resolves a relative `base`. Throws
/// ConfigError "SPEC:LINE: KEY: REASON".
DesignSpec parse_design_spec(std::string_view text, const std::string& source, const std::string& folder);

/// Reads and parses a spec file. Throws ConfigError.
DesignSpec load_design_spec(const std::string& path);

/// The YAML text of the design at parameter values x (the base config with each parameter set,
/// numbers in their shortest exact form), headed by `comment` lines.
std::string design_config_text(const DesignSpec& spec, const std::vector<double>& x, const std::string& comment = "");

/// The config of the design at x. Throws ConfigError when those values make no valid config.
Config design_config(const DesignSpec& spec, const std::vector<double>& x, const std::string& name);

/// The tolerance cost of a config: sum over its inputs of u_base / u (the base design costs the
/// number of its inputs; halving every tolerance doubles it).
double tolerance_cost(const DesignSpec& spec, const Config& config);

/// The price by grade of the design's values: the sum over the parameters with `grades` of the
/// interpolated price of x_k (the tolerance cost adds it).
double grade_cost(const DesignSpec& spec, const std::vector<double>& x);

/// The geometry cost of parameter values x: sum over the parameters of cost_per_unit x_k.
double geometry_cost(const DesignSpec& spec, const std::vector<double>& x);

}  // namespace tricept::app
