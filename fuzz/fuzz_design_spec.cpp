// libFuzzer target: the design spec of `tricept-unc design` (its YAML, the parameter paths into
// the base config, ranges, constraints, objectives and search settings), then, on a spec it
// accepts, the configs of the designs at the ranges' ends and midpoints, their YAML text and their
// tolerance cost. Relative `base` paths resolve in a folder that does not exist. Any crash, hang,
// leak, sanitizer report, exception other than ConfigError, or a NaN cost is a finding.
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <string_view>
#include <vector>

#include "io/config.hpp"
#include "design/spec.hpp"

using namespace tricept;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  app::DesignSpec spec;
  try {
    spec = app::parse_design_spec(text, "fuzz.yaml", "/nonexistent-tricept-fuzz");
  } catch (const app::ConfigError&) {
    return 0;
  }
  if (spec.parameters.empty() || spec.objectives.size() < 2) std::abort();  // the parser requires both
  for (const app::DesignParameter& p : spec.parameters)
    if (!(p.lower < p.upper) || !std::isfinite(p.lower) || !std::isfinite(p.upper)) std::abort();
  for (double t : {0.0, 0.5, 1.0}) {
    std::vector<double> x;
    for (const app::DesignParameter& p : spec.parameters) x.push_back(p.lower + t * (p.upper - p.lower));
    (void)app::design_config_text(spec, x, "fuzz");
    try {
      const app::Config c = app::design_config(spec, x, "fuzz");
      if (std::isnan(app::tolerance_cost(spec, c))) std::abort();
    } catch (const app::ConfigError&) {
      // values that make no valid config: a design the search records as invalid
    }
  }
  return 0;
}
