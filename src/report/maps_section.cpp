// The report's maps: per-ray maps and the faces' largest standard uncertainty (MapsComputation).
#include <cstdlib>
#include <cmath>

#include "report/sections.hpp"
#include "app/maps.hpp"
#include "app/options.hpp"
#include "io/output.hpp"

namespace tricept::app::report_sections {

/// A number as the maps' CSV files print it (%.10g): the report lays out what `maps` writes.
double as_printed(double v) { return std::strtod(format("%.10g", v).c_str(), nullptr); }

Section maps_section(const Config& config, const BudgetSummary* budget, Facts& facts, const std::atomic<bool>* cancel) {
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
    if (budget != nullptr) {
      const std::string name = budget->inputs[dominant_entry(budget->over_cube->balance.dominant[k])];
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

}  // namespace tricept::app::report_sections
