// libFuzzer target: the measurement CSV of `tricept-unc calibrate` (and of its plan files): the
// CSV parser, then the measurements and the commanded lengths of what it accepts. The first byte
// picks whether an instrument model stands in for missing uncertainty columns. Any crash, hang,
// leak, sanitizer report, exception other than UsageError, or an accepted measurement with a
// non-finite number or a non-positive uncertainty is a finding.
#include <cstdint>
#include <cstdlib>
#include <optional>
#include <string_view>

#include "errors.hpp"
#include "measurements.hpp"

using namespace tricept;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  std::optional<cli::InstrumentModel> instrument;
  if (data[0] & 1) instrument = cli::InstrumentModel{1.0 + (data[0] >> 1), 0.5};
  const std::string_view text(reinterpret_cast<const char*>(data + 1), size - 1);
  cli::CsvTable table;
  try {
    table = cli::parse_csv(text, "fuzz.csv");
  } catch (const cli::UsageError&) {
    return 0;
  }
  if (table.rows.size() != table.lines.size()) std::abort();
  for (const auto& row : table.rows)
    if (row.size() != table.header.size()) std::abort();  // the parser checks every row's width
  try {
    for (const ToolPointMeasurement& m : cli::measurements_from_csv(table, instrument)) {
      if (!m.commanded.allFinite() || !m.point.allFinite() || !m.sigma.allFinite()) std::abort();
      if (!(m.sigma.minCoeff() > 0.0)) std::abort();
    }
  } catch (const cli::UsageError&) {
  }
  try {
    for (const Eigen::Vector3d& c : cli::commanded_from_csv(table))
      if (!c.allFinite()) std::abort();
  } catch (const cli::UsageError&) {
  }
  return 0;
}
