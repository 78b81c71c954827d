// tricept-unc compensate: a program (G-code or a CSV of points) corrected for a calibrated machine
// whose controller keeps its nominal kinematics: every point Q becomes the commanded point Q_c
// with FK_calibrated(IK_controller(Q_c)) = Q (compensate_point), written as the same program.
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <optional>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "app/analyses.hpp"
#include "app/model.hpp"
#include "app/options.hpp"
#include "io/config.hpp"
#include "io/csv.hpp"
#include "io/errors.hpp"
#include "io/interrupt.hpp"
#include "io/output.hpp"
#include "io/path_input.hpp"
#include "io/sha256.hpp"
#include "io/staging.hpp"
#include "io/text.hpp"
#include "tricept/compensation.hpp"
#include "tricept/kinematics/inverse.hpp"
#include "tricept/support/parallel.hpp"
#include "tricept/support/symmetric3.hpp"

namespace tricept::app {
namespace {

std::string whole_file(const std::string& path, const char* what) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (f == nullptr) throw UsageError(format("compensate: cannot read %s '%s': %s", what, path.c_str(), std::strerror(errno)));
  std::string text;
  char buffer[65536];
  for (std::size_t n; (n = std::fread(buffer, 1, sizeof buffer, f)) > 0;) text.append(buffer, n);
  std::fclose(f);
  return text;
}

/// The controller's config: --controller, else the nominal the calibration records (unchanged
/// since: its SHA-256 is checked).
Config controller_config(const CompensateOptions& o, const Config& cal) {
  if (!o.controller.empty()) return load_config_file(o.controller);
  if (cal.calibration_nominal.empty())
    throw UsageError("compensate: " + o.calibration + " records no nominal config (not written by tricept-unc calibrate?): "
                     "give the controller's with --controller NOMINAL.yaml");
  if (cal.calibration_nominal == "paper") return parse_config(paper_config_text(), "<built-in: data/tricept-paper.yaml>");
  const std::string text = whole_file(cal.calibration_nominal, "the calibration's nominal config");
  if (sha256_hex(text) != cal.calibration_nominal_sha256)
    throw UsageError("compensate: " + cal.calibration_nominal + " has changed since the calibration (its SHA-256 differs from the one "
                     + o.calibration + " records): give the controller's config with --controller");
  return parse_config(text, cal.calibration_nominal);
}

/// Refuses a calibration of another machine than the controller's: a joint, the tool or the
/// central joint more than 1 mm apart, a rod scale beyond 1e-3, or other strokes.
void require_same_machine(const Geometry<double>& controller, const Geometry<double>& machine, const std::string& cal,
                          const std::string& ctl) {
  double worst = 0.0;
  std::string what;
  const auto check = [&](const Eigen::Vector3d& a, const Eigen::Vector3d& b, const std::string& name) {
    const double d = (a - b).norm();
    if (d > worst) worst = d, what = name;
  };
  const char* rods = "ABC";
  for (int i = 0; i < kRodCount; ++i) {
    check(controller.base_joints[i], machine.base_joints[i], std::string("base joint ") + rods[i]);
    check(controller.platform_joints[i], machine.platform_joints[i], std::string("platform joint ") + rods[i]);
  }
  check(controller.tool, machine.tool, "the tool");
  check(controller.central_joint, machine.central_joint, "the central joint");
  check(controller.rod_offset, machine.rod_offset, "a rod offset");
  if (worst > 1.0)
    throw UsageError(format("compensate: %s is a calibration of another machine than the controller's %s (%s differs by %.3f mm; a "
                            "calibration moves parts by micrometres)", cal.c_str(), ctl.c_str(), what.c_str(), worst));
  if ((machine.rod_scale - controller.rod_scale).cwiseAbs().maxCoeff() > 1e-3 || machine.stroke_min != controller.stroke_min ||
      machine.stroke_max != controller.stroke_max)
    throw UsageError(format("compensate: %s is a calibration of another machine than the controller's %s (its rod scales or stroke differ)",
                            cal.c_str(), ctl.c_str()));
}

/// A number for the program: fixed, 6 decimals (1 nm), no negative zero.
std::string coordinate(double v) {
  std::string s = format("%.6f", v);
  if (s == "-0.000000") s = "0.000000";
  return s;
}

/// A feed for the program: mm/min to 6 decimals, trailing zeros dropped.
std::string feed_word(double mm_per_min) {
  std::string s = format("%.6f", mm_per_min);
  while (!s.empty() && s.back() == '0') s.pop_back();
  if (!s.empty() && s.back() == '.') s.pop_back();
  return "F" + s;
}

/// A G-code line taken apart: its words that stay (everything but the coordinates X Y Z I J K
/// R, the motion words G0-G3 and the modes G20 G21 G90 G91, which the compensated program fixes
/// once: absolute millimetres), its N word, and its comments. `unit_mm` is the program's length
/// unit in mm (1, or 25.4 after G20), modal across lines: a G20 or G21 on the line sets it for
/// the whole line (as PathReader reads its coordinates), and every kept word that carries a
/// length follows it into millimetres: F, a feed in length units a minute (G94; G93 and G95 are
/// refused by the reader), becomes mm/min.
struct CompensatedLine {
  std::string n_word, kept, comment;
  bool g10 = false;  ///< G10 L2/L20: G54's origin set (written back as G10 L2 P1 with the origin in mm)
  bool g53 = false;  ///< machine coordinates on this line
};

CompensatedLine split_gcode(std::string_view raw, double& unit_mm) {
  CompensatedLine out;
  std::string code;
  int depth = 0;
  for (std::size_t k = 0; k < raw.size(); ++k) {
    const char c = raw[k];
    if (depth == 0 && c == ';') {
      out.comment += std::string(raw.substr(k));
      break;
    }
    if (c == '(') depth = 1;
    if (depth > 0) out.comment += c;
    else code += c;
    if (c == ')') depth = 0, code += ' ';
  }
  struct Word {
    char letter;
    std::string number;
  };
  std::vector<Word> words;
  std::size_t k = 0;
  while (k < code.size()) {
    const char c = static_cast<char>(std::toupper(static_cast<unsigned char>(code[k])));
    if (c == ' ' || c == '\t') {
      ++k;
      continue;
    }
    std::size_t e = k + 1;
    while (e < code.size() && (std::isdigit(static_cast<unsigned char>(code[e])) || code[e] == '.' || code[e] == '-' || code[e] == '+' || code[e] == ' '))
      ++e;
    std::string number = code.substr(k + 1, e - k - 1);
    number.erase(std::remove(number.begin(), number.end(), ' '), number.end());
    words.push_back({c, std::move(number)});
    k = e;
  }
  // The line's unit first: G20 X1 F40 and F40 X1 G20 are the same line.
  for (const Word& w : words) {
    double g = -1.0;
    if (w.letter == 'G' && read_number(w.number, g) == NumberStatus::ok && (g == 20 || g == 21)) unit_mm = g == 20 ? 25.4 : 1.0;
  }
  for (const Word& w : words) {
    const char c = w.letter;
    double g = -1.0;
    if (c == 'G') (void)read_number(w.number, g);
    if (c == 'G' && g == 10) out.g10 = true;
    if (c == 'G' && g == 53) out.g53 = true;
    const bool dropped = std::strchr("XYZIJKRLP", c) != nullptr ||
                         (c == 'G' && (g == 0 || g == 1 || g == 2 || g == 3 || g == 10 || g == 20 || g == 21 || g == 90 || g == 91));
    std::string word = std::string(1, c) + w.number;
    double f = 0.0;
    if (c == 'F' && unit_mm != 1.0 && read_number(w.number, f) == NumberStatus::ok) word = feed_word(f * unit_mm);
    if (c == 'N') out.n_word = word;
    else if (!dropped) out.kept += (out.kept.empty() ? "" : " ") + word;
  }
  return out;
}

/// What the run found.
struct CompensationSummary {
  long points = 0, lines = 0;
  double largest = 0.0, sum_sq = 0.0;  ///< |Q_c - Q| [mm]
  long largest_line = 0;
  double worst_u = 0.0;  ///< the largest sqrt(lambda_max) of the calibrated machine at a target [mm]
  long worst_u_line = 0;
  Eigen::Vector3d worst_u_at = Eigen::Vector3d::Zero();
  int max_iterations = 0;
};

/// A volumetric compensation table: the corrections Q_c - Q at the nodes of an n^3 grid over
/// the cube, x fastest, then y, then z.
struct Table {
  int n = 0;
  Cube cube;
  std::vector<Eigen::Vector3d> d;  ///< [mm]
  const Eigen::Vector3d& at(int i, int j, int k) const { return d[static_cast<std::size_t>((k * n + j) * n + i)]; }
  double spacing() const { return cube.side / (n - 1); }
  /// Trilinear interpolation of the corrections at Q (inside the cube).
  Eigen::Vector3d interpolate(const Eigen::Vector3d& Q) const {
    const Eigen::Vector3d u = (Q - cube.lower()) / spacing();
    int c[3];
    double f[3];
    for (int a = 0; a < 3; ++a) {
      c[a] = std::clamp(static_cast<int>(std::floor(u[a])), 0, n - 2);
      f[a] = u[a] - c[a];
    }
    Eigen::Vector3d r = Eigen::Vector3d::Zero();
    for (int corner = 0; corner < 8; ++corner) {
      const int di = corner & 1, dj = (corner >> 1) & 1, dk = (corner >> 2) & 1;
      const double w = (di ? f[0] : 1 - f[0]) * (dj ? f[1] : 1 - f[1]) * (dk ? f[2] : 1 - f[2]);
      r += w * at(c[0] + di, c[1] + dj, c[2] + dk);
    }
    return r;
  }
};

/// The corrections at the points of an m^3 grid over the cube (x fastest), on threads; throws
/// KinematicsError at a point the calibrated machine cannot reach within its stroke.
std::vector<Eigen::Vector3d> corrections_on_grid(const Geometry<double>& controller, const Geometry<double>& machine, const Cube& cube,
                                                 int m, int threads) {
  std::vector<Eigen::Vector3d> d(static_cast<std::size_t>(m) * m * m);
  std::vector<Status> status(d.size(), Status::ok);
  const double h = cube.side / (m - 1);
  parallel_for(m * m, threads, [&](int jk) {
    const int j = jk % m, k = jk / m;
    for (int i = 0; i < m; ++i) {
      const std::size_t at = static_cast<std::size_t>((k * m + j) * m + i);
      const Eigen::Vector3d Q = cube.lower() + h * Eigen::Vector3d(i, j, k);
      const CompensationResult c = compensate_point(controller, machine, Q);
      status[at] = c.status;
      d[at] = c.commanded_point - Q;
    }
  }, interrupt_flag());
  throw_if_interrupted();
  for (std::size_t at = 0; at < d.size(); ++at)
    if (status[at] != Status::ok) {
      const int i = static_cast<int>(at % m), j = static_cast<int>(at / m % m), k = static_cast<int>(at / m / m);
      const Eigen::Vector3d Q = cube.lower() + h * Eigen::Vector3d(i, j, k);
      throw KinematicsError(format("compensate: --table: the grid point (%.4f, %.4f, %.4f) mm of the cube cannot be compensated (%s): "
                                   "give a calibration whose workspace.cube the machine reaches", Q[0], Q[1], Q[2],
                                   std::string(to_string(status[at])).c_str()));
    }
  return d;
}

/// The table of n^3 nodes and its interpolation error: the largest |interpolated - exact| over
/// the points of the grid twice as fine that are not nodes (cell, face and edge centres) [mm].
std::pair<Table, double> table_with_error(const Geometry<double>& controller, const Geometry<double>& machine, const Cube& cube, int n,
                                          int threads) {
  const int m = 2 * n - 1;
  const std::vector<Eigen::Vector3d> fine = corrections_on_grid(controller, machine, cube, m, threads);
  Table t;
  t.n = n;
  t.cube = cube;
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) t.d.push_back(fine[static_cast<std::size_t>((2 * k * m + 2 * j) * m + 2 * i)]);
  double worst = 0.0;
  const double h = cube.side / (m - 1);
  for (int k = 0; k < m; ++k)
    for (int j = 0; j < m; ++j)
      for (int i = 0; i < m; ++i) {
        if (i % 2 == 0 && j % 2 == 0 && k % 2 == 0) continue;
        const Eigen::Vector3d Q = cube.lower() + h * Eigen::Vector3d(i, j, k);
        worst = std::max(worst, (t.interpolate(Q) - fine[static_cast<std::size_t>((k * m + j) * m + i)]).norm());
      }
  return {std::move(t), worst};
}

