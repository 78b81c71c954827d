// libFuzzer target: the measurement CSV of `tricept-unc calibrate` (and of its plan files): the
// CSV parser, then the measurements and the commanded lengths of what it accepts. The first byte
// picks whether an instrument or a tracker model stands in for missing uncertainty columns
// (sxx..szz, sx,sy,sz, sigma). Any crash, hang,
// leak, sanitizer report, exception other than UsageError, or an accepted measurement with a
// non-finite number or a non-positive uncertainty is a finding.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <optional>
#include <string_view>

#include "io/errors.hpp"
#include "io/measurements.hpp"

using namespace tricept;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  // Bit 0: an instrument model; bit 1: a tracker model (its station from the higher bits), to
  // stand in for missing uncertainty columns (both together: a one-line refusal).
  std::optional<app::InstrumentModel> instrument;
  std::optional<TrackerModel> tracker;
  if (data[0] & 1) instrument = app::InstrumentModel{1.0 + (data[0] >> 2), 0.5};
  if (data[0] & 2) {
    TrackerModel t;
    t.station = Eigen::Vector3d(100.0 * (data[0] >> 2), -500.0, 300.0);
    t.range_um = 10.0;
    t.range_um_per_m = 0.3;
    t.transverse_um = 15.0;
    t.transverse_um_per_m = 6.0;
    tracker = t;
  }
  const std::string_view text(reinterpret_cast<const char*>(data + 1), size - 1);
  app::CsvTable table;
  try {
    table = app::parse_csv(text, "fuzz.csv");
  } catch (const app::UsageError&) {
    return 0;
  }
  // Every field reads as a finite number within the bound or is refused with a UsageError.
  for (std::size_t r = 0; r < table.size(); ++r)
    for (int c = 0; c < static_cast<int>(table.header.size()); ++c) {
      try {
        const double v = table.number(r, c);
        if (!std::isfinite(v) || std::abs(v) > 1e9) std::abort();
      } catch (const app::UsageError&) {
      }
    }
  try {
    for (const ToolPointMeasurement& m : app::measurements_from_csv(table, instrument, tracker)) {
      if (!m.commanded.allFinite() || !m.point.allFinite() || !m.sigma.allFinite() || !std::all_of(m.temperature_deviation_K.begin(), m.temperature_deviation_K.end(), [](double t) { return std::isfinite(t); }))
        std::abort();
      if (!(m.sigma.minCoeff() > 0.0)) std::abort();
      // An accepted covariance (the columns or the tracker's) whitens: finite, and W Sigma W^T = I.
      Eigen::Matrix3d W;
      if (!whitening_of(m, W)) std::abort();
      if (m.has_covariance && !((W * m.covariance * W.transpose() - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() < 1e-6)) std::abort();
    }
  } catch (const app::UsageError&) {
  }
  try {
    for (const Eigen::Vector3d& c : app::commanded_from_csv(table))
      if (!c.allFinite()) std::abort();
  } catch (const app::UsageError&) {
  }
  return 0;
}
