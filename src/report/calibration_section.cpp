// The report's calibration: a `calibrate --json` document laid out.
#include <algorithm>
#include <cmath>
#include <fstream>

#include "report/sections.hpp"
#include "app/options.hpp"
#include "io/output.hpp"

namespace tricept::app::report_sections {

/// The `calibrate --json` document in `path`; UsageError when it cannot be read or is not one.
ordered_json read_calibration(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw UsageError("report: --calibration: cannot open " + path);
  ordered_json d;
  try {
    d = ordered_json::parse(in);
  } catch (const std::exception& e) {
    throw UsageError("report: --calibration: " + path + " is not JSON: " + e.what());
  }
  if (!d.is_object() || !d.contains("command") || d["command"] != "calibrate" || !d.contains("fit") ||
      !d.contains("parameters") || !d.contains("largest_residuals"))
    throw UsageError("report: --calibration: " + path + " is not the output of tricept-unc calibrate --json");
  return d;
}

Section calibration_section(const ordered_json& d) {
  Section s;
  const ordered_json& fit = d["fit"];
  s.reading = format("%d measurements; %zu deviations identified; chi-square %.4g for %d degrees of freedom (%s); RMS residual %.3f um.",
                     fit["measurements"].get<int>(), d["parameters"].size(), fit["chi2"].get<double>(), fit["dof"].get<int>(),
                     fit["chi2_passed"].get<bool>() ? "passed" : "FAILED", 1e3 * fit["rms_residual_mm"].get<double>());
  // u: the calibrated machine's (the deviations left out considered); u (fit alone): if they were zero.
  const bool fit_alone = !d["parameters"].empty() && d["parameters"][0].contains("standard_uncertainty_fit");
  const std::size_t considered = d.contains("considered") ? d["considered"].size() : 0;
  if (considered > 0)
    s.reading += format(" The stated uncertainties count the %zu deviations the fit left out (held at nominal; their prior considered).",
                        considered);
  html::Table p{"The identified deviations and their standard uncertainties",
                fit_alone ? std::vector<std::string>{"parameter", "unit", "value", "u", "u (fit alone)"}
                          : std::vector<std::string>{"parameter", "unit", "value", "u"},
                {}};
  for (const auto& r : d["parameters"]) {
    std::vector<std::string> row = {escape(r["name"].get<std::string>()), escape(r["unit"].get<std::string>()),
                                    num(r["value"].get<double>(), "%.6e"), num(r["standard_uncertainty"].get<double>(), "%.3e")};
    if (fit_alone) row.push_back(num(r["standard_uncertainty_fit"].get<double>(), "%.3e"));
    p.rows.push_back(row);
  }
  s.body = html::table(p);
  std::vector<html::RangeBar> bars;
  double top = 1.0;
  for (const auto& r : d["largest_residuals"]) {
    html::RangeBar b;
    b.label = r["id"].get<std::string>() + " (line " + std::to_string(r["line"].get<int>()) + ")";
    b.hi = r["normalised"].get<double>();
    b.note = format("%.2f", b.hi);
    top = std::max(top, b.hi);
    bars.push_back(b);
  }
  if (!bars.empty()) s.body += html::svg_range_bars(bars, "normalised residual", std::ceil(top), "The largest residuals");
  // Before against after, as calibrate stated them: the nominal config it started from and the
  // calibrated config it wrote (read back), at that config's cube centre; not this report's
  // config, which may be the calibrated one (then "before" was "after": issue 51).
  if (d.contains("out") && d.contains("uncertainty_at_cube_centre")) {
    const ordered_json& u = d["uncertainty_at_cube_centre"];
    const auto& c = u["point_mm"];
    html::Table t{format("At the cube's centre (%s, %s, %s) mm, before (the nominal config the calibration started from, %s) and after "
                         "(the calibrated config, %s) [um]",
                         num(c[0].get<double>(), "%g").c_str(), num(c[1].get<double>(), "%g").c_str(), num(c[2].get<double>(), "%g").c_str(),
                         escape(d["config"].get<std::string>()).c_str(), escape(d["out"].get<std::string>()).c_str()),
                  {"", "u(Qx)", "u(Qy)", "u(Qz)", "sqrt(&lambda;<sub>max</sub>)"}, {}};
    for (const char* row : {"before", "after"}) {
      const ordered_json& r = u[row];
      t.rows.push_back({row, um(r["standard_uncertainty_mm"][0]), um(r["standard_uncertainty_mm"][1]), um(r["standard_uncertainty_mm"][2]),
                        "<span data-k=\"calibration-" + std::string(row) + "\">" + um(r["largest_standard_uncertainty_mm"]) + "</span>"});
    }
    s.body += html::table(t);
  }
  if (d.contains("checks")) {
    const ordered_json& ch = d["checks"];
    if (ch["passed"].get<bool>()) {
      s.body += "<p>The fit passed the checks before writing (chi-square with the left-out deviations' prior, every value within 5 "
                "times its spread over the prior, temperatures in range).</p>";
    } else {
      std::string why;
      for (const auto& f : ch["failed"]) why += (why.empty() ? "" : "; ") + f.get<std::string>();
      s.body += "<p class=\"fail\">The fit failed its checks" + std::string(ch["forced"].get<bool>() ? " and was written with --force" : "") +
                ": " + escape(why) + ".</p>";
    }
  }
  return s;
}

}  // namespace tricept::app::report_sections
