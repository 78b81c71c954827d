// The report's workspace: the config's cube against the stroke-limited workspace, and the largest cube.
#include "report/sections.hpp"
#include "app/options.hpp"
#include "io/output.hpp"

namespace tricept::app::report_sections {

namespace {

ordered_json cube_document(const Config& config, bool check) {
  CubeOptions o;
  o.check = check;
  o.json = true;
  return app::cube(config, o).document;
}

}  // namespace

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

}  // namespace tricept::app::report_sections
