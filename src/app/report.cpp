// tricept-unc report --out REPORT.html: one self-contained HTML page of the whole analysis (the
// machine and its inputs, points, workspace, sweep, maps, budget, Monte Carlo, certified bounds,
// calibration, provenance), every number from the other commands' own JSON documents, run here.
#include <unistd.h>

#include <algorithm>
#include <optional>
#include <chrono>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <map>
#include <numbers>
#include <sstream>

#include "app/analyses.hpp"
#include "app/certify.hpp"
#include "app/maps.hpp"
#include "app/mc.hpp"
#include "app/point.hpp"
#include "app/sweep.hpp"
#include "io/config.hpp"
#include "io/errors.hpp"
#include "io/interrupt.hpp"
#include "app/options.hpp"
#include "io/measurements.hpp"
#include "io/output.hpp"
#include "report/html.hpp"
#include "report/page.hpp"
#include "io/sha256.hpp"
#include "io/staging.hpp"
#include "tricept/uncertainty/coverage.hpp"
#include "tricept/kinematics/inverse.hpp"
#include "tricept/version.hpp"

namespace tricept::app {
namespace {

namespace fs = std::filesystem;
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

const char* const kElements[6] = {"Qx,Qx", "Qx,Qy", "Qx,Qz", "Qy,Qy", "Qy,Qz", "Qz,Qz"};
const int kElementRow[6] = {0, 0, 0, 1, 1, 2}, kElementCol[6] = {0, 1, 2, 1, 2, 2};

/// The analyses' results, each with the options the report shows: typed (app/point.hpp, app/mc.hpp)
/// where the analysis has one, else its document.
PointSummary point_summary(const Config& config, const Eigen::Vector3d& Q) {
  PointOptions o;
  o.point = Q;
  return compute(config, o);
}
ordered_json cube_document(const Config& config, bool check) {
  CubeOptions o;
  o.check = check;
  o.json = true;
  return app::cube(config, o).document;
}
ordered_json budget_document(const Config& config) {
  BudgetOptions o;
  o.cube = true;
  o.json = true;
  return app::budget(config, o).document;
}

/// Progress on stderr when it is a terminal.
void progress(int k, int n, const char* what) {
  static const bool tty = isatty(2) != 0;
  if (tty) std::fprintf(stderr, "\rreport: [%d/%d] %-40s", k, n, what);
  if (tty && k == n) std::fprintf(stderr, "\r%70s\r", "");
}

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
};

// ---- 1. The machine ----------------------------------------------------------------------

Section machine_section(const Config& config) {
  const Geometry<double>& g = config.model.geometry;
  Section s;
  s.reading = format("A Tricept machine with %d uncertain inputs; the driven rods' stroke is [%g, %g] mm.", config.model.size(),
                     g.stroke_min, g.stroke_max);
  html::Table geo{"Geometry [mm], fixed frame (base joints) and platform frame (platform joints, tool)",
                  {"", "x", "y", "z"}, {}};
  const auto row = [&](const std::string& name, const Eigen::Vector3d& v) {
    geo.rows.push_back({escape(name), mm3(v[0]), mm3(v[1]), mm3(v[2])});
  };
  for (int i = 0; i < 3; ++i) row(std::string("base joint ") + kRodNames[i], g.base_joints[static_cast<std::size_t>(i)]);
  for (int i = 0; i < 3; ++i) row(std::string("platform joint ") + kRodNames[i], g.platform_joints[static_cast<std::size_t>(i)]);
  row("tool q", g.tool);
  row("central joint", g.central_joint);
  if (has_rod_calibration(g)) {
    row("rod offset [mm]", g.rod_offset);
    geo.rows.push_back({"rod scale [mm/mm]", num(g.rod_scale[0], "%.3e"), num(g.rod_scale[1], "%.3e"), num(g.rod_scale[2], "%.3e")});
  }
  s.body += html::machine_drawing(config.model.geometry, config.cube ? &*config.cube : nullptr) + html::table(geo);
  html::Table in{"Inputs: the distribution of each error, its half-width a (bounded ones), and the standard uncertainty "
                 "u = sqrt(U_x,ii) (eq. 22; type B, GUM 4.3), in the input's unit",
                 {"input", "unit", "distribution", "half-width a", "u"}, {}};
  for (int k = 0; k < config.model.size(); ++k) {
    const std::size_t u = static_cast<std::size_t>(k);
    const bool known = u < config.distributions.size();
    const std::string dist = known ? std::string(to_string(config.distributions[u].distribution)) : "";
    const bool bounded = known && config.distributions[u].distribution != Distribution::normal;
    in.rows.push_back({escape(config.model.inputs[u].name), escape(config.model.inputs[u].unit), escape(dist),
                       bounded ? num(config.distributions[u].scale, "%.4e") : "",
                       cell("input-u-" + std::to_string(k), num(std::sqrt(std::max(config.model.U_x(k, k), 0.0)), "%.4e"))});
  }
  s.body += html::table(in);
  html::Table cor{"Correlated inputs (nonzero off-diagonal elements of U_x)", {"input", "input", "correlation"}, {}};
  for (int i = 0; i < config.model.size(); ++i)
    for (int j = i + 1; j < config.model.size(); ++j)
      if (config.model.U_x(i, j) != 0.0) {
        const double d = std::sqrt(config.model.U_x(i, i) * config.model.U_x(j, j));
        cor.rows.push_back({escape(config.model.inputs[static_cast<std::size_t>(i)].name),
                            escape(config.model.inputs[static_cast<std::size_t>(j)].name),
                            num(d > 0 ? config.model.U_x(i, j) / d : 0.0, "%.4f")});
      }
  s.body += cor.rows.empty() ? "<p>No correlated inputs: U_x is diagonal.</p>" : html::table(cor);
  s.body += "<p>How Monte Carlo draws the inputs: " + escape(input_model_description(config)) + ".</p>";
  return s;
}

// ---- 2. Points ------------------------------------------------------------------------------

Section points_section(const Config& config) {
  const Cube& cube = require_cube(config, "report");
  Section s;
  html::Table t{"At the cube's centre and corners: standard uncertainties u, the largest one sqrt(lambda_max(U_y)) and the "
                "95 % coverage ellipsoid's semi-axes [um]; U = 2 u",
                {"point", "Q [mm]", "u(Qx)", "u(Qy)", "u(Qz)", "U(Qx)", "U(Qy)", "U(Qz)", "sqrt(&lambda;<sub>max</sub>)",
                 "ellipsoid semi-axes", "&kappa;"},
                {}};
  std::vector<std::pair<std::string, Eigen::Vector3d>> points = {{"centre", cube.center}};
  for (int k = 0; k < 8; ++k)
    points.emplace_back(format("corner %c%c%c", k & 1 ? '+' : '-', k & 2 ? '+' : '-', k & 4 ? '+' : '-'), cube.corner(k));
  double worst = 0.0;
  std::string worst_name;
  std::string centre_covariance;
  for (std::size_t p = 0; p < points.size(); ++p) {
    const auto& [name, Q] = points[p];
    std::optional<PointSummary> d;
    try {
      d = point_summary(config, Q);
    } catch (const KinematicsError& e) {
      t.rows.push_back({escape(name), escape(format("(%.3f, %.3f, %.3f)", Q[0], Q[1], Q[2])), "<span class=\"fail\">" + escape(e.what()) + "</span>"});
      continue;
    }
    const std::string key = "point-" + std::to_string(p);
    const Eigen::Vector3d& u = d->standard_uncertainty;
    const Eigen::Vector3d U = d->coverage_factor * u;
    const std::array<double, 3>& axes = d->ellipsoid.semi_axes;
    const double lam = d->ellipsoid.largest_standard_uncertainty;
    if (lam > worst) worst = lam, worst_name = name;
    if (p == 0) {
      html::Table U_y{"U<sub>y</sub> at the centre [mm<sup>2</sup>] (eq. 21)", {"", "Qx", "Qy", "Qz"}, {}};
      for (int i = 0; i < 3; ++i)
        U_y.rows.push_back({kAxisNames[i], cell(format("point-0-U%d0", i), e4(d->covariance(i, 0))),
                            cell(format("point-0-U%d1", i), e4(d->covariance(i, 1))),
                            cell(format("point-0-U%d2", i), e4(d->covariance(i, 2)))});
      centre_covariance = html::table(U_y);
    }
    t.rows.push_back({escape(name), point_text(to_json_vector(d->point)), cell(key + "-u0", um(u[0])), cell(key + "-u1", um(u[1])),
                      cell(key + "-u2", um(u[2])), um(U[0]), um(U[1]), um(U[2]), cell(key + "-lam", um(lam)),
                      um(axes[0]) + ", " + um(axes[1]) + ", " + um(axes[2]), num(d->condition_number, "%.3g")});
  }
  s.reading = worst > 0.0 ? format("Of these nine points the %s is positioned least precisely: sqrt(lambda_max) = %.4f um.",
                                   worst_name.c_str(), 1e3 * worst)
                          : "No point of the cube has a result.";
  s.body = html::table(t) + centre_covariance;
  return s;
}

// ---- 3. The workspace ------------------------------------------------------------------------

Section workspace_section(const Config& config) {
  Section s;
  const ordered_json largest = cube_document(config, false);
  std::string body;
  if (config.cube) {
    const ordered_json check = cube_document(config, true);
    const bool inside = check["inside_workspace"].get<bool>();
    s.reading = inside ? format("The config's cube lies inside the stroke-limited workspace with a worst margin of %.3f mm.",
                                check["margin"].get<double>())
                       : format("The config's cube LEAVES the workspace: a rod passes its stroke by %.3f mm.",
                                -check["margin"].get<double>());
    body += rods_table(check, "The rods over the config's cube: their extreme lengths, where, and the margin to the stroke");
  } else {
    s.reading = "The config has no cube; the largest one is below.";
  }
  body += "<p>The largest axis-aligned cube inside the stroke-limited workspace: centre " + point_text(largest["cube"]["center"]) +
          " mm, side " + cell("cube-largest-side", num(largest["cube"]["side"].get<double>(), "%.3f")) + " mm (worst margin " +
          num(largest["margin"].get<double>(), "%.3f") + " mm).</p>";
  s.body = body + rods_table(largest, "The rods over the largest cube");
  return s;
}

// ---- 4. The sweep ------------------------------------------------------------------------------

/// True for the paper's machine, inputs and cube (its eq. 24 applies).
bool is_papers_config(const Config& config) {
  const Config paper = paper_config();
  const std::optional<CircularDesign> d = closed_form_design(config), p = closed_form_design(paper);
  return d && p && config.cube && paper.cube && config.cube->center == paper.cube->center && config.cube->side == paper.cube->side &&
         config.U_x == paper.U_x && d->base_radius == p->base_radius && d->platform_radius == p->platform_radius &&
         d->stroke_min == p->stroke_min && d->stroke_max == p->stroke_max && d->tool == p->tool;
}

Section sweep_section(const Config& config, const std::atomic<bool>* cancel) {
  require_cube(config, "report");
  SweepAnalysisOptions so;
  so.cancel = cancel;
  const SweepSummary d = compute(config, so);
  const SweepResult& r = d.result;
  Section s;
  const bool base = d.want_base, direct = d.want_direct;
  // The paper's printed eq. (24) (tests/test_sweep.cpp checks the base method against it).
  const double paper_lo[6] = {0.0000185, -7.0896e-6, -7.3262e-6, 0.0000185, -7.3394e-6, 0.0000038};
  const double paper_hi[6] = {0.0000368, 7.0896e-6, 7.2188e-6, 0.0000370, 7.3394e-6, 0.0000138};
  const bool paper = base && is_papers_config(config);
  std::vector<std::string> head = {"U<sub>y</sub> element"};
  if (direct) head.insert(head.end(), {"direct: min", "direct: max", "min at Q [mm]", "max at Q [mm]"});
  if (base) head.insert(head.end(), {"base (eq. 24): min", "base: max"});
  if (paper) head.insert(head.end(), {"paper's eq. (24): min", "max"});
  html::Table t{"The extremes of U_y [mm<sup>2</sup>] over the cube along rays of fixed (alpha, beta): the direct method's true "
                "range and the paper's base-matrix method's enclosure",
                head, {}};
  for (int e = 0; e < 6; ++e) {
    std::vector<std::string> row = {kElements[e]};
    const int k = kElementRow[e], l = kElementCol[e];
    if (direct) {
      row.push_back(cell(format("sweep-direct-min-%d%d", k, l), e4(d.direct_lo(k, l))));
      row.push_back(cell(format("sweep-direct-max-%d%d", k, l), e4(d.direct_hi(k, l))));
      row.push_back(point_text(to_json_vector(r.min[static_cast<std::size_t>(kDirectOffset + e)].point)));
      row.push_back(point_text(to_json_vector(r.max[static_cast<std::size_t>(kDirectOffset + e)].point)));
    }
    if (base) {
      row.push_back(cell(format("sweep-base-min-%d%d", k, l), e4(d.base_lo(k, l))));
      row.push_back(cell(format("sweep-base-max-%d%d", k, l), e4(d.base_hi(k, l))));
    }
    if (paper) {
      row.push_back(e4(paper_lo[e]));
      row.push_back(e4(paper_hi[e]));
    }
    t.rows.push_back(row);
  }
  const Eigen::Matrix3d &lo = direct ? d.direct_lo : d.base_lo, &hi = direct ? d.direct_hi : d.base_hi;
  const auto u = [](double variance) { return 1e3 * std::sqrt(std::max(variance, 0.0)); };  // [um]
  s.reading = format("Over the cube u(Qx) lies in [%.4f, %.4f] um, u(Qy) in [%.4f, %.4f] um and u(Qz) in [%.4f, %.4f] um (%s method).",
                     u(lo(0, 0)), u(hi(0, 0)), u(lo(1, 1)), u(hi(1, 1)), u(lo(2, 2)), u(hi(2, 2)), direct ? "direct" : "base");
  s.body = html::table(t) + format("<p>%ld rays of a %dx%d grid over (alpha, beta) cross the cube; %ld ray analyses, %ld evaluations "
                                   "(%s).%s</p>",
                                   r.grid_rays, d.grid, d.grid, r.rays, r.evaluations,
                                   d.model.closed_form ? "closed form (eq. 20)" : "autodiff of the full model",
                                   paper ? " The paper prints its eq. (24) to two or three significant digits on the diagonal "
                                           "and five off it; the base method reproduces every printed value."
                                         : "");
  return s;
}

/// The input that dominates a coordinate's variance at the most points of the cube (the first of
/// equals), from the rows of a `budget --cube` document's coordinate.
std::size_t dominant_input(const ordered_json& rows) {
  std::size_t best = 0;
  for (std::size_t i = 0; i < rows.size(); ++i)
    if (rows[i]["dominant_fraction"].get<double>() > rows[best]["dominant_fraction"].get<double>()) best = i;
  return best;
}

// ---- 5. Maps ---------------------------------------------------------------------------------

/// A number as the maps' CSV files print it (%.10g): the report lays out what `maps` writes.
double as_printed(double v) { return std::strtod(format("%.10g", v).c_str(), nullptr); }

Section maps_section(const Config& config, const ordered_json& budget, Facts& facts, const std::atomic<bool>* cancel) {
  require_cube(config, "report");
  // The maps command's computation, in memory (app/maps.hpp): the same numbers its files hold.
  MapsOptions mo;
  mo.cancel = cancel;
  mo.no_plots = true;
  mo.face_grid = 25;
  mo.grid = 32;
  MapsComputation maps = maps_prepare(config, mo);
  maps_compute(config, mo, maps);
  Section s;
  std::map<std::string, std::vector<std::array<double, 3>>> by_face;
  const char* const face_names[6] = {"x-", "x+", "y-", "y+", "z-", "z+"};
  const FaceSummary extremes = face_extremes(maps.faces);
  for (int f = 0; f < 6; ++f) {
    const auto [u, v] = FaceGrid::face_axes(f);
    for (std::size_t k = 0; k < maps.faces.point[f].size(); ++k)
      if (maps.faces.valid[f][k])
        by_face[face_names[f]].push_back(
            {as_printed(maps.faces.point[f][k][u]), as_printed(maps.faces.point[f][k][v]), 1e3 * maps.faces.value[f][k]});
  }
  facts.faces_max_mm = 1e-3 * extremes.hi;
  facts.faces_max_at = extremes.at_max;
  s.reading = format("On the cube's faces sqrt(lambda_max(U_y)) ranges from %.4f to %.4f um, largest at Q = %s mm.", extremes.lo,
                     extremes.hi, point_text(to_json_vector(extremes.at_max)).c_str());
  const char* axis = "xyz";
  std::string figs;
  for (const char* face : face_names) {
    html::HeatMap m = grid_map(by_face[face]);
    const int k = face[0] - 'x';
    const int a = k == 0 ? 1 : 0, b = k == 2 ? 1 : 2;
    m.title = std::string("face ") + face + " (" + axis[k] + " = " + (face[1] == '-' ? "min" : "max") + ")";
    m.u_label = std::string(1, axis[a]) + " [mm]";
    m.v_label = std::string(1, axis[b]) + " [mm]";
    m.unit = "sqrt(lambda_max) [um]";
    figs += html::svg_heatmap(m);
  }
  s.body = "<div class=\"figs\">" + figs + "</div><p class=\"caption\">The largest standard uncertainty sqrt(lambda_max(U_y)) [um] "
           "on the six faces of the cube.</p>";
  // The paper's influence maps (its Figures 3-10) of the input that dominates each variance, where
  // the maps have the base matrices (the closed form); else each variance's largest value along
  // each ray, all inputs together.
  std::string infl;
  bool by_input = false;
  constexpr int kDiagonalElement[3] = {0, 3, 5};  // U_y[k,k] in kUyElements' order
  for (int k = 0; k < 3; ++k) {
    std::vector<std::array<double, 3>> pts;
    std::string title;
    if (budget.contains("budget")) {
      const ordered_json& rows = budget["budget"][k]["inputs"];
      const std::string name = rows[dominant_input(rows)]["input"].get<std::string>();
      const int function = base_map_function(maps, name, kDiagonalElement[k]);
      int index = -1;
      for (int i = 0; i < config.model.size(); ++i)
        if (config.model.inputs[static_cast<std::size_t>(i)].name == name) index = i;
      if (function >= 0 && index >= 0) {
        // A base matrix's map is A E A^T for a unit E (mm^2/mm^2): times the input's variance, its
        // contribution to the variance [mm^2].
        for (const RayMapPoint& p : ray_map_max(maps, function))
          pts.push_back({as_printed(p.alpha_deg), as_printed(p.beta_deg), p.value * config.model.U_x(index, index)});
        title = "u(" + std::string(kAxisNames[k]) + ")^2 from " + name + ", max over each ray";
        by_input = true;
      }
    }
    if (pts.empty()) {
      for (const RayMapPoint& p : ray_map_max(maps, kDirectOffset + kDiagonalElement[k]))
        pts.push_back({as_printed(p.alpha_deg), as_printed(p.beta_deg), p.value});
      title = "u(" + std::string(kAxisNames[k]) + ")^2, max over each ray";
    }
    html::HeatMap m = grid_map(pts);
    m.title = title;
    m.u_label = "alpha [deg]";
    m.v_label = "beta [deg]";
    m.unit = by_input ? "contribution [um^2]" : "variance [um^2]";
    m.scale = 1e6;
    infl += html::svg_heatmap(m);
  }
  if (!infl.empty())
    s.body += "<div class=\"figs\">" + infl + "</div><p class=\"caption\">" +
              (by_input ? "Influence maps (the paper's Figures 3-10): for each coordinate, the contribution of the input that "
                          "dominates its variance most often over the cube (section budget), the largest along each ray of fixed "
                          "(alpha, beta)."
                        : "For each coordinate, the largest variance along each ray of fixed (alpha, beta), all inputs together "
                          "(the full model's maps have no per-input base matrices; the budget below says which inputs dominate).") +
              "</p>";
  return s;
}

// ---- 6. The budget -----------------------------------------------------------------------------

Section budget_section(const Config& config, const ordered_json& d, Facts& facts) {
  require_cube(config, "report");
  Section s;
  std::string figs, reading;
  const bool has_terms = d["budget"][0].contains("terms");
  const std::size_t rows_total = has_terms ? d["budget"][0]["terms"].size() : d["budget"][0]["inputs"].size();
  bool correlated = false;
  if (has_terms)
    for (const auto& t : d["budget"][0]["terms"]) correlated = correlated || t["combination"].size() > 1;
  for (int k = 0; k < 3; ++k) {
    const ordered_json& c = d["budget"][k];
    // The non-negative terms (an uncorrelated input alone, a correlated group by its principal
    // directions): for correlated inputs their own c^2 u^2 are no shares of the variance.
    const ordered_json& rows = c.contains("terms") ? c["terms"] : c["inputs"];
    const char* key = c.contains("terms") ? "name" : "input";
    std::vector<html::RangeBar> bars;
    const ordered_json& top_row = rows[dominant_input(rows)];
    const std::string top = top_row[key].get<std::string>();
    const double top_fraction = top_row["dominant_fraction"].get<double>();
    for (const auto& r : rows) {
      html::RangeBar b;
      b.label = r[key].get<std::string>();
      b.lo = 100 * r["share_min"].get<double>();
      b.hi = 100 * r["share_max"].get<double>();
      const double f = r["dominant_fraction"].get<double>();
      b.note = f > 0 ? format("dominates at %.0f %%", 100 * f) : "";
      if (rows.size() <= 12 || b.hi >= 1.0) bars.push_back(b);
    }
    figs += html::svg_range_bars(bars, "share of u(" + std::string(kAxisNames[k]) + ")^2 [%]", 100.0,
                                 "Budget of " + std::string(kAxisNames[k]) + " over the cube");
    reading += format("%s%s dominates u(%s) at %.0f %% of the grid", k ? "; " : "", top.c_str(), kAxisNames[k], 100 * top_fraction);
    facts.dominant.push_back(format("%s dominates u(%s) on %.0f %% of the cube (%.0f-%.0f %% of its variance)", top.c_str(), kAxisNames[k],
                                    100 * top_fraction, 100 * top_row["share_min"].get<double>(), 100 * top_row["share_max"].get<double>()));
  }
  s.reading = reading + ".";
  s.body = "<div class=\"figs col\">" + figs + "</div><p class=\"caption\">Each input's share of each variance: its range over a " +
           std::to_string(d["grid"].get<int>()) + "<sup>3</sup> grid of the cube (bar), and where it is the largest share." +
           (rows_total > 12 ? " Terms whose share stays below 1 % are left out." : "") +
           (correlated ? " Correlated inputs enter by their groups' principal directions (combinations of the inputs in units of their "
                         "standard uncertainties): every term's share is non-negative and they add up to 100 % at each point." : "") +
           "</p>";
  return s;
}

// ---- 7. Monte Carlo --------------------------------------------------------------------------

Section mc_section(const Config& config, long trials, Facts& facts, const std::atomic<bool>* cancel) {
  require_cube(config, "report");
  McOptions mo;
  mo.cancel = cancel;
  mo.cube = true;
  mo.trials = trials;
  const McSummary d = compute(config, mo);
  Section s;
  html::Table t{format("Monte Carlo (JCGM 101, %ld trials a point, seed 1) through the exact forward kinematics against the GUM "
                       "result: standard uncertainties [um] and the validation of the GUM's 95 %% interval (JCGM 101 section 8)",
                       trials),
                {"point", "u MC (Qx, Qy, Qz)", "u GUM (Qx, Qy, Qz)", "max(d_low, d_high) / delta", "validated"}, {}};
  int passed = 0, total = 0;
  double worst_ratio = 0.0;
  std::string left_out;  // points where drawn machines found no pose (left out of their trials)
  for (const McPoint& p : d.points) {
    if (const long n = p.mc.failed_trials; n > 0)
      left_out += format("%s%s: %ld of %ld", left_out.empty() ? "" : "; ", p.name.c_str(), n, n + p.mc.trials);
    std::string mc, gum, ratio, ok;
    bool all = true;
    for (int k = 0; k < 3; ++k) {
      const GumValidation& v = p.validation[static_cast<std::size_t>(k)];
      mc += (k ? ", " : "") + um(std::sqrt(p.mc.covariance(k, k)));
      gum += (k ? ", " : "") + um(v.u_gum);
      const double r = std::max(v.d_low, v.d_high) / v.delta;
      worst_ratio = std::max(worst_ratio, r);
      ratio += (k ? ", " : "") + num(r, "%.2f");
      all = all && v.passed;
    }
    passed += all ? 1 : 0;
    ++total;
    t.rows.push_back({escape(p.name), mc, gum, ratio, all ? "yes" : "<b>no</b>"});
  }
  facts.mc_passed = passed;
  facts.mc_total = total;
  facts.mc_worst_ratio = worst_ratio;
  facts.mc_input_model = d.input_model;
  s.reading = passed == total
                  ? format("The GUM result is validated at all %d points (every coordinate within the numerical tolerance).", total)
                  : format("The GUM result is validated at %d of the %d points: its 95 %% interval ends differ from Monte Carlo's by "
                           "up to %.1f times the numerical tolerance.",
                           passed, total, worst_ratio);
  s.body = html::table(t) + "<p>Inputs drawn as: " + escape(d.input_model) +
           ". A ratio above 1 means the GUM interval's end differs from Monte Carlo's by more than the tolerance delta "
           "(for rectangular inputs the GUM's normal interval is wider than the true one: JCGM 101's own example).</p>";
  if (!left_out.empty())
    s.body += "<p>Drawn machines that found no pose at a point (their forward kinematics failed) are left out of its trials while "
              "they are at most 0.1 % of them: " + escape(left_out) + ".</p>";
  return s;
}

// ---- 8. Certified bounds ---------------------------------------------------------------------------

Section certify_section(const Config& config, double tolerance, Facts& facts, const std::atomic<bool>* cancel) {
  require_cube(config, "report");
  CertifyAnalysisOptions co;
  co.cancel = cancel;
  co.tolerance = tolerance;
  const CertifySummary d = compute(config, co);
  const CertifyResult& r = d.r;
  Section s;
  html::Table t{"Certified bounds of U_y [mm<sup>2</sup>] over the whole cube (interval branch and bound): no point of the cube lies "
                "beyond a bound; the attained value is reached at the point given",
                {"element", "certified min", "attained min", "gap / range", "certified max", "attained max", "gap / range"}, {}};
  for (std::size_t e = 0; e < 6; ++e) {
    const CertifiedBound &lo = r.min[e], &hi = r.max[e];
    const double range = hi.attained - lo.attained;
    const auto gap = [&](const CertifiedBound& b) { return num(range > 0 ? b.gap / range : 0.0, "%.1e"); };
    t.rows.push_back({escape(kElements[e]), e4(lo.bound), e4(lo.attained), gap(lo), e4(hi.bound), e4(hi.attained), gap(hi)});
  }
  const CertifiedBound& lam = r.largest_uncertainty;
  facts.certified_bound_mm = lam.bound;
  facts.certified_attained_mm = lam.attained;
  facts.certified_at = lam.where;
  s.reading = format("Certified: sqrt(lambda_max(U_y)) <= %.4f um everywhere in the cube (%.4f um attained), %s.", 1e3 * lam.bound,
                     1e3 * lam.attained, d.converged ? "every gap within the tolerance" : "NOT every gap within the tolerance");
  s.body = html::table(t) + format("<p>%ld boxes, tolerance %g of each range, route: %s.</p>", r.boxes, tolerance,
                                   d.closed_form ? "closed form (eq. 20)" : "implicit function theorem of the full model");
  return s;
}

// ---- Summary ------------------------------------------------------------------------------------

/// The conclusion first: the worst standard uncertainty over the cube and U = k u, where, against
/// the tolerance when one is given, what dominates, and the Monte Carlo verdict in words.
Section summary_section(const Config& config, const Facts& f, double tolerance_um) {
  Section s;
  constexpr double k = 2.0;
  std::string items;
  std::optional<double> worst;
  if (f.certified_bound_mm) {
    worst = *f.certified_bound_mm;
    items += format("<li>Worst case over the cube: sqrt(lambda_max(U_y)) is at most <b data-k=\"summary-worst\">%.4f</b> um "
                    "(certified; %.4f um reached at %s mm), so U = %g u is at most <b data-k=\"summary-U\">%.4f</b> um.</li>",
                    1e3 * *f.certified_bound_mm, 1e3 * *f.certified_attained_mm,
                    escape(format("(%.3f, %.3f, %.3f)", (*f.certified_at)[0], (*f.certified_at)[1], (*f.certified_at)[2])).c_str(), k,
                    1e3 * k * *f.certified_bound_mm);
  } else if (f.faces_max_mm) {
    worst = *f.faces_max_mm;
    items += format("<li>Worst case found over the cube: sqrt(lambda_max(U_y)) = <b data-k=\"summary-worst\">%.4f</b> um at %s mm "
                    "(the faces' grid; not certified: <code>--certify</code> proves a bound), so U = %g u = "
                    "<b data-k=\"summary-U\">%.4f</b> um.</li>",
                    1e3 * *f.faces_max_mm,
                    escape(format("(%.3f, %.3f, %.3f)", (*f.faces_max_at)[0], (*f.faces_max_at)[1], (*f.faces_max_at)[2])).c_str(), k,
                    1e3 * k * *f.faces_max_mm);
  }
  std::string verdict;
  if (tolerance_um > 0.0 && worst) {
    const bool pass = 1e3 * k * *worst <= tolerance_um;
    verdict = pass ? "pass" : "fail";
    items += format("<li>Against the tolerance U &le; %g um: <b class=\"%s\" data-k=\"summary-verdict\">%s</b>%s.</li>", tolerance_um,
                    pass ? "pass" : "fail", pass ? "PASS" : "FAIL",
                    pass ? (f.certified_bound_mm ? " everywhere in the cube (certified)" : " at every point evaluated (not certified)")
                         : " (the worst point exceeds it)");
  }
  if (!f.spec_verdict.empty())
    items += format("<li>%s: <b class=\"%s\" data-k=\"summary-spec\">%s</b>.</li>", f.spec_text.c_str(), f.spec_verdict.c_str(),
                    f.spec_verdict == "pass" ? "PASSED" : "FAILED");
  if (!f.spec_230_verdict.empty())
    items += format("<li>%s: <b class=\"%s\" data-k=\"summary-spec-230\">%s</b>.</li>", f.spec_230_text.c_str(),
                    f.spec_230_verdict.c_str(), f.spec_230_verdict == "pass" ? "PASSED" : "FAILED");
  // What each figure measures, side by side (issue 59: a reader compared U with the ellipsoid and
  // AP_P one to one).
  if (worst) {
    const CoverageEllipsoid e = coverage_ellipsoid(Eigen::Matrix3d(Eigen::Matrix3d::Identity() * (*worst * *worst)), 0.95);
    items += format("<li data-k=\"summary-criteria\">What the figures measure: U = k sqrt(lambda_max) = %.4f um is one-dimensional, "
                    "k = %g standard uncertainties along the worst direction at the worst point (what PASS or FAIL above "
                    "judges); the 95 %% coverage ellipsoid there, a three-dimensional region holding 95 %% of the positions, "
                    "reaches <b data-k=\"summary-ellipsoid\">%.4f</b> um along that direction (sqrt(chi2_3(0.95)) = %.3f "
                    "standard uncertainties)%s. Neither is ISO 9283's AP_P, the distance of a machine's mean position from "
                    "the commanded one (a machine's fixed error, predicted over machines built to the config).</li>",
                    1e3 * k * *worst, k, 1e3 * e.semi_axes[0], std::sqrt(e.chi_square),
                    f.iso_ap_mm ? format("; AP_P is predicted up to %.4f um (below)", 1e3 * *f.iso_ap_mm).c_str() : "");
  }
  for (const std::string& d : f.dominant) items += "<li>" + escape(d) + ".</li>";
  if (f.mc_total) {
    items += *f.mc_passed == *f.mc_total
                 ? format("<li>Monte Carlo (JCGM 101) confirms the GUM's 95 %% intervals at all %d points checked: their ends agree "
                          "within the numerical tolerance.</li>",
                          *f.mc_total)
                 : format("<li>Monte Carlo (JCGM 101) does not confirm the GUM's 95 %% intervals at %s of the %d points checked: "
                          "their ends differ from Monte Carlo's by up to %.1f times the numerical tolerance, so the output is not "
                          "normal enough for the GUM's normal interval (inputs drawn as: %s). "
                          "Take the coverage intervals from Monte Carlo (section Monte Carlo validation).</li>",
                          *f.mc_passed == 0 ? "any" : std::to_string(*f.mc_total - *f.mc_passed).c_str(), *f.mc_total,
                          f.mc_worst_ratio, escape(f.mc_input_model).c_str());
  }
  if (f.iso_ap_mm) {
    // RP comes from the per-move inputs alone: without them it is not modelled, not zero.
    const std::string rp = config.repeatability.inputs.empty()
                               ? std::string("RP <b data-k=\"summary-iso-rp\">not modelled</b> (no repeatability inputs in the config: "
                                             "docs/config.md, \"Repeatability\")")
                               : format("RP up to <b data-k=\"summary-iso-rp\">%.4f</b> um", 1e3 * *f.iso_rp_mm);
    items += format("<li>Acceptance: ISO 9283 predicted AP_P up to <b data-k=\"summary-iso-ap\">%.4f</b> um and %s at the test "
                    "cube's poses (section Acceptance)%s.</li>",
                    1e3 * *f.iso_ap_mm, rp.c_str(), f.iso_measured.empty() ? "" : ("; " + escape(f.iso_measured)).c_str());
  }
  s.reading = worst ? format("Worst case sqrt(lambda_max(U_y)) %s %.4f um, U = %.4f um (k = %g)%s.",
                             f.certified_bound_mm ? "at most" : "found", 1e3 * *worst, 1e3 * k * *worst, k,
                             verdict.empty() ? "" : (verdict == "pass" ? ": within the tolerance" : ": over the tolerance"))
                    : "The worst case over the cube could not be computed for this config.";
  s.body = "<ul>" + items + "</ul><p>Config " + escape(config.source) + "; the sections below give every number's source.</p>";
  return s;
}

// ---- Acceptance: ISO 9283 and ISO 230-2 ---------------------------------------------------------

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
  body += html::table(iso230_table(config, io.cube, lines_230, spec_230, facts, cancel));
  s.reading = format("A machine built to the config is predicted at ISO 9283 AP_P up to %.4f um (median, worst pose) and %s%s.",
                     1e3 * *facts.iso_ap_mm,
                     config.repeatability.inputs.empty() ? "RP not modelled (no repeatability inputs in the config)"
                                                         : format("RP up to %.4f um (mean, worst pose)", 1e3 * *facts.iso_rp_mm).c_str(),
                     measured ? ("; " + facts.iso_measured).c_str() : "");
  s.body = body;
  return s;
}

