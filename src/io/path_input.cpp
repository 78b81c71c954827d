// The toolpath readers of `tricept-unc path` (path_input.hpp).
#include "io/path_input.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <numbers>

#include "io/errors.hpp"
#include "io/text.hpp"

namespace tricept::app {


PathFormat path_format(const std::string& format, const std::string& file, const std::string& command) {
  if (format == "csv") return PathFormat::csv;
  if (format == "gcode") return PathFormat::gcode;
  if (format != "auto") throw UsageError(command + ": --format: expected csv, gcode or auto, got '" + format + "'");
  const std::size_t dot = file.find_last_of('.');
  const std::string ext = dot == std::string::npos ? "" : file.substr(dot);
  if (ext == ".csv" || ext == ".CSV") return PathFormat::csv;
  if (ext == ".nc" || ext == ".NC" || ext == ".gcode" || ext == ".ngc" || ext == ".tap" || ext == ".cnc") return PathFormat::gcode;
  throw UsageError(command + ": cannot tell the format of '" + file + "' from its name: give --format csv or --format gcode");
}

void set_work_offset(PathReaderOptions& o, const Eigen::Vector3d& offset, const std::string& command) {
  for (int k = 0; k < 3; ++k) {
    if (!(std::abs(offset[k]) <= 1e6))
      throw UsageError(command + ": --work-offset: |" + std::string(1, "XYZ"[k]) + "| must be at most 1e6 mm");
    o.work_offset[k] = offset[k];
  }
  o.has_work_offset = true;
}

PathReader::PathReader(std::FILE* file, std::string name, PathReaderOptions options)
    : options_(options), reader_(file, std::move(name), options.max_line, options.prefix) {}

PathReader::~PathReader() = default;

void PathReader::fail(const std::string& why, long column) const { reader_.fail(why, column); }

namespace {
const double kNoOffset[3] = {0.0, 0.0, 0.0};
}  // namespace

void PathReader::move_to(const double to[3], bool interpolated, std::string extra, bool rapid, bool machine) {
  if (!std::isfinite(to[0]) || !std::isfinite(to[1]) || !std::isfinite(to[2]))
    fail("a coordinate beyond the range of doubles (after units and incremental moves)");
  const double* const offset = machine ? kNoOffset : options_.work_offset;
  if (options_.densify <= 0.0 && queue_.empty() && out_ != nullptr && out_->size() < out_limit_) {
    // What `next` would make of the queued move, without the queue.
    PathPoint& p = out_->emplace_back();
    p.x = to[0] + offset[0];  // program -> machine frame
    p.y = to[1] + offset[1];
    p.z = to[2] + offset[2];
    p.line = reader_.line();
    p.interpolated = interpolated;
    p.rapid = rapid;
    p.tool_length = -tool_offset_;
    if (!extra.empty()) p.extra = std::move(extra);
    restart_ = false;
    return;  // last_ is read only when densifying

  }
  Target t;
  for (int k = 0; k < 3; ++k) t.to[k] = to[k] + offset[k];  // program -> machine frame
  t.line = reader_.line();
  t.interpolated = interpolated;
  t.rapid = rapid;
  t.extra = std::move(extra);
  t.tool_length = -tool_offset_;
  if (restart_ && have_position_) {
    t.restart = true;
    for (int k = 0; k < 3; ++k) t.start[k] = position_[k] + options_.work_offset[k];
  }
  restart_ = false;
  queue_.push_back(std::move(t));
}

bool PathReader::next(std::vector<PathPoint>& out, std::size_t max_points) {
  out.clear();
  out_ = &out;
  out_limit_ = max_points;
  struct Release {  // no pointer to the chunk kept past the call
    PathReader& r;
    ~Release() { r.out_ = nullptr; }
  } release{*this};
  std::string_view line;
  while (out.size() < max_points) {
    if (step_ < steps_) {  // the segment being densified: its next point
      ++step_;
      PathPoint p;
      const double t = static_cast<double>(step_) / static_cast<double>(steps_);
      const bool end = step_ == steps_;
      p.x = end ? segment_.to[0] : from_[0] + t * (segment_.to[0] - from_[0]);
      p.y = end ? segment_.to[1] : from_[1] + t * (segment_.to[1] - from_[1]);
      p.z = end ? segment_.to[2] : from_[2] + t * (segment_.to[2] - from_[2]);
      p.line = segment_.line;
      p.interpolated = end ? segment_.interpolated : true;
      p.rapid = segment_.rapid;
      p.tool_length = segment_.tool_length;
      if (end) p.extra = segment_.extra;
      out.push_back(std::move(p));
      continue;
    }
    if (!queue_.empty()) {  // the next move: straight to it, or densified
      if (options_.densify <= 0.0) {  // no densifying: the point itself
        Target& t = queue_.front();
        PathPoint p;
        p.x = t.to[0], p.y = t.to[1], p.z = t.to[2];
        p.line = t.line;
        p.interpolated = t.interpolated;
        p.rapid = t.rapid;
        p.tool_length = t.tool_length;
        p.extra = std::move(t.extra);
        for (int k = 0; k < 3; ++k) last_[k] = t.to[k];
        have_last_ = true;
        out.push_back(std::move(p));
        queue_.pop_front();
        continue;
      }
      segment_ = std::move(queue_.front());
      queue_.pop_front();
      steps_ = 1;
      step_ = 0;
      if (have_last_ && options_.densify > 0.0) {
        const double dx = segment_.to[0] - last_[0], dy = segment_.to[1] - last_[1], dz = segment_.to[2] - last_[2];
        const double length = std::sqrt(dx * dx + dy * dy + dz * dz);
        const double n = std::ceil(length / options_.densify);
        if (n > 1e9) fail("--densify " + std::to_string(options_.densify) + " would put more than 1e9 points on one segment");
        steps_ = std::max(1L, static_cast<long>(n));
      }
      if (segment_.restart) {  // a tool offset changed: from the tool point where the machine stands
        for (int k = 0; k < 3; ++k) last_[k] = segment_.start[k];
        have_last_ = true;
        const double dx = segment_.to[0] - last_[0], dy = segment_.to[1] - last_[1], dz = segment_.to[2] - last_[2];
        const double n = std::ceil(std::sqrt(dx * dx + dy * dy + dz * dz) / options_.densify);
        if (n > 1e9) fail("--densify " + std::to_string(options_.densify) + " would put more than 1e9 points on one segment");
        steps_ = std::max(1L, static_cast<long>(n));
      }
      for (int k = 0; k < 3; ++k) {
        from_[k] = last_[k];
        last_[k] = segment_.to[k];
      }
      have_last_ = true;
      continue;
    }
    if (!reader_.next(line)) return !out.empty();
    if (options_.format == PathFormat::csv)
      csv_line(line);
    else
      gcode_line(line);
  }
  return true;
}

void PathReader::csv_line(std::string_view line) {
  if (trim_field(line).empty()) return;
  std::vector<std::string_view>& fields = fields_buffer_;
  std::vector<long>& columns = columns_buffer_;
  split_csv(line, fields, &columns);
  if (!header_done_) {
    fields_ = fields.size();
    for (std::size_t k = 0; k < fields.size(); ++k) {
      const std::string name = lower_case(std::string(trim_field(fields[k])));
      const int axis = name == "x" ? 0 : name == "y" ? 1 : name == "z" ? 2 : -1;
      if (axis >= 0) {
        if (column_[axis] >= 0) fail("column '" + name + "' appears twice in the header", columns[k]);
        column_[axis] = static_cast<int>(k);
      } else {
        if (!extra_header_.empty()) extra_header_ += ',';
        extra_header_ += trim_field(fields[k]);
      }
    }
    for (int axis = 0; axis < 3; ++axis)
      if (column_[axis] < 0)
        fail(std::string("the header has no column '") + "xyz"[axis] + "' (expected a header row naming x, y and z)");
    header_done_ = true;
    return;
  }
  if (fields.size() != fields_)
    fail("expected " + std::to_string(fields_) + " fields as in the header, got " + std::to_string(fields.size()));
  double to[3];
  for (int axis = 0; axis < 3; ++axis) {
    const std::size_t k = static_cast<std::size_t>(column_[axis]);
    const NumberStatus st = read_number(trim_field(fields[k]), to[axis]);
    if (st != NumberStatus::ok)
      fail(std::string("'") + std::string(trim_field(fields[k])) + "' is " + (st == NumberStatus::empty ? "not a finite number" : number_problem(st)) +
               " (column " + "xyz"[axis] + ")",
           columns[k]);
  }
  std::string extra;
  if (fields.size() > 3) {
    bool first = true;
    for (std::size_t k = 0; k < fields.size(); ++k) {
      if (static_cast<int>(k) == column_[0] || static_cast<int>(k) == column_[1] || static_cast<int>(k) == column_[2]) continue;
      if (!first) extra += ',';
      extra += fields[k];
      first = false;
    }
  }
  move_to(to, false, std::move(extra));
}

std::string PathReader::gcode_without_comments(std::string_view raw) const {
  // Comments: ( ... ) anywhere, ; to the end of the line.
  std::string line;
  int depth = 0;
  for (std::size_t k = 0; k < raw.size(); ++k) {
    const char c = raw[k];
    if (depth == 0 && c == ';') break;
    if (c == '(') {
      if (depth > 0) fail("nested comment", static_cast<long>(k) + 1);
      depth = 1;
      continue;
    }
    if (c == ')') {
      if (depth == 0) fail("')' without '('", static_cast<long>(k) + 1);
      depth = 0;
      line += ' ';
      continue;
    }
    if (depth == 0) line += c;
  }
  if (depth > 0) fail("comment not closed on its line");
  return line;
}

void PathReader::gcode_g_word(double g, const std::string& number, long column, GcodeWords& w) {
  if (g == 0 || g == 1 || g == 2 || g == 3) {
    w.motion = static_cast<int>(g);
  } else if (g == 17 || g == 18 || g == 19) {
    plane_ = static_cast<int>(g);
  } else if (g == 20) {
    unit_ = 25.4;
  } else if (g == 21) {
    unit_ = 1.0;
  } else if (g == 90) {
    absolute_ = true;
  } else if (g == 91) {
    absolute_ = false;
  } else if (g == 10) {
    w.g10 = true;  // G10 L2 / L20 P0|P1: G54's origin (below, with the line's words)
  } else if (g == 53) {
    w.g53 = true;  // this line's coordinates in the machine frame (non-modal)
  } else if (g == 54) {
    // The first work offset: its origin comes from --work-offset, without which the program
    // would be read as machine coordinates.
    if (!options_.has_work_offset)
      fail("G54 selects a work offset: give its origin in the machine frame with --work-offset X,Y,Z [mm] "
           "(--work-offset 0,0,0 if the program is in machine coordinates)",
           column);
  } else if (g == 55 || g == 56 || g == 57 || g == 58 || g == 59 || g == 92) {
    fail("G" + number + ": only the work offset G54 is supported (its origin from --work-offset X,Y,Z or G10 L2 P1); " +
             (g == 92 ? std::string("G92's coordinate shift is not") : "split the program at each change of work offset"),
         column);
  } else if (g == 43) {
    w.g43 = true;  // the tool length offset of H's tool (or the loaded one), from --tool-table
  } else if (g == 49) {
    w.g49 = true;
  } else if (g == 94 || g == 40 || g == 80 || g == 64 || g == 61) {
    // feed-rate mode and cancels: no effect on the path's geometry
  } else {
    fail("unsupported G-code G" + number +
             " (supported: G0-G3, G10 L2/L20 P1, G17-G21, G43 Hn and G49 with --tool-table, G53, G54, G90, G91; G40, G61, G64, G80, "
             "G94 ignored)",
         column);
  }
}

PathReader::GcodeWords PathReader::gcode_words(const std::string& line) {
  GcodeWords w;
  w.motion = motion_;
  std::size_t k = 0;
  while (k < line.size()) {
    const char c = static_cast<char>(std::toupper(static_cast<unsigned char>(line[k])));
    if (c == ' ' || c == '\t') {
      ++k;
      continue;
    }
    const long column = static_cast<long>(k) + 1;
    if (c < 'A' || c > 'Z') fail(std::string("expected a word (a letter and a number), got '") + line[k] + "'", column);
    std::size_t e = k + 1;
    while (e < line.size() && (std::isdigit(static_cast<unsigned char>(line[e])) || line[e] == '.' || line[e] == '-' || line[e] == '+' || line[e] == ' '))
      ++e;
    std::string number = line.substr(k + 1, e - k - 1);
    number.erase(std::remove(number.begin(), number.end(), ' '), number.end());
    double v = 0.0;
    if (const NumberStatus st = read_number(number, v); st != NumberStatus::ok)
      fail(std::string("word ") + c + ": '" + number + "' is " + (st == NumberStatus::empty ? "not a number" : number_problem(st)), column);
    k = e;
    if (c == 'G') {
      gcode_g_word(v, number, column, w);
      continue;
    }
    if (c == 'T' || c == 'H') {
      if (!(v >= 0 && v <= 99999 && v == std::floor(v))) fail(std::string(1, c) + number + ": a tool number is a whole number from 0 to 99999", column);
      int& n = c == 'T' ? w.t : w.h;
      if (n >= 0) fail(std::string("word ") + c + " twice on one line", column);
      n = static_cast<int>(v);
      continue;
    }
    if (c == 'M' && v == 6) w.m6 = true;
    if (c == 'N' || c == 'F' || c == 'S' || c == 'M' || c == 'O') continue;  // no effect on the geometry
    if (c == 'X' || c == 'Y' || c == 'Z' || c == 'I' || c == 'J' || c == 'K' || c == 'R' || c == 'L' || c == 'P') {
      if (w.given[c - 'A']) fail(std::string("word ") + c + " twice on one line", column);
      w.given[c - 'A'] = true;
      w.value[c - 'A'] = v;
      continue;
    }
    fail(std::string("unsupported word ") + c + number + " (supported: G, X, Y, Z, I, J, K, R, L and P with G10, T, M6, H with G43; N, F, S, other M ignored)", column);
  }
  return w;
}

void PathReader::gcode_g10(const GcodeWords& w) {
  // G10 L2 P1 X Y Z: G54's origin in the machine frame; L20: so that the current position has
  // these work coordinates. The axes not given keep theirs; the machine does not move, so the
  // programmed position is its work coordinates in the new origin.
  const double* value = w.value;
  const bool* given = w.given;
  if (w.g53 || w.motion != motion_) fail("G10 with a motion word or G53 on the same line");
  const double l = given['L' - 'A'] ? value['L' - 'A'] : -1.0, pn = given['P' - 'A'] ? value['P' - 'A'] : -1.0;
  if (l != 2 && l != 20) fail("G10: only L2 and L20 (G54's origin) are supported");
  if (pn != 0 && pn != 1) fail("G10: only P1 (G54) or P0 (the current system, G54) is supported");
  for (char c : {'I', 'J', 'K', 'R'})
    if (given[c - 'A']) fail(std::string("G10: word ") + c + " (rotation and other axes) is not supported");
  if (l == 20 && !have_position_) fail("G10 L20 before any move: the current position is unknown");
  double offset[3];
  for (int a = 0; a < 3; ++a) {
    offset[a] = options_.work_offset[a];
    if (!given["XYZ"[a] - 'A']) continue;
    const double v = value["XYZ"[a] - 'A'] * unit_;
    offset[a] = l == 2 ? v : position_[a] + options_.work_offset[a] - v;
    if (!std::isfinite(offset[a]) || std::abs(offset[a]) > 1e6) fail("G10: a work offset beyond 1e6 mm");
  }
  for (int a = 0; a < 3; ++a) {
    if (have_position_) position_[a] += options_.work_offset[a] - offset[a];
    options_.work_offset[a] = offset[a];
  }
  options_.has_work_offset = true;
  offset_changes_.push_back({reader_.line(), {offset[0], offset[1], offset[2]}});
}

void PathReader::gcode_g53_move(const GcodeWords& w) {
  // Machine coordinates on this line only: absolute, a straight move.
  if (motion_ >= 2) fail("G53 with an arc (G2, G3): only G0 and G1");
  if (!absolute_) fail("G53 in incremental mode (G91): machine coordinates are absolute");
  // The point: the machine coordinates less the tool offset in force (G53's coordinates are the
  // controlled point's, which LinuxCNC offsets by G43 from the tool's).
  double machine[3];
  for (int a = 0; a < 3; ++a) {
    const bool g = w.given["XYZ"[a] - 'A'];
    if (!have_position_ && !g) fail("the first move must give X, Y and Z: the start position is unknown");
    machine[a] = g ? w.value["XYZ"[a] - 'A'] * unit_ - (a == 2 ? tool_offset_ : 0.0) : position_[a] + options_.work_offset[a];
  }
  move_to(machine, false, "", motion_ == 0, true);
  for (int a = 0; a < 3; ++a) position_[a] = machine[a] - options_.work_offset[a];
  have_position_ = true;
}

void PathReader::gcode_tool(const GcodeWords& w) {
  // As LinuxCNC orders a line: T selects, M6 loads, then G43 or G49, then the motion.
  if (w.t >= 0) tool_selected_ = w.t;
  if (w.m6) tool_loaded_ = tool_selected_;
  if (w.h >= 0 && !w.g43) fail("H" + std::to_string(w.h) + " without G43");
  if (w.g43 && w.g49) fail("G43 and G49 on one line");
  if (!w.g43 && !w.g49) return;
  double offset = 0.0;
  if (w.g43) {
    const int n = w.h >= 0 ? w.h : tool_loaded_;
    if (options_.tool_table == nullptr)
      fail("G43: the tool's length comes from LinuxCNC's tool table: give it with --tool-table FILE (mm; docs/controller.md)");
    if (n != 0) {
      const auto it = options_.tool_table->z_offset.find(n);
      if (it == options_.tool_table->z_offset.end())
        fail("G43" + std::string(w.h >= 0 ? " H" + std::to_string(n) : " (the loaded tool T" + std::to_string(n) + ")") + ": tool " +
             std::to_string(n) + " is not in the tool table " + options_.tool_table->source);
      offset = it->second;
    }
  }
  if (offset == tool_offset_) return;
  // The machine stands still; its tool point, what the program's coordinates now say, moves by
  // the change along LinuxCNC's Z (machine = program + offset).
  if (have_position_) position_[2] -= offset - tool_offset_;
  tool_offset_ = offset;
  restart_ = true;
}

void PathReader::gcode_line(std::string_view raw) {
  const std::string line = gcode_without_comments(raw);
  if (!line.empty() && line[0] == '%') return;  // program start/end marker
  const GcodeWords w = gcode_words(line);
  const double* value = w.value;
  const bool* given = w.given;
  if ((given['L' - 'A'] || given['P' - 'A']) && !w.g10) fail(std::string("word ") + (given['L' - 'A'] ? "L" : "P") + " without G10");
  if (w.g10) return gcode_g10(w);
  gcode_tool(w);
  motion_ = w.motion;
  const bool axes = given['X' - 'A'] || given['Y' - 'A'] || given['Z' - 'A'];
  const bool arc_words = given['I' - 'A'] || given['J' - 'A'] || given['K' - 'A'] || given['R' - 'A'];
  if (!axes && !arc_words) return;
  if (motion_ < 0) fail("a coordinate before any motion word (G0, G1, G2, G3)");
  if (arc_words && motion_ < 2) fail("I, J, K or R on a straight move (G" + std::to_string(motion_) + ")");
  double to[3];
  for (int a = 0; a < 3; ++a) {
    const bool g = given["XYZ"[a] - 'A'];
    if (!have_position_ && (!g || !absolute_))
      fail("the first move must give X, Y and Z in absolute mode (G90): the start position is unknown");
    const double v = g ? value["XYZ"[a] - 'A'] * unit_ : 0.0;
    to[a] = g ? (absolute_ ? v : position_[a] + v) : position_[a];
  }
  if (w.g53) return gcode_g53_move(w);
  if (motion_ >= 2) {
    double offset[3] = {0.0, 0.0, 0.0};
    bool has_offset = false;
    for (int a = 0; a < 3; ++a)
      if (given["IJK"[a] - 'A']) {
        offset[a] = value["IJK"[a] - 'A'] * unit_;
        has_offset = true;
      }
    const bool has_radius = given['R' - 'A'];
    if (has_offset == has_radius) fail("an arc needs either I/J/K (its centre) or R (its radius)");
    arc(motion_ == 2, to, offset, has_offset, has_radius ? value['R' - 'A'] * unit_ : 0.0, has_radius);
  } else {
    move_to(to, false, "", motion_ == 0);
  }
  for (int a = 0; a < 3; ++a) position_[a] = to[a];
  have_position_ = true;
}

void PathReader::arc(bool clockwise, const double end[3], const double offset[3], bool has_offset, double radius,
                     bool has_radius) {
  // The plane's axes (u, v) and the helix axis w: G17 XY, G18 ZX, G19 YZ.
  const int u = plane_ == 17 ? 0 : plane_ == 18 ? 2 : 1;
  const int v = plane_ == 17 ? 1 : plane_ == 18 ? 0 : 2;
  const int w = 3 - u - v;
  const double su = position_[u], sv = position_[v], eu = end[u], ev = end[v];
  double cu = 0.0, cv = 0.0;
  if (has_offset) {
    cu = su + offset[u];
    cv = sv + offset[v];
    const double r0 = std::hypot(su - cu, sv - cv), r1 = std::hypot(eu - cu, ev - cv);
    if (!(r0 > 0.0)) fail("arc of radius zero (its centre is its start point)");
    if (std::abs(r0 - r1) > 1e-3 * std::max(1.0, r0) + 1e-6)
      fail("arc end point is " + std::to_string(r1) + " mm from the centre, its start " + std::to_string(r0) + " mm");
    radius = r0;
  } else {
    const double du = eu - su, dv = ev - sv, d = std::hypot(du, dv);
    const double r = std::abs(radius);
    if (!(d > 0.0)) fail("an arc given by R needs an end point other than its start");
    if (d > 2.0 * r * (1.0 + 1e-9)) fail("arc radius R " + std::to_string(r) + " mm does not fit its end points " + std::to_string(d) + " mm apart");
    const double h = std::sqrt(std::max(0.0, r * r - 0.25 * d * d));
    // The centre to the left of the chord for counter-clockwise arcs of at most 180 deg.
    double side = clockwise ? -1.0 : 1.0;
    if (radius < 0.0) side = -side;  // R < 0: the arc of more than 180 deg
    cu = su + 0.5 * du - side * h * dv / d;
    cv = sv + 0.5 * dv + side * h * du / d;
    radius = r;
  }
  double a0 = std::atan2(sv - cv, su - cu), a1 = std::atan2(ev - cv, eu - cu);
  double sweep = a1 - a0;
  const double two_pi = 2.0 * std::numbers::pi;
  if (clockwise) {
    while (sweep >= 0.0) sweep -= two_pi;
  } else {
    while (sweep <= 0.0) sweep += two_pi;
  }
  if (has_radius && std::abs(std::abs(sweep) - two_pi) < 1e-12) sweep = 0.0;
  // Chords within the tolerance: r (1 - cos(dphi / 2)) <= tol.
  const double tol = std::min(options_.chord_tolerance, radius);
  const double dphi = 2.0 * std::acos(1.0 - tol / radius);
  const double chords = std::max(1.0, std::ceil(std::abs(sweep) / dphi));
  if (chords > 1e5) fail("arc would take more than 1e5 chords within the chord tolerance");
  const long n = static_cast<long>(chords);
  for (long i = 1; i <= n; ++i) {
    double p[3];
    if (i == n) {
      for (int a = 0; a < 3; ++a) p[a] = end[a];
    } else {
      const double t = static_cast<double>(i) / static_cast<double>(n);
      const double phi = a0 + t * sweep;
      p[u] = cu + radius * std::cos(phi);
      p[v] = cv + radius * std::sin(phi);
      p[w] = position_[w] + t * (end[w] - position_[w]);
    }
    move_to(p, i < n, "");
  }
}

}  // namespace tricept::app
