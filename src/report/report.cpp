// tricept-unc report --out REPORT.html: one self-contained HTML page of the whole analysis (the
// machine and its inputs, points, workspace, sweep, maps, budget, Monte Carlo, certified bounds,
// acceptance, calibration, provenance), each section laid out from the analyses run here
// (report/sections.hpp).
#include <unistd.h>

#include <cstdio>

#include "report/report.hpp"
#include "report/sections.hpp"
#include "app/iso230_4.hpp"
#include "app/options.hpp"
#include "io/measurements.hpp"
#include "io/interrupt.hpp"
#include "io/output.hpp"
#include "io/sha256.hpp"
#include "io/staging.hpp"
#include "tricept/version.hpp"

namespace tricept::app {

namespace report_sections {

/// Progress on stderr when it is a terminal.
void progress(int k, int n, const char* what) {
  static const bool tty = isatty(2) != 0;
  if (tty) std::fprintf(stderr, "\rreport: [%d/%d] %-40s", k, n, what);
  if (tty && k == n) std::fprintf(stderr, "\r%70s\r", "");
}

}  // namespace report_sections

using namespace report_sections;

/// The command line as the provenance prints it: a PostgreSQL URI's password (`--history
/// postgresql://user:PASSWORD@...`) as ***.
std::string without_passwords(std::string text) {
  for (std::size_t k = text.find("postgres"); k != std::string::npos; k = text.find("postgres", k + 1)) {
    const std::size_t end = std::min(text.find_first_of(" \t'\"", k), text.size());
    const std::string uri = redacted_database(text.substr(k, end - k));
    text.replace(k, end - k, uri);
  }
  return text;
}

Result report(const Config& config, const ReportOptions& o) {
  Result result;
  if (o.out.empty()) throw UsageError("report: --out REPORT.html is required");
  if (o.mc_trials < 1000) throw UsageError(format("report: --mc-trials %ld: at least 1000", o.mc_trials));
  check_bounds("--mc-trials", static_cast<double>(o.mc_trials), bounds::report_mc_trials);
  check_bounds("--certify-tol", o.certify_tolerance, bounds::certify_tolerance);
  check_bounds("--tolerance", o.tolerance_um, bounds::path_tolerance);
  check_bounds("--spec-ap", o.spec_ap_um, bounds::iso_spec);
  check_bounds("--spec-rp", o.spec_rp_um, bounds::iso_spec);
  std::string chromium;
  if (!o.pdf.empty()) {
    chromium = html::find_chromium();
    if (chromium.empty())
      throw UsageError("report: --pdf needs Chromium, which is not on PATH (Debian: apt-get install chromium); nothing was written");
  }
  // A cube the machine cannot cover is refused before anything is written, as by every command
  // that covers it (a report on it headlined extrapolated values, issue 59).
  if (config.cube) require_cube_in_workspace(config, "report");
  (void)parse_230(o.iso230_2, o.spec_230);  // bad --iso230-2 or --spec-230: refused before any work
  check_bounds("--ballbar-radius", o.ballbar_radius, bounds::iso230_4_radius);
  check_bounds("--instrument-uncertainty", o.instrument_uncertainty_um, bounds::instrument_um);
  check_member("--decision", o.decision, members::iso_decisions);
  if (!o.iso230_4.empty()) (void)ballbar_from_csv(read_csv_file(o.iso230_4, {"direction"}), LengthUnit::um);  // a bad file: likewise
  const ordered_json calibration = o.calibration.empty() ? ordered_json() : read_calibration(o.calibration);
  // The history read before any work: a database that does not read is refused first. Its spec:
  // --tolerance's U = 2 sqrt(lambda_max), as the summary judges it.
  std::optional<HistoryTrend> trend;
  if (!o.history.empty()) {
    if (o.machine.empty()) throw UsageError("report: --history: give --machine ID, the machine whose history to report");
    trend = trend_of(o.machine, HistoryDb::open(o.history, false)->list(o.machine, false, true), 0.01, o.tolerance_um / 2.0);
  }
  const int steps = 9 + (o.certify ? 1 : 0) + (o.calibration.empty() ? 0 : 1) + (config.stiffness ? 1 : 0) + (trend ? 1 : 0);
  int step = 0;
  std::vector<Section> sections;
  const auto add = [&](const char* what, Section s) {
    throw_if_cancelled(o.cancel);
    progress(++step, steps, what);
    sections.push_back(std::move(s));
  };
  Facts facts;
  add("the machine", guarded("machine", "The machine and its inputs", [&] { return machine_section(config); }));
  add("points", guarded("points", "The uncertainty at the cube's centre and corners", [&] { return points_section(config); }));
  add("workspace", guarded("workspace", "The workspace", [&] { return workspace_section(config); }));
  add("sweep", guarded("sweep", "The sweep: the extremes of U_y over the cube", [&] { return sweep_section(config, o.cancel); }));
  std::optional<BudgetSummary> budget;
  try {
    if (config.cube) budget = budget_summary(config);
  } catch (const KinematicsError&) {
  }
  add("maps", guarded("maps", "Maps", [&] { return maps_section(config, budget ? &*budget : nullptr, facts, o.cancel); }));
  add("budget", guarded("budget", "The budget over the cube", [&] {
        if (!budget) return budget_section(config, budget_summary(config), facts);
        return budget_section(config, *budget, facts);
      }));
  add("Monte Carlo", guarded("mc", "Monte Carlo validation", [&] { return mc_section(config, o.mc_trials, facts, o.cancel); }));
  if (o.certify)
    add("certify", guarded("certify", "Certified bounds", [&] { return certify_section(config, o.certify_tolerance, facts, o.cancel); }));
  if (config.stiffness)
    add("stiffness", guarded("stiffness", "Stiffness under load", [&] { return stiffness_section(config, facts, o.cancel); }));
  add("acceptance", guarded("acceptance", "Acceptance: ISO 9283, ISO 230-2 and ISO 230-4", [&] { return acceptance_section(config, o.iso9283, o.spec_ap_um, o.spec_rp_um, o.instrument_uncertainty_um, o.decision, o.iso230_2, o.spec_230, o.iso230_4, o.ballbar_radius, facts, o.cancel); }));
  if (!o.calibration.empty())
    add("calibration", guarded("calibration", "Calibration", [&] { return calibration_section(calibration); }));
  if (trend)
    add("history", guarded("history", "The machine's history", [&] { return history_section(*trend, redacted_database(o.history), o.tolerance_um / 2.0); }));
  add("provenance", guarded("provenance", "Provenance", [&] { return provenance_section(config, without_passwords(o.invocation)); }));
  // Numbered as they stand (no gap where a section is left out), the summary first.
  for (std::size_t i = 0; i < sections.size(); ++i) sections[i].title = std::to_string(i + 1) + ". " + sections[i].title;
  sections.insert(sections.begin(), guarded("summary", "Summary", [&] { return summary_section(config, facts, o.tolerance_um); }));

  const std::string page = html::page(config.source, sections);
  throw_if_cancelled(o.cancel);
  if (!o.summary_page.empty()) {
    // The buyer's page: the summary's verdicts, the machine in a line, the cube, and what
    // produced them; the whole report beside it for every number's source.
    html::Section what{"machine", "The machine and its test", "", ""};
    const Geometry<double>& g = config.model.geometry;
    std::string items;
    const auto item = [&items](const std::string& k, const std::string& v) { items += "<li>" + k + ": " + v + "</li>"; };
    item("config", escape(config.source));
    item("config SHA-256", "<code data-k=\"buyer-sha256\">" + sha256_hex(config.text) + "</code>");
    item("rod strokes", format("%g to %g mm", g.stroke_min, g.stroke_max));
    if (config.cube)
      item("cube judged", format("centre (%g, %g, %g) mm, side %g mm", config.cube->center[0], config.cube->center[1],
                                 config.cube->center[2], config.cube->side));
    item("inputs", format("%d uncertain inputs (%s)", config.model.size(), escape(input_model_description(config)).c_str()));
    item("produced by", escape(std::string("tricept-unc ") + kVersion + ", " + without_passwords(o.invocation)));
    item("the whole report", escape(o.out));
    what.body = "<ul>" + items + "</ul>";
    what.reading = "Every number above comes from the whole report, whose sections give each one's source.";
    html::Section verdicts = sections.front();
    verdicts.title = "Summary";
    const std::string below = "the sections below give every number's source";
    if (const std::size_t at = verdicts.body.find(below); at != std::string::npos)
      verdicts.body.replace(at, below.size(), "the whole report gives every number's source");
    const std::string one = html::page("Positioning uncertainty: summary for " + config.source,
                                       "The verdicts of the tricept report on this machine, on one page.", {verdicts, what});
    write_file_atomic(o.summary_page, one);
  }
  if (o.pdf.empty()) {
    write_file_atomic(o.out, page);
    return finish(result, kExitOk);
  }
  write_file_atomic(o.out, page);
  html::print_to_pdf(chromium, o.out, o.pdf);
  return finish(result, kExitOk);
}

}  // namespace tricept::app
