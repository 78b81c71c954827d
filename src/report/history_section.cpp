// The report's history: a machine's calibrations over time from the history database (docs/
// history.md): the change tests, the deviations that moved most with their uncertainty, the drift
// lines and the next calibration's date.
#include <algorithm>
#include <cmath>
#include <set>

#include "app/history.hpp"
#include "io/output.hpp"
#include "report/sections.hpp"

namespace tricept::app::report_sections {
namespace {

/// One deviation over time: each calibration's value [um, or the unit's 1e6 for a scale] with
/// its fit-alone +-2u bar, the machine's +-2u as a lighter bar, and the drift line.
std::string deviation_plot(const HistoryTrend& t, const std::string& name) {
  const bool scale = name.find("scale") != std::string::npos;
  const double k = scale ? 1e6 : 1e3;  // mm -> um, or 1 -> 1e-6
  const char* unit = scale ? "1e-6" : "um";
  struct P {
    double days, v, u_fit, u;
  };
  std::vector<P> pts;
  for (const CalibrationEntry& e : t.calibrations)
    for (std::size_t i = 0; i < e.identified.size(); ++i)
      if (e.identified[i] == name) {
        const auto j = static_cast<Eigen::Index>(i);
        pts.push_back({e.days, k * e.values[j], k * std::sqrt(std::max(e.fit_covariance(j, j), 0.0)),
                       k * std::sqrt(std::max(e.machine_covariance(j, j), 0.0))});
      }
  if (pts.empty()) return "";
  const double d0 = pts.front().days;
  double x1 = std::max(1.0, pts.back().days - d0), lo = 1e300, hi = -1e300;
  for (const P& p : pts) lo = std::min(lo, p.v - 2 * p.u), hi = std::max(hi, p.v + 2 * p.u);
  const double pad = 0.05 * std::max(hi - lo, 1e-9);
  html::Canvas c(-0.03 * x1, 1.03 * x1, lo - pad, hi + pad, 300, 220, "days since " + date_of_days(d0), std::string(name) + " [" + unit + "]",
                 name, false);
  for (const P& p : pts) {
    const double x = p.days - d0;
    c.line(x, p.v - 2 * p.u, x, p.v + 2 * p.u, "#c6dbef", 5.0);
    c.line(x, p.v - 2 * p.u_fit, x, p.v + 2 * p.u_fit, "#2171b5", 1.5);
    c.circle(x, p.v, 2.5, "#08306b");
  }
  if (t.drift.computed)
    for (std::size_t i = 0; i < t.drift.names.size(); ++i)
      if (t.drift.names[i] == name) {
        const auto j = static_cast<Eigen::Index>(i);
        const auto at = [&](double days) { return k * (t.drift.current[j] + t.drift.rate[j] * (days - t.drift.last_days) / 365.25); };
        c.line(0.0, at(d0), pts.back().days - d0, at(pts.back().days), "#d94801", 1.2, true);
      }
  c.caption("dark bar: +-2u of the fit alone; light: +-2u of the calibrated machine; dashed: the drift line");
  return c.svg();
}

}  // namespace

Section history_section(const HistoryTrend& t, const std::string& db, double spec_um) {
  Section s;
  if (t.calibrations.empty()) {
    s.reading = "No calibration of machine " + escape(t.machine) + " in " + escape(db) + ".";
    return s;
  }
  int changed = 0;
  for (const ChangeTest& c : t.changes) changed += c.significant ? 1 : 0;
  s.reading = format("%zu calibrations of machine %s from %s to %s in %s; %d of the %zu changes between consecutive calibrations significant "
                     "(p < %g, against the two fits' own uncertainty).",
                     t.calibrations.size(), escape(t.machine).c_str(), t.calibrations.front().date.c_str(), t.calibrations.back().date.c_str(),
                     escape(db).c_str(), changed, t.changes.size(), t.alpha);
  if (t.next && t.next->computed)
    s.reading += t.next->outside_now ? format(" The machine is outside the spec (%g um on sqrt(lambda_max)) already.", spec_um)
                                     : format(" With the drift fitted, it leaves the spec (%g um on sqrt(lambda_max) over the cube) on %s (95 %%: %s to %s).",
                                              spec_um, t.next->date.empty() ? "no date within 100 years" : t.next->date.c_str(),
                                              t.next->low.empty() ? "beyond" : t.next->low.c_str(), t.next->high.empty() ? "beyond 100 years" : t.next->high.c_str());
  html::Table changes{"Changes between consecutive calibrations", {"from", "to", "chi2", "dof", "p", "verdict", "moved most (z)"}, {}};
  std::vector<std::string> plotted;
  for (const ChangeTest& c : t.changes) {
    if (!c.comparable) {
      changes.rows.push_back({std::to_string(c.from), std::to_string(c.to), "", "", "", "not compared: " + escape(c.reason), ""});
      continue;
    }
    std::string moved;
    for (std::size_t i = 0; i < c.deviations.size() && i < 2; ++i)
      moved += (i ? ", " : "") + escape(c.deviations[i].name) + format(" (%.2f)", c.deviations[i].z);
    changes.rows.push_back({std::to_string(c.from) + " (" + c.from_date + ")", std::to_string(c.to) + " (" + c.to_date + ")", num(c.chi2, "%.4g"),
                            std::to_string(c.dof), num(c.p_value, "%.3g"),
                            c.significant ? "<span class=\"fail\">changed</span>" : "no change shown", moved});
    if (c.significant && !c.deviations.empty() && std::find(plotted.begin(), plotted.end(), c.deviations[0].name) == plotted.end())
      plotted.push_back(c.deviations[0].name);
  }
  // The deviations that moved, then those whose drift is largest against its uncertainty: four plots.
  if (t.drift.computed) {
    std::vector<std::pair<double, std::string>> by_z;
    for (std::size_t i = 0; i < t.drift.names.size(); ++i) {
      const auto j = static_cast<Eigen::Index>(i);
      by_z.emplace_back(-std::abs(t.drift.rate[j]) / std::sqrt(std::max(t.drift.rate_covariance(j, j), 1e-300)), t.drift.names[i]);
    }
    std::sort(by_z.begin(), by_z.end());
    for (const auto& [z, name] : by_z)
      if (plotted.size() < 4 && std::find(plotted.begin(), plotted.end(), name) == plotted.end()) plotted.push_back(name);
  }
  s.body = html::table(changes);
  for (const std::string& name : plotted) s.body += deviation_plot(t, name);
  if (t.drift.computed) {
    html::Table rates{format("Drift rates over %zu calibrations (GLS; the lines' chi2 %.4g for %d dof, p = %.3g)", t.drift.records.size(), t.drift.chi2,
                             t.drift.dof, t.drift.p_value),
                      {"deviation", "rate a year", "u", "z"}, {}};
    for (std::size_t i = 0; i < t.drift.names.size(); ++i) {
      const auto j = static_cast<Eigen::Index>(i);
      const double u = std::sqrt(std::max(t.drift.rate_covariance(j, j), 0.0));
      rates.rows.push_back({escape(t.drift.names[i]), num(t.drift.rate[j], "%+.3e"), num(u, "%.3e"), num(u > 0 ? t.drift.rate[j] / u : 0.0, "%.2f")});
    }
    s.body += html::table(rates);
  } else {
    s.body += "<p>Drift rates: not computed: " + escape(t.drift.reason) + ".</p>";
  }
  return s;
}

}  // namespace tricept::app::report_sections
