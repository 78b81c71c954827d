#pragma once
/// \file
/// The report (`tricept-unc report`), a front over the application layer as the command line and
/// Python are: its sections, one file each here (`NAME_section.cpp`), each running the analyses it
/// shows and laying out their typed results (app/NAME.hpp: PointSummary, SweepSummary, McSummary,
/// CertifySummary, MapsComputation) or, where an analysis has none yet, its document; report.cpp
/// calls them in order and writes the page. Internal to src/report.

#include <atomic>
#include <cstddef>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "app/analyses.hpp"
#include "app/budget.hpp"
#include "app/history.hpp"
#include "io/errors.hpp"
#include "render/html.hpp"
#include "render/page.hpp"

namespace tricept::app::report_sections {

using nlohmann::ordered_json;
using html::escape;
using html::num;
using html::Section;
using html::cell;
using html::e4;
using html::mm3;
using html::point_text;
using html::um;
using html::section_html;
using html::rods_table;
using html::grid_map;


inline constexpr const char* kElements[6] = {"Qx,Qx", "Qx,Qy", "Qx,Qz", "Qy,Qy", "Qy,Qz", "Qz,Qz"};
inline constexpr int kElementRow[6] = {0, 0, 0, 1, 1, 2}, kElementCol[6] = {0, 1, 2, 1, 2, 2};

/// What the summary at the top says, gathered as the sections are made (each optional: a section
/// that could not be computed leaves its part out).
struct Facts {
  std::optional<double> faces_max_mm;           ///< the largest sqrt(lambda_max) on the cube's faces' grid
  std::optional<Eigen::Vector3d> faces_max_at;
  std::optional<double> certified_bound_mm, certified_attained_mm;
  std::optional<Eigen::Vector3d> certified_at;
  std::vector<std::string> dominant;            ///< per coordinate: "A0 dominates u(Qx) on 100 % of the cube"
  std::optional<int> mc_passed, mc_total;
  double mc_worst_ratio = 0.0;
  std::string mc_input_model;
  /// ISO 9283 predicted for machines built to the config: the largest median AP_P and mean RP over
  /// P1-P5 [mm]; the measured verdict when cycles were given ("" otherwise).
  std::optional<double> iso_ap_mm, iso_rp_mm;
  std::string iso_measured;
  /// With --spec-ap/--spec-rp: the acceptance verdict ("pass"/"fail") and what it was judged on.
  std::string spec_verdict, spec_text;
  std::string spec_230_verdict, spec_230_text;  ///< ISO 230-2's, as the two above
  /// With a stiffness section: the smallest translational stiffness over the cube [N/mm] and, with
  /// loads, the largest deflection [mm], and where.
  std::optional<double> stiffness_min, deflection_max;
  std::optional<Eigen::Vector3d> stiffness_min_at, deflection_max_at;
};

/// A section made by `fn`, or, where its analysis refuses the config (a point it cannot reach, a
/// cube outside the workspace), the section with the refusal in its place.
template <class Fn>
Section guarded(const std::string& id, const std::string& title, Fn&& fn) {
  try {
    Section s = fn();
    s.id = id;
    s.title = title;
    return s;
  } catch (const KinematicsError& e) {
    return {id, title, "Not computed for this config.", "<p class=\"fail\">" + escape(e.what()) + "</p>"};
  } catch (const ConfigError& e) {
    return {id, title, "Not computed for this config.", "<p class=\"fail\">" + escape(e.what()) + "</p>"};
  }
}

/// Progress on stderr when it is a terminal: "report: [k/n] what".
void progress(int k, int n, const char* what);

// The sections, in the page's order (each in NAME_section.cpp).
Section machine_section(const Config& config);
Section points_section(const Config& config);
Section workspace_section(const Config& config);
Section sweep_section(const Config& config, const std::atomic<bool>* cancel);
/// `budget`: the budget over the cube (null when it could not be made).
Section maps_section(const Config& config, const BudgetSummary* budget, Facts& facts, const std::atomic<bool>* cancel);
Section budget_section(const Config& config, const BudgetSummary& d, Facts& facts);
Section mc_section(const Config& config, long trials, Facts& facts, const std::atomic<bool>* cancel);
Section certify_section(const Config& config, double tolerance, Facts& facts, const std::atomic<bool>* cancel);
/// The conclusion first, from what the other sections gathered in `f`.
Section summary_section(const Config& config, const Facts& f, double tolerance_um);
/// `ballbar`: a measured ISO 230-4 test (its CSV, or ""), of radius `ballbar_radius` [mm] (0: the predicted circle's).
Section acceptance_section(const Config& config, const std::string& cycles, double spec_ap_um, double spec_rp_um,
                           double instrument_uncertainty_um, const std::string& decision, const NamedTexts& lines_230, const NamedNumbers& spec_230, const std::string& ballbar, double ballbar_radius,
                           Facts& facts, const std::atomic<bool>* cancel);
Section calibration_section(const ordered_json& d);
/// The machine's history (`--history DB --machine ID`): its trend laid out (docs/history.md).
Section history_section(const HistoryTrend& t, const std::string& db, double spec_um);
/// With the config's `stiffness` section (and its loads).
Section stiffness_section(const Config& config, Facts& facts, const std::atomic<bool>* cancel);
Section provenance_section(const Config& config, const std::string& invocation);

/// `budget --cube` (BudgetSummary::over_cube set), as budget_section and maps_section lay it out.
BudgetSummary budget_summary(const Config& config);
/// The entry that dominates coordinate k's variance at the most points of the cube (the first of
/// equals), from a count a point of each entry (CubeBalance::dominant, tdominant).
std::size_t dominant_entry(const std::vector<long>& counts);
/// --iso230-2's lines (axis -> file) and --spec-230's limits (figure -> um), checked.
std::pair<std::map<std::string, std::string>, std::map<std::string, double>> parse_230(const NamedTexts& lines_230,
                                                                                      const NamedNumbers& spec_230);
/// The `calibrate --json` document in `path`; UsageError when it cannot be read or is not one.
ordered_json read_calibration(const std::string& path);

}  // namespace tricept::app::report_sections
