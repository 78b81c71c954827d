// The report's stiffness (StiffnessSummary, issue 53): the weakest direction over the cube, the
// largest deflection under the config's loads and its uncertainty, and the cube's centre and
// corners; only for a config with a `stiffness` section.
#include "report/sections.hpp"
#include "app/options.hpp"
#include "app/stiffness.hpp"
#include "io/interrupt.hpp"
#include "io/output.hpp"
#include "tricept/sweep/face_map.hpp"

namespace tricept::app::report_sections {
namespace {
std::string at_text(const Eigen::Vector3d& Q) { return format("(%.3f, %.3f, %.3f)", Q[0], Q[1], Q[2]); }

/// The smallest translational stiffness on the cube's six faces and, with loads, |deflection|:
/// `maps`' stiffness_faces.csv at the report's 25 x 25 points a face, as heat maps.
std::string face_maps(const Config& config, bool loaded, const std::atomic<bool>* cancel) {
  const StiffnessFaces faces = stiffness_on_faces(config, *config.cube, 25, 0, cancel);
  throw_if_cancelled(cancel);
  const char* const face_names[6] = {"x-", "x+", "y-", "y+", "z-", "z+"};
  const char* axis = "xyz";
  std::string out;
  for (int which = 0; which < (loaded ? 2 : 1); ++which) {
    std::string figs;
    for (int f = 0; f < 6; ++f) {
      const auto [u, v] = FaceGrid::face_axes(f);
      std::vector<std::array<double, 3>> pts;
      for (std::size_t k = 0; k < faces.point[f].size(); ++k)
        if (faces.valid[f][k])
          pts.push_back({faces.point[f][k][u], faces.point[f][k][v],
                         which == 0 ? 1e-3 * faces.min_stiffness[f][k] : 1e3 * faces.deflection[f][k].norm()});
      html::HeatMap m = grid_map(pts);
      m.title = std::string("face ") + face_names[f] + " (" + axis[f / 2] + " = " + (f % 2 ? "max" : "min") + ")";
      m.u_label = std::string(1, axis[u]) + " [mm]";
      m.v_label = std::string(1, axis[v]) + " [mm]";
      m.unit = which == 0 ? "k_min [N/um]" : "|d| [um]";
      figs += html::svg_heatmap(m);
    }
    out += "<div class=\"figs\">" + figs + "</div><p class=\"caption\">" +
           (which == 0 ? "The smallest translational stiffness at the tool point [N/um] on the six faces of the cube (tricept-unc maps: "
                         "stiffness_faces.csv)."
                       : "The deflection of the tool point under the config's loads, |d| [um], on the six faces of the cube.") +
           "</p>";
  }
  return out;
}
}  // namespace

Section stiffness_section(const Config& config, Facts& facts, const std::atomic<bool>* cancel) {
  require_cube(config, "report");
  StiffnessOptions o;
  o.cube = true;
  o.cancel = cancel;
  const StiffnessSummary d = compute(config, o);
  const StiffnessExtremum& w = *d.weakest;
  const Eigen::Vector3d& dir = w.at.translational.directions.col(0);
  facts.stiffness_min = w.value;
  facts.stiffness_min_at = w.at.point;
  Section s;
  std::string body = format(
      "<p>The smallest translational stiffness at the tool point over the cube (the platform free to turn): "
      "<b data-k=\"stiffness-min\">%.3f</b> N/um at %s mm, along (%.4f, %.4f, %.4f) (a %d<sup>3</sup> grid polished %s to %g mm). "
      "The springs: docs/stiffness.md's virtual-joint model of the config's <code>stiffness</code> section.</p>",
      1e-3 * w.value, escape(at_text(w.at.point)).c_str(), dir[0], dir[1], dir[2], d.grid,
      w.converged ? "until converged" : "(NOT converged)", w.tolerance);
  const bool loaded = d.largest_deflection.has_value();
  if (loaded) {
    const StiffnessExtremum& l = *d.largest_deflection;
    facts.deflection_max = l.value;
    facts.deflection_max_at = l.at.point;
    const Eigen::Vector3d& u = l.at.deflection_standard_uncertainty;
    body += format("<p>The largest deflection under the config's loads: <b data-k=\"deflection-max\">%.3f</b> um at %s mm, "
                   "(%.3f, %.3f, %.3f) um, with a standard uncertainty of (%.3f, %.3f, %.3f) um from the springs' and loads' "
                   "tolerances. It is a systematic error: <code>compensate --deflection</code> corrects a program or a table for it.</p>",
                   1e3 * l.value, escape(at_text(l.at.point)).c_str(), 1e3 * l.at.deflection[0], 1e3 * l.at.deflection[1],
                   1e3 * l.at.deflection[2], 1e3 * u[0], 1e3 * u[1], 1e3 * u[2]);
  }
  html::Table t{"The cube's centre and corners: the translational stiffness [N/um] and, under the loads, the deflection [um]",
                {"point [mm]", "smallest", "largest", "weakest direction", "|deflection|", "u(deflection) x, y, z"}, {}};
  const Cube& cube = *config.cube;
  std::vector<Eigen::Vector3d> points{cube.center};
  for (int c = 0; c < 8; ++c) points.push_back(cube.corner(c));
  for (const Eigen::Vector3d& Q : points) {
    const StiffnessAtPoint a = stiffness_at(config, Q);
    const Eigen::Vector3d& v = a.translational.directions.col(0);
    const Eigen::Vector3d& u = a.deflection_standard_uncertainty;
    t.rows.push_back({escape(at_text(Q)), num(1e-3 * a.translational.min(), "%.3f"), num(1e-3 * a.translational.max(), "%.3f"),
                      escape(format("(%.3f, %.3f, %.3f)", v[0], v[1], v[2])), loaded ? num(1e3 * a.deflection.norm(), "%.3f") : "",
                      loaded ? escape(format("%.3f, %.3f, %.3f", 1e3 * u[0], 1e3 * u[1], 1e3 * u[2])) : ""});
  }
  body += html::table(t);
  if (loaded && !d.largest_deflection->at.inputs.empty()) {
    html::Table b{"What the deflection's uncertainty comes from at its largest", {"input", "unit", "value", "u", "share"}, {}};
    for (const StiffnessInputShare& x : d.largest_deflection->at.inputs)
      b.rows.push_back({escape(x.name), escape(x.unit), num(x.value, "%g"), num(x.standard_uncertainty, "%g"),
                        num(100 * x.share, "%.2f") + " %"});
    body += html::table(b);
  }
  body += face_maps(config, loaded, cancel);
  s.body = body;
  s.reading = loaded ? format("The machine is weakest at %.3f N/um; under its loads the tool point moves by up to %.3f um.",
                              1e-3 * w.value, 1e3 * d.largest_deflection->value)
                     : format("The machine is weakest at %.3f N/um (no loads in the config).", 1e-3 * w.value);
  return s;
}

}  // namespace tricept::app::report_sections
