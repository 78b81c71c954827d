#pragma once
/// \file
/// Output of the commands: stdout, printf-style formatting, JSON of matrices and poses, tables,
/// and the progress bar on stderr.

#include <array>
#include <charconv>
#include <cmath>
#include <cstring>
#include <functional>
#include <numbers>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "tricept/model/pose.hpp"

namespace tricept::app {

/// The names of the end point's coordinates and of the rods, as every table and message prints
/// them.
inline constexpr const char* kAxisNames[3] = {"Qx", "Qy", "Qz"};
inline constexpr const char* kRodNames[3] = {"A0", "A1", "A-1"};

/// Degrees per radian, for the angles printed in degrees.
inline constexpr double kDegPerRad = 180.0 / std::numbers::pi;


/// Writes the whole text to stdout and flushes; throws std::runtime_error when that fails.
void write_stdout(const std::string& text);

/// Writes a JSON document to stdout as `dump(2)` and a newline (the command line's --json).
void write_document(const nlohmann::ordered_json& document);

/// printf into a std::string.
std::string format(const char* fmt, ...) __attribute__((format(printf, 1, 2)));

/// A double in its shortest form that reads back to the same value (std::to_chars).
std::string exact_number(double value);

/// Writes x with 4 decimals at p and returns the end: the same bytes as std::to_chars(p, end, x,
/// std::chars_format::fixed, 4) (up to 330 characters), about 10 times faster (`path`'s rows).
/// The integer nearest to x 10^4 gives the digits where the rounding of that product cannot
/// matter; within two units of its last place of a half (a tie, or 685.00004999999999, whose
/// product rounds up to ...0.5), and for |x| >= 9e11, std::to_chars decides. The sign of a
/// negative x that rounds to zero is kept (-0.00004: "-0.0000"), as std::to_chars keeps it.
inline char* fixed4(char* p, double x) {
  // "00" "01" ... "99": two digits a copy.
  static constexpr char kPairs[] =
      "00010203040506070809101112131415161718192021222324252627282930313233343536373839404142434445464748495051525354555657585960616263646566676869"
      "707172737475767778798081828384858687888990919293949596979899";
  const auto pair = [](char* w, unsigned v) {
    std::memcpy(w, kPairs + 2 * v, 2);
    return w + 2;
  };
  const double scaled = x * 1e4;
  const double a = std::abs(scaled);
  if (!(a < 9e15)) return std::to_chars(p, p + 400, x, std::chars_format::fixed, 4).ptr;
  // floor(a) by truncation (exact below 2^53; no libm call), and llround's result where no tie is
  // near: floor(a) + (frac > 0.5).
  const unsigned long long whole = static_cast<unsigned long long>(a);
  const double frac = a - static_cast<double>(whole);
  if (std::abs(frac - 0.5) <= 4.5e-16 * a) return std::to_chars(p, p + 400, x, std::chars_format::fixed, 4).ptr;
  const unsigned long long u = whole + (frac > 0.5 ? 1 : 0);
  if (std::signbit(x)) *p++ = '-';
  // The integer part: below 10^4 (a toolpath's millimetres and micrometres) two digits a copy.
  const unsigned long long i = u / 10000;
  const auto f = static_cast<unsigned>(u - i * 10000);
  if (i < 100) {
    if (i < 10)
      *p++ = static_cast<char>('0' + i);
    else
      p = pair(p, static_cast<unsigned>(i));
  } else if (i < 10000) {
    const auto hi = static_cast<unsigned>(i / 100);
    if (hi < 10)
      *p++ = static_cast<char>('0' + hi);
    else
      p = pair(p, hi);
    p = pair(p, static_cast<unsigned>(i % 100));
  } else {
    p = std::to_chars(p, p + 24, i).ptr;
  }
  *p++ = '.';
  p = pair(p, f / 100);
  return pair(p, f % 100);
}

/// JSON of a matrix as nested arrays, row-major; of a vector as a flat array.
nlohmann::ordered_json to_json(const Eigen::MatrixXd& m);
nlohmann::ordered_json to_json_vector(const Eigen::VectorXd& v);
nlohmann::ordered_json pose_json(const Pose<double>& pose);

/// A readable matrix block with row and column labels.
std::string matrix_table(const Eigen::MatrixXd& m, const std::vector<std::string>& rows,
                         const std::vector<std::string>& cols, const char* cell_format);

/// "A0 = 214.709106 mm, A1 = ..." for the rods whose flag is false.
std::string out_of_stroke_rods(const Eigen::Vector3d& rods, const std::array<bool, 3>& in_stroke);

/// A progress bar on stderr, drawn only when stderr is a terminal (never in pipes, files or CI).
class ProgressBar {
 public:
  explicit ProgressBar(std::string label);
  ~ProgressBar();
  /// A callback for SweepOptions::progress, or an empty function when stderr is no terminal.
  std::function<void(long, long)> callback();
  /// A free status line after the label instead of the bar (for work without a known total),
  /// redrawn in place; nothing when stderr is no terminal.
  void show(const std::string& text);
  bool active() const noexcept { return active_; }
  /// Clears the bar's line.
  void finish();

 private:
  std::string label_;
  bool active_ = false, drawn_ = false;
  int last_percent_ = -1;
  std::size_t last_length_ = 0;
};

}  // namespace tricept::app
