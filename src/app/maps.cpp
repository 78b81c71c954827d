// tricept-unc maps --out DIR: the paper's influence maps (Figures 3-10) as CSV files and PNG plots,
// and the largest standard uncertainty over the cube's faces.
#include <unistd.h>

#include <algorithm>
#include <csignal>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>

#include "app/maps.hpp"

#include "app/analyses.hpp"
#include "io/errors.hpp"
#include "app/options.hpp"
#include "app/model.hpp"
#include "io/output.hpp"
#include "io/interrupt.hpp"
#include "io/process.hpp"
#include "io/staging.hpp"
#include "io/text.hpp"
#include "tricept/sweep/face_map.hpp"
#include "tricept/sweep/sweep.hpp"


namespace tricept::app {
namespace {

const char* const kElementFile[6] = {"QxQx", "QxQy", "QxQz", "QyQy", "QyQz", "QzQz"};
const char* const kElementName[6] = {"Qx,Qx", "Qx,Qy", "Qx,Qz", "Qy,Qy", "Qy,Qz", "Qz,Qz"};
const char* const kInput[5] = {"A0", "A1", "A-1", "r", "R"};
const char* const kInputFile[5] = {"A0", "A1", "Am1", "r", "R"};  // file names: A-1 as Am1
const char* const kFaceName[6] = {"x-", "x+", "y-", "y+", "z-", "z+"};

/// One map: the min or the max along each ray of one sweep function.
struct MapSpec {
  int function;
  bool max;
  std::string stem, title, unit;
};

std::vector<MapSpec> map_specs(const SweepModel& model) {
  std::vector<MapSpec> specs;
  for (int e = 0; e < 6; ++e)
    for (int m = 0; m < 2; ++m) {
      const auto [k, l] = kUyElements[e];
      specs.push_back({kDirectOffset + e, m == 1, format("direct_%s_%s", kElementFile[e], m ? "max" : "min"),
                       format("%s over each ray of U_y[%d,%d] (%s) for the config's U_x", m ? "Maximum" : "Minimum", k + 1,
                              l + 1, kElementName[e]),
                       "mm^2"});
    }
  for (int b = 0; model.closed_form && b < 15; ++b) {
    const auto [i, j] = kBaseMatrices[b];
    for (int e = 0; e < 6; ++e)
      for (int m = 0; m < 2; ++m) {
        const auto [k, l] = kUyElements[e];
        specs.push_back({kBaseOffset + 6 * b + e, m == 1,
                         format("base_%s-%s_%s_%s", kInputFile[i], kInputFile[j], kElementFile[e], m ? "max" : "min"),
                         format("Influence of U_x[%d,%d] (%s,%s) on the %s of U_y[%d,%d] (%s) along each ray", i + 1, j + 1,
                                kInput[i], kInput[j], m ? "maximum" : "minimum", k + 1, l + 1, kElementName[e]),
                         "1 (A E A^T for a unit base matrix E)"});
      }
  }
  return specs;
}

/// A string for a gnuplot single-quoted literal (a quote is doubled there).
std::string gp(const std::string& s) {
  std::string out;
  for (char c : s) {
    out += c;
    if (c == '\'') out += '\'';
  }
  return out;
}

/// Runs gnuplot on `script` with `folder` as its working folder; throws with its first error line.
void run_gnuplot(const std::string& gnuplot, const std::string& folder, const std::string& script) {
  const int rc = run_process(gnuplot, {script}, ProcessOptions{folder, "/dev/null", "gnuplot.log"});
  if (rc < 0) throw std::runtime_error("maps: cannot start gnuplot");
  if (rc != 0) {
    std::ifstream log(folder + "/gnuplot.log");
    std::string line, first;
    while (std::getline(log, line))
      if (first.empty() && !line.empty()) first = line;
    throw std::runtime_error("maps: gnuplot failed: " + first);
  }
}

/// The per-ray maps: one CSV file each, and (with `plots`) their gnuplot commands appended to
/// `script`.
void write_ray_maps(StagingDir& out, const std::vector<MapSpec>& specs, const SweepSetup& setup, const RayGrid& grid,
                    const std::string& where, bool plots, std::string& script) {
  const double deg = 180.0 / std::numbers::pi;
  const double hx = 0.5 * setup.d_alpha * deg, hy = 0.5 * setup.d_beta * deg;
  for (const MapSpec& m : specs) {
    std::string csv = "# " + m.title + "\n# " + where + "; rays that miss the cube are left out\n";
    csv += "alpha [deg],beta [deg],value [" + m.unit + "],z of the extremum [mm]\n";
    for (int i = 0; i < setup.n; ++i)
      for (int j = 0; j < setup.n; ++j) {
        const RayGrid::Ray& r = grid.rays[static_cast<std::size_t>(i * setup.n + j)];
        if (!r.hit) continue;
        const std::size_t f = static_cast<std::size_t>(m.function);
        const double v = m.max ? r.hi[f] : r.lo[f];
        const double z = m.max ? r.zhi[f] : r.zlo[f];
        require_finite(Eigen::Vector2d(v, z), "map value");
        csv += format("%.10g,%.10g,%.17g,%.10g\n", setup.alpha(i) * deg, setup.beta(j) * deg, v, z);
      }
    out.write(m.stem + ".csv", csv);
    if (plots) {
      out.path(m.stem + ".png");
      script += format("set output '%s.png'\nset title '%s'\nset cblabel '%s'\n", m.stem.c_str(), gp(m.title).c_str(),
                       gp(m.unit).c_str());
      script += format("plot '%s.csv' every ::1 using 1:2:(%.12g):(%.12g):3 with boxxyerror fs solid noborder lc palette notitle\n",
                       m.stem.c_str(), hx, hy);
    }
  }

}

/// A page of six face maps: `csv`'s column `column` over each face's (u, v), into `png`.png.
struct FacePlot {
  std::string csv, png, label, title;
  int column;
};
void face_multiplot(StagingDir& out, const FacePlot& p, double lo, double hi, const Cube& cube, int face_grid, const std::string& where,
                    std::string& script) {
  out.path(p.png + ".png");
  const double h = 0.5 * cube.side / (face_grid - 1);
  script += format("set output '%s.png'\nset terminal pngcairo size 1500,1000 noenhanced font ',10'\n"
                   "unset title\nset cbrange [%.12g:%.12g]\nset cblabel '%s'\n"
                   "set multiplot layout 2,3 title '%s (%s)'\n",
                   p.png.c_str(), lo, hi, p.label.c_str(), p.title.c_str(), gp(where).c_str());
  const char* axis[3] = {"x", "y", "z"};
  for (int f = 0; f < 6; ++f) {
    const auto [u, v] = FaceGrid::face_axes(f);
    script += format("set title 'face %s (%s = %g mm)'\nset xlabel '%s [mm]'\nset ylabel '%s [mm]'\n", kFaceName[f],
                     axis[f / 2], f % 2 ? cube.upper()[f / 2] : cube.lower()[f / 2], axis[u], axis[v]);
    script += format("plot '%s.csv' every ::1 using (strcol(1) eq '%s' ? $2 : NaN):3:(%.12g):(%.12g):%d "
                     "with boxxyerror fs solid noborder lc palette notitle\n",
                     p.csv.c_str(), kFaceName[f], h, h, p.column);
  }
  script += "unset multiplot\n";
}

/// The largest standard uncertainty on the faces: its CSV file and (with `plots`) its gnuplot
/// commands appended to `script`.
void write_face_map(StagingDir& out, const FaceGrid& faces, const FaceSummary& summary, const Cube& cube, int face_grid,
                    const std::string& where, bool plots, std::string& script) {
  const double lo = summary.lo, hi = summary.hi;
  std::string csv = "# Largest standard uncertainty sqrt(lambda_max(U_y)) of Q on the cube's faces\n# " + where +
                    "; face x- is x = min, u and v are the face's other two axes in the order x, y, z\n"
                    "face,u [mm],v [mm],x [mm],y [mm],z [mm],u_max [um]\n";
  for (int f = 0; f < 6; ++f) {
    const auto [u, v] = FaceGrid::face_axes(f);
    for (std::size_t k = 0; k < faces.point[f].size(); ++k) {
      if (!faces.valid[f][k]) continue;
      const Eigen::Vector3d& Q = faces.point[f][k];
      const double um = 1e3 * faces.value[f][k];
      csv += format("%s,%.10g,%.10g,%.10g,%.10g,%.10g,%.17g\n", kFaceName[f], Q[u], Q[v], Q[0], Q[1], Q[2], um);
    }
  }
  out.write("largest_uncertainty_faces.csv", csv);
  if (plots)
    face_multiplot(out, {"largest_uncertainty_faces", "largest_uncertainty_faces", "sqrt(lambda_max(U_y)) [um]",
                         "Largest standard uncertainty of Q on the faces of the cube", 7},
                   lo, hi, cube, face_grid, where, script);
}

/// The stiffness on the faces: one CSV (the smallest translational stiffness, and with loads the
/// deflection) and (with `plots`) a page of six faces for each.
void write_stiffness_face_maps(StagingDir& out, const StiffnessFaces& faces, const MapsSummary::StiffnessExtremes& e, const Cube& cube,
                               int face_grid, const std::string& where, bool plots, std::string& script) {
  std::string csv = "# The smallest translational stiffness at the tool point (the platform free to turn) on the cube's faces" +
                    std::string(faces.loaded ? ", and the deflection under the config's loads" : "") + "\n# " + where +
                    "; face x- is x = min, u and v are the face's other two axes in the order x, y, z\n"
                    "face,u [mm],v [mm],x [mm],y [mm],z [mm],k_min [N/um]" +
                    std::string(faces.loaded ? ",d_x [um],d_y [um],d_z [um],|d| [um]" : "") + "\n";
  for (int f = 0; f < 6; ++f) {
    const auto [u, v] = FaceGrid::face_axes(f);
    for (std::size_t k = 0; k < faces.point[f].size(); ++k) {
      if (!faces.valid[f][k]) continue;
      const Eigen::Vector3d& Q = faces.point[f][k];
      csv += format("%s,%.10g,%.10g,%.10g,%.10g,%.10g,%.17g", kFaceName[f], Q[u], Q[v], Q[0], Q[1], Q[2], 1e-3 * faces.min_stiffness[f][k]);
      if (faces.loaded) {
        const Eigen::Vector3d d = 1e3 * faces.deflection[f][k];
        csv += format(",%.17g,%.17g,%.17g,%.17g", d[0], d[1], d[2], d.norm());
      }
      csv += "\n";
    }
  }
  out.write("stiffness_faces.csv", csv);
  if (!plots) return;
  face_multiplot(out, {"stiffness_faces", "min_stiffness_faces", "k_min [N/um]",
                       "Smallest translational stiffness at the tool point on the faces of the cube", 7},
                 e.k_lo, e.k_hi, cube, face_grid, where, script);
  if (faces.loaded)
    face_multiplot(out, {"stiffness_faces", "deflection_faces", "|d| [um]", "Deflection of the tool point under the loads on the faces of the cube", 11},
                   e.d_lo, e.d_hi, cube, face_grid, where, script);
}

/// `--slice`'s planes: (axis, value [mm]), each inside the cube.
std::vector<std::pair<int, double>> slice_planes(const NamedNumbers& slices, const Cube& cube) {
  std::vector<std::pair<int, double>> out;
  for (const auto& item : slices) {
    const std::string& key = item.first;
    const double v = item.second;
    const int axis = key == "x" ? 0 : key == "y" ? 1 : key == "z" ? 2 : -1;
    if (axis < 0 || !std::isfinite(v))
      throw UsageError(format("maps: --slice '%s': expected AXIS=VALUE, AXIS x, y or z and VALUE in mm (z=750)", text_of(item).c_str()));
    if (v < cube.lower()[axis] || v > cube.upper()[axis])
      throw UsageError(format("maps: --slice %s: outside the cube, whose %s runs from %g to %g mm", text_of(item).c_str(), key.c_str(),
                              cube.lower()[axis], cube.upper()[axis]));
    out.emplace_back(axis, v);
  }
  return out;
}

/// A slice's file name without its extension.
std::string slice_name(const SliceGrid& slice) {
  const char* axis[3] = {"x", "y", "z"};
  return format("largest_uncertainty_slice_%s%s", axis[slice.axis], exact_number(slice.at).c_str());
}

/// A slice's extremes [um]; exit 3 where a point of it has no usable pose.
FaceSummary slice_extremes(const SliceGrid& slice) {
  const char* axis[3] = {"x", "y", "z"};
  FaceSummary summary;
  long missing = 0;
  for (std::size_t k = 0; k < slice.point.size(); ++k) {
    if (!slice.valid[k]) {
      ++missing;
      continue;
    }
    const Eigen::Vector3d& Q = slice.point[k];
    const double um = 1e3 * slice.value[k];
    require_finite(Eigen::Vector2d(um, Q.sum()), "slice value");
    if (um > summary.hi) {
      summary.hi = um;
      summary.at_max = Q;
    }
    summary.lo = std::min(summary.lo, um);
  }
  if (missing > 0) throw KinematicsError(format("maps: --slice %s=%g: %ld points of the slice have no usable pose", axis[slice.axis], slice.at, missing));
  return summary;
}

/// A slice's CSV and (with `plots`) its gnuplot commands.
void write_slice_map(StagingDir& out, const SliceGrid& slice, const FaceSummary& summary, const std::string& name, const Cube& cube,
                     const std::string& where, bool plots, std::string& script) {
  const char* axis[3] = {"x", "y", "z"};
  const auto [u, v] = FaceGrid::face_axes(2 * slice.axis);
  std::string csv = format("# Largest standard uncertainty sqrt(lambda_max(U_y)) of Q on the slice %s = %g mm of the cube\n# %s; "
                           "%dx%d points on the slice, u = %s and v = %s\nu [mm],v [mm],x [mm],y [mm],z [mm],u_max [um]\n",
                           axis[slice.axis], slice.at, where.c_str(), slice.n, slice.n, axis[u], axis[v]);
  for (std::size_t k = 0; k < slice.point.size(); ++k) {
    const Eigen::Vector3d& Q = slice.point[k];
    csv += format("%.10g,%.10g,%.10g,%.10g,%.10g,%.17g\n", Q[u], Q[v], Q[0], Q[1], Q[2], 1e3 * slice.value[k]);
  }
  out.write(name + ".csv", csv);
  if (plots) {
    out.path(name + ".png");
    const double h = 0.5 * cube.side / (slice.n - 1);
    script += format("set output '%s.png'\nset terminal pngcairo size 900,700 noenhanced font ',10'\nset cbrange [%.12g:%.12g]\n"
                     "set cblabel 'sqrt(lambda_max(U_y)) [um]'\nset title 'Largest standard uncertainty of Q on the slice %s = %g mm of the cube'\n"
                     "set xlabel '%s [mm]'\nset ylabel '%s [mm]'\n"
                     "plot '%s.csv' every ::1 using 1:2:(%.12g):(%.12g):6 with boxxyerror fs solid noborder lc palette notitle\n",
                     name.c_str(), summary.lo, summary.hi, axis[slice.axis], slice.at, axis[u], axis[v],
                     name.c_str(), h, h);
  }
}

/// The stiffness maps' extremes over their valid points (N/um, um), the first of equal ones.
MapsSummary::StiffnessExtremes stiffness_extremes(const StiffnessFaces& faces) {
  MapsSummary::StiffnessExtremes e;
  e.k_lo = e.d_lo = std::numeric_limits<double>::infinity();
  e.k_hi = e.d_hi = -std::numeric_limits<double>::infinity();
  for (int f = 0; f < 6; ++f)
    for (std::size_t k = 0; k < faces.point[f].size(); ++k) {
      if (!faces.valid[f][k]) continue;
      const double km = 1e-3 * faces.min_stiffness[f][k], d = 1e3 * faces.deflection[f][k].norm();
      require_finite(Eigen::Vector2d(km, d), "stiffness on a face");
      if (km < e.k_lo) e.k_lo = km, e.k_at_min = faces.point[f][k];
      e.k_hi = std::max(e.k_hi, km);
      if (d > e.d_hi) e.d_hi = d, e.d_at_max = faces.point[f][k];
      e.d_lo = std::min(e.d_lo, d);
    }
  if (!std::isfinite(e.k_lo)) throw KinematicsError("maps: no point of the cube's faces has a stiffness (no pose, or the springs singular)");
  return e;
}

}  // namespace

FaceSummary face_extremes(const FaceGrid& faces) {
  FaceSummary s;
  for (int f = 0; f < 6; ++f)
    for (std::size_t k = 0; k < faces.point[f].size(); ++k) {
      if (!faces.valid[f][k]) continue;
      const Eigen::Vector3d& Q = faces.point[f][k];
      const double um = 1e3 * faces.value[f][k];
      require_finite(Eigen::Vector2d(um, Q.sum()), "face value");
      if (um > s.hi) {
        s.hi = um;
        s.at_max = Q;
      }
      s.lo = std::min(s.lo, um);
    }
  return s;
}

MapsComputation maps_prepare(const Config& config, const MapsOptions& o) {
  check_bounds("--grid", o.grid, bounds::rays);
  check_bounds("--samples", o.samples, bounds::ray_samples);
  check_bounds("--face-grid", o.face_grid, bounds::face_grid);
  check_bounds("--threads", o.threads, bounds::threads);
  require_cube_in_workspace(config, "maps");
  MapsComputation c;
  c.slice_planes = slice_planes(o.slice, *config.cube);
  // The paper's model: the direct maps and all 15 base matrices' (its Figures 3-10); a full
  // model: the direct maps (its base matrices would be one per nonzero of U_x).
  c.model = sweep_model(config, false);
  return c;
}

void maps_compute(const Config& config, const MapsOptions& o, MapsComputation& c) {
  const Cube& cube = *config.cube;
  ProgressBar bar("maps");
  const SweepOptions options = sweep_options(o.grid, o.samples, o.threads, bar, o.cancel);
  c.setup = prepare_sweep(c.model, cube, options);
  require_status(c.setup.status, format("maps: cube centre (%g, %g, %g) mm, side %g mm: a corner", cube.center[0],
                                        cube.center[1], cube.center[2], cube.side));
  c.grid = ray_grid(c.setup, c.model, cube, options, true);
  bar.finish();
  throw_if_cancelled(o.cancel);
  c.faces = largest_uncertainty_on_faces(config.model, cube, o.face_grid, o.threads, cancel_flag(o.cancel));
  throw_if_cancelled(o.cancel);
  for (const auto& [axis, at] : c.slice_planes) {
    c.slices.push_back(largest_uncertainty_on_slice(config.model, cube, axis, at, o.face_grid, o.threads, cancel_flag(o.cancel)));
    throw_if_cancelled(o.cancel);
  }
  if (config.stiffness) {
    c.stiffness = stiffness_on_faces(config, cube, o.face_grid, o.threads, cancel_flag(o.cancel));
    throw_if_cancelled(o.cancel);
  }
}

std::vector<RayMapPoint> ray_map_max(const MapsComputation& c, int function) {
  const double deg = 180.0 / std::numbers::pi;
  const SweepSetup& setup = c.setup;
  std::vector<RayMapPoint> out;
  for (int i = 0; i < setup.n; ++i)
    for (int j = 0; j < setup.n; ++j) {
      const RayGrid::Ray& r = c.grid.rays[static_cast<std::size_t>(i * setup.n + j)];
      if (r.hit) out.push_back({setup.alpha(i) * deg, setup.beta(j) * deg, r.hi[static_cast<std::size_t>(function)]});
    }
  return out;
}

int base_map_function(const MapsComputation& c, const std::string& input, int element) {
  if (!c.model.closed_form) return -1;
  for (int b = 0; b < 15; ++b) {
    const auto [i, j] = kBaseMatrices[static_cast<std::size_t>(b)];
    if (i == j && input == kInput[i]) return kBaseOffset + 6 * b + element;
  }
  return -1;
}

MapsSummary compute(const Config& config, const MapsOptions& o) {
  if (o.out.empty()) throw UsageError("maps: --out FOLDER is required");
  MapsSummary s;
  s.maps = maps_prepare(config, o);
  s.plots = !o.no_plots;
  if (s.plots) {
    s.gnuplot = find_on_path("gnuplot");
    if (s.gnuplot.empty())
      throw UsageError("maps: gnuplot not found on PATH (Debian: apt-get install gnuplot-nox), or pass --no-plots");
  }
  maps_compute(config, o, s.maps);
  s.config_source = config.source;
  s.cube = *config.cube;
  s.out = o.out;
  s.face_grid = o.face_grid;
  s.map_count = map_specs(s.maps.model).size();
  s.faces = face_extremes(s.maps.faces);
  for (const SliceGrid& sl : s.maps.slices) {
    s.slice_extremes.push_back(slice_extremes(sl));
    s.slice_names.push_back(slice_name(sl));
  }
  if (s.maps.stiffness) s.stiffness = stiffness_extremes(*s.maps.stiffness);
  return s;
}

void write_maps(MapsSummary& s) {
  const Cube& cube = s.cube;
  const SweepSetup& setup = s.maps.setup;
  StagingDir out(s.out);
  const std::string where = format("cube centre (%g, %g, %g) mm, side %g mm; %dx%d rays over (alpha, beta); config %s",
                                   cube.center[0], cube.center[1], cube.center[2], cube.side, setup.n, setup.n,
                                   s.config_source.c_str());
  std::string script =
      "set terminal pngcairo size 900,700 noenhanced font ',10'\n"
      "set datafile separator ','\nset palette rgbformulae 33,13,10\nset xlabel 'alpha [deg]'\n"
      "set ylabel 'beta [deg]'\nset size ratio -1\nset grid front\nset autoscale fix\n";
  write_ray_maps(out, map_specs(s.maps.model), setup, s.maps.grid, where, s.plots, script);
  const std::string face_where = format("cube centre (%g, %g, %g) mm, side %g mm; %dx%d points on each face; config %s",
                                        cube.center[0], cube.center[1], cube.center[2], cube.side, s.face_grid, s.face_grid,
                                        s.config_source.c_str());
  write_face_map(out, s.maps.faces, s.faces, cube, s.face_grid, face_where, s.plots, script);
  const std::string slice_where = format("cube centre (%g, %g, %g) mm, side %g mm; config %s", cube.center[0], cube.center[1],
                                         cube.center[2], cube.side, s.config_source.c_str());
  for (std::size_t k = 0; k < s.maps.slices.size(); ++k)
    write_slice_map(out, s.maps.slices[k], s.slice_extremes[k], s.slice_names[k], cube, slice_where, s.plots, script);
  if (s.maps.stiffness) write_stiffness_face_maps(out, *s.maps.stiffness, *s.stiffness, cube, s.face_grid, face_where, s.plots, script);
  if (s.plots) {
    std::ofstream gp(out.folder() + "/maps.gp");  // gnuplot's script: staged, not committed
    gp << script;
    gp.close();
    if (!gp) throw OutputError("cannot write into the output folder '" + s.out + "' (disk full?)");
    run_gnuplot(s.gnuplot, out.folder(), "maps.gp");
  }
  s.files = out.commit();
}

nlohmann::ordered_json to_json(const MapsSummary& s) {
  const char* ax[3] = {"x", "y", "z"};
  nlohmann::ordered_json j;
  j["command"] = "maps";
  j["config"] = s.config_source;
  j["status"] = "ok";
  j["out"] = s.out;
  j["grid"] = s.maps.setup.n;
  j["grid_rays_crossing"] = s.maps.grid.hits;
  j["evaluations"] = s.maps.grid.evaluations;
  j["largest_standard_uncertainty_on_faces"] = {{"min", 1e-3 * s.faces.lo}, {"max", 1e-3 * s.faces.hi}, {"max_at", to_json_vector(s.faces.at_max)}};
  if (!s.maps.slices.empty()) {
    nlohmann::ordered_json slices = nlohmann::ordered_json::array();
    for (std::size_t k = 0; k < s.maps.slices.size(); ++k) {
      const SliceGrid& sl = s.maps.slices[k];
      const FaceSummary& m = s.slice_extremes[k];
      slices.push_back({{"axis", ax[sl.axis]}, {"at", sl.at}, {"file", s.slice_names[k] + ".csv"}, {"min", 1e-3 * m.lo}, {"max", 1e-3 * m.hi},
                        {"max_at", to_json_vector(m.at_max)}});
    }
    j["slices"] = slices;
  }
  if (s.stiffness) {
    const MapsSummary::StiffnessExtremes& e = *s.stiffness;
    j["stiffness_on_faces"] = {{"file", "stiffness_faces.csv"},
                               {"min_translational_stiffness", {{"min", e.k_lo}, {"max", e.k_hi}, {"min_at", to_json_vector(e.k_at_min)}, {"unit", "N/um"}}}};
    if (s.maps.stiffness->loaded)
      j["stiffness_on_faces"]["deflection"] = {{"min", 1e-3 * e.d_lo}, {"max", 1e-3 * e.d_hi}, {"max_at", to_json_vector(e.d_at_max)}};
  }
  j["files"] = s.files;
  return j;
}

std::string to_text(const MapsSummary& s) {
  const char* ax[3] = {"x", "y", "z"};
  const SweepSetup& setup = s.maps.setup;
  const Eigen::Vector3d& at_max = s.faces.at_max;
  std::string t = format("Wrote %zu files into %s: %zu maps of the per-ray min and max (CSV%s) over %ld rays of a %dx%d grid,\n"
                         "and the largest standard uncertainty on the cube's faces: %.4f to %.4f um, largest at "
                         "Q = (%.3f, %.3f, %.3f) mm (largest_uncertainty_faces.csv%s)\n",
                         s.files.size(), s.out.c_str(), s.map_count, s.plots ? " and PNG" : "", s.maps.grid.hits, setup.n, setup.n,
                         s.faces.lo, s.faces.hi, at_max[0], at_max[1], at_max[2], s.plots ? ", .png" : "");
  for (std::size_t k = 0; k < s.maps.slices.size(); ++k) {
    const SliceGrid& sl = s.maps.slices[k];
    const FaceSummary& m = s.slice_extremes[k];
    t += format("slice %s = %g mm: %.4f to %.4f um, largest at Q = (%.3f, %.3f, %.3f) mm (%s.csv%s)\n", ax[sl.axis], sl.at, m.lo, m.hi,
                m.at_max[0], m.at_max[1], m.at_max[2], s.slice_names[k].c_str(), s.plots ? ", .png" : "");
  }
  if (s.stiffness) {
    const MapsSummary::StiffnessExtremes& e = *s.stiffness;
    t += format("the smallest translational stiffness on the faces: %.3f to %.3f N/um, smallest at Q = (%.3f, %.3f, %.3f) mm "
                "(stiffness_faces.csv%s)\n",
                e.k_lo, e.k_hi, e.k_at_min[0], e.k_at_min[1], e.k_at_min[2], s.plots ? ", min_stiffness_faces.png" : "");
    if (s.maps.stiffness->loaded)
      t += format("the deflection under the config's loads on the faces: %.3f to %.3f um, largest at Q = (%.3f, %.3f, %.3f) mm%s\n", e.d_lo,
                  e.d_hi, e.d_at_max[0], e.d_at_max[1], e.d_at_max[2], s.plots ? " (deflection_faces.png)" : "");
  }
  return t;
}

Result maps(const Config& config, const MapsOptions& o) {
  MapsSummary s = compute(config, o);
  write_maps(s);
  Result result = rendered(s, o.json);
  return result;
}

}  // namespace tricept::app
