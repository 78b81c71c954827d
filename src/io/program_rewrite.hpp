#pragma once
// A program's lines written back with other points (`compensate`): a G-code line taken apart into
// the words that stay and written as absolute moves in mm, a CSV row with its x, y, z replaced.
// Beside io/path_input.hpp, which reads the points of the same lines.
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

namespace tricept::app {

/// A coordinate for the program: fixed, 6 decimals (1 nm), no negative zero.
std::string program_coordinate(double v);

/// A feed for the program: "F" and mm/min to 6 decimals, trailing zeros dropped.
std::string feed_word(double mm_per_min);

/// A G-code line taken apart: its words that stay (everything but the coordinates X Y Z I J K
/// R, the motion words G0-G3 and the modes G20 G21 G90 G91, which the rewritten program fixes
/// once: absolute millimetres), its N word, and its comments.
struct GcodeLineWords {
  std::string n_word, kept, comment;
  bool g10 = false;  ///< G10 L2/L20: G54's origin set (written back as G10 L2 P1 with the origin in mm)
  bool g53 = false;  ///< machine coordinates on this line
};

/// `raw` taken apart. `unit_mm` is the program's length unit in mm (1, or 25.4 after G20), modal
/// across lines: a G20 or G21 on the line sets it for the whole line (as PathReader reads its
/// coordinates), and every kept word that carries a length follows it into millimetres: F, a feed
/// in length units a minute (G94; G93 and G95 are refused by the reader), becomes mm/min.
GcodeLineWords split_gcode(std::string_view raw, double& unit_mm);

/// A point of a rewritten line: where the move goes, in the line's frame [mm], and whether it is
/// a rapid (G0).
struct RewrittenPoint {
  Eigen::Vector3d point;
  bool rapid = false;
};

/// The program's lines written back in order, each with its new points.
class ProgramRewriter {
 public:
  /// `header`: the G-code comment lines written before the program's first line that is not a
  /// '%' (ignored for CSV).
  ProgramRewriter(bool gcode, std::string header) : gcode_(gcode), header_(std::move(header)) {}
  /// Appends line `raw` to `text` with its `points` (none for a line without a move). G-code: the
  /// moves as G0/G1 X Y Z in mm, the N word, kept words and comments on the first; a G10 line as
  /// G10 L2 P1 with `g54`, the origin in effect [mm, machine frame]; `words` is `raw` taken apart
  /// (split_gcode). CSV: the first non-blank row is the header naming x, y, z; a row with a point
  /// gets its coordinates replaced. Returns true when the line's points were written.
  bool append(std::string_view raw, const GcodeLineWords& words, const Eigen::Vector3d& g54, const std::vector<RewrittenPoint>& points,
              std::string& text);

 private:
  bool gcode_line(std::string_view raw, const GcodeLineWords& g, const Eigen::Vector3d& g54, const std::vector<RewrittenPoint>& points,
                  std::string& text);
  bool csv_row(std::string_view raw, const std::vector<RewrittenPoint>& points, std::string& text);

  bool gcode_;
  std::string header_;
  bool header_written_ = false;
  bool csv_header_ = false;
  int csv_columns_[3] = {-1, -1, -1};  ///< the columns of x, y, z
  std::vector<std::string_view> fields_;
};

}  // namespace tricept::app
