// The report's section 1: the machine and its inputs.
#include <cmath>
#include <numbers>

#include "report/sections.hpp"
#include "app/options.hpp"
#include "io/output.hpp"
#include "tricept/kinematics/inverse.hpp"

namespace tricept::app::report_sections {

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

}  // namespace tricept::app::report_sections
