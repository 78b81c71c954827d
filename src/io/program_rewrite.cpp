// A program's lines written back with other points (program_rewrite.hpp).
#include "io/program_rewrite.hpp"

#include <algorithm>
#include <cctype>
#include <cstring>

#include "io/csv.hpp"
#include "io/output.hpp"
#include "io/text.hpp"

namespace tricept::app {

std::string program_coordinate(double v) {
  std::string s = format("%.6f", v);
  if (s == "-0.000000") s = "0.000000";
  return s;
}

std::string feed_word(double mm_per_min) {
  std::string s = format("%.6f", mm_per_min);
  while (!s.empty() && s.back() == '0') s.pop_back();
  if (!s.empty() && s.back() == '.') s.pop_back();
  return "F" + s;
}

GcodeLineWords split_gcode(std::string_view raw, double& unit_mm) {
  GcodeLineWords out;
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

bool ProgramRewriter::append(std::string_view raw, const GcodeLineWords& words, const Eigen::Vector3d& g54,
                             const std::vector<RewrittenPoint>& points, std::string& text) {
  return gcode_ ? gcode_line(raw, words, g54, points, text) : csv_row(raw, points, text);
}

bool ProgramRewriter::gcode_line(std::string_view raw, const GcodeLineWords& g, const Eigen::Vector3d& g54,
                                 const std::vector<RewrittenPoint>& points, std::string& text) {
  if (!raw.empty() && raw.front() == '%') {
    text += std::string(raw) + "\n";
    return false;
  }
  if (!header_written_) {
    text += header_;
    header_written_ = true;
  }
  if (g.g10) {
    // G54's origin as the program set it, in mm and machine coordinates (an L20's, which depends
    // on where the machine stands, made explicit: the rewritten program's machine stands elsewhere).
    std::string l = g.n_word;
    l += (l.empty() ? "" : " ") + std::string("G10 L2 P1 X") + program_coordinate(g54[0]) + " Y" + program_coordinate(g54[1]) + " Z" +
         program_coordinate(g54[2]);
    if (!g.kept.empty()) l += " " + g.kept;
    if (!g.comment.empty()) l += " " + g.comment;
    text += l + "\n";
    return false;
  }
  if (points.empty()) {
    std::string l = g.n_word;
    if (!g.kept.empty()) l += (l.empty() ? "" : " ") + g.kept;
    if (!g.comment.empty()) l += (l.empty() ? "" : " ") + g.comment;
    if (!l.empty() || raw.empty()) text += l + "\n";
    return false;
  }
  for (std::size_t k = 0; k < points.size(); ++k) {
    const RewrittenPoint& p = points[k];
    std::string l = k == 0 ? g.n_word : "";
    l += (l.empty() ? "" : " ") + std::string(p.rapid ? "G0" : "G1") + " X" + program_coordinate(p.point[0]) + " Y" +
         program_coordinate(p.point[1]) + " Z" + program_coordinate(p.point[2]);
    if (k == 0 && !g.kept.empty()) l += " " + g.kept;
    if (k == 0 && !g.comment.empty()) l += " " + g.comment;
    text += l + "\n";
  }
  return true;
}

bool ProgramRewriter::csv_row(std::string_view raw, const std::vector<RewrittenPoint>& points, std::string& text) {
  split_csv(raw, fields_);
  if (!csv_header_ && !trim_field(raw).empty()) {
    for (std::size_t k = 0; k < fields_.size(); ++k) {
      const std::string name = lower_case(std::string(trim_field(fields_[k])));
      if (name == "x" || name == "y" || name == "z") csv_columns_[name[0] - 'x'] = static_cast<int>(k);
    }
    csv_header_ = true;
    text += std::string(raw) + "\n";
    return false;
  }
  if (points.empty()) {
    text += std::string(raw) + "\n";
    return false;
  }
  std::string row;
  for (std::size_t k = 0; k < fields_.size(); ++k) {
    if (k) row += ',';
    int axis = -1;
    for (int a = 0; a < 3; ++a)
      if (csv_columns_[a] == static_cast<int>(k)) axis = a;
    row += axis >= 0 ? program_coordinate(points.front().point[axis]) : std::string(fields_[k]);
  }
  text += row + "\n";
  return true;
}

}  // namespace tricept::app
