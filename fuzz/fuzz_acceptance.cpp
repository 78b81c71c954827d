// libFuzzer target: the measured tests of the acceptance analyses, `iso9283 --evaluate`'s cycles
// and `iso230-2 --evaluate`'s deviations: the CSV parser, then each reader of what it accepts.
// The first byte picks the reader. Any crash, hang, leak, sanitizer report, exception other
// than UsageError, or an accepted test that is not one (ISO 9283: five poses in the same
// cycles, at least 2, finite positions; ISO 230-2: at least 2 targets and 2 cycles, sizes that
// match, finite deviations whose figures are finite) is a finding.
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "app/acceptance_input.hpp"
#include "io/errors.hpp"
#include "io/measurements.hpp"

using namespace tricept;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  const bool cycles = (data[0] & 1) == 0;
  const std::string_view text(reinterpret_cast<const char*>(data + 1), size - 1);
  app::CsvTable table;
  try {
    table = app::parse_csv(text, "fuzz.csv", {cycles ? "pose" : "direction"});
  } catch (const app::UsageError&) {
    return 0;
  }
  try {
    if (cycles) {
      const app::Iso9283Cycles c = app::iso9283_cycles_from_csv(table);
      const std::size_t n = c.at[0].size();
      if (n < 2) std::abort();
      for (const auto& pose : c.at) {
        if (pose.size() != n) std::abort();
        for (const auto& [cycle, x] : pose)
          if (cycle < 0 || !x.allFinite() || !c.at[0].count(cycle)) std::abort();
      }
    } else {
      const app::Iso230Measured m = app::iso230_deviations_from_csv(table);
      const std::size_t cells = static_cast<std::size_t>(m.d.targets) * static_cast<std::size_t>(m.d.cycles);
      if (m.d.targets < 2 || m.d.cycles < 2 || m.d.up.size() != cells || m.d.down.size() != cells) std::abort();
      const Iso230Figures f = iso230_2_figures(m.d);
      if (f.status != Status::ok) std::abort();
      for (double v : {f.E, f.M, f.R, f.A, f.B, f.B_mean})
        if (!std::isfinite(v)) std::abort();
    }
  } catch (const app::UsageError&) {
  }
  return 0;
}
