// tricept-unc history add|list|show|remove|export|trend: the machine's records over time
// (docs/history.md).
#include "app/history.hpp"

#include <chrono>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "app/model.hpp"
#include "io/output.hpp"
#include "io/sha256.hpp"
#include "tricept/version.hpp"

namespace tricept::app {
namespace {

using nlohmann::ordered_json;

constexpr std::uintmax_t kMaxRecordFileBytes = 64u << 20;

std::string file_bytes(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) throw UsageError("history add: " + path + ": no such file");
  if (std::filesystem::file_size(path, ec) > kMaxRecordFileBytes)
    throw UsageError("history add: " + path + ": larger than " + std::to_string(kMaxRecordFileBytes) + " bytes: not a result of tricept-unc");
  std::ifstream f(path, std::ios::binary);
  std::ostringstream buf;
  buf << f.rdbuf();
  if (!f && !f.eof()) throw UsageError("history add: " + path + ": cannot read it");
  return buf.str();
}

std::string now_minutes() {
  const std::time_t t = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::tm tm{};
  gmtime_r(&t, &tm);
  char b[32];
  std::strftime(b, sizeof b, "%Y-%m-%dT%H:%M", &tm);
  return b;
}

/// A calibrated config's record: its fit, its machine covariance over the identified and the
/// considered deviations, the config itself (for the trend's specification).
void calibration_record(const std::string& path, const std::string& text, HistoryRecord& r) {
  const Config c = parse_config(text, path);
  if (c.calibration_nominal.empty())
    throw UsageError("history add: " + path + ": a config without a calibration section: not a calibrated config (calibrate --out)");
  if (!c.calibration_fit)
    throw UsageError("history add: " + path + ": its calibration section has no fit (identified, values, fit_covariance): written by an older "
                     "tricept-unc; calibrate again to add it");
  const CalibrationFit& f = *c.calibration_fit;
  std::vector<std::string> all = f.identified;
  all.insert(all.end(), f.considered.begin(), f.considered.end());
  const std::vector<std::string> names = input_names(c);
  std::vector<int> at;
  for (const std::string& n : all) {
    const auto it = std::find(names.begin(), names.end(), n);
    if (it == names.end()) throw UsageError("history add: " + path + ": calibration lists " + n + ", which is not among its inputs");
    at.push_back(static_cast<int>(it - names.begin()));
  }
  const Eigen::Index m = static_cast<Eigen::Index>(all.size());
  Eigen::MatrixXd S(m, m);
  for (Eigen::Index i = 0; i < m; ++i)
    for (Eigen::Index j = 0; j < m; ++j) S(i, j) = c.model.U_x(at[static_cast<std::size_t>(i)], at[static_cast<std::size_t>(j)]);
  r.kind = "calibration";
  ordered_json p;
  p["kind"] = r.kind;
  p["identified"] = f.identified;
  p["values"] = to_json_vector(f.values);
  p["fit_covariance"] = to_json(f.fit_covariance);
  p["considered"] = f.considered;
  p["machine_covariance"] = to_json(S);
  p["measurements"] = f.measurements;
  p["chi2"] = f.chi2;
  p["dof"] = f.dof;
  r.payload = p.dump();
  for (std::size_t i = 0; i < f.identified.size(); ++i)
    r.deviations.push_back({f.identified[i], "identified", f.values[static_cast<Eigen::Index>(i)],
                            std::sqrt(std::max(f.fit_covariance(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(i)), 0.0))});
  for (std::size_t i = f.identified.size(); i < all.size(); ++i)
    r.deviations.push_back({all[i], "considered", std::nullopt, std::sqrt(std::max(S(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(i)), 0.0))});
  r.figures.push_back({"measurements", static_cast<double>(f.measurements), ""});
  r.figures.push_back({"chi2", f.chi2, ""});
  r.figures.push_back({"dof", static_cast<double>(f.dof), ""});
  if (f.dof > 0) r.figures.push_back({"s0_squared", f.chi2 / f.dof, ""});
}

/// A result's --json: validate's, or an evaluated acceptance test's.
void document_record(const std::string& path, const nlohmann::json& j, HistoryRecord& r) {
  const std::string command = j.is_object() && j.contains("command") && j["command"].is_string() ? j["command"].get<std::string>() : "";
  if (command == "calibrate")
    throw UsageError("history add: " + path + ": calibrate's --json: add the calibrated config it writes (calibrate --out FILE), which holds the machine");
  if (command != "validate" && command != "iso9283" && command != "iso230-2" && command != "iso230-4")
    throw UsageError("history add: " + path + ": a JSON document of unknown kind" + (command.empty() ? "" : " (command '" + command + "')") +
                     ": expected the --json of validate, iso9283, iso230-2 or iso230-4 --evaluate");
  if (command != "validate" && !j.contains("measurements"))
    throw UsageError("history add: " + path + ": " + command + "'s prediction, not a measured test: add the --json of " + command + " --evaluate");
  r.kind = command;
  flatten(j, "", r.figures);
  ordered_json p;
  p["kind"] = r.kind;
  p["document"] = j;
  r.payload = p.dump();
}

}  // namespace

