#pragma once
/// \file
/// The toolpath readers of `tricept-unc path`: a CSV of points or a G-code program, read as a
/// stream (constant memory whatever the file's size) into points with their source line, the
/// arcs linearised within a chord tolerance and every segment densified on request. Bad input
/// throws UsageError with the line (and column), as `path: FILE:LINE: why`.

#include <cstdint>
#include <cstdio>
#include <deque>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "io/csv.hpp"
#include "io/tool_table.hpp"

namespace tricept::app {

/// One point of the path [mm], fixed frame.
struct PathPoint {
  long line = 0;              ///< the source line that programmed it (the segment's end)
  double x = 0.0, y = 0.0, z = 0.0;
  bool interpolated = false;  ///< added by --densify or an arc's linearisation
  bool rapid = false;         ///< on a G0 move (its end point and the points densified along it)
  /// Set by `path --skip-rapids`: the point follows skipped rapid moves, so no judged move leads
  /// into it (the summary's long-move check and worst stretch start again there).
  bool resumes = false;
  std::string extra;          ///< CSV: the row's other fields, comma-separated, as written
  /// G-code with a tool table: the tool length L [mm] in force (G43 Hn: L = -Z of tool n, 0 after
  /// G49), by which the machine's tool vector is lengthened along its axis for this point.
  double tool_length = 0.0;
};

enum class PathFormat { csv, gcode };

struct PathReaderOptions {
  PathFormat format = PathFormat::csv;
  double densify = 0.0;          ///< > 0: at most this far apart along each segment [mm]
  double chord_tolerance = 0.01; ///< an arc's chords deviate at most this much from it [mm]
  std::size_t max_line = 1 << 20;  ///< longer lines are refused [bytes]
  /// The origin of the program's coordinates (G54's work offset) in the machine's fixed frame
  /// [mm]: added to every point, of a CSV path or a G-code program (`--work-offset X,Y,Z`).
  double work_offset[3] = {0.0, 0.0, 0.0};
  /// Whether --work-offset was given: G-code that selects G54 is refused without it (the program
  /// would be read as machine coordinates, at the wrong place without a word).
  bool has_work_offset = false;
  std::string prefix = "path: ";  ///< before the file's name in messages (the command that reads it)
  /// `--tool-table`: the tools G43 Hn takes its offsets from (not owned; none: G43 is refused).
  const ToolTable* tool_table = nullptr;
};

/// The format of `file` for `--format` (csv, gcode, or auto: by the extension, .csv or .CSV;
/// .nc .NC .gcode .ngc .tap .cnc). Throws UsageError "COMMAND: ..." when it cannot tell.
PathFormat path_format(const std::string& format, const std::string& file, const std::string& command);

/// The work offset (`--work-offset`) [mm] into `o` (at most 1e6 mm each, finite). Throws UsageError "COMMAND: --work-offset: ...".
void set_work_offset(PathReaderOptions& o, const Eigen::Vector3d& offset, const std::string& command);

/// Reads a path from a FILE (not owned) in chunks.
class PathReader {
 public:
  PathReader(std::FILE* file, std::string name, PathReaderOptions options);
  /// Appends up to `max_points` points to `out` (cleared first); false at the end of the input.
  bool next(std::vector<PathPoint>& out, std::size_t max_points);
  /// CSV: the header's extra columns, comma-separated ("" when none).
  const std::string& extra_header() const { return extra_header_; }
  /// A change of G54's origin by the program (G10 L2 or L20) [mm, machine frame], on `line`;
  /// `offset_changes` lists them in line order as the reader has met them (ahead of the points
  /// `next` gave out: its caller takes them by line).
  struct OffsetChange {
    long line;
    double offset[3];
  };
  const std::vector<OffsetChange>& offset_changes() const { return offset_changes_; }
  long lines_read() const { return reader_.line(); }

 private:
  void csv_line(std::string_view line);
  void gcode_line(std::string_view line);
  /// A G-code line's words, as read: the axis, arc and G10 words' values, the motion mode it
  /// leaves, whether it has G10 or G53.
  struct GcodeWords {
    double value[26];
    bool given[26] = {};
    int motion = -1;
    bool g10 = false, g53 = false;
    int t = -1, h = -1;  ///< the T (tool select) and H (G43's tool) words' numbers, -1 without
    bool m6 = false, g43 = false, g49 = false;
  };
  std::string gcode_without_comments(std::string_view raw) const;
  GcodeWords gcode_words(const std::string& line);
  void gcode_g_word(double g, const std::string& number, long column, GcodeWords& w);
  void gcode_g10(const GcodeWords& w);
  void gcode_g53_move(const GcodeWords& w);
  /// T, M6, G43 Hn and G49: the tool length in force from this line on.
  void gcode_tool(const GcodeWords& w);
  /// Queues a move to `to` (programmed by the current line; `interpolated` for an arc's chords),
  /// in the program's frame (the work offset added), or in the machine's with `machine` (G53).
  void move_to(const double to[3], bool interpolated, std::string extra, bool rapid = false, bool machine = false);
  void arc(bool clockwise, const double end[3], const double offset[3], bool has_offset, double radius, bool has_radius);
  [[noreturn]] void fail(const std::string& why, long column = 0) const;

  PathReaderOptions options_;
  LineReader reader_;
  /// The chunk `next` is filling and its size limit: a move goes straight into it when nothing
  /// is queued and it is not densified (a CSV row's point: no queue entry, no second move).
  std::vector<PathPoint>* out_ = nullptr;
  std::size_t out_limit_ = 0;
  // CSV
  bool header_done_ = false;
  std::size_t fields_ = 0;
  int column_[3] = {-1, -1, -1};
  std::string extra_header_;
  std::vector<OffsetChange> offset_changes_;
  // G-code modal state
  int motion_ = -1;  ///< 0, 1, 2, 3; -1 before any
  bool absolute_ = true;
  double unit_ = 1.0;  ///< mm per program unit (25.4 after G20)
  int plane_ = 17;
  int tool_selected_ = 0, tool_loaded_ = 0;  ///< T's and M6's tool (0: none)
  double tool_offset_ = 0.0;                 ///< G43's Z offset in force [mm] (0 after G49)
  /// After a change of the tool offset: the next segment starts at the new tool point (the machine
  /// stands still, its tip moved by the offset's change), not at the last point given out.
  bool restart_ = false;
  // The programmed position (G-code) and the last point given out (densifying).
  bool have_position_ = false;
  double position_[3] = {0.0, 0.0, 0.0};
  bool have_last_ = false;
  double last_[3] = {0.0, 0.0, 0.0};
  // Moves waiting to be given out, and the segment being densified.
  struct Target {
    double to[3];
    long line;
    bool interpolated;
    bool rapid;
    std::string extra;
    double tool_length = 0.0;
    bool restart = false;       ///< densifying: start at `start`, not at the last point
    double start[3] = {0.0, 0.0, 0.0};
  };
  std::deque<Target> queue_;
  Target segment_{};
  long steps_ = 0, step_ = 0;
  double from_[3] = {0.0, 0.0, 0.0};
  std::vector<std::string_view> fields_buffer_;
  std::vector<long> columns_buffer_;

 public:
  ~PathReader();
  PathReader(const PathReader&) = delete;
  PathReader& operator=(const PathReader&) = delete;
};

}  // namespace tricept::app
