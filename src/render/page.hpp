#pragma once
/// \file
/// The report's page (`tricept-unc report`): its sections, the number cells the tests find, the
/// machine's drawing, the tables and heat maps of documents, the page itself and its PDF. HTML
/// from data: the numbers come from the analyses' results (the sections of src/report gather them).

#include <array>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "render/html.hpp"
#include "tricept/model/geometry.hpp"
#include "tricept/workspace/cube.hpp"

namespace tricept::app::html {

/// um from mm, 4 decimals; a number as %.4e; mm as %.3f; a point [mm] as (x, y, z).
std::string um(double mm);
std::string e4(double v);
std::string mm3(double v);
std::string point_text(const nlohmann::ordered_json& p);
/// A number cell that tests can find: data-k names the document's value it prints.
std::string cell(const std::string& key, const std::string& text);

/// One section: its id, title, one-line reading and body; a section that the config does not allow
/// (no cube, a cube that leaves the workspace, an unreachable point) says why instead, and the
/// rest of the report stands. Bad options and internal errors stop the report.
struct Section {
  std::string id, title, reading, body;
};
std::string section_html(const Section& s);

/// The whole page: the title naming the config `source`, the method in a line, the navigation,
/// the sections, the stylesheet (screen and A4 print).
std::string page(const std::string& source, const std::vector<Section>& sections);

/// A page of another kind (design's report): its own heading and opening paragraph (HTML).
std::string page(const std::string& title, const std::string& intro_html, const std::vector<Section>& sections);

/// The machine to scale at the pose of the cube's centre (or mid-stroke): top and side views.
std::string machine_drawing(const Geometry<double>& g, const Cube* cube);

/// A table of the rods' extreme lengths over a cube, from a `cube` document.
std::string rods_table(const nlohmann::ordered_json& d, const std::string& caption);

/// A heat map of scattered (u, v, value) rows that lie on a regular grid.
HeatMap grid_map(const std::vector<std::array<double, 3>>& points);

/// Chromium's executable on PATH, or empty.
std::string find_chromium();
/// Prints the page at `html_path` to `pdf` with headless Chromium (A4, the print stylesheet), into
/// a temporary beside it then renamed: a PDF appears whole or not at all. Throws OutputError or
/// std::runtime_error.
void print_to_pdf(const std::string& chromium, const std::string& html_path, const std::string& pdf);

}  // namespace tricept::app::html