void flatten(const nlohmann::json& j, const std::string& path, std::vector<HistoryRecord::Figure>& out) {
  if (j.is_object()) {
    for (auto it = j.begin(); it != j.end(); ++it) flatten(it.value(), path.empty() ? it.key() : path + "." + it.key(), out);
  } else if (j.is_array()) {
    // A list of named results (iso9283's poses, P1-P5): each by its name; other lists (points,
    // intervals) are not figures.
    for (const auto& e : j)
      if (e.is_object() && e.contains("name") && e["name"].is_string()) flatten(e, path + "." + e["name"].get<std::string>(), out);
  } else if (j.is_number()) {
    out.push_back({path, j.get<double>(), ""});
  } else if (j.is_boolean()) {
    out.push_back({path, std::nullopt, j.get<bool>() ? "true" : "false"});
  } else if (j.is_string()) {
    const std::string leaf = path.substr(path.rfind('.') == std::string::npos ? 0 : path.rfind('.') + 1);
    if (leaf == "verdict" || leaf == "decision" || leaf == "status") out.push_back({path, std::nullopt, j.get<std::string>()});
  }
}

std::string history_database(const HistoryOptions& o) {
  if (!o.db.empty()) return o.db;
  if (const char* env = std::getenv("TRICEPT_HISTORY"); env && *env) return env;
  return "tricept-history.sqlite";
}

HistoryRecord record_of_file(const std::string& path, const std::string& machine, const std::string& date) {
  if (machine.empty()) throw UsageError("history add: give --machine ID, the machine the record is of");
  return record_of_text(file_bytes(path), path, machine, date);
}

HistoryRecord record_of_text(const std::string& text, const std::string& path, const std::string& machine, const std::string& date) {
  if (machine.empty()) throw UsageError("history add: give --machine ID, the machine the record is of");
  if (machine.size() > 200 || machine.find_first_of("\n\r\t") != std::string::npos)
    throw UsageError("history add: --machine: at most 200 characters, on one line");
  HistoryRecord r;
  r.machine = machine;
  r.date = date.empty() ? now_minutes() : date;
  days_of_date(r.date, "history add --date");
  if (r.date.size() == 10) r.date += "T00:00";
  r.source = path;
  r.tool_version = kVersion;
  r.sha256 = sha256_hex(text);
  r.content = text;
  const std::size_t first = text.find_first_not_of(" \t\r\n");
  if (first != std::string::npos && text[first] == '{') {
    nlohmann::json j;
    try {
      j = nlohmann::json::parse(text);
    } catch (const nlohmann::json::exception& e) {
      throw UsageError("history add: " + path + ": not JSON: " + e.what());
    }
    document_record(path, j, r);
  } else {
    try {
      calibration_record(path, text, r);
    } catch (const ConfigError& e) {
      throw UsageError("history add: " + path + ": neither a calibrated config nor a result's --json (" + e.what() + ")");
    }
  }
  return r;
}

