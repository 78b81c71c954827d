#include "render/page.hpp"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>

#include "io/errors.hpp"
#include "io/output.hpp"
#include "io/process.hpp"
#include "io/staging.hpp"
#include "io/text.hpp"
#include "tricept/kinematics/inverse.hpp"

namespace tricept::app::html {
namespace {

namespace fs = std::filesystem;
using nlohmann::ordered_json;

const char* const kStyle = R"(
body{font-family:"DejaVu Sans",Arial,sans-serif;font-size:13px;color:#222;max-width:1100px;margin:24px auto;padding:0 16px}
h1{font-size:22px;margin-bottom:2px} h2{font-size:17px;border-bottom:1px solid #bbb;padding-bottom:3px;margin-top:28px}
p.reading{font-weight:bold;color:#0b4f8a} p.caption{color:#555;font-size:12px} .fail{color:#b00} .pass{color:#060}
table{border-collapse:collapse;margin:8px 0 14px} caption{text-align:left;color:#444;padding:3px 0;font-size:12px}
th,td{border:1px solid #ccc;padding:3px 7px;text-align:right;white-space:nowrap} th{background:#f0f3f7} td:first-child,th:first-child{text-align:left}
.figs{display:flex;flex-wrap:wrap;gap:6px} .figs.col{flex-direction:column}
svg.plot{font-size:10px;font-family:inherit} svg .t{font-size:12px;font-weight:bold} svg .frame{fill:none;stroke:#444;stroke-width:0.8}
svg .ax{stroke:#444} svg .bar{fill:#1f77b4;opacity:0.8} svg .mark{fill:#d62728}
pre{background:#f7f7f7;border:1px solid #ddd;padding:8px;font-size:11px;white-space:pre-wrap}
nav a{margin-right:10px}
@page{size:A4;margin:14mm}
@media print{body{margin:0;max-width:none;font-size:11px} nav{display:none} section{break-before:page} section:first-of-type{break-before:auto}
 .figs svg{break-inside:avoid} table{break-inside:auto;font-size:9px} tr{break-inside:avoid} th,td{white-space:normal;padding:2px 4px}}
)";

}  // namespace

std::string um(double mm) { return num(1e3 * mm, "%.4f"); }
std::string e4(double v) { return num(v, "%.4e"); }
std::string mm3(double v) { return num(v, "%.3f"); }
std::string point_text(const ordered_json& p) {
  return "(" + mm3(p[0].get<double>()) + ", " + mm3(p[1].get<double>()) + ", " + mm3(p[2].get<double>()) + ")";
}
std::string cell(const std::string& key, const std::string& text) { return "<span data-k=\"" + key + "\">" + text + "</span>"; }

std::string section_html(const Section& s) {
  return "<section id=\"" + s.id + "\"><h2>" + escape(s.title) + "</h2><p class=\"reading\">" + s.reading + "</p>\n" + s.body +
         "</section>\n";
}

std::string page(const std::string& source, const std::vector<Section>& sections) {
  std::string page = "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>tricept report: " +
                     escape(source) + "</title><style>" + kStyle + "</style></head><body>\n";
  page += "<h1>Positioning uncertainty of a Tricept machine</h1><p>Config " + escape(source) +
          "; units: mm, um (micrometres), mm<sup>2</sup>; GUM (JCGM 100) with U_y = A U_x A<sup>T</sup> (eqs. 20-22 of "
          "Kurekov&aacute; et al., Acta IMEKO 4(4), 2015), validated by Monte Carlo (JCGM 101).</p>\n<nav>";
  for (const Section& s : sections) page += "<a href=\"#" + s.id + "\">" + escape(s.title) + "</a>";
  page += "</nav>\n";
  for (const Section& s : sections) page += section_html(s);
  page += "</body></html>\n";
  return page;
}

std::string page(const std::string& title, const std::string& intro_html, const std::vector<Section>& sections) {
  std::string page = "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>" + escape(title) + "</title><style>" +
                     kStyle + "</style></head><body>\n<h1>" + escape(title) + "</h1><p>" + intro_html + "</p>\n<nav>";
  for (const Section& s : sections) page += "<a href=\"#" + s.id + "\">" + escape(s.title) + "</a>";
  page += "</nav>\n";
  for (const Section& s : sections) page += section_html(s);
  page += "</body></html>\n";
  return page;
}

std::string machine_drawing(const Geometry<double>& g, const Cube* cube) {
  // The pose at the cube's centre (or straight down the central rod at mid-stroke).
  Eigen::Vector3d Q = cube ? cube->center : Eigen::Vector3d(0, 0, 0.5 * (g.stroke_min + g.stroke_max));
  const InverseResult<double> ik = inverse_kinematics(g, Q);
  const bool posed = has_pose(ik.status);
  const Eigen::Matrix3d R = rotation_fixed_platform(trig_of(ik.pose));
  std::array<Eigen::Vector3d, 3> platform;
  for (int i = 0; i < 3; ++i) {
    Eigen::Vector3d v = g.platform_joints[static_cast<std::size_t>(i)];
    v[2] += ik.pose.z;
    platform[static_cast<std::size_t>(i)] = R * v + g.central_joint;
  }
  Eigen::Vector3d P2 = R * Eigen::Vector3d(0, 0, ik.pose.z) + g.central_joint;
  double reach = 0.0;
  for (int i = 0; i < 3; ++i) reach = std::max(reach, g.base_joints[static_cast<std::size_t>(i)].head<2>().norm());
  if (cube) reach = std::max(reach, cube->center.head<2>().norm() + cube->side);
  const double pad = 0.12 * reach + 10.0;
  std::string s;
  for (int view = 0; view < 2; ++view) {
    // view 0: top (x, y); view 1: side (x, z).
    const int a = 0, b = view == 0 ? 1 : 2;
    double lo_a = -reach - pad, hi_a = reach + pad, lo_b = view == 0 ? -reach - pad : -0.1 * g.stroke_max - pad;
    double hi_b = view == 0 ? reach + pad : (cube ? cube->center[2] + cube->side : g.stroke_max) + pad;
    html::Canvas c(lo_a, hi_a, lo_b, hi_b, 330, 330, view == 0 ? "x [mm]" : "x [mm]", view == 0 ? "y [mm]" : "z [mm]",
                   view == 0 ? "top view (fixed frame)" : "side view (fixed frame)");
    if (cube) {
      const Eigen::Vector3d lo = cube->lower(), hi = lo + Eigen::Vector3d::Constant(cube->side);
      c.rect(lo[a], lo[b], hi[a], hi[b], "#d62728", "rgba(214,39,40,0.08)");
    }
    if (posed) {
      c.line(g.central_joint[a], g.central_joint[b], P2[a], P2[b], "#444", 3.0);
      for (int i = 0; i < 3; ++i) {
        const Eigen::Vector3d& bi = g.base_joints[static_cast<std::size_t>(i)];
        const Eigen::Vector3d& pi = platform[static_cast<std::size_t>(i)];
        c.line(bi[a], bi[b], pi[a], pi[b], "#1f77b4", 2.0);
      }
      for (int i = 0; i < 3; ++i) {
        const Eigen::Vector3d& pi = platform[static_cast<std::size_t>(i)];
        const Eigen::Vector3d& pj = platform[static_cast<std::size_t>((i + 1) % 3)];
        c.line(pi[a], pi[b], pj[a], pj[b], "#2ca02c", 1.5);
        c.circle(pi[a], pi[b], 3.5, "#2ca02c");
      }
      c.line(P2[a], P2[b], Q[a], Q[b], "#ff7f0e", 1.5, true);
      c.circle(Q[a], Q[b], 3.5, "#ff7f0e");
    }
    for (int i = 0; i < 3; ++i) {
      const Eigen::Vector3d& bi = g.base_joints[static_cast<std::size_t>(i)];
      c.circle(bi[a], bi[b], 4.5, "#1f77b4");
      c.text(bi[a], bi[b] + (view == 0 ? 0.04 : -0.06) * reach, kRodNames[i], "middle", 11);
    }
    c.circle(g.central_joint[a], g.central_joint[b], 4.0, "#444");
    s += c.svg();
  }
  return "<div class=\"figs\">" + s + "</div><p class=\"caption\">The machine to scale at the pose of the cube's centre: fixed "
         "joints of the driven rods (blue), the rods, the platform joints (green), the central rod (grey), the tool point "
         "(orange) and the workspace cube (red).</p>";
}

std::string rods_table(const ordered_json& d, const std::string& caption) {
  html::Table t{caption, {"rod", "min [mm]", "where", "max [mm]", "where", "margin [mm]"}, {}};
  for (const auto& r : d["rods"])
    t.rows.push_back({escape(r["rod"].get<std::string>()), mm3(r["min"]), point_text(r["min_at"]), mm3(r["max"]),
                      point_text(r["max_at"]), num(r["margin"].get<double>(), "%.3f")});
  return html::table(t);
}

html::HeatMap grid_map(const std::vector<std::array<double, 3>>& points) {
  html::HeatMap m;
  for (const auto& p : points) {
    m.u.push_back(p[0]);
    m.v.push_back(p[1]);
  }
  const auto uniq = [](std::vector<double>& a) {
    std::sort(a.begin(), a.end());
    a.erase(std::unique(a.begin(), a.end(), [](double x, double y) { return std::abs(x - y) <= 1e-9 * (1 + std::abs(x)); }), a.end());
  };
  uniq(m.u);
  uniq(m.v);
  m.value.assign(m.u.size() * m.v.size(), std::nan(""));
  for (const auto& p : points) {
    const auto i = std::lower_bound(m.u.begin(), m.u.end(), p[0] - 1e-9 * (1 + std::abs(p[0]))) - m.u.begin();
    const auto j = std::lower_bound(m.v.begin(), m.v.end(), p[1] - 1e-9 * (1 + std::abs(p[1]))) - m.v.begin();
    m.value[static_cast<std::size_t>(j) * m.u.size() + static_cast<std::size_t>(i)] = p[2];
  }
  return m;
}

std::string find_chromium() {
  for (const char* name : {"chromium", "chromium-browser", "google-chrome"}) {
    const std::string p = find_on_path(name);
    if (!p.empty()) return p;
  }
  return "";
}

void print_to_pdf(const std::string& chromium, const std::string& html_path, const std::string& pdf) {
  // Chromium writes a temporary beside the PDF, which then takes its name durably (commit_file).
  const std::string tmp = pdf + ".tmp-" + std::to_string(getpid());
  const int rc = run_process(chromium, {"--headless", "--no-sandbox", "--disable-gpu", "--no-pdf-header-footer", "--print-to-pdf=" + tmp,
                                        "file://" + fs::absolute(html_path).string()});
  std::error_code ec;
  if (rc != 0 || !fs::exists(tmp) || fs::file_size(tmp, ec) == 0) {
    fs::remove(tmp, ec);
    throw std::runtime_error("report: Chromium could not print " + html_path + " to PDF (exit " + std::to_string(rc) + ")");
  }
  try {
    commit_file(tmp, pdf);
  } catch (...) {
    fs::remove(tmp, ec);
    throw;
  }
}

}  // namespace tricept::app::html
