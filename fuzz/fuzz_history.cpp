// libFuzzer target: the history's reader of a record (`history add`: a calibrated config's fit, or
// a result's JSON, tricept::app::record_of_text), then the trend over the last records accepted
// (the change tests between them, the drift's GLS, and with the first byte's bit 0 the next
// calibration's date). Any crash, hang, leak, sanitizer report, exception other than
// UsageError, ConfigError or KinematicsError, or a p-value outside [0, 1] is a finding.
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <vector>

#include "app/history.hpp"
#include "io/config.hpp"

using namespace tricept;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1 || size > 200000) return 0;
  static std::vector<app::HistoryRecord> kept;  // the last records accepted, a few days apart
  static long long next_id = 1;
  const bool spec = data[0] & 1;
  const std::string text(reinterpret_cast<const char*>(data) + 1, size - 1);
  try {
    app::HistoryRecord r = app::record_of_text(text, "fuzz", "F", app::date_of_days(20000.0 + static_cast<double>(next_id)));
    r.id = next_id++;
    kept.push_back(std::move(r));
    if (kept.size() > 6) kept.erase(kept.begin());
    const app::HistoryTrend t = app::trend_of("F", kept, 0.01, spec ? 30.0 : 0.0);
    for (const app::ChangeTest& c : t.changes)
      if (c.comparable && !(c.p_value >= 0.0 && c.p_value <= 1.0)) std::abort();
    if (t.drift.computed && !(t.drift.p_value >= 0.0 && t.drift.p_value <= 1.0)) std::abort();
    (void)app::to_json(app::HistorySummary{app::HistoryAction::trend, "fuzz", false, {}, std::nullopt, t, "csv"}).dump();
  } catch (const app::UsageError&) {
  } catch (const app::ConfigError&) {
  } catch (const app::KinematicsError&) {
  }
  return 0;
}