namespace {

CalibrationEntry entry_of(const HistoryRecord& r, const nlohmann::json& p) {
  CalibrationEntry e;
  e.id = r.id;
  e.date = r.date;
  e.days = days_of_date(r.date, "record " + std::to_string(r.id));
  e.identified = p["identified"].get<std::vector<std::string>>();
  e.considered = p["considered"].get<std::vector<std::string>>();
  const auto matrix = [](const nlohmann::json& m) {
    Eigen::MatrixXd M(static_cast<Eigen::Index>(m.size()), m.empty() ? 0 : static_cast<Eigen::Index>(m[0].size()));
    for (std::size_t i = 0; i < m.size(); ++i)
      for (std::size_t j = 0; j < m[i].size(); ++j) M(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)) = m[i][j].get<double>();
    return M;
  };
  const std::vector<double> v = p["values"].get<std::vector<double>>();
  e.values = Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size()));
  e.fit_covariance = matrix(p["fit_covariance"]);
  e.machine_covariance = matrix(p["machine_covariance"]);
  return e;
}

}  // namespace

std::vector<CalibrationEntry> calibrations_of(const std::vector<HistoryRecord>& records) {
  std::vector<CalibrationEntry> out;
  for (const HistoryRecord& r : records)
    if (r.kind == "calibration" && !r.removed) out.push_back(entry_of(r, nlohmann::json::parse(r.payload)));
  return out;
}

namespace {

/// An evaluated ISO 9283 test's largest AP_P over its poses [mm] and its standard uncertainty
/// (its 95 % interval's half-width / 1.96), or none for a document without them.
std::optional<FigurePoint> largest_ap(const nlohmann::json& d, double days) {
  if (!d.contains("poses") || !d["poses"].is_array()) return std::nullopt;
  std::optional<FigurePoint> best;
  for (const auto& pose : d["poses"]) {
    if (!pose.contains("measured") || !pose["measured"].contains("AP")) continue;
    const auto& ap = pose["measured"]["AP"];
    if (!ap.contains("P") || !ap["P"].is_number()) continue;
    const double v = ap["P"].get<double>();
    double u = 0.0;
    if (ap.contains("P_ci95") && ap["P_ci95"].is_array() && ap["P_ci95"].size() == 2)
      u = (ap["P_ci95"][1].get<double>() - ap["P_ci95"][0].get<double>()) / (2.0 * 1.959963984540054);
    if (!best || v > best->value) best = FigurePoint{days, v, u};
  }
  return best;
}

}  // namespace

