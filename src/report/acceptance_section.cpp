// The report's acceptance: ISO 9283 and ISO 230-2, predicted and measured.
#include <algorithm>
#include <cmath>
#include <map>

#include "report/sections.hpp"
#include "app/options.hpp"
#include "io/output.hpp"
#include "io/text.hpp"

namespace tricept::app::report_sections {

/// --iso230-2's lines (axis -> file) and --spec-230's limits (figure -> um), checked.
std::pair<std::map<std::string, std::string>, std::map<std::string, double>> parse_230(const NamedTexts& lines_230,
                                                                                      const NamedNumbers& spec_230) {
  std::map<std::string, std::string> measured_230;
  for (const auto& [axis, file] : lines_230) {
    if (axis != "x" && axis != "y" && axis != "z") throw UsageError("report: --iso230-2 " + axis + "=...: the axis is x, y or z");
    measured_230[axis] = file;
  }
  std::map<std::string, double> spec230;
  for (const auto& item : spec_230) {
    const std::string& figure = item.first;
    if (figure != "E" && figure != "M" && figure != "R" && figure != "A" && figure != "B")
      throw UsageError("report: --spec-230 " + figure + "=...: the figure is E, M, R, A or B (ISO 230-2)");
    if (!(item.second > 0.0) || !std::isfinite(item.second))
      throw UsageError("report: --spec-230 " + text_of(item) + ": a positive number of um");
    spec230[figure] = item.second;
  }
  return {measured_230, spec230};
}

/// The test cube seen along one axis (a square), the five poses on it, labelled.
std::string iso_view(const ordered_json& d, int u, int v) {
  const char* names = "XYZ";
  const Eigen::Vector3d c(d["cube"]["center"][0].get<double>(), d["cube"]["center"][1].get<double>(), d["cube"]["center"][2].get<double>());
  const double h = 0.5 * d["cube"]["side"].get<double>(), pad = 0.15 * h;
  html::Canvas canvas(c[u] - h - pad, c[u] + h + pad, c[v] - h - pad, c[v] + h + pad, 260, 260, std::string(1, names[u]) + " [mm]",
                      std::string(1, names[v]) + " [mm]", format("The test cube seen along %c", names[3 - u - v]));
  canvas.rect(c[u] - h, c[v] - h, c[u] + h, c[v] + h, "#555");
  std::vector<Eigen::Vector3d> P;
  for (const ordered_json& p : d["poses"])
    P.emplace_back(p["commanded"][0].get<double>(), p["commanded"][1].get<double>(), p["commanded"][2].get<double>());
  // The measuring plane's trace: P2-P3-P4-P5 around it.
  for (std::size_t k = 1; k < P.size(); ++k) {
    const Eigen::Vector3d& a = P[k];
    const Eigen::Vector3d& b = P[k + 1 < P.size() ? k + 1 : 1];
    canvas.line(a[u], a[v], b[u], b[v], "#1f77b4", 1.0, true);
  }
  for (std::size_t k = 0; k < P.size(); ++k) {
    canvas.circle(P[k][u], P[k][v], 4.0, k == 0 ? "#d62728" : "#1f77b4");
    canvas.text(P[k][u] + 0.04 * h, P[k][v] + 0.04 * h, "P" + std::to_string(k + 1));
  }
  return canvas.svg();
}

/// The ISO 9283 verdict against AP_P <= spec_ap_um and RP <= spec_rp_um at every pose, into
/// `facts`: on the measured cycles (ISO 9283's own figures), else on the prediction's 95th
/// percentiles (what a machine built to the config meets with 95 % probability a pose).
void iso9283_verdict(const Config& config, const ordered_json& d, bool measured, double spec_ap_um, double spec_rp_um, Facts& facts) {
  bool pass = true;
  double ap = 0.0, rp = 0.0;
  for (const ordered_json& p : d["poses"]) {
    const double a = measured ? p["measured"]["AP"]["P"].get<double>() : p["predicted"]["AP"]["P"]["p95"].get<double>();
    const double r = measured ? p["measured"]["RP"]["value"].get<double>() : p["predicted"]["RP"]["p95"].get<double>();
    ap = std::max(ap, a), rp = std::max(rp, r);
    if (spec_ap_um > 0.0) pass = pass && 1e3 * a <= spec_ap_um;
    if (spec_rp_um > 0.0) pass = pass && 1e3 * r <= spec_rp_um;
  }
  facts.spec_verdict = pass ? "pass" : "fail";
  std::string spec;
  if (spec_ap_um > 0.0) spec += format("AP_P &le; %g um", spec_ap_um);
  if (spec_rp_um > 0.0) spec += format("%sRP &le; %g um", spec.empty() ? "" : ", ", spec_rp_um);
  const bool rp_modelled = measured || !config.repeatability.inputs.empty();
  facts.spec_text = format("ISO 9283 acceptance against %s at every pose, judged on %s: worst AP_P %.4g um, RP %s", spec.c_str(),
                           measured ? "the measured cycles" : "the prediction's 95th percentiles (no measured cycles given)", 1e3 * ap,
                           rp_modelled ? format("%.4g um", 1e3 * rp).c_str() : "not modelled (no repeatability inputs)");
}

/// The ISO 9283 table: each pose's predicted AP_P and RP (and the measured ones beside them);
/// the worst predicted medians into `facts`.
html::Table iso9283_table(const ordered_json& d, bool measured, Facts& facts) {
  html::Table t;
  t.caption = format("ISO 9283 (%s): predicted for %d machines built to the config, each tested %d times at each pose (Monte Carlo "
                     "through the exact forward kinematics; the linear GUM value in parentheses) [um]%s",
                     d["standard"].get<std::string>().c_str(), d["machines"].get<int>(), d["cycles"].get<int>(),
                     measured ? "; measured: the cycles given, with 95 % bootstrap intervals; as predicted: AP_P at most the predicted p95 "
                                "and RP inside the predicted range" : "");
  t.head = {"pose", "commanded [mm]", "AP_P median / p95 (linear)", "RP mean [95 % range] (linear)"};
  if (measured) t.head.insert(t.head.end(), {"AP_P measured [95 %]", "RP measured [95 %]", "as predicted"});
  double ap_worst = 0.0, rp_worst = 0.0;
  for (const ordered_json& p : d["poses"]) {
    const ordered_json& pr = p["predicted"];
    ap_worst = std::max(ap_worst, pr["AP"]["P"]["median"].get<double>());
    rp_worst = std::max(rp_worst, pr["RP"]["mean"].get<double>());
    std::vector<std::string> row = {escape(p["name"].get<std::string>()), point_text(p["commanded"]),
                                    cell("iso9283-" + p["name"].get<std::string>() + "-AP", num(1e3 * pr["AP"]["P"]["median"].get<double>(), "%.4f")) + " / " +
                                        num(1e3 * pr["AP"]["P"]["p95"].get<double>(), "%.4f") + " (" +
                                        num(1e3 * pr["AP"]["P_linear_mean"].get<double>(), "%.4f") + ")",
                                    cell("iso9283-" + p["name"].get<std::string>() + "-RP", num(1e3 * pr["RP"]["mean"].get<double>(), "%.4f")) + " [" +
                                        num(1e3 * pr["RP"]["low"].get<double>(), "%.4f") + ", " +
                                        num(1e3 * pr["RP"]["high"].get<double>(), "%.4f") + "] (" + num(1e3 * pr["RP"]["linear"].get<double>(), "%.4f") + ")"};
    if (measured) {
      const ordered_json& m = p["measured"];
      row.push_back(cell("iso9283-" + p["name"].get<std::string>() + "-AP-measured", num(1e3 * m["AP"]["P"].get<double>(), "%.4f")) + " [" + num(1e3 * m["AP"]["P_ci95"][0].get<double>(), "%.4f") + ", " +
                    num(1e3 * m["AP"]["P_ci95"][1].get<double>(), "%.4f") + "]");
      row.push_back(cell("iso9283-" + p["name"].get<std::string>() + "-RP-measured", num(1e3 * m["RP"]["value"].get<double>(), "%.4f")) + " [" + num(1e3 * m["RP"]["ci95"][0].get<double>(), "%.4f") + ", " +
                    num(1e3 * m["RP"]["ci95"][1].get<double>(), "%.4f") + "]");
      const bool in = m["within_prediction"]["AP"].get<bool>() && m["within_prediction"]["RP"].get<bool>();
      row.push_back(in ? "<span class=\"pass\">yes</span>" : "<span class=\"fail\">no</span>");
    }
    t.rows.push_back(row);
  }
  facts.iso_ap_mm = ap_worst;
  facts.iso_rp_mm = rp_worst;
  return t;
}

/// Which poses the measured cycles leave the prediction at, and by how much: the measured AP_P
/// against the predicted p95, RP against its range.
std::string iso9283_agreement(const ordered_json& d) {
  std::string off;
  for (const auto& p : d["poses"]) {
    const ordered_json& m = p["measured"];
    const ordered_json& pr = p["predicted"];
    if (!m["within_prediction"]["AP"].get<bool>())
      off += format("%s%s AP_P %.4g um above the predicted 95th percentile %.4g um", off.empty() ? "" : "; ", p["name"].get<std::string>().c_str(),
                    1e3 * m["AP"]["P"].get<double>(), 1e3 * pr["AP"]["P"]["p95"].get<double>());
    if (!m["within_prediction"]["RP"].get<bool>())
      off += format("%s%s RP %.4g um outside the predicted [%.4g, %.4g] um", off.empty() ? "" : "; ", p["name"].get<std::string>().c_str(),
                    1e3 * m["RP"]["value"].get<double>(), 1e3 * pr["RP"]["low"].get<double>(), 1e3 * pr["RP"]["high"].get<double>());
  }
  return off.empty() ? "the measured cycles agree with the prediction at every pose" : "the measured cycles leave the prediction at: " + off;
}

/// ISO 230-2 along the three axes through the test cube (`cube`: "config" or "largest"), the
/// measured lines beside them, and the verdict against `spec_230` into `facts`: the table.
html::Table iso230_table(const Config& config, const std::string& cube, const NamedTexts& lines_230, const NamedNumbers& spec_230,
                         Facts& facts, const std::atomic<bool>* cancel) {
  const auto [measured_230, spec230] = parse_230(lines_230, spec_230);
  html::Table u;
  u.caption = "ISO 230-2:2014 along lines through the test cube's centre, over its side (5 targets, 5 cycles each way, 1000 machines): "
              "median (95th percentile) [um]; B only the approaches' scatter (no direction-dependent input in the model)";
  if (!measured_230.empty()) u.caption += "; measured: iso230-2 --evaluate of the deviations given";
  u.head = {"line", "E", "M", "R", "A", "B"};
  bool pass230 = true;
  std::string worst230;
  for (const char* axis : {"x", "y", "z"}) {
    Iso230Options o230;
    o230.cancel = cancel;
    o230.axis = axis;
    o230.cube = cube;
    o230.json = true;
    const ordered_json e = app::iso230_2(config, o230).document;
    const ordered_json& pr = e["predicted"];
    std::vector<std::string> row = {std::string("along ") + axis};
    for (const char* f : {"E", "M", "R", "A", "B"})
      row.push_back(cell(std::string("iso230-") + axis + "-" + f, num(1e3 * pr[f]["median"].get<double>(), "%.4f")) + " (" +
                    num(1e3 * pr[f]["p95"].get<double>(), "%.4f") + ")");
    u.rows.push_back(row);
    ordered_json me;
    if (const auto it = measured_230.find(axis); it != measured_230.end()) {
      Iso230Options m230 = o230;
      m230.evaluate = it->second;
      me = app::iso230_2(config, m230).document["measured"];
      std::vector<std::string> mrow = {std::string("measured along ") + axis};
      for (const char* f : {"E", "M", "R", "A", "B"})
        mrow.push_back(cell(std::string("iso230-") + axis + "-" + f + "-measured", num(1e3 * me[f].get<double>(), "%.4f")));
      u.rows.push_back(mrow);
    }
    for (const auto& [f, limit] : spec230) {
      const double v = 1e3 * (me.is_null() ? pr[f]["p95"].get<double>() : me[f].get<double>());
      if (!(v <= limit)) {
        pass230 = false;
        worst230 += format("%s%s along %s %.4g um (%s)", worst230.empty() ? "" : ", ", f.c_str(), axis, v,
                           me.is_null() ? "predicted p95" : "measured");
      }
    }
  }
  if (!spec230.empty()) {
    std::string spec;
    for (const auto& [f, limit] : spec230) spec += format("%s%s &le; %g um", spec.empty() ? "" : ", ", f.c_str(), limit);
    std::string on = measured_230.empty() ? "the prediction's 95th percentiles (no measured line given)" : "";
    if (!measured_230.empty()) {
      on = "the measured lines (";
      bool first = true;
      for (const auto& [axis, file] : measured_230) on += (first ? "" : ", ") + axis, first = false;
      on += ")" + std::string(measured_230.size() < 3 ? ", the prediction's 95th percentiles along the others" : "");
    }
    facts.spec_230_verdict = pass230 ? "pass" : "fail";
    facts.spec_230_text = format("ISO 230-2 acceptance against %s along x, y and z, judged on %s%s", spec.c_str(), on.c_str(),
                                 pass230 ? "" : (": exceeded by " + worst230).c_str());
  }
  return u;
}

Section acceptance_section(const Config& config, const std::string& cycles, double spec_ap_um, double spec_rp_um,
                           const NamedTexts& lines_230, const NamedNumbers& spec_230, Facts& facts, const std::atomic<bool>* cancel) {
  Section s;
  Iso9283Options io;
  io.cancel = cancel;
  io.cube = config.cube ? "config" : "largest";
  io.json = true;
  io.evaluate = cycles;
  const bool measured = !cycles.empty();
  if (measured) io.spec_ap_um = spec_ap_um, io.spec_rp_um = spec_rp_um;
  const Result r9283 = app::iso9283(config, io);
  const ordered_json& d = r9283.document;
  if (spec_ap_um > 0.0 || spec_rp_um > 0.0) iso9283_verdict(config, d, measured, spec_ap_um, spec_rp_um, facts);
  const html::Table t = iso9283_table(d, measured, facts);
  if (measured) facts.iso_measured = iso9283_agreement(d);
  std::string body = "<p>The test cube: centre " + point_text(d["cube"]["center"]) + " mm, side " +
                     num(d["cube"]["side"].get<double>(), "%.3f") + " mm (" + escape(d["cube"]["from"].get<std::string>()) +
                     "), measuring plane " + std::to_string(d["plane"].get<int>()) +
                     " (docs/acceptance.md); P1 its centre, P2-P5 on the plane's diagonals at 10 % from its corners.</p>";
  body += "<div class=\"plots\">" + iso_view(d, 0, 1) + iso_view(d, 0, 2) + iso_view(d, 1, 2) + "</div>";
  body += html::table(t);
  if (d["per_move_inputs"].get<int>() == 0)
    body += "<p>The config has no repeatability inputs (its inputs are fixed per machine): RP is 0. A <code>repeatability</code> "
            "section says what changes from one move to the next (docs/config.md).</p>";
  if (d.contains("under_load"))
    body += "<p>Predicted under the config's masses under gravity (no tool force: nothing cuts in the test), each machine with its "
            "springs and loads drawn once: the sag is a systematic error of each pose, in AP and AD (docs/stiffness.md). The nominal "
            "deflection at P1: (" + um(d["under_load"]["deflection"][0][0].get<double>()) + ", " +
            um(d["under_load"]["deflection"][0][1].get<double>()) + ", " + um(d["under_load"]["deflection"][0][2].get<double>()) + ") um.</p>";
  body += html::table(iso230_table(config, io.cube, lines_230, spec_230, facts, cancel));
  s.reading = format("A machine built to the config is predicted at ISO 9283 AP_P up to %.4f um (median, worst pose) and %s%s.",
                     1e3 * *facts.iso_ap_mm,
                     config.repeatability.inputs.empty() ? "RP not modelled (no repeatability inputs in the config)"
                                                         : format("RP up to %.4f um (mean, worst pose)", 1e3 * *facts.iso_rp_mm).c_str(),
                     measured ? ("; " + facts.iso_measured).c_str() : "");
  s.body = body;
  return s;
}

}  // namespace tricept::app::report_sections