// ---- 9. Calibration ------------------------------------------------------------------------------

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

// ---- 10. Provenance ------------------------------------------------------------------------------

Section provenance_section(const Config& config, const std::string& invocation) {
  const std::string& config_text = config.text;
  Section s;
  const std::time_t now = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  char date[32];
  std::strftime(date, sizeof date, "%Y-%m-%d %H:%M:%S UTC", std::gmtime(&now));
  s.reading = "What produced this report.";
  html::Table t{"", {}, {}};
  t.rows.push_back({"tricept", escape(std::string("tricept-unc ") + kVersion)});
  t.rows.push_back({"date", date});
  t.rows.push_back({"command", "<code>" + escape(invocation) + "</code>"});
  t.rows.push_back({"config", escape(config.source)});
  t.rows.push_back({"config SHA-256", "<code data-k=\"config-sha256\">" + sha256_hex(config_text) + "</code>"});
  s.body = html::table(t) + "<details open><summary>The config</summary><pre>" + escape(config_text) + "</pre></details>";
  return s;
}

}  // namespace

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
  const ordered_json calibration = o.calibration.empty() ? ordered_json() : read_calibration(o.calibration);
  const int steps = 9 + (o.certify ? 1 : 0) + (o.calibration.empty() ? 0 : 1);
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
  ordered_json budget;
  try {
    if (config.cube) budget = budget_document(config);
  } catch (const KinematicsError&) {
  }
  add("maps", guarded("maps", "Maps", [&] { return maps_section(config, budget, facts, o.cancel); }));
  add("budget", guarded("budget", "The budget over the cube", [&] {
        if (budget.is_null()) return budget_section(config, budget_document(config), facts);
        return budget_section(config, budget, facts);
      }));
  add("Monte Carlo", guarded("mc", "Monte Carlo validation", [&] { return mc_section(config, o.mc_trials, facts, o.cancel); }));
  if (o.certify)
    add("certify", guarded("certify", "Certified bounds", [&] { return certify_section(config, o.certify_tolerance, facts, o.cancel); }));
  add("acceptance", guarded("acceptance", "Acceptance: ISO 9283 and ISO 230-2", [&] { return acceptance_section(config, o.iso9283, o.spec_ap_um, o.spec_rp_um, o.iso230_2, o.spec_230, facts, o.cancel); }));
  if (!o.calibration.empty())
    add("calibration", guarded("calibration", "Calibration", [&] { return calibration_section(calibration); }));
  add("provenance", guarded("provenance", "Provenance", [&] { return provenance_section(config, o.invocation); }));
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
    item("produced by", escape(std::string("tricept-unc ") + kVersion + ", " + o.invocation));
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