HistoryTrend trend_of(const std::string& machine, const std::vector<HistoryRecord>& records, double alpha, double spec_um, double spec_ap_um) {
  HistoryTrend t;
  t.machine = machine;
  t.alpha = alpha;
  // Each payload read once: the calibrations, and each figure of every record in date order.
  const HistoryRecord* last = nullptr;
  std::vector<FigurePoint> ap_points;
  for (const HistoryRecord& r : records) {
    if (r.removed) continue;
    const nlohmann::json p = nlohmann::json::parse(r.payload);
    std::vector<HistoryRecord::Figure> figs;
    if (r.kind == "calibration") {
      t.calibrations.push_back(entry_of(r, p));
      last = &r;
      figs.push_back({"chi2", p["chi2"].get<double>(), ""});
      if (p["dof"].get<int>() > 0) figs.push_back({"s0_squared", p["chi2"].get<double>() / p["dof"].get<int>(), ""});
    } else {
      flatten(p["document"], "", figs);
      if (r.kind == "iso9283")
        if (const auto ap = largest_ap(p["document"], days_of_date(r.date, "record " + std::to_string(r.id)))) ap_points.push_back(*ap);
    }
    for (const HistoryRecord::Figure& f : figs) {
      auto it = std::find_if(t.figures.begin(), t.figures.end(), [&](const FigureSeries& s) { return s.kind == r.kind && s.name == f.name; });
      if (it == t.figures.end()) it = t.figures.insert(t.figures.end(), FigureSeries{r.kind, f.name, {}});
      it->points.push_back({r.id, r.date, f.value, f.text});
    }
  }
  for (std::size_t i = 1; i < t.calibrations.size(); ++i) t.changes.push_back(change_between(t.calibrations[i - 1], t.calibrations[i], alpha));
  // The drift over all calibrations where a straight line explains them (a steady drift shows as
  // changes too); else since the last change: a step (a re-homing error, a replaced encoder) is
  // not a drift.
  t.drift = drift_fit(t.calibrations);
  std::size_t since = 0;
  for (std::size_t i = 0; i < t.changes.size(); ++i)
    if (t.changes[i].significant) since = i + 1;
  if (t.drift.computed && t.drift.p_value >= alpha) since = 0;
  if (since > 0) {
    t.drift = drift_fit(std::vector<CalibrationEntry>(t.calibrations.begin() + static_cast<std::ptrdiff_t>(since), t.calibrations.end()));
    t.drift_since = t.calibrations[since].id;
    if (!t.drift.computed)
      t.drift.reason += format(" since the change between records %lld and %lld", t.calibrations[since - 1].id, t.calibrations[since].id);
  }
  if (spec_um > 0.0) {
    if (!last) {
      t.next = NextCalibration{};
      t.next->spec_um = spec_um;
      t.next->reason = "no calibration";
    } else {
      // The latest calibrated config, as it was added.
      const Config latest = parse_config(last->content, "record " + std::to_string(last->id));
      t.next = next_calibration(latest, t.drift, spec_um);
    }
  }
  if (spec_ap_um > 0.0) t.next_acceptance = figure_crossing(ap_points, spec_ap_um * 1e-3, "iso9283 AP_P, the largest of the poses [mm]");
  return t;
}

HistorySummary compute(const HistoryOptions& o) {
  HistorySummary s;
  s.action = o.action;
  const std::string where = history_database(o);
  s.db = redacted_database(where);  // what is shown: never a password
  s.format = o.format;
  check_member("--format", o.format, members::history_formats);
  check_bounds("--alpha", o.alpha, bounds::history_alpha);
  if (o.spec_um != 0.0) check_bounds("--spec-um", o.spec_um, bounds::history_spec);
  if (o.spec_ap_um != 0.0) check_bounds("--spec-ap-um", o.spec_ap_um, bounds::history_spec);
  if ((o.action == HistoryAction::export_records || o.action == HistoryAction::trend) && o.machine.empty())
    throw UsageError("history: give --machine ID");
  if (o.action == HistoryAction::add) {
    HistoryRecord r = record_of_file(o.file, o.machine, o.date);  // before the database: a bad file touches nothing
    const auto db = HistoryDb::open(where, true, &s.created);
    r.id = db->add(r);
    s.record = db->get(r.id);
    return s;
  }
  const auto db = HistoryDb::open(where, false);
  switch (o.action) {
    case HistoryAction::list: s.records = db->list(o.machine, o.removed, false); break;
    case HistoryAction::show: s.record = db->get(o.record); break;
    case HistoryAction::remove:
      db->remove(o.record);
      s.record = db->get(o.record);
      break;
    case HistoryAction::export_records: s.records = db->list(o.machine, o.removed, true); break;
    case HistoryAction::trend: s.trend = trend_of(o.machine, db->list(o.machine, false, true), o.alpha, o.spec_um, o.spec_ap_um); break;
    case HistoryAction::add: break;
  }
  return s;
}

Result history(const HistoryOptions& o) {
  const HistorySummary s = compute(o);
  Result r;
  if (s.action == HistoryAction::export_records && s.format == "csv")
    r.text = export_csv(s.records);
  else if (s.action == HistoryAction::export_records && !o.json)
    r.text = to_json(s).dump(2) + "\n";
  else
    r = rendered(s, o.json);
  if (s.created) r.warnings.push_back("history: made " + s.db + " (the history database)");
  if (s.trend)
    for (const ChangeTest& c : s.trend->changes)
      if (c.significant) r.warnings.push_back(format("history: the machine changed between records %lld and %lld (p = %.3g)", c.from, c.to, c.p_value));
  return r;
}

}  // namespace tricept::app