Result compensation_table(const CompensateOptions& o, const Config& cal, const Config& ctl) {
  Result out;
  if (!cal.cube) throw UsageError("compensate: --table: " + o.calibration + " has no workspace.cube (the table's extent)");
  if (!(o.step > 0.0) && !(o.max_error_um > 0.0)) throw UsageError("compensate: --table needs --step MM or --max-error UM");
  if (o.step > 0.0 && o.max_error_um > 0.0) throw UsageError("compensate: give --step or --max-error, not both");
  const Cube& cube = *cal.cube;
  const int threads = resolve_threads(o.threads);
  std::pair<Table, double> best;
  if (o.step > 0.0) {
    const double cells = std::ceil(cube.side / o.step - 1e-9);
    if (cells > 256) throw UsageError(format("compensate: --step %g mm: more than 256 cells along the cube's side %g mm", o.step, cube.side));
    best = table_with_error(ctl.model.geometry, cal.model.geometry, cube, static_cast<int>(std::max(1.0, cells)) + 1, threads);
  } else {
    // Halve the spacing until trilinear interpolation is within the stated error.
    for (int n = 3;; n = 2 * n - 1) {
      best = table_with_error(ctl.model.geometry, cal.model.geometry, cube, n, threads);
      if (1e3 * best.second <= o.max_error_um) break;
      if (n > 129)
        throw UsageError(format("compensate: --max-error %g um: not reached with 256 cells a side (%.4g um at a spacing of %g mm)",
                                o.max_error_um, 1e3 * best.second, cube.side / (n - 1)));
    }
  }
  const Table& t = best.first;
  double largest = 0.0;
  for (const Eigen::Vector3d& d : t.d) largest = std::max(largest, d.norm());
  std::string csv = format("# tricept-unc compensate --table: corrections for the calibrated machine %s (sha256 %s), controller %s\n",
                           o.calibration.c_str(), sha256_hex(whole_file(o.calibration, "the calibration")).c_str(), ctl.source.c_str());
  csv += format("# a %dx%dx%d grid over the cube centre (%.6f, %.6f, %.6f) mm, side %.6f mm: spacing %.6f mm, x fastest, then y, then z\n",
                t.n, t.n, t.n, cube.center[0], cube.center[1], cube.center[2], cube.side, t.spacing());
  csv += format("# command the point Q + (dx, dy, dz) for the target Q; trilinear interpolation errs at most %.6f um (checked on the grid "
                "twice as fine)\nx,y,z,dx,dy,dz\n", 1e3 * best.second);
  for (int k = 0; k < t.n; ++k)
    for (int j = 0; j < t.n; ++j)
      for (int i = 0; i < t.n; ++i) {
        const Eigen::Vector3d Q = cube.lower() + t.spacing() * Eigen::Vector3d(i, j, k);
        const Eigen::Vector3d& d = t.at(i, j, k);
        csv += coordinate(Q[0]) + "," + coordinate(Q[1]) + "," + coordinate(Q[2]) + "," + format("%.9f,%.9f,%.9f\n", d[0], d[1], d[2]);
      }
  AtomicFile file(o.table);
  file.write(csv);
  file.commit();
  if (o.json) {
    nlohmann::ordered_json j;
    j["command"] = "compensate";
    j["table"] = o.table;
    j["calibration"] = o.calibration;
    j["controller"] = ctl.source;
    j["nodes_per_side"] = t.n;
    j["spacing_mm"] = t.spacing();
    j["interpolation_error_mm"] = best.second;
    j["largest_correction_mm"] = largest;
    out.document = j;
  } else {
    out.text = format("compensate: a %dx%dx%d table (spacing %.4f mm) over the cube of %s written to %s; largest correction %.4f um; "
                      "trilinear interpolation errs at most %.6f um (checked at the %d points of the grid twice as fine between the nodes)\n",
                      t.n, t.n, t.n, t.spacing(), o.calibration.c_str(), o.table.c_str(), 1e3 * largest, 1e3 * best.second,
                      (2 * t.n - 1) * (2 * t.n - 1) * (2 * t.n - 1) - t.n * t.n * t.n);
  }
  return finish(out, kExitOk);
}

}  // namespace

