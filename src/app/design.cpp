// tricept-unc design: the best machines for a workspace and an accuracy. A quasi-random
// screening of the spec's parameter ranges, then NSGA-II, every design judged by its largest
// inscribed cube and the worst sqrt(lambda_max) and u(Q_z) over the cube it is judged on; the
// Pareto front with a config file for each of its designs (docs/design.md).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <map>
#include <thread>
#include <unistd.h>

#include "app/analyses.hpp"
#include "design/eval.hpp"
#include "design/mpi.hpp"
#include "design/search.hpp"
#include "io/errors.hpp"
#include "io/interrupt.hpp"
#include "io/output.hpp"
#include "render/html.hpp"
#include "render/page.hpp"
#include "io/staging.hpp"
#include "tricept/certify/certify.hpp"

namespace tricept::app {
namespace {

/// A certified re-check of one front design.
struct Recheck {
  std::string status;          ///< "ok", "not_converged", or why certify refused the cube
  double bound = 0.0, attained = 0.0;  ///< sqrt(lambda_max) over the judged cube [mm]
  long boxes = 0;
  double seconds = 0.0;
};

Recheck recheck(const DesignSpec& spec, const DesignRecord& r, double tolerance, const std::atomic<bool>* cancel) {
  Recheck out;
  const Config c = design_config(spec, r.x, format("design %ld", r.id));
  const Cube cube = spec.required_cube ? *spec.required_cube : r.metrics.largest;
  CertifyOptions o;
  o.tolerance = tolerance;
  o.cancel = cancel_flag(cancel);
  const std::optional<CircularDesign> closed = closed_form_design(c);
  // The full model's enclosures are loose (issue 18): a box budget keeps a re-check bounded.
  if (!closed) o.max_boxes = 400'000;
  const CertifyResult cr = closed ? certify_cube(*closed, c.U_x, cube, o) : certify_cube(c.model, cube, o);
  throw_if_cancelled(cancel);
  out.boxes = cr.boxes;
  out.seconds = cr.seconds;
  if (cr.status != Status::ok) {
    out.status = std::string(to_string(cr.status));
  } else if (!cr.in_stroke) {
    out.status = "stroke_not_certified";
  } else {
    out.status = cr.largest_uncertainty.converged ? "ok" : "not_converged";
    out.bound = cr.largest_uncertainty.bound;
    out.attained = cr.largest_uncertainty.attained;
  }
  return out;
}

std::string objective_label(Objective o) {
  switch (o) {
    case Objective::side: return "largest cube side [mm]";
    case Objective::sqrt_lambda_max: return "worst sqrt(lambda_max) [um]";
    case Objective::u_z: return "worst u(Qz) [um]";
    case Objective::stroke: return "stroke [mm]";
    case Objective::tolerance_cost: return "tolerance cost [1]";
    case Objective::cost: return "cost [1]";
    case Objective::min_stiffness: return "smallest translational stiffness [N/um]";
  }
  return "";
}

/// The objective as plotted and tabulated: lengths of uncertainty in um.
double shown(const DesignRecord& r, Objective o) {
  const double v = objective_value(r, o);
  return (o == Objective::sqrt_lambda_max || o == Objective::u_z) ? 1e3 * v : v;
}

/// The front in the plane of the first two objectives: every feasible design grey, the front
/// blue (joined in order of the first objective), the base design as a black ring.
std::string front_svg(const DesignSpec& spec, const std::vector<const DesignRecord*>& feasible,
                      const std::vector<const DesignRecord*>& front, const DesignRecord* base, int color_by) {
  const Objective ox = spec.objectives[0], oy = spec.objectives[1];
  double x0 = INFINITY, x1 = -INFINITY, y0 = INFINITY, y1 = -INFINITY;
  const auto grow = [&](const DesignRecord* r) {
    x0 = std::min(x0, shown(*r, ox));
    x1 = std::max(x1, shown(*r, ox));
    y0 = std::min(y0, shown(*r, oy));
    y1 = std::max(y1, shown(*r, oy));
  };
  // The axes scaled to the front and the base design, widened by half the front's range, so that
  // the front fills the plot (far-off feasible designs squeezed it into a corner: issue 59);
  // the feasible designs beyond are left out and counted in the title.
  for (const DesignRecord* r : front) grow(r);
  if (base && base->feasible()) grow(base);
  if (front.empty())
    for (const DesignRecord* r : feasible) grow(r);
  if (!(x1 >= x0)) { x0 = 0; x1 = 1; y0 = 0; y1 = 1; }
  {
    const double wx = 0.5 * (x1 - x0), wy = 0.5 * (y1 - y0);
    double fx0 = INFINITY, fx1 = -INFINITY, fy0 = INFINITY, fy1 = -INFINITY;
    for (const DesignRecord* r : feasible) {
      fx0 = std::min(fx0, shown(*r, ox)), fx1 = std::max(fx1, shown(*r, ox));
      fy0 = std::min(fy0, shown(*r, oy)), fy1 = std::max(fy1, shown(*r, oy));
    }
    x0 = std::max(x0 - wx, std::min(x0, fx0)), x1 = std::min(x1 + wx, std::max(x1, fx1));
    y0 = std::max(y0 - wy, std::min(y0, fy0)), y1 = std::min(y1 + wy, std::max(y1, fy1));
  }
  const auto inside = [&](const DesignRecord* r) {
    const double x = shown(*r, ox), y = shown(*r, oy);
    return x >= x0 && x <= x1 && y >= y0 && y <= y1;
  };
  const long beyond = std::count_if(feasible.begin(), feasible.end(), [&](const DesignRecord* r) { return !inside(r); });
  const double px = std::max(x1 - x0, 1e-12 + 1e-9 * std::abs(x1)) * 0.06, py = std::max(y1 - y0, 1e-12 + 1e-9 * std::abs(y1)) * 0.06;
  std::string title = format("Pareto front: %zu of %zu feasible designs", front.size(), feasible.size());
  if (beyond > 0) title += format(" (%ld beyond the axes)", beyond);
  if (spec.objectives.size() == 3) title += format(" (label: %s)", objective_label(spec.objectives[2]).c_str());
  // --color-by: every point in viridis by that parameter's value over the feasible designs.
  double v0 = INFINITY, v1 = -INFINITY;
  const std::size_t cb = static_cast<std::size_t>(std::max(color_by, 0));
  if (color_by >= 0) {
    for (const DesignRecord* r : feasible) v0 = std::min(v0, r->x[cb]), v1 = std::max(v1, r->x[cb]);
  }
  const auto colour = [&](const DesignRecord* r, const char* plain) {
    return color_by < 0 ? std::string(plain) : html::viridis(v1 > v0 ? (r->x[cb] - v0) / (v1 - v0) : 0.5);
  };
  // Each axis its own range (two quantities, not a drawing), the colour legend under the plot.
  html::Canvas c(x0 - px, x1 + px, y0 - py, y1 + py, 640, 460, objective_label(ox), objective_label(oy), title, false);
  if (color_by >= 0) c.caption(format("colour: %s from %.4g (dark) to %.4g (yellow)", spec.parameters[cb].path.c_str(), v0, v1));
  for (const DesignRecord* r : feasible)
    if (inside(r)) c.circle(shown(*r, ox), shown(*r, oy), 2.0, colour(r, "#bbbbbb").c_str());
  for (std::size_t k = 1; k < front.size(); ++k)
    c.line(shown(*front[k - 1], ox), shown(*front[k - 1], oy), shown(*front[k], ox), shown(*front[k], oy), "#1f5fbf", 1.0, true);
  for (const DesignRecord* r : front) {
    c.circle(shown(*r, ox), shown(*r, oy), 3.5, colour(r, "#1f5fbf").c_str(), color_by < 0 ? "none" : "#1f5fbf");
    if (spec.objectives.size() == 3) c.text(shown(*r, ox), shown(*r, oy), format(" %.4g", shown(*r, spec.objectives[2])), "start", 9);
  }
  if (base && base->feasible()) {
    c.circle(shown(*base, ox), shown(*base, oy), 6.0, "none", "#000000");
    c.text(shown(*base, ox), shown(*base, oy), "  base", "start", 11);
  }
  std::string svg = c.svg();
  const std::size_t at = svg.find("role=\"img\">");
  svg.insert(at + 11, "<style>svg{font-size:10px;font-family:sans-serif} .t{font-size:12px;font-weight:bold} "
                      ".frame{fill:none;stroke:#444;stroke-width:0.8}</style><rect width=\"100%\" height=\"100%\" fill=\"white\"/>");
  return svg + "\n";
}

nlohmann::ordered_json record_json(const DesignSpec& spec, const DesignRecord& r) {
  nlohmann::ordered_json j;
  j["id"] = r.id;
  j["origin"] = r.origin;
  nlohmann::ordered_json p = nlohmann::ordered_json::object();
  for (std::size_t k = 0; k < spec.parameters.size(); ++k) p[spec.parameters[k].path] = r.x[k];
  j["parameters"] = p;
  nlohmann::ordered_json ob = nlohmann::ordered_json::object();
  for (Objective o : spec.objectives) ob[objective_name(o)] = objective_value(r, o);
  j["objectives"] = ob;
  j["status"] = r.status;
  j["feasible"] = r.feasible();
  j["violation"] = r.violation;
  const DesignMetrics& m = r.metrics;
  j["largest_cube"] = {{"center", to_json_vector(m.largest.center)}, {"side", m.largest.side}};
  j["margin"] = m.margin;
  j["sqrt_lambda_max"] = {{"value", m.largest_sd}, {"at", to_json_vector(m.largest_sd_at)}};
  j["u_z"] = {{"value", m.u_z}, {"at", to_json_vector(m.u_z_at)}};
  j["stroke"] = m.stroke;
  j["tolerance_cost"] = r.cost;
  if (std::any_of(spec.parameters.begin(), spec.parameters.end(), [](const DesignParameter& d) { return d.cost_per_unit > 0.0; }))
    j["geometry_cost"] = r.geometry_cost;
  if (spec.needs_stiffness()) j["min_stiffness"] = {{"value", r.min_stiffness}, {"at", to_json_vector(r.min_stiffness_at)}};
  return j;
}

/// The base design's record and the front designs that dominate it (at least as good in every
/// objective, better in one); null without a base design.
nlohmann::ordered_json base_against_front(const DesignSpec& spec, const DesignRecord* base, const std::vector<const DesignRecord*>& front) {
  nlohmann::ordered_json base_json = nullptr;
  if (base) {
    base_json = record_json(spec, *base);
    nlohmann::ordered_json by = nlohmann::ordered_json::array();
    const std::vector<double> fb = fitness(spec, *base);
    for (const DesignRecord* r : front) {
      const std::vector<double> fr = fitness(spec, *r);
      bool all = true, some = false;
      for (std::size_t k = 0; k < fb.size(); ++k) {
        all = all && fr[k] <= fb[k];
        some = some || fr[k] < fb[k];
      }
      if (all && some) by.push_back(r->id);
    }
    base_json["dominated_by"] = by;
  }
  return base_json;
}

/// The front's document (front.json; --json adds the run's timings): the spec, the front designs
/// with their objectives (and certified bounds), the base design against the front.
nlohmann::ordered_json front_document(const DesignSpec& spec, const DesignEvaluator& ev, const std::vector<const DesignRecord*>& feasible,
                                      const std::map<std::string, long>& statuses, const std::vector<const DesignRecord*>& front,
                                      const std::vector<Recheck>& checks, const nlohmann::ordered_json& base_json, bool certify) {
  nlohmann::ordered_json doc;
  doc["command"] = "design";
  doc["spec"] = spec.source;
  doc["base"] = spec.base_source;
  doc["seed"] = spec.seed;
  nlohmann::ordered_json objs = nlohmann::ordered_json::array();
  for (Objective ob : spec.objectives)
    objs.push_back({{"name", objective_name(ob)}, {"sense", objective_maximised(ob) ? "max" : "min"}, {"unit", objective_unit(ob)}});
  doc["objectives"] = objs;
  nlohmann::ordered_json params = nlohmann::ordered_json::array();
  for (const DesignParameter& p : spec.parameters) params.push_back({{"path", p.path}, {"lower", p.lower}, {"upper", p.upper}});
  doc["parameters"] = params;
  nlohmann::ordered_json cons = nlohmann::ordered_json::object();
  if (spec.required_cube) cons["cube"] = {{"center", to_json_vector(spec.required_cube->center)}, {"side", spec.required_cube->side}};
  if (spec.min_side) cons["min_side"] = *spec.min_side;
  if (spec.max_sqrt_lambda_max) cons["max_sqrt_lambda_max"] = *spec.max_sqrt_lambda_max;
  if (spec.max_u_z) cons["max_u_z"] = *spec.max_u_z;
  if (spec.min_stiffness) cons["min_stiffness"] = *spec.min_stiffness;
  cons["min_stroke_margin"] = spec.min_stroke_margin;
  doc["constraints"] = cons;
  doc["search"] = {{"screening", spec.screening}, {"sampling", spec.sampling}, {"population", spec.population},
                   {"generations", spec.generations}, {"grid", spec.grid}};
  doc["designs"] = static_cast<long>(ev.records().size());
  doc["feasible"] = static_cast<long>(feasible.size());
  doc["statuses"] = statuses;
  nlohmann::ordered_json fj = nlohmann::ordered_json::array();
  for (std::size_t k = 0; k < front.size(); ++k) {
    nlohmann::ordered_json j = record_json(spec, *front[k]);
    j["config"] = format("front-%ld.yaml", front[k]->id);
    if (certify) {
      const Recheck& c = checks[k];
      j["certified_sqrt_lambda_max"] = {{"status", c.status}, {"bound", c.bound}, {"attained", c.attained},
                                        {"boxes", c.boxes}, {"seconds", c.seconds}};
    }
    fj.push_back(j);
  }
  doc["front"] = fj;
  doc["base_design"] = base_json;

  return doc;
}

/// A front design's config: the spec's base with the design's values and the cube it was judged
/// on as its workspace.cube, with a comment naming it and its objectives.
std::string front_config_text(const DesignSpec& spec, const DesignRecord& rec) {
  const DesignRecord* r = &rec;
  std::string comment = format("tricept-unc design: front design %ld of %s (%s)\n", r->id, spec.source.c_str(), r->origin.c_str());
  for (Objective ob : spec.objectives) comment += format("%s = %.10g %s\n", objective_name(ob), objective_value(*r, ob), objective_unit(ob));
  comment += spec.required_cube ? "workspace.cube is the spec's required cube, the cube it was judged on\n"
                                : "workspace.cube is the design's largest inscribed cube, the cube it was judged on\n";
  std::string text = design_config_text(spec, r->x, comment);
  // The judged cube as the config's cube, so that `sweep`, `certify` and `report` judge the same.
  const Cube& c = spec.required_cube ? *spec.required_cube : r->metrics.largest;
  const std::string cube_line = "workspace:\n  cube: {center: [" + exact_number(c.center[0]) + ", " + exact_number(c.center[1]) +
                                ", " + exact_number(c.center[2]) + "], side: " + exact_number(c.side) + "}\n";
  const std::size_t w = text.find("\nworkspace:");
  if (w != std::string::npos) {
    std::size_t end = text.find("\n", w + 1);
    while (end != std::string::npos && end + 1 < text.size() && (text[end + 1] == ' ' || text[end + 1] == '\t'))
      end = text.find("\n", end + 1);
    text = text.substr(0, w + 1) + text.substr(end == std::string::npos ? text.size() : end + 1);
  }
  text += cube_line;
  (void)parse_config(text, format("front-%ld.yaml", r->id));  // a front config always loads
  return text;
}

/// The front design nearest the ideal point (each objective scaled to [0, 1] over the front).
const DesignRecord* knee(const DesignSpec& spec, const std::vector<const DesignRecord*>& front) {
  if (front.empty()) return nullptr;
  const std::size_t m = spec.objectives.size();
  std::vector<double> lo(m, INFINITY), hi(m, -INFINITY);
  for (const DesignRecord* r : front) {
    const std::vector<double> f = fitness(spec, *r);
    for (std::size_t k = 0; k < m; ++k) lo[k] = std::min(lo[k], f[k]), hi[k] = std::max(hi[k], f[k]);
  }
  const DesignRecord* best = front.front();
  double best_d = INFINITY;
  for (const DesignRecord* r : front) {
    const std::vector<double> f = fitness(spec, *r);
    double d = 0.0;
    for (std::size_t k = 0; k < m; ++k) {
      const double t = hi[k] > lo[k] ? (f[k] - lo[k]) / (hi[k] - lo[k]) : 0.0;
      d += t * t;
    }
    if (d < best_d) best_d = d, best = r;
  }
  return best;
}

/// report.html: the run, the front, the chosen design against the base design, the costs, and
/// what the judgement leaves out.
std::string design_report(const DesignSpec& spec, const nlohmann::ordered_json& doc, const std::vector<const DesignRecord*>& feasible,
                          const std::vector<const DesignRecord*>& front, const DesignRecord* base, const DesignRecord* chosen,
                          const std::string& svg, const std::string& run_line) {
  using html::escape;
  using html::num;
  std::vector<html::Section> sections;
  // 1. The run and its constraints.
  {
    html::Section s{"run", "1. The run", "", ""};
    std::string rejected;
    if (doc.contains("rejected_by"))
      for (const auto& [name, n] : doc["rejected_by"].items()) rejected += format("%s%s %ld", rejected.empty() ? "" : ", ", name.c_str(), n.get<long>());
    s.reading = escape(run_line);
    s.body = "<ul>";
    for (const DesignParameter& p : spec.parameters) s.body += format("<li>%s in [%g, %g]</li>", escape(p.path).c_str(), p.lower, p.upper);
    if (spec.required_cube)
      s.body += format("<li>required cube: centre (%g, %g, %g) mm, side %g mm</li>", spec.required_cube->center[0],
                       spec.required_cube->center[1], spec.required_cube->center[2], spec.required_cube->side);
    if (spec.min_side) s.body += format("<li>min_side %g mm</li>", *spec.min_side);
    if (spec.max_sqrt_lambda_max) s.body += format("<li>max_sqrt_lambda_max %g um</li>", 1e3 * *spec.max_sqrt_lambda_max);
    if (spec.max_u_z) s.body += format("<li>max_u_z %g um</li>", 1e3 * *spec.max_u_z);
    if (spec.min_stiffness) s.body += format("<li>min_stiffness %g N/um</li>", *spec.min_stiffness);
    if (spec.min_stroke_margin > 0.0) s.body += format("<li>min_stroke_margin %g mm</li>", spec.min_stroke_margin);
    s.body += format("<li>%zu feasible designs, %zu on the front; rejected by: %s</li></ul>", feasible.size(), front.size(),
                     rejected.empty() ? "none" : escape(rejected).c_str());
    sections.push_back(s);
  }
  // 2. The front.
  {
    html::Section s{"front", "2. The Pareto front", format("%zu designs on the front of its objectives.", front.size()), svg};
    html::Table t{"The front, in order of the first objective (all of them; front.csv holds the same)", {"id"}, {}};
    for (Objective ob : spec.objectives) t.head.push_back(objective_label(ob));
    for (const DesignParameter& p : spec.parameters) t.head.push_back(p.path);
    for (const DesignRecord* r : front) {
      std::vector<std::string> row = {std::to_string(r->id) + (r == chosen ? " (chosen)" : "")};
      for (Objective ob : spec.objectives) row.push_back(num(shown(*r, ob), "%.6g"));
      for (double x : r->x) row.push_back(num(x, "%.6g"));
      t.rows.push_back(row);
    }
    s.body += html::table(t);
    sections.push_back(s);
  }
  // 3. The chosen design against the base design.
  if (chosen) {
    html::Section s{"chosen", "3. The chosen design against the base design", "", ""};
    const auto col = [&](const DesignRecord* r, std::vector<std::vector<std::string>>& rows) {
      std::size_t i = 0;
      const auto put = [&](const std::string& what, const std::string& v) {
        if (i >= rows.size()) rows.push_back({what});
        rows[i++].push_back(v);
      };
      for (std::size_t k = 0; k < spec.parameters.size(); ++k) put(spec.parameters[k].path, r ? num(r->x[k], "%.6g") : "-");
      for (Objective ob : spec.objectives) put(objective_label(ob), r && r->feasible() ? num(shown(*r, ob), "%.6g") : "-");
      put("worst sqrt(lambda_max) [um]", r && r->metrics.judged_accuracy ? num(1e3 * r->metrics.largest_sd, "%.4f") : "-");
      put("largest cube side [mm]", r && r->metrics.largest.side > 0 ? num(r->metrics.largest.side, "%.3f") : "-");
      put("tolerance cost [1]", r ? num(r->cost, "%.4f") : "-");
      put("status", r ? (r->feasible() ? std::string("feasible") : "infeasible: " + violated_constraints(spec, *r)) : "-");
    };
    std::vector<std::vector<std::string>> rows;
    col(chosen, rows);
    col(base, rows);
    const bool by_choice = doc.contains("chosen") && doc["chosen"]["by"] == "--choose";
    s.reading = format("Design %ld (%s) against the base design (%s).", chosen->id,
                       by_choice ? "chosen with --choose" : "the front's knee: nearest the ideal point, each objective scaled to the front",
                       base ? (base->feasible() ? "feasible" : "infeasible") : "outside the parameter ranges");
    html::Table t{"Parameters, objectives and costs", {"", format("design %ld", chosen->id), "base design"}, rows};
    s.body = html::table(t);
    sections.push_back(s);
  }
  // 4. What the judgement leaves out.
  {
    html::Section s{"assumptions", format("%zu. Assumptions left out", sections.size() + 1), "What a design's numbers do not include.", ""};
    s.body = "<ul>"
             "<li>The accuracy is the first-order (GUM) propagation of the base config's inputs at each design's nominal "
             "geometry; Monte Carlo validates it for the chosen design only when run on its config (front-ID.yaml).</li>"
             "<li>No deflection under load: the machine's stiffness, the cutting force and its own weight are not modelled.</li>"
             "<li>Temperatures: only the thermal inputs the base config lists.</li>";
    s.body += spec.base.model.geometry.joint_limits.any()
                  ? "<li>Joint limits: the base config's, for every design (docs/config.md).</li>"
                  : "<li>Joint limits: none stated in the base config, so the strokes alone bound each workspace; small "
                    "platforms and steeply tilted rods are not penalised (machine.joint_limits).</li>";
    bool graded = false;
    for (const DesignParameter& p : spec.parameters) graded = graded || !p.grades.empty();
    s.body += graded ? "<li>Tolerance cost: the spec's prices by grade, and 1/u for the other inputs.</li>"
                     : "<li>Tolerance cost: 1/u per input (a proxy for a grade's price; costs: gives prices by grade).</li>";
    s.body += "<li>Collisions between rods, and the joints' own axes, are not checked.</li></ul>";
    sections.push_back(s);
  }
  return html::page("tricept design: " + spec.source,
                    "Design exploration of " + escape(spec.source) + " (base config " + escape(spec.base_source) +
                        "); lengths in mm, uncertainties in um.",
                    sections);
}

/// front.csv, front.json, front.svg and a config for each front design into `folder`: all or none.
void write_front_files(const std::string& folder, const DesignSpec& spec, const nlohmann::ordered_json& doc,
                       const std::vector<const DesignRecord*>& feasible, const std::vector<const DesignRecord*>& front,
                       const DesignRecord* base, int color_by, const std::string& report_html) {
  StagingDir out(folder);
  if (!report_html.empty()) out.write("report.html", report_html);
  std::string csv = csv_header(spec, false) + "\n";
  for (const DesignRecord* r : front) csv += csv_row(spec, *r, false) + "\n";
  out.write("front.csv", csv);
  out.write("front.json", doc.dump(2) + "\n");
  out.write("front.svg", front_svg(spec, feasible, front, base, color_by));
  for (const DesignRecord* r : front) out.write(format("front-%ld.yaml", r->id), front_config_text(spec, *r));
  out.commit();
}

/// design's table: the run, the front's objectives (and certified bounds), the base design, the files.
std::string design_text(const DesignSpec& spec, const DesignOptions& o, const DesignEvaluator& ev,
                        const std::vector<const DesignRecord*>& feasible, const std::vector<const DesignRecord*>& front,
                        const std::vector<Recheck>& checks, const DesignRecord* base, const nlohmann::ordered_json& base_json,
                        double seconds, int ranks) {
  const double computed_seconds = ev.compute_seconds();
  const int threads = o.threads > 0 ? o.threads : std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  std::string s = format("Design exploration of %s: %zu designs (%ld computed, %ld from the checkpoint), %zu feasible, "
                         "front of %zu; %.1f s (%.1f designs/s) on %s\n",
                         spec.source.c_str(), ev.records().size(), ev.computed(), ev.reused(), feasible.size(), front.size(),
                         seconds, computed_seconds > 0 ? static_cast<double>(ev.computed()) / computed_seconds : 0.0,
                         ranks > 1 ? format("%d MPI ranks (rank 0 the search, %d evaluating on %s each)", ranks, ranks - 1,
                                            o.threads > 0 ? format("%d threads", o.threads).c_str() : "all their cores")
                                         .c_str()
                                   : format("%d thread%s", threads, threads == 1 ? "" : "s").c_str());
  // The rows: `--top` front designs spread evenly along the front (both ends), or all.
  std::vector<std::size_t> rows;
  const std::size_t F = front.size(), top = static_cast<std::size_t>(o.top);
  for (std::size_t k = 0; k < F; ++k) rows.push_back(k);
  if (top > 0 && top < F) {
    rows.clear();
    for (std::size_t k = 0; k < top; ++k) {
      const std::size_t i = top == 1 ? 0 : static_cast<std::size_t>(std::llround(static_cast<double>(k) * (F - 1) / (top - 1)));
      if (rows.empty() || rows.back() != i) rows.push_back(i);
    }
  }
  s += format("%6s", "id");
  for (Objective ob : spec.objectives) s += format(" %28s", objective_label(ob).c_str());
  if (o.certify) s += format(" %24s", "certified sqrt(l_max) [um]");
  std::vector<int> widths;
  for (const DesignParameter& p : spec.parameters) {
    widths.push_back(std::max(12, static_cast<int>(p.path.size())));
    s += format(" %*s", widths.back(), p.path.c_str());
  }
  s += "\n";
  for (std::size_t k : rows) {
    s += format("%6ld", front[k]->id);
    for (Objective ob : spec.objectives) s += format(" %28.6g", shown(*front[k], ob));
    if (o.certify)
      s += checks[k].status == "ok" || checks[k].status == "not_converged"
               ? format(" %24s", format("<= %.6g%s", 1e3 * checks[k].bound, checks[k].status == "ok" ? "" : " (open)").c_str())
               : format(" %24s", checks[k].status.c_str());
    for (std::size_t p = 0; p < spec.parameters.size(); ++p) s += format(" %*.6g", widths[p], front[k]->x[p]);
    s += "\n";
  }
  if (rows.size() < F)
    s += format("(%zu of the front's %zu designs, spread evenly along it; all in front.csv; --top 0 lists them all)\n", rows.size(), F);
  if (base_json.is_object())
    s += format("base design (id %ld): %s, dominated by %zu front designs\n", base->id, base->feasible() ? "feasible" : "infeasible",
                base_json["dominated_by"].size());
  s += format("files: %s/{designs.csv, front.csv, front.json, front.svg, front-ID.yaml}\n", o.out.c_str());
  return s;
}

/// The search: the base design, the screening, then NSGA-II's generations, each batch through
/// `ev` (checkpointed); `stage` names the one running (the progress line).
void search_designs(const DesignSpec& spec, DesignEvaluator& ev, std::string& stage) {
  std::vector<std::vector<double>> xs, f;
  const auto add = [&](const std::vector<DesignRecord>& rs) {
    for (const DesignRecord& r : rs) {
      xs.push_back(r.x);
      f.push_back(fitness(spec, r));
    }
  };
  if (spec.base_point) {
    stage = "design: base";
    add(ev.evaluate({*spec.base_point}, "base"));
  }
  stage = "design: screening";
  add(ev.evaluate(screening_designs(spec, spec.screening, spec.seed), "screening"));
  nsga2_search(spec, xs, f, spec.seed, [&](const std::vector<std::vector<double>>& batch, int g) {
    stage = format("design: generation %d/%d", g, spec.generations);
    std::vector<std::vector<double>> out;
    for (const DesignRecord& r : ev.evaluate(batch, format("generation-%d", g))) out.push_back(fitness(spec, r));
    return out;
  });
}

/// --color-by's parameter (its index in the spec), or -1 without it; UsageError for a name that
/// is no parameter.
int color_by_index(const DesignSpec& spec, const DesignOptions& o) {
  int color_by = -1;
  if (!o.color_by.empty()) {
    std::string names;
    for (std::size_t k = 0; k < spec.parameters.size(); ++k) {
      if (spec.parameters[k].path == o.color_by) color_by = static_cast<int>(k);
      names += (k ? ", " : "") + spec.parameters[k].path;
    }
    if (color_by < 0)
      throw UsageError(format("design: --color-by: '%s' is not a parameter of %s (its parameters: %s)", o.color_by.c_str(),
                              spec.source.c_str(), names.c_str()));
  }
  return color_by;
}

/// The records sorted out: the feasible ones, their Pareto front (in order of the first
/// objective, then id), the base design, the statuses, what each constraint rejected, and the
/// infeasible design of least violation.
struct FrontOfRecords {
  std::vector<const DesignRecord*> feasible, front;
  const DesignRecord* base = nullptr;
  std::map<std::string, long> statuses, rejected;
  const DesignRecord* nearest = nullptr;
};

FrontOfRecords front_of_records(const DesignSpec& spec, const DesignEvaluator& ev) {
  FrontOfRecords out;
  std::vector<const DesignRecord*>& feasible = out.feasible;
  const DesignRecord*& base = out.base;
  std::map<std::string, long>& statuses = out.statuses;
  std::map<std::string, long>& rejected = out.rejected;
  const DesignRecord*& nearest = out.nearest;
  // The front over every feasible design, in order of the first objective (then id).
  long infeasible = 0;
  for (const auto& [id, r] : ev.records()) {
    if (r.origin == "base") base = &r;
    ++statuses[r.status];
    if (r.feasible()) {
      feasible.push_back(&r);
      continue;
    }
    ++infeasible;
    const std::string names = violated_constraints(spec, r);
    for (std::size_t at = 0; at <= names.size();) {
      const std::size_t end = std::min(names.find('+', at), names.size());
      ++rejected[names.substr(at, end - at)];
      at = end + 1;
    }
    if (!nearest || r.violation < nearest->violation || (r.violation == nearest->violation && r.id < nearest->id)) nearest = &r;
  }
  std::vector<std::vector<double>> ff;
  for (const DesignRecord* r : feasible) ff.push_back(fitness(spec, *r));
  std::vector<const DesignRecord*>& front = out.front;
  for (std::size_t k : pareto_front(ff)) front.push_back(feasible[k]);
  std::sort(front.begin(), front.end(), [&](const DesignRecord* a, const DesignRecord* b) {
    const double fa = fitness(spec, *a)[0], fb = fitness(spec, *b)[0];
    return fa < fb || (fa == fb && a->id < b->id);
  });
  return out;
}

/// Front designs on a parameter's bound, with a warning each.
nlohmann::ordered_json front_on_bounds(const DesignSpec& spec, const std::vector<const DesignRecord*>& front,
                                       std::vector<std::string>& warnings) {
  // Front designs on a parameter's bound (within 0.5 % of its range): the optimum may lie beyond
  // the range, the bound then deciding the design rather than the machine (issue 59: with the
  // strokes alone bounding the workspace, r ran to the lower end of any range given).
  nlohmann::ordered_json on_bounds = nlohmann::ordered_json::array();
  for (std::size_t p = 0; p < spec.parameters.size(); ++p) {
    const DesignParameter& par = spec.parameters[p];
    const double tol = 0.005 * (par.upper - par.lower);
    for (const bool upper : {false, true}) {
      const double bound = upper ? par.upper : par.lower;
      long n = 0;
      for (const DesignRecord* r : front) n += std::abs(r->x[p] - bound) <= tol ? 1 : 0;
      if (n == 0) continue;
      on_bounds.push_back({{"parameter", par.path}, {"bound", upper ? "upper" : "lower"}, {"value", bound}, {"designs", n}});
      const bool geometry = par.path.rfind("machine.", 0) == 0;
      warnings.push_back(format("design: %ld of the front's %zu designs sit on the %s bound of %s (%g, spec line %d): "
                                       "the best designs may lie beyond the range; widen it%s",
                                       n, front.size(), upper ? "upper" : "lower", par.path.c_str(), bound, par.line,
                                       geometry ? ", or state what limits the machine there (machine.joint_limits for the "
                                                  "joints' tilts)"
                                                : ""));
    }
  }
  return on_bounds;
}

/// Why no design is on the front: what each constraint rejected, and the nearest design.
std::string no_design_message(const DesignSpec& spec, const DesignEvaluator& ev, const FrontOfRecords& fr, const std::string& checkpoint) {
  const std::map<std::string, long>& rejected = fr.rejected;
  const DesignRecord* nearest = fr.nearest;
  std::string why;
  for (const auto& [name, n] : rejected) why += format("%s%s %ld", why.empty() ? "" : ", ", name.c_str(), n);
  std::string near;
  if (nearest) {
    const DesignMetrics& m = nearest->metrics;
    near = format("; the nearest is design %ld (violation %.3g: %s", nearest->id, nearest->violation,
                  violated_constraints(spec, *nearest).c_str());
    if (spec.max_sqrt_lambda_max && m.judged_accuracy)
      near += format(", sqrt(lambda_max) %.4g um against %.4g um", 1e3 * m.largest_sd, 1e3 * *spec.max_sqrt_lambda_max);
    if (spec.max_u_z && m.judged_accuracy) near += format(", u_z %.4g um against %.4g um", 1e3 * m.u_z, 1e3 * *spec.max_u_z);
    if (spec.min_side) near += format(", largest cube %.4g mm against %.4g mm", m.largest.side, *spec.min_side);
    if (spec.min_stiffness && m.judged_accuracy)
      near += format(", smallest stiffness %.4g N/um against %.4g N/um", nearest->min_stiffness, *spec.min_stiffness);
    near += "; parameters";
    for (std::size_t p = 0; p < spec.parameters.size(); ++p)
      near += format(" %s = %.6g", spec.parameters[p].path.c_str(), nearest->x[p]);
    near += ")";
  }
  return format("design: none of the %zu designs meets the constraints: rejected by %s%s (every design in %s, its constraint column)",
                ev.records().size(), why.c_str(), near.c_str(), checkpoint.c_str());
}

}  // namespace

Result design(const DesignOptions& o) {
  Result result;
  if (o.spec.empty()) throw UsageError("design: the spec (YAML) is required");
  if (o.out.empty()) throw UsageError("design: --out FOLDER is required");
  check_bounds("--threads", o.threads, bounds::threads);
  check_bounds("--certify-tol", o.certify_tolerance, bounds::certify_tolerance);
  check_bounds("--top", o.top, bounds::design_top);
  const bool mpi = launched_by_mpi();
  std::unique_ptr<MpiDesignSession> session;
  if (mpi) session = std::make_unique<MpiDesignSession>();
  const bool worker = session && session->rank() != 0;
  DesignSpec spec;
  try {
    spec = load_design_spec(o.spec);
  } catch (...) {
    if (worker) return finish(result, kExitUsage);  // rank 0 says why, once
    throw;
  }
  if (o.seed) spec.seed = *o.seed;
  if (worker) return finish(result, session->serve(spec, o.threads));
  const int color_by = color_by_index(spec, o);
  if (spec.generations > 0) require_nsga2();  // before any design is computed or the checkpoint made

  namespace fs = std::filesystem;
  std::error_code ec;
  fs::create_directories(o.out, ec);
  if (ec || !fs::is_directory(o.out)) throw UsageError(format("design: --out %s: cannot create the folder: %s", o.out.c_str(),
                                                             ec ? ec.message().c_str() : "not a folder"));
  const std::string checkpoint = (fs::path(o.out) / "designs.csv").string();
  const auto t0 = std::chrono::steady_clock::now();
  DesignEvaluator ev(spec, checkpoint, o.resume, o.threads, session ? session->remote(spec) : DesignEvaluator::Remote{});
  ev.cancel = o.cancel;
  const bool tty = isatty(2) == 1;
  std::string stage;
  ev.progress = [&](long done, long total) {
    if (tty && (done == total || done % 8 == 0))
      std::fprintf(stderr, "\r%s: %ld/%ld designs, %ld in all   %s", stage.c_str(), done, total, ev.computed() + ev.reused(),
                   done == total ? "\n" : "");
  };
  try {
    search_designs(spec, ev, stage);
  } catch (const Interrupted& e) {
    result.log = format("\ntricept-unc: design: %s after %ld designs: %s holds them; --resume continues the run (no front "
                        "was written)\n", e.what(), ev.computed() + ev.reused(), checkpoint.c_str());
    return finish(result, 128 + e.signal);
  }
  if (session) session->stop_workers();
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  const FrontOfRecords fr = front_of_records(spec, ev);
  const std::vector<const DesignRecord*>& feasible = fr.feasible;
  const std::vector<const DesignRecord*>& front = fr.front;
  const DesignRecord* base = fr.base;
  std::vector<Recheck> checks;
  try {
    for (std::size_t k = 0; o.certify && k < front.size(); ++k) {
      if (tty) std::fprintf(stderr, "\rdesign: certify %zu/%zu   ", k + 1, front.size());
      checks.push_back(recheck(spec, *front[k], o.certify_tolerance, o.cancel));
    }
  } catch (const Interrupted& e) {
    result.log = format("\ntricept-unc: design: %s while certifying the front: %s holds every design; --resume "
                        "recomputes the front (no front was written)\n", e.what(), checkpoint.c_str());
    return finish(result, 128 + e.signal);
  }
  if (tty && o.certify) std::fprintf(stderr, "\n");

  const nlohmann::ordered_json base_json = base_against_front(spec, base, front);

  nlohmann::ordered_json doc = front_document(spec, ev, feasible, fr.statuses, front, checks, base_json, o.certify);
  doc["rejected_by"] = fr.rejected;  // designs each constraint rejected (a design may violate several)
  const nlohmann::ordered_json on_bounds = front_on_bounds(spec, front, result.warnings);
  doc["on_bounds"] = on_bounds;
  // The chosen design: --choose ID (a front design), else the front's knee.
  const DesignRecord* chosen = nullptr;
  if (o.choose >= 0) {
    for (const DesignRecord* r : front)
      if (r->id == o.choose) chosen = r;
    if (!chosen) throw UsageError(format("design: --choose %ld: not a front design (front.csv lists them)", o.choose));
    doc["chosen"] = {{"id", chosen->id}, {"by", "--choose"}};
  } else if ((chosen = knee(spec, front)) != nullptr) {
    doc["chosen"] = {{"id", chosen->id}, {"by", "knee"}};
  }
  const std::string report_html =
      o.report ? design_report(spec, doc, feasible, front, base, chosen, front_svg(spec, feasible, front, base, color_by),
                               format("%zu designs, %ld computed, %.1f s", ev.records().size(), ev.computed(), seconds))
               : std::string();
  write_front_files(o.out, spec, doc, feasible, front, base, color_by, report_html);

  const double computed_seconds = ev.compute_seconds();
  if (o.json) {
    nlohmann::ordered_json j = doc;
    j["out"] = o.out;
    j["computed"] = ev.computed();
    j["reused"] = ev.reused();
    j["seconds"] = seconds;
    j["designs_per_second"] = computed_seconds > 0 ? static_cast<double>(ev.computed()) / computed_seconds : 0.0;
    result.document = j;
  } else {
    result.text = design_text(spec, o, ev, feasible, front, checks, base, base_json, seconds, session ? session->size() : 1);
  }
  if (front.empty()) throw KinematicsError(no_design_message(spec, ev, fr, checkpoint));
  return finish(result, kExitOk);
}

}  // namespace tricept::app
