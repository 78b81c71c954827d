// tricept-unc path: the uncertainty at every point of a toolpath (CSV of points or G-code),
// streamed in chunks through the batch kernels, several threads a chunk, rows in input order.
#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <future>
#include <memory>
#include <optional>
#include <string_view>
#include <Eigen/Eigenvalues>
#include <nlohmann/json.hpp>

#include "app/path.hpp"
#include "app/analyses.hpp"
#include "app/stiffness.hpp"
#include "io/config.hpp"
#include "app/temperature.hpp"
#include "app/tool_length.hpp"
#include "io/errors.hpp"
#include "io/interrupt.hpp"
#include "app/options.hpp"
#include "io/output.hpp"
#include "io/text.hpp"
#include "io/path_input.hpp"
#include "io/staging.hpp"
#include "tricept/batch.hpp"
#include "tricept/uncertainty/propagation.hpp"
#include "tricept/support/parallel.hpp"

namespace tricept::app {

namespace {

constexpr std::size_t kChunk = 1 << 15;  // points per chunk: about 15 MB of state whatever the file


/// Writes the characters of `text` at p and returns the end.
char* put(char* p, std::string_view text) {
  std::memcpy(p, text.data(), text.size());
  return p + text.size();
}

/// What the run found, for the summary.

/// Point i has a result whose expanded U = k sqrt(lambda_max) exceeds the tolerance [mm] (the
/// column `over`, the summary's count and stretch).
bool over_tolerance_at(const UncertaintyBatch& result, std::size_t i, double k, double tol_mm) {
  const Status st = result.status[i];
  return (has_pose(st)) && tol_mm > 0.0 && k * result.largest[i] > tol_mm;
}

/// A point under the config's loads: its deflection and sqrt(lambda_max(U_y + U_d)).
struct LoadAt {
  bool ok = false;  ///< a result and a stiffness there
  Eigen::Vector3d deflection = Eigen::Vector3d::Zero();  ///< [mm]
  double largest = 0.0;                                  ///< [mm]
};

/// Point i of the chunk under the loads (U_y from the batch's covariance columns).
LoadAt load_at(const Config& config, const UncertainLoad& load, const UncertaintyBatch& result, const PathPoint& p, std::size_t i) {
  LoadAt out;
  if (!has_pose(result.status[i])) return out;
  const DeflectionUnderLoad d = deflection_under_load(load, config.model.geometry, Eigen::Vector3d(p.x, p.y, p.z));
  if (d.status != Status::ok && d.status != Status::out_of_stroke) return out;
  Eigen::Matrix3d U = d.covariance;
  for (int e = 0; e < 6; ++e) {
    const auto [r, c] = kUyElements[static_cast<std::size_t>(e)];
    U(r, c) += result.covariance[static_cast<std::size_t>(e)][i];
    if (r != c) U(c, r) += result.covariance[static_cast<std::size_t>(e)][i];
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig;
  eig.computeDirect(U, Eigen::EigenvaluesOnly);
  out.ok = true;
  out.deflection = d.deflection;
  out.largest = std::sqrt(std::max(eig.eigenvalues()[2], 0.0));
  return out;
}

/// `--by-line`: the points of one program line, folded as they stream (lines come in order).
struct LineRow {
  long line = 0, points = 0, with_result = 0, out_of_stroke = 0, no_pose = 0, over = 0;
  double worst = -1.0;  ///< the largest sqrt(lambda_max) of the line's points with a result [mm]
  double at[3] = {0, 0, 0};
  double deflection = -1.0, load_worst = -1.0;  ///< under load: the largest |d| and sqrt(lambda_max(U_y + U_d)) [mm]

  void add_load(const LoadAt& l) {
    if (!l.ok) return;
    deflection = std::max(deflection, l.deflection.norm());
    load_worst = std::max(load_worst, l.largest);
  }

  void add(const PathPoint& p, Status st, double largest, bool over_tol) {
    ++points;
    const bool has = has_pose(st);
    with_result += has;
    out_of_stroke += st == Status::out_of_stroke;
    no_pose += !has;
    over += over_tol;
    if (has && largest > worst) {
      worst = largest;
      at[0] = p.x, at[1] = p.y, at[2] = p.z;
    }
  }
  /// The row: `line,points,with_result,out_of_stroke,no_pose,over,u_max_um,U_um,x,y,z` (the
  /// worst point's; the last five empty when no point of the line has a result), under load then
  /// `d_max_um,U_load_um` (empty without a stiffness).
  void append(std::string& s, double k, bool loaded) const {
    char row[512];
    char* w = std::to_chars(row, row + 24, line).ptr;
    for (long v : {points, with_result, out_of_stroke, no_pose, over}) {
      *w++ = ',';
      w = std::to_chars(w, w + 24, v).ptr;
    }
    if (worst >= 0.0) {
      for (double v : {worst * 1e3, k * worst * 1e3, at[0], at[1], at[2]}) {
        *w++ = ',';
        w = fixed4(w, v);
      }
    } else {
      w = put(w, ",,,,,");
    }
    if (loaded) {
      if (load_worst >= 0.0) {
        for (double v : {deflection * 1e3, k * load_worst * 1e3}) {
          *w++ = ',';
          w = fixed4(w, v);
        }
      } else {
        w = put(w, ",,");
      }
    }
    *w++ = '\n';
    s.append(row, static_cast<std::size_t>(w - row));
  }
};

/// `--skip-rapids`: drops the chunk's rapid points, but for a rapid's end point that a feed move
/// starts from (kept, marked `resumes`). `pending` carries such an end point across chunks.
void skip_rapids(std::vector<PathPoint>& chunk, std::optional<PathPoint>& pending, long& skipped) {
  std::vector<PathPoint> kept;
  kept.reserve(chunk.size());
  bool gap = false;
  for (PathPoint& p : chunk) {
    if (p.rapid) {
      ++skipped;
      gap = true;
      if (!p.interpolated) pending = std::move(p);  // the rapid's end point
      continue;
    }
    if (pending) {
      pending->resumes = true;
      kept.push_back(std::move(*pending));
      pending.reset();
      --skipped;
      gap = false;
    }
    p.resumes = gap || p.resumes;
    gap = false;
    kept.push_back(std::move(p));
  }
  chunk.swap(kept);
}

/// The CSV rows of points a..b of a chunk, appended to `s` (the columns of the header that
/// `path` writes, and each point's pass-through columns when the input has any: `extra`).
/// Under load (`load` not null), each row's `d_x_um,d_y_um,d_z_um,d_um,u_max_load_um,U_load_um`
/// follow `interpolated` (empty where the point has no stiffness).
void append_rows(std::string& s, const std::vector<PathPoint>& chunk, const UncertaintyBatch& result, std::size_t a, std::size_t b,
                 double k, double tol_mm, bool extra, const std::vector<LoadAt>* load) {
  const std::size_t m = b - a;
  s.reserve(m * 110);
  // Each row's fixed part in a buffer large enough for 12 numbers of 400 characters, then
  // one append (the pass-through columns separately: a line may be 1 MB). Appended as pointer
  // and length: libstdc++'s append(first, last) goes through replace(), which Clang calls
  // out of line for every row.
  char row[6144];
  for (std::size_t i = a; i < b; ++i) {
    const PathPoint& p = chunk[i];
    const Status st = result.status[i];
    char* w = std::to_chars(row, row + 24, p.line).ptr;
    *w++ = ',';
    w = fixed4(w, p.x);
    *w++ = ',';
    w = fixed4(w, p.y);
    *w++ = ',';
    w = fixed4(w, p.z);
    for (int r = 0; r < kRodCount; ++r) {
      *w++ = ',';
      w = fixed4(w, result.rods[r][i]);
    }
    w = put(w, result.in_stroke[i] == 7 ? ",1," : ",0,");
    w = put(w, to_string(st));
    for (int c = 0; c < 3; ++c) {
      *w++ = ',';
      w = fixed4(w, result.u[c][i] * 1e3);
    }
    *w++ = ',';
    w = fixed4(w, result.largest[i] * 1e3);
    *w++ = ',';
    w = fixed4(w, k * result.largest[i] * 1e3);
    w = put(w, over_tolerance_at(result, i, k, tol_mm) ? ",1," : ",0,");
    *w++ = p.interpolated ? '1' : '0';
    if (load) {
      const LoadAt& l = (*load)[i];
      if (l.ok) {
        for (double v : {l.deflection[0] * 1e3, l.deflection[1] * 1e3, l.deflection[2] * 1e3, l.deflection.norm() * 1e3,
                         l.largest * 1e3, k * l.largest * 1e3}) {
          *w++ = ',';
          w = fixed4(w, v);
        }
      } else {
        w = put(w, ",,,,,,");
      }
    }
    if (extra) {
      *w++ = ',';
      s.append(row, static_cast<std::size_t>(w - row));
      s += p.extra;
      s += '\n';
    } else {
      *w++ = '\n';
      s.append(row, static_cast<std::size_t>(w - row));
    }
  }
}

/// The chunk's points into the summary in input order, and --by-line's rows of the lines it
/// completes into `lines` (`line_row` the line still open). `load`: the points under load, or empty.
void fold_chunk(const std::vector<PathPoint>& chunk, const UncertaintyBatch& result, const std::vector<LoadAt>& load,
                const PathOptions& o, double k, double tol_mm, PathSummary& summary, LineRow& line_row, std::string& lines) {
  PathCounts& sum = summary.counts;
  const bool loaded = summary.under_load.has_value();
  for (std::size_t i = 0; i < chunk.size(); ++i) {
    const bool over_i = over_tolerance_at(result, i, k, tol_mm);
    sum.add(chunk[i], result.status[i], result.largest[i], over_i);
    if (loaded) {
      if (load[i].ok)
        summary.under_load->add(chunk[i], load[i].deflection.norm(), load[i].largest, tol_mm > 0.0 && k * load[i].largest > tol_mm);
      else if (has_pose(result.status[i]))
        ++summary.under_load->no_stiffness;
    }
    if (!o.by_line) continue;
    if (line_row.points > 0 && chunk[i].line != line_row.line) {
      line_row.append(lines, k, loaded);
      line_row = LineRow{};
    }
    line_row.line = chunk[i].line;
    line_row.add(chunk[i], result.status[i], result.largest[i], over_i);
    if (loaded) line_row.add_load(load[i]);
  }
}

/// path's summary as a document (--json; the rows went to --out).
}  // namespace

nlohmann::ordered_json to_json(const PathSummary& summary) {
  const PathOptions& o = summary.options;
  const PathCounts& sum = summary.counts;
  const char* model_name = summary.model_name;
  const double k = o.coverage_factor;
  nlohmann::ordered_json j;
  j["command"] = "path";
  j["config"] = summary.config_source;
  if (!summary.temperatures.empty()) j["temperature"] = temperature_json(summary.temperatures);
  j["input"] = o.input;
  j["model"] = model_name;
  j["batch_architecture"] = batch_architecture();
  j["coverage_factor"] = k;
  j["tolerance_um"] = o.tolerance_um;
  if (o.work_offset) j["work_offset"] = text_of(*o.work_offset);
  if (!o.tool_table.empty()) {
    nlohmann::ordered_json t = nlohmann::ordered_json::array();
    for (const auto& [L, n] : summary.tool_lengths) t.push_back({{"length_mm", L}, {"points", n}});
    j["tool_table"] = {{"file", o.tool_table},
                       {"rule", "G43's tool lengthens the tool vector along its axis by L = -Z (docs/controller.md)"},
                       {"tools", t}};
  }
  j["points"] = sum.points;
  j["with_result"] = sum.with_result;
  j["over_tolerance"] = sum.over;
  j["out_of_stroke"] = sum.out_of_stroke;
  j["unreachable"] = sum.unreachable;
  j["singular"] = sum.singular;
  j["ill_conditioned"] = sum.ill_conditioned;
  j["invalid"] = sum.invalid;
  // Keys of their own only where they can occur (a config's joint limits; a point behind the base).
  if (summary.joint_limits) j["joint_limit"] = sum.joint_limit;
  if (sum.behind_base > 0) j["behind_base"] = sum.behind_base;
  if (sum.worst >= 0.0) {
    j["worst"] = {{"line", sum.worst_line},
                  {"point", {sum.worst_point[0], sum.worst_point[1], sum.worst_point[2]}},
                  {"u_max_um", sum.worst * 1e3},
                  {"U_um", k * sum.worst * 1e3}};
  }
  if (sum.best_length > 0)
    j["worst_stretch"] = {{"first_line", sum.best_first}, {"last_line", sum.best_last}, {"points", sum.best_length}, {"length_mm", sum.best_mm}};
  if (o.skip_rapids) j["skipped_rapid_points"] = sum.skipped_rapids;
  if (o.densify <= 0.0 && sum.long_moves > 0)
    j["long_moves"] = {{"threshold_mm", kLongMoveMm}, {"count", sum.long_moves}, {"rapid", sum.long_rapids}, {"longest_mm", sum.longest_mm}, {"longest_line", sum.longest_line}};
  if (const auto& l = summary.under_load) {
    nlohmann::ordered_json u = {{"model", "each point's deflection under the config's loads, a systematic error beside U_y (not "
                                          "compensated), and k sqrt(lambda_max(U_y + U_d)); over_tolerance and worst stay U_y's"}};
    if (l->largest_deflection >= 0.0)
      u["largest_deflection"] = {{"um", l->largest_deflection * 1e3}, {"line", l->largest_deflection_line},
                                 {"point", {l->largest_deflection_point[0], l->largest_deflection_point[1], l->largest_deflection_point[2]}}};
    if (l->worst >= 0.0)
      u["worst"] = {{"line", l->worst_line}, {"point", {l->worst_point[0], l->worst_point[1], l->worst_point[2]}},
                    {"u_max_um", l->worst * 1e3}, {"U_um", k * l->worst * 1e3}};
    u["over_tolerance"] = l->over;
    u["no_stiffness"] = l->no_stiffness;
    j["under_load"] = u;
  }
  return j;
}

/// path's summary as text (for stderr: stdout holds the rows).
std::string to_text(const PathSummary& summary) {
  const PathOptions& o = summary.options;
  const PathCounts& sum = summary.counts;
  const char* model_name = summary.model_name;
  const double k = o.coverage_factor, tol_mm = o.tolerance_um * 1e-3;
  std::string s = format("path: %ld points (%s, %s): %ld with a result, %ld out of stroke, %ld unreachable, %ld singular, %ld ill-conditioned, %ld invalid",
                         sum.points, model_name, batch_architecture(), sum.with_result, sum.out_of_stroke, sum.unreachable,
                         sum.singular, sum.ill_conditioned, sum.invalid);
  if (summary.joint_limits) s += format(", %ld beyond a joint limit (with a result)", sum.joint_limit);
  if (sum.behind_base > 0) s += format(", %ld behind the base", sum.behind_base);
  s += "\n";
  if (!summary.temperatures.empty()) s += "path: " + temperature_text(summary.temperatures);
  if (!o.tool_table.empty()) {
    s += "path: tools from " + o.tool_table + " (G43 lengthens the tool along its axis by L = -Z):";
    if (summary.tool_lengths.empty()) s += " none in force";
    for (const auto& [L, n] : summary.tool_lengths) s += format(" L %g mm on %ld points;", L, n);
    if (s.back() == ';') s.pop_back();
    s += "\n";
  }
  if (sum.worst >= 0.0)
    s += format("path: worst sqrt(lambda_max) %.4f um (U = %.4f um, k = %g) at line %ld (%.4f, %.4f, %.4f) mm\n", sum.worst * 1e3,
                k * sum.worst * 1e3, k, sum.worst_line, sum.worst_point[0], sum.worst_point[1], sum.worst_point[2]);
  if (tol_mm > 0.0) {
    s += format("path: %ld points over the tolerance U > %g um\n", sum.over, o.tolerance_um);
    if (sum.best_length > 0)
      s += format("path: worst stretch: lines %ld to %ld, %ld points over %.3f mm\n", sum.best_first, sum.best_last, sum.best_length,
                  sum.best_mm);
  }
  if (o.skip_rapids)
    s += format("path: %ld %s of rapid moves (G0) not judged (--skip-rapids)\n", sum.skipped_rapids,
                sum.skipped_rapids == 1 ? "point" : "points");
  if (o.densify <= 0.0 && sum.long_moves > 0) {
    const std::string rapids =
        sum.long_rapids > 0 ? format(", %ld of them rapid (G0; --skip-rapids leaves rapids out)", sum.long_rapids) : std::string();
    s += format("path: warning: %ld %s longer than %g mm %s judged at %s end points only (the longest %.3f mm, line %ld%s): "
                "give --densify MM to judge the points between\n",
                sum.long_moves, sum.long_moves == 1 ? "move" : "moves", kLongMoveMm, sum.long_moves == 1 ? "is" : "are",
                sum.long_moves == 1 ? "its" : "their", sum.longest_mm, sum.longest_line, rapids.c_str());
  }
  if (const auto& l = summary.under_load) {
    if (l->largest_deflection >= 0.0)
      s += format("path: under the config's loads: largest deflection %.4f um at line %ld (%.4f, %.4f, %.4f) mm, not compensated; "
                  "worst sqrt(lambda_max(U_y + U_d)) %.4f um (U = %.4f um) at line %ld\n",
                  l->largest_deflection * 1e3, l->largest_deflection_line, l->largest_deflection_point[0],
                  l->largest_deflection_point[1], l->largest_deflection_point[2], l->worst * 1e3, k * l->worst * 1e3, l->worst_line);
    if (tol_mm > 0.0) s += format("path: under load %ld points over the tolerance U > %g um\n", l->over, o.tolerance_um);
    if (l->no_stiffness > 0) s += format("path: %ld points with a result have no stiffness (the springs leave the platform free)\n", l->no_stiffness);
  }
  return s;
}


/// path's options checked, and what the reader makes of them (the format, densify, chords, G54).
namespace {

PathReaderOptions path_reader_options(const PathOptions& o) {
  check_member("--format", o.format, members::path_formats);
  check_bounds("--tolerance", o.tolerance_um, bounds::path_tolerance);
  check_bounds("--densify", o.densify, bounds::densify);
  check_bounds("--chord", o.chord, bounds::chord);
  check_bounds("--k", o.coverage_factor, bounds::path_k);
  check_bounds("--threads", o.threads, bounds::threads);
  if (o.input.empty()) throw UsageError("path: give a path file, or - for stdin");
  PathReaderOptions ro;
  ro.format = o.input == "-" && o.format == "auto" ? PathFormat::csv : path_format(o.format, o.input, "path");
  if (o.skip_rapids && ro.format != PathFormat::gcode)
    throw UsageError("path: --skip-rapids: a CSV path has no rapid moves (G0); it applies to G-code");
  ro.densify = o.densify;
  ro.chord_tolerance = o.chord;
  if (o.work_offset) set_work_offset(ro, *o.work_offset, "path");
  return ro;
}

}  // namespace

namespace {

/// The rows' header line: a point's or a line's (--by-line), the load's columns, a CSV's own.
std::string header_of(const PathOptions& o, bool loaded, const std::string& extra) {
  std::string h = o.by_line ? "line,points,with_result,out_of_stroke,no_pose,over,u_max_um,U_um,x,y,z"
                            : "line,x,y,z,A0,A1,A-1,in_stroke,status,u_x_um,u_y_um,u_z_um,u_max_um,U_um,over,interpolated";
  if (loaded) h += o.by_line ? ",d_max_um,U_load_um" : ",d_x_um,d_y_um,d_z_um,d_um,u_max_load_um,U_load_um";
  if (!o.by_line && !extra.empty()) h += "," + extra;
  return h + "\n";
}

/// Each point's machine (`point_config`): the config's, or with G43's tool (made once a length,
/// here: the pieces only read them); the lengths in force counted into `lengths`.
void machines_of(const std::vector<PathPoint>& chunk, ToolConfigs& tooled, std::vector<std::pair<double, long>>& lengths,
                 std::vector<const Config*>& point_config) {
  point_config.resize(chunk.size());
  for (std::size_t i = 0; i < chunk.size(); ++i) {
    const double L = chunk[i].tool_length;
    point_config[i] = &tooled.at(L);
    if (L == 0.0) continue;
    auto it = std::find_if(lengths.begin(), lengths.end(), [&](const auto& t) { return t.first == L; });
    if (it == lengths.end()) it = lengths.insert(it, {L, 0});
    ++it->second;
  }
}

/// U at points [r, r + m) of the chunk's coordinates on one machine (`c`, its closed form when it has one).
void uncertainty_of_run(const Config& c, const std::optional<CircularDesign>& closed, std::array<const std::vector<double>*, 3> xyz,
                        std::size_t r, std::size_t m, const UncertaintyBatchView& rows_view) {
  const PointsSoA P{std::span<const double>(*xyz[0]).subspan(r, m), std::span<const double>(*xyz[1]).subspan(r, m),
                    std::span<const double>(*xyz[2]).subspan(r, m)};
  const UncertaintyBatchView v = rows_view.subview(r, m);
  if (closed)
    paper_uncertainty_batch(*closed, c.U_x, P, v);
  else
    model_uncertainty_batch(c.model, P, v);
}

/// The path on `config` as it is (compute applies --temperature first to `reference`, and to
/// each tool's config of it).
PathSummary compute_as_given(const Config& config, const Config& reference, const PathOptions& o, const Sink& rows) {
  PathReaderOptions ro = path_reader_options(o);
  const std::unique_ptr<ToolTable> tools = tool_table_of(o.tool_table, "path");
  if (tools && ro.format != PathFormat::gcode) throw UsageError("path: --tool-table: a CSV path has no G43; it applies to G-code");
  ro.tool_table = tools.get();
  ToolConfigs tooled(config, reference, o.temperature, "path");
  std::FILE* in = o.input == "-" ? stdin : std::fopen(o.input.c_str(), "rb");
  if (in == nullptr) throw UsageError("path: cannot read '" + o.input + "': " + std::strerror(errno));
  const std::unique_ptr<std::FILE, int (*)(std::FILE*)> closer(in == stdin ? nullptr : in, std::fclose);
  std::setvbuf(in, nullptr, _IOFBF, 1 << 20);
  PathReader reader(in, o.input == "-" ? "<stdin>" : o.input, ro);

  std::unique_ptr<AtomicFile> file;
  if (!o.out.empty() && o.out != "-") file = std::make_unique<AtomicFile>(o.out);
  const auto emit = [&](const std::string& text) {
    if (file)
      file->write(text);
    else
      rows(text);
  };

  const std::optional<CircularDesign> paper = closed_form_design(config);
  const double k = o.coverage_factor, tol_mm = o.tolerance_um * 1e-3;
  const int threads = resolve_threads(o.threads);
  std::vector<PathPoint> chunk;
  // The chunk the reader's thread is filling, on a cache line of its own: beside this thread's
  // vectors, every append's write of its end took their line away from this thread (false
  // sharing: perf put a fifth of the run on that one load).
  struct alignas(64) OwnLine {
    std::vector<PathPoint> points;
  } next_chunk;
  std::vector<double> x, y, z;
  // The rows of each piece of a chunk, and --by-line's rows: kept from chunk to chunk with their
  // capacity (freed, 8 buffers of 0.45 MB a chunk went back to the system and faulted anew).
  std::vector<std::string> text;
  std::string lines;
  UncertaintyBatch result;
  PathSummary summary;
  PathCounts& sum = summary.counts;
  const bool loaded = config.stiffness && config.stiffness->loads;
  if (loaded) summary.under_load.emplace();
  std::vector<LoadAt> load;  // under load: the chunk's points
  std::vector<const Config*> point_config;  // each point's machine (its tool)
  const UncertainLoad springs_and_loads = loaded ? uncertain_load(*config.stiffness) : UncertainLoad{};
  bool header = false;
  // A pipeline of two stages: the next chunk is read and parsed (one thread) while this one is
  // computed, formatted and written.
  bool more = reader.next(chunk, kChunk);
  std::optional<PathPoint> pending_rapid;  // --skip-rapids: a rapid's end point, kept if a feed move starts there
  LineRow line_row;                        // --by-line: the line being folded
  while (more) {
    throw_if_cancelled(o.cancel);
    std::future<bool> reading = std::async(std::launch::async, [&] { return reader.next(next_chunk.points, kChunk); });
    if (o.skip_rapids) skip_rapids(chunk, pending_rapid, sum.skipped_rapids);
    const std::size_t n = chunk.size();
    x.resize(n);
    y.resize(n);
    z.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      x[i] = chunk[i].x;
      y[i] = chunk[i].y;
      z[i] = chunk[i].z;
    }
    result.resize(n, 0);  // no sensitivities: the rows do not show A (5.5 MB to zero and fault in)
    // The columns the rows show: neither U_y, nor kappa, nor A (the kernels skip an empty column).
    UncertaintyBatchView rows_view = result.view();
    if (!loaded) rows_view.covariance = {};  // under load U_y joins U_d
    rows_view.condition = {};
    load.resize(loaded ? n : 0);
    machines_of(chunk, tooled, summary.tool_lengths, point_config);
    // The chunk in `parts` pieces, one task each; every piece formats its own rows.
    const int parts = std::max(1, std::min<int>(threads * 4, static_cast<int>((n + 1023) / 1024)));
    text.resize(static_cast<std::size_t>(parts));
    for (std::string& t : text) t.clear();
    // Read here, not by each piece: the reader's thread is writing the same object meanwhile.
    const bool extra_columns = !reader.extra_header().empty();
    parallel_for(parts, threads, [&](int part) {
      const std::size_t a = n * static_cast<std::size_t>(part) / static_cast<std::size_t>(parts);
      const std::size_t b = n * static_cast<std::size_t>(part + 1) / static_cast<std::size_t>(parts);
      for (std::size_t r = a; r < b;) {  // runs of one machine (one tool)
        std::size_t e = r + 1;
        while (e < b && point_config[e] == point_config[r]) ++e;
        const Config& c = *point_config[r];
        uncertainty_of_run(c, &c == &config ? paper : closed_form_design(c), {&x, &y, &z}, r, e - r, rows_view);
        if (loaded)
          for (std::size_t i = r; i < e; ++i) load[i] = load_at(c, springs_and_loads, result, chunk[i], i);
        r = e;
      }
      if (!o.by_line)
        append_rows(text[static_cast<std::size_t>(part)], chunk, result, a, b, k, tol_mm, extra_columns, loaded ? &load : nullptr);
    });
    throw_if_cancelled(o.cancel);
    if (!header) {
      emit(header_of(o, loaded, reader.extra_header()));
      header = true;
    }
    for (const std::string& row : text) emit(row);
    // The summary (and --by-line's rows), in input order.
    lines.clear();
    fold_chunk(chunk, result, load, o, k, tol_mm, summary, line_row, lines);
    if (!lines.empty()) emit(lines);
    more = reading.get();
    std::swap(chunk, next_chunk.points);
  }
  if (line_row.points > 0) {
    std::string last;
    line_row.append(last, k, loaded);
    emit(last);
  }
  if (!header) throw UsageError("path: " + (o.input == "-" ? std::string("<stdin>") : o.input) + ": no points (an empty file, or a header only)");
  if (file) file->commit();

  summary.config_source = config.source;
  summary.options = o;
  summary.options.cancel = nullptr;
  summary.model_name = paper ? "the paper's closed form (eq. 20)" : "the full model (SIMD)";
  summary.joint_limits = config.model.geometry.joint_limits.any();
  return summary;
}

}  // namespace

PathSummary compute(const Config& config, const PathOptions& o, const Sink& rows) {
  const AtTemperature hot = at_temperature(config, o.temperature, "path");
  PathSummary summary = compute_as_given(hot.config, config, o, rows);
  summary.temperatures = hot.readings;
  return summary;
}

Result path(const Config& config, const PathOptions& o, const Sink& rows) {
  const PathSummary s = compute(config, o, rows);
  Result out;
  if (o.json)
    out.document = to_json(s);
  else
    out.log = to_text(s);
  return out;
}

}  // namespace tricept::app