Result compensate(const CompensateOptions& o) {
  Result out;
  check_member("--format", o.format, members::path_formats);
  check_bounds("--chord", o.chord, bounds::chord);
  check_bounds("--densify", o.densify, bounds::densify);
  check_bounds("--coverage-factor", o.coverage_factor, bounds::coverage_factor);
  check_bounds("--threads", o.threads, bounds::threads);
  if (o.calibration.empty()) throw UsageError("compensate: --calibration CAL.yaml is required (a config written by calibrate --out)");
  if (!o.table.empty()) {
    if (!o.program.empty() || !o.out.empty()) throw UsageError("compensate: --table writes a table instead of a program: give no program and no --out");
  } else {
    if (o.step > 0.0 || o.max_error_um > 0.0) throw UsageError("compensate: --step and --max-error are for --table");
    if (o.program.empty() || o.program == "-") throw UsageError("compensate: give the program as a file (G-code or CSV), or --table FILE");
    if (o.out.empty()) throw UsageError("compensate: --out FILE is required (the compensated program)");
  }
  const Config cal = load_config_file(o.calibration);
  const Config ctl = controller_config(o, cal);
  require_same_machine(ctl.model.geometry, cal.model.geometry, o.calibration, ctl.source);
  if (!o.table.empty()) return compensation_table(o, cal, ctl);

  PathReaderOptions ro;
  ro.format = path_format(o.format, o.program, "compensate");
  const bool gcode = ro.format == PathFormat::gcode;
  if (!gcode && o.densify > 0.0) throw UsageError("compensate: --densify: a CSV's points are the program; it applies to G-code");
  ro.densify = o.densify;
  ro.chord_tolerance = o.chord;
  ro.prefix = "compensate: ";
  if (!o.work_offset.empty()) set_work_offset(ro, o.work_offset, "compensate");
  Eigen::Vector3d offset(ro.work_offset[0], ro.work_offset[1], ro.work_offset[2]);  // G54's origin in effect (G10 moves it)
  std::size_t offset_change = 0;

  // Two readers of the program: the points (PathReader: arcs, increments, units, offsets) and its
  // lines as written (to keep their other words and comments).
  const auto open = [&] {
    std::FILE* f = std::fopen(o.program.c_str(), "rb");
    if (f == nullptr) throw UsageError("compensate: cannot read '" + o.program + "': " + std::strerror(errno));
    return std::unique_ptr<std::FILE, int (*)(std::FILE*)>(f, std::fclose);
  };
  const auto points_file = open(), lines_file = open();
  PathReader reader(points_file.get(), o.program, ro);
  LineReader lines(lines_file.get(), o.program, ro.max_line, "compensate: ");
  std::vector<PathPoint> chunk;
  std::size_t next = 0;
  bool more = true;
  const auto pull = [&]() -> const PathPoint* {  // the next point, or none at the end
    while (next >= chunk.size()) {
      if (!more) return nullptr;
      more = reader.next(chunk, 4096);
      next = 0;
      if (chunk.empty() && !more) return nullptr;
    }
    return &chunk[next];
  };

  const std::string cal_sha = sha256_hex(whole_file(o.calibration, "the calibration"));
  AtomicFile file(o.out);
  std::string text;
  const auto flush = [&] {
    file.write(text);
    text.clear();
  };
  CompensationSummary sum;
  int csv_columns[3] = {-1, -1, -1};
  bool csv_header = false, header_written = false;
  std::vector<std::string_view> fields;
  const auto header = [&]() {
    if (header_written || !gcode) return;
    text += format("(tricept-unc compensate: for the calibrated machine %s, sha256 %s)\n", o.calibration.c_str(), cal_sha.c_str());
    text += format("(controller kinematics: %s; arcs as chords within %g mm%s)\n", ctl.source.c_str(), o.chord,
                   o.densify > 0.0 ? format(", moves split every %g mm", o.densify).c_str() : "");
    text += "G21 G90 (the compensated coordinates: absolute, mm)\n";
    header_written = true;
  };
  double unit_mm = 1.0;  // the program's length unit (G20, G21), for its kept words
  std::string_view raw;
  while (lines.next(raw)) {
    throw_if_interrupted();
    const long ln = lines.line();
    (void)pull();  // the reader past this line: its G10 seen
    for (const auto& ch = reader.offset_changes(); offset_change < ch.size() && ch[offset_change].line <= ln; ++offset_change)
      offset = Eigen::Vector3d(ch[offset_change].offset[0], ch[offset_change].offset[1], ch[offset_change].offset[2]);
    // The line taken apart once: its words for the output, G53 for its points' frame.
    const CompensatedLine g = gcode ? split_gcode(raw, unit_mm) : CompensatedLine{};
    const Eigen::Vector3d frame = g.g53 ? Eigen::Vector3d::Zero() : offset;  // machine -> the line's frame
    // This line's points.
    std::vector<std::pair<Eigen::Vector3d, bool>> compensated;  // Q_c in the program's frame, rapid
    for (const PathPoint* p = pull(); p != nullptr && p->line == ln; p = (++next, pull())) {
      const Eigen::Vector3d Q(p->x, p->y, p->z);  // machine frame (the offset added)
      const CompensationResult c = compensate_point(ctl.model.geometry, cal.model.geometry, Q);
      if (c.status != Status::ok) {
        // Why, in the machine's terms: the calibrated machine's own inverse kinematics of the target.
        const InverseResult<double> reach = inverse_kinematics(cal.model.geometry, Q);
        std::string why = reach.status == Status::out_of_stroke
                              ? "out of stroke: " + out_of_stroke_rods(reach.rods, reach.in_stroke) +
                                    format(" (stroke [%g, %g] mm)", cal.model.geometry.stroke_min, cal.model.geometry.stroke_max)
                          : reach.status == Status::ok
                              ? (c.status == Status::out_of_stroke ? "the calibrated machine reaches it only outside its stroke"
                                                                   : "the correction did not converge (" + std::string(to_string(c.status)) + ")")
                              : "unreachable (" + std::string(to_string(reach.status)) + ")";
        // A program written in work coordinates read as machine coordinates: its points near the origin.
        if (o.work_offset.empty() && Q.norm() <= 0.5 * cal.model.geometry.stroke_min)
          why += "; the program's points lie near the origin: in work coordinates? (G54 with --work-offset X,Y,Z, the origin in the machine frame)";
        throw KinematicsError(format("compensate: %s:%ld: the target (%.4f, %.4f, %.4f) mm cannot be compensated: %s", o.program.c_str(),
                                     ln, Q[0] - frame[0], Q[1] - frame[1], Q[2] - frame[2], why.c_str()));
      }
      const double d = (c.commanded_point - Q).norm();
      ++sum.points;
      sum.sum_sq += d * d;
      sum.max_iterations = std::max(sum.max_iterations, c.iterations);
      if (d > sum.largest) sum.largest = d, sum.largest_line = ln;
      // What the compensated machine still misses there: the calibration's U_y at the target.
      const InverseResult<double> ik = inverse_kinematics(cal.model.geometry, Q);
      const Eigen::Matrix3d U = model_sensitivity(cal, ik.trig, ik.pose.z, ik.rods, format("compensate: line %ld", ln)).U_y;
      const double u = std::sqrt(std::max(largest_eigenvalue_symmetric3(U), 0.0));
      if (u > sum.worst_u) sum.worst_u = u, sum.worst_u_line = ln, sum.worst_u_at = Q - frame;
      compensated.emplace_back(c.commanded_point - frame, p->rapid);
    }
    if (gcode) {
      if (!raw.empty() && raw.front() == '%') {
        text += std::string(raw) + "\n";
        continue;
      }
      header();
      if (g.g10) {
        // G54's origin as the program set it, in mm and machine coordinates (an L20's, which
        // depends on where the machine stands, made explicit: the compensated machine stands elsewhere).
        std::string l = g.n_word;
        l += (l.empty() ? "" : " ") + std::string("G10 L2 P1 X") + coordinate(offset[0]) + " Y" + coordinate(offset[1]) + " Z" + coordinate(offset[2]);
        if (!g.kept.empty()) l += " " + g.kept;
        if (!g.comment.empty()) l += " " + g.comment;
        text += l + "\n";
        continue;
      }
      if (compensated.empty()) {
        std::string l = g.n_word;
        if (!g.kept.empty()) l += (l.empty() ? "" : " ") + g.kept;
        if (!g.comment.empty()) l += (l.empty() ? "" : " ") + g.comment;
        if (!l.empty() || raw.empty()) text += l + "\n";
      } else {
        ++sum.lines;
        for (std::size_t k = 0; k < compensated.size(); ++k) {
          const auto& [q, rapid] = compensated[k];
          std::string l = k == 0 ? g.n_word : "";
          l += (l.empty() ? "" : " ") + std::string(rapid ? "G0" : "G1") + " X" + coordinate(q[0]) + " Y" + coordinate(q[1]) + " Z" +
               coordinate(q[2]);
          if (k == 0 && !g.kept.empty()) l += " " + g.kept;
          if (k == 0 && !g.comment.empty()) l += " " + g.comment;
          text += l + "\n";
        }
      }
    } else {
      // CSV: the same rows, x, y, z replaced.
      split_csv(raw, fields);
      if (!csv_header && !trim_field(raw).empty()) {
        for (std::size_t k = 0; k < fields.size(); ++k) {
          const std::string name = lower_case(std::string(trim_field(fields[k])));
          if (name == "x" || name == "y" || name == "z") csv_columns[name[0] - 'x'] = static_cast<int>(k);
        }
        csv_header = true;
        text += std::string(raw) + "\n";
        continue;
      }
      if (compensated.empty()) {
        text += std::string(raw) + "\n";
        continue;
      }
      ++sum.lines;
      std::string row;
      for (std::size_t k = 0; k < fields.size(); ++k) {
        if (k) row += ',';
        int axis = -1;
        for (int a = 0; a < 3; ++a)
          if (csv_columns[a] == static_cast<int>(k)) axis = a;
        row += axis >= 0 ? coordinate(compensated.front().first[axis]) : std::string(fields[k]);
      }
      text += row + "\n";
    }
    if (text.size() > (1 << 20)) flush();
  }
  if (sum.points == 0) throw UsageError("compensate: " + o.program + ": no points to compensate");
  flush();
  file.commit();

  const double k = o.coverage_factor, rms = std::sqrt(sum.sum_sq / static_cast<double>(sum.points));
  if (o.json) {
    nlohmann::ordered_json j;
    j["command"] = "compensate";
    j["program"] = o.program;
    j["calibration"] = o.calibration;
    j["calibration_sha256"] = cal_sha;
    j["controller"] = ctl.source;
    j["out"] = o.out;
    j["points"] = sum.points;
    j["lines"] = sum.lines;
    j["correction_mm"] = {{"largest", sum.largest}, {"largest_line", sum.largest_line}, {"rms", rms}};
    j["newton_iterations_max"] = sum.max_iterations;
    j["remaining"] = {{"coverage_factor", k},
                      {"sqrt_lambda_max_mm", sum.worst_u},
                      {"expanded_mm", k * sum.worst_u},
                      {"line", sum.worst_u_line},
                      {"at", to_json_vector(sum.worst_u_at)}};
    out.document = j;
  } else {
    out.text = format("compensate: %ld points on %ld lines of %s corrected for %s (controller: %s), written to %s\n", sum.points,
                      sum.lines, o.program.c_str(), o.calibration.c_str(), ctl.source.c_str(), o.out.c_str());
    out.text += format("correction |Q_c - Q|: largest %.4f um (line %ld), RMS %.4f um; Newton converged to 1e-9 mm in at most %d iterations\n",
                       1e3 * sum.largest, sum.largest_line, 1e3 * rms, sum.max_iterations);
    out.text += format("what the compensated machine still misses (the calibration's uncertainty): at most sqrt(lambda_max(U_y)) = %.4f um, "
                       "U = %.4f um (k = %g), at line %ld (%.4f, %.4f, %.4f) mm\n",
                       1e3 * sum.worst_u, 1e3 * k * sum.worst_u, k, sum.worst_u_line, sum.worst_u_at[0], sum.worst_u_at[1],
                       sum.worst_u_at[2]);
  }
  return finish(out, kExitOk);
}

}  // namespace tricept::app
