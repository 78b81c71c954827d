// history's rendering: JSON, text, export's CSV (docs/history.md).
#include "app/history.hpp"

#include "io/output.hpp"

namespace tricept::app {
namespace {

using nlohmann::ordered_json;

ordered_json history_record_json(const HistoryRecord& r, bool with_payload) {
  ordered_json j;
  j["id"] = r.id;
  j["machine"] = r.machine;
  j["date"] = r.date;
  j["kind"] = r.kind;
  j["source"] = r.source;
  j["sha256"] = r.sha256;
  j["tool_version"] = r.tool_version;
  j["added"] = r.added;
  j["removed"] = r.removed ? ordered_json(*r.removed) : ordered_json(nullptr);
  if (with_payload && !r.payload.empty()) {
    j["payload"] = ordered_json::parse(r.payload);  // the file itself (content) left out: history show prints what was read of it
  }
  return j;
}

const char* action_name(HistoryAction a) {
  switch (a) {
    case HistoryAction::add: return "add";
    case HistoryAction::list: return "list";
    case HistoryAction::show: return "show";
    case HistoryAction::remove: return "remove";
    case HistoryAction::export_records: return "export";
    case HistoryAction::trend: return "trend";
  }
  return "";
}

ordered_json change_json(const ChangeTest& c) {
  ordered_json j;
  j["from"] = c.from;
  j["to"] = c.to;
  j["from_date"] = c.from_date;
  j["to_date"] = c.to_date;
  j["comparable"] = c.comparable;
  if (!c.comparable) {
    j["reason"] = c.reason;
    return j;
  }
  j["chi2"] = c.chi2;
  j["dof"] = c.dof;
  j["p_value"] = c.p_value;
  j["significant"] = c.significant;
  ordered_json d = ordered_json::array();
  for (const DeviationChange& x : c.deviations)
    d.push_back({{"name", x.name}, {"difference", x.difference}, {"standard_uncertainty", x.standard_uncertainty}, {"z", x.z},
                 {"p_value", x.p_value}, {"significant", x.significant}});
  j["deviations"] = d;
  return j;
}

ordered_json trend_json(const HistoryTrend& t) {
  ordered_json j;
  j["machine"] = t.machine;
  j["alpha"] = t.alpha;
  ordered_json cal = ordered_json::array();
  for (const CalibrationEntry& e : t.calibrations) cal.push_back({{"record", e.id}, {"date", e.date}});
  j["calibrations"] = cal;
  // Each deviation over time with its standard uncertainty (the fit's, and the machine's).
  ordered_json dev = ordered_json::object();
  for (const CalibrationEntry& e : t.calibrations)
    for (std::size_t i = 0; i < e.identified.size(); ++i) {
      const auto k = static_cast<Eigen::Index>(i);
      dev[e.identified[i]].push_back({{"record", e.id}, {"date", e.date}, {"value", e.values[k]},
                                      {"standard_uncertainty_fit", std::sqrt(std::max(e.fit_covariance(k, k), 0.0))},
                                      {"standard_uncertainty", std::sqrt(std::max(e.machine_covariance(k, k), 0.0))}});
    }
  j["deviations"] = dev;
  ordered_json ch = ordered_json::array();
  for (const ChangeTest& c : t.changes) ch.push_back(change_json(c));
  j["changes"] = ch;
  ordered_json d;
  d["computed"] = t.drift.computed;
  d["since_record"] = t.drift_since ? ordered_json(t.drift_since) : ordered_json(nullptr);
  if (!t.drift.computed) {
    d["reason"] = t.drift.reason;
  } else {
    d["records"] = t.drift.records;
    d["chi2"] = t.drift.chi2;
    d["dof"] = t.drift.dof;
    d["p_value"] = t.drift.p_value;
    ordered_json rates = ordered_json::array();
    for (std::size_t i = 0; i < t.drift.names.size(); ++i) {
      const auto k = static_cast<Eigen::Index>(i);
      rates.push_back({{"name", t.drift.names[i]}, {"rate_per_year", t.drift.rate[k]},
                       {"standard_uncertainty", std::sqrt(std::max(t.drift.rate_covariance(k, k), 0.0))}, {"current", t.drift.current[k]}});
    }
    d["rates"] = rates;
    d["rate_covariance"] = to_json(t.drift.rate_covariance);
  }
  j["drift"] = d;
  if (t.next) {
    const NextCalibration& n = *t.next;
    ordered_json x;
    x["computed"] = n.computed;
    x["spec_um"] = n.spec_um;
    if (!n.computed) {
      x["reason"] = n.reason;
    } else {
      x["figure_now_um"] = n.figure_now_um;
      x["outside_now"] = n.outside_now;
      // OPC UA machine tools' CalibrationPrognosisType names alike.
      x["DateOfCalibration"] = t.calibrations.back().date;
      x["date"] = n.date.empty() ? ordered_json(nullptr) : ordered_json(n.date);
      x["low"] = n.low.empty() ? ordered_json(nullptr) : ordered_json(n.low);
      x["high"] = n.high.empty() ? ordered_json(nullptr) : ordered_json(n.high);
      x["CalibrationInterval_days"] = n.date.empty() ? ordered_json(nullptr) : ordered_json(n.years * 365.25);
      x["horizon_years"] = n.horizon_years;
    }
    j["next_calibration"] = x;
  }
  if (t.next_acceptance) {
    const FigureCrossing& c = *t.next_acceptance;
    ordered_json x;
    x["figure"] = c.figure;
    x["computed"] = c.computed;
    x["spec"] = c.spec;
    x["evaluations"] = c.evaluations;
    if (!c.computed) {
      x["reason"] = c.reason;
    } else {
      x["current"] = c.current;
      x["current_standard_uncertainty"] = c.current_u;
      x["rate_per_year"] = c.rate;
      x["rate_standard_uncertainty"] = c.rate_u;
      x["birge_ratio"] = c.birge;
      x["outside_now"] = c.outside_now;
      x["date"] = c.date.empty() ? ordered_json(nullptr) : ordered_json(c.date);
      x["low"] = c.low.empty() ? ordered_json(nullptr) : ordered_json(c.low);
      x["high"] = c.high.empty() ? ordered_json(nullptr) : ordered_json(c.high);
      x["horizon_years"] = c.horizon_years;
    }
    j["next_acceptance"] = x;
  }
  ordered_json figs = ordered_json::array();
  for (const FigureSeries& f : t.figures) {
    ordered_json pts = ordered_json::array();
    for (const FigureSeries::Point& p : f.points)
      pts.push_back({{"record", p.record}, {"date", p.date}, {"value", p.value ? ordered_json(*p.value) : ordered_json(nullptr)}, {"text", p.text}});
    figs.push_back({{"kind", f.kind}, {"name", f.name}, {"points", pts}});
  }
  j["figures"] = figs;
  return j;
}

std::string csv_cell(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string q = "\"";
  for (char ch : s) q += ch == '"' ? std::string("\"\"") : std::string(1, ch);
  return q + "\"";
}

std::string trend_text(const HistoryTrend& t) {
  std::string s = format("machine %s: %zu calibrations\n", t.machine.c_str(), t.calibrations.size());
  if (!t.changes.empty()) s += format("changes between consecutive calibrations (alpha %g):\n", t.alpha);
  for (const ChangeTest& c : t.changes) {
    s += format("  %lld -> %lld (%s -> %s): ", c.from, c.to, c.from_date.c_str(), c.to_date.c_str());
    if (!c.comparable) {
      s += "not compared: " + c.reason + "\n";
      continue;
    }
    s += format("chi2 %.4g for %d dof, p = %.3g: %s", c.chi2, c.dof, c.p_value, c.significant ? "CHANGED" : "no change shown");
    if (c.significant) {
      s += "; moved most:";
      for (std::size_t i = 0; i < c.deviations.size() && i < 3; ++i)
        s += format(" %s %+.4g (z %.3g)", c.deviations[i].name.c_str(), c.deviations[i].difference, c.deviations[i].z);
    }
    s += "\n";
  }
  if (!t.drift.computed) {
    s += "drift rates: not computed: " + t.drift.reason + "\n";
  } else {
    s += format("drift rates over %zu calibrations%s (GLS; lines' chi2 %.4g for %d dof, p = %.3g%s) [unit/year]:\n", t.drift.records.size(),
                t.drift_since ? format(" since record %lld", t.drift_since).c_str() : "", t.drift.chi2, t.drift.dof, t.drift.p_value,
                t.drift.p_value < t.alpha ? ": not a straight line, the next date below is doubtful" : "");
    for (std::size_t i = 0; i < t.drift.names.size(); ++i) {
      const auto k = static_cast<Eigen::Index>(i);
      const double u = std::sqrt(std::max(t.drift.rate_covariance(k, k), 0.0));
      s += format("  %-20s %+.4e  u %.3e  (z %.2f)\n", t.drift.names[i].c_str(), t.drift.rate[k], u, u > 0 ? t.drift.rate[k] / u : 0.0);
    }
  }
  if (t.next) {
    const NextCalibration& n = *t.next;
    if (!n.computed)
      s += "next calibration: not computed: " + n.reason + "\n";
    else if (n.outside_now)
      s += format("next calibration: now: sqrt(lambda_max) reaches %.4g um over the cube, beyond the spec %g um\n", n.figure_now_um, n.spec_um);
    else
      s += format("next calibration (spec %g um on sqrt(lambda_max) over the cube, %.4g um now): %s (95 %%: %s to %s)\n", n.spec_um,
                  n.figure_now_um, n.date.empty() ? "beyond 100 years" : n.date.c_str(), n.low.empty() ? "beyond" : n.low.c_str(),
                  n.high.empty() ? "beyond 100 years" : n.high.c_str());
  }
  if (t.next_acceptance) {
    const FigureCrossing& c = *t.next_acceptance;
    if (!c.computed)
      s += "next acceptance failure (" + c.figure + "): not computed: " + c.reason + "\n";
    else if (c.outside_now)
      s += format("next acceptance failure (%s): now: %.4g um at the last test, beyond the spec %g um\n", c.figure.c_str(), 1e3 * c.current, 1e3 * c.spec);
    else
      s += format("next acceptance failure (%s over %d tests, %+.3g um/year, u %.3g): %s (95 %%: %s to %s), spec %g um\n", c.figure.c_str(),
                  c.evaluations, 1e3 * c.rate, 1e3 * c.rate_u, c.date.empty() ? "not within 100 years" : c.date.c_str(),
                  c.low.empty() ? "beyond" : c.low.c_str(), c.high.empty() ? "beyond 100 years" : c.high.c_str(), 1e3 * c.spec);
  }
  return s;
}

}  // namespace

std::string export_csv(const std::vector<HistoryRecord>& records) {
  std::string s = "record,machine,date,kind,removed,source,sha256,quantity,name,role,value,standard_uncertainty,text\n";
  for (const HistoryRecord& r : records) {
    const std::string head = std::to_string(r.id) + "," + csv_cell(r.machine) + "," + r.date + "," + r.kind + "," +
                             (r.removed ? *r.removed : "") + "," + csv_cell(r.source) + "," + r.sha256 + ",";
    const nlohmann::json p = nlohmann::json::parse(r.payload);
    if (r.kind == "calibration") {
      const auto& ids = p["identified"];
      for (std::size_t i = 0; i < ids.size(); ++i)
        s += head + "deviation," + ids[i].get<std::string>() + ",identified," + exact_number(p["values"][i].get<double>()) + "," +
             exact_number(std::sqrt(std::max(p["fit_covariance"][i][i].get<double>(), 0.0))) + ",\n";
      const auto& mc = p["machine_covariance"];
      for (std::size_t i = 0; i < p["considered"].size(); ++i) {
        const std::size_t k = ids.size() + i;
        s += head + "deviation," + p["considered"][i].get<std::string>() + ",considered,," +
             exact_number(std::sqrt(std::max(mc[k][k].get<double>(), 0.0))) + ",\n";
      }
      s += head + "figure,chi2,,," + exact_number(p["chi2"].get<double>()) + ",,\n";
      s += head + "figure,dof,,," + std::to_string(p["dof"].get<int>()) + ",,\n";
    } else {
      // The figures as stored, from the document.
      std::vector<HistoryRecord::Figure> figs;
      flatten(p["document"], "", figs);
      for (const HistoryRecord::Figure& f : figs)
        s += head + "figure," + csv_cell(f.name) + ",," + (f.value ? exact_number(*f.value) : "") + ",," + csv_cell(f.text) + "\n";
    }
  }
  return s;
}

ordered_json to_json(const HistorySummary& s) {
  ordered_json j;
  j["command"] = std::string("history ") + action_name(s.action);
  j["db"] = s.db;
  if (s.action == HistoryAction::add) j["created"] = s.created;
  if (s.record) j["record"] = history_record_json(*s.record, s.action == HistoryAction::show);
  if (s.action == HistoryAction::list || s.action == HistoryAction::export_records) {
    ordered_json rs = ordered_json::array();
    for (const HistoryRecord& r : s.records) rs.push_back(history_record_json(r, s.action == HistoryAction::export_records));
    j["records"] = rs;
  }
  if (s.trend) j["trend"] = trend_json(*s.trend);
  return j;
}

std::string to_text(const HistorySummary& s) {
  switch (s.action) {
    case HistoryAction::add:
      return format("record %lld: %s of machine %s, %s (%s)\n", s.record->id, s.record->kind.c_str(), s.record->machine.c_str(),
                    s.record->date.c_str(), s.db.c_str());
    case HistoryAction::remove:
      return format("record %lld removed (kept in %s, marked %s)\n", s.record->id, s.db.c_str(), s.record->removed->c_str());
    case HistoryAction::list: {
      std::string t = format("%6s  %-16s  %-11s  %-16s  %s\n", "record", "date", "kind", "machine", "source");
      for (const HistoryRecord& r : s.records)
        t += format("%6lld  %-16s  %-11s  %-16s  %s%s\n", r.id, r.date.c_str(), r.kind.c_str(), r.machine.c_str(), r.source.c_str(),
                    r.removed ? (" (removed " + *r.removed + ")").c_str() : "");
      return t;
    }
    case HistoryAction::show: return to_json(s)["record"].dump(2) + "\n";
    case HistoryAction::export_records: return export_csv(s.records);
    case HistoryAction::trend: return trend_text(*s.trend);
  }
  return "";
}

}  // namespace tricept::app
