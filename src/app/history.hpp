#pragma once
/// \file
/// `history` as a typed result (docs/history.md): a record added, the records listed, shown,
/// removed or exported, or a machine's trend (its changes between calibrations, its drift rates,
/// the date it leaves a specification); what the command line renders.

#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "app/analyses.hpp"
#include "app/history_trend.hpp"
#include "io/history_db.hpp"

namespace tricept::app {

/// The database `o.db` names: the option, else $TRICEPT_HISTORY, else tricept-history.sqlite.
std::string history_database(const HistoryOptions& o);

/// A record made from a file (its kind, deviations, figures and payload), not yet stored.
/// Throws UsageError (ConfigError for a calibrated config that does not read) for a file of an
/// unknown kind, naming what it expected.
HistoryRecord record_of_file(const std::string& path, const std::string& machine, const std::string& date);
/// The same from the file's bytes (`path` names it in messages).
HistoryRecord record_of_text(const std::string& text, const std::string& path, const std::string& machine, const std::string& date);

/// Every number, flag and verdict of a result's document by its path ("distance.measured.AD";
/// a list of named results by their names, "poses.P1.measured.AP.P"; other lists left out): the
/// figures of a validate or acceptance record, appended to `out`.
void flatten(const nlohmann::json& j, const std::string& path, std::vector<HistoryRecord::Figure>& out);

/// One figure of the records over time (validate's, the acceptance tests', a calibration's fit).
struct FigureSeries {
  std::string kind, name;
  struct Point {
    long long record;
    std::string date;
    std::optional<double> value;
    std::string text;
  };
  std::vector<Point> points;
};

struct HistoryTrend {
  std::string machine;
  double alpha = 0.01;
  std::vector<CalibrationEntry> calibrations;  ///< in date order
  std::vector<ChangeTest> changes;             ///< between consecutive calibrations
  /// The drift over the calibrations since the last significant change (from record
  /// `drift_since`; 0: all of them): a step is not a drift.
  DriftFit drift;
  long long drift_since = 0;
  std::optional<NextCalibration> next;
  std::optional<FigureCrossing> next_acceptance;  ///< with --spec-ap-um
  std::vector<FigureSeries> figures;
};

struct HistorySummary {
  HistoryAction action = HistoryAction::list;
  std::string db;  ///< as shown: a PostgreSQL URI's password as *** (redacted_database)
  bool created = false;                  ///< add: the database was made
  std::vector<HistoryRecord> records;    ///< list, export
  std::optional<HistoryRecord> record;   ///< add (as stored), show, remove
  std::optional<HistoryTrend> trend;
  std::string format = "csv";            ///< export
};

HistorySummary compute(const HistoryOptions& o);
nlohmann::ordered_json to_json(const HistorySummary& s);
std::string to_text(const HistorySummary& s);
/// export's CSV: one row a deviation or figure of each record.
std::string export_csv(const std::vector<HistoryRecord>& records);

/// The calibrations among `records` (payload read), in their order.
std::vector<CalibrationEntry> calibrations_of(const std::vector<HistoryRecord>& records);
/// The trend of a machine's records (not removed, date order).
/// `spec_ap_um` > 0: the date the evaluated ISO 9283 tests' largest AP_P reaches it (`next_acceptance`).
HistoryTrend trend_of(const std::string& machine, const std::vector<HistoryRecord>& records, double alpha, double spec_um, double spec_ap_um = 0.0);

}  // namespace tricept::app
