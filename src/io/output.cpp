#include "io/output.hpp"

#include "io/errors.hpp"

#include <charconv>

#include <cerrno>
#include <cstdarg>
#include <cstring>
#include <algorithm>
#include <cstdio>
#include <stdexcept>

#include <unistd.h>

namespace tricept::app {

void write_stdout(const std::string& text) {
  errno = 0;
  std::fwrite(text.data(), 1, text.size(), stdout);
  if (std::fflush(stdout) != 0 || std::ferror(stdout)) {
    const int e = errno;
    if (e == EPIPE) throw BrokenPipe();
    throw OutputError(std::string("cannot write to standard output: ") + (e ? std::strerror(e) : "write error"));
  }
}

void write_document(const nlohmann::ordered_json& document) { write_stdout(document.dump(2) + "\n"); }

std::string format(const char* fmt, ...) {
  va_list args;
  va_start(args, fmt);
  va_list copy;
  va_copy(copy, args);
  const int n = std::vsnprintf(nullptr, 0, fmt, copy);
  va_end(copy);
  std::string s(n > 0 ? static_cast<std::size_t>(n) : 0, '\0');
  if (n > 0) std::vsnprintf(s.data(), s.size() + 1, fmt, args);
  va_end(args);
  return s;
}

nlohmann::ordered_json to_json(const Eigen::MatrixXd& m) {
  nlohmann::ordered_json rows = nlohmann::ordered_json::array();
  for (Eigen::Index i = 0; i < m.rows(); ++i) {
    nlohmann::ordered_json row = nlohmann::ordered_json::array();
    for (Eigen::Index j = 0; j < m.cols(); ++j) row.push_back(m(i, j));
    rows.push_back(row);
  }
  return rows;
}

nlohmann::ordered_json to_json_vector(const Eigen::VectorXd& v) {
  nlohmann::ordered_json a = nlohmann::ordered_json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) a.push_back(v[i]);
  return a;
}

nlohmann::ordered_json pose_json(const Pose<double>& pose) {
  return {{"alpha", pose.alpha}, {"beta", pose.beta}, {"z", pose.z}};
}

std::string matrix_table(const Eigen::MatrixXd& m, const std::vector<std::string>& rows,
                         const std::vector<std::string>& cols, const char* cell_format) {
  std::string s = format("%-6s", "");
  for (const auto& c : cols) s += format(" %13s", c.c_str());
  s += '\n';
  for (Eigen::Index i = 0; i < m.rows(); ++i) {
    s += format("%-6s", rows[static_cast<std::size_t>(i)].c_str());
    for (Eigen::Index j = 0; j < m.cols(); ++j) {
      s += ' ';
      s += format(cell_format, m(i, j) + 0.0);  // + 0.0 prints -0 as 0
    }
    s += '\n';
  }
  return s;
}

std::string out_of_stroke_rods(const Eigen::Vector3d& rods, const std::array<bool, 3>& in_stroke) {
  const char* names[3] = {"A0", "A1", "A-1"};
  std::string which;
  for (int i = 0; i < 3; ++i)
    if (!in_stroke[static_cast<std::size_t>(i)]) which += (which.empty() ? "" : ", ") + format("%s = %.6f mm", names[i], rods[i]);
  return which;
}

ProgressBar::ProgressBar(std::string label) : label_(std::move(label)), active_(::isatty(2) == 1) {}

ProgressBar::~ProgressBar() { finish(); }

std::function<void(long, long)> ProgressBar::callback() {
  if (!active_) return {};
  return [this](long done, long total) {
    const int percent = total > 0 ? static_cast<int>(100 * done / total) : 100;
    if (percent == last_percent_) return;
    last_percent_ = percent;
    const int width = 40, filled = width * percent / 100;
    std::fprintf(stderr, "\r%s [%s%s] %3d%%", label_.c_str(), std::string(static_cast<std::size_t>(filled), '#').c_str(),
                 std::string(static_cast<std::size_t>(width - filled), ' ').c_str(), percent);
    std::fflush(stderr);
    drawn_ = true;
  };
}

void ProgressBar::show(const std::string& text) {
  if (!active_) return;
  const std::string line = label_ + " " + text;
  const int pad = last_length_ > line.size() ? static_cast<int>(last_length_ - line.size()) : 0;
  std::fprintf(stderr, "\r%s%*s", line.c_str(), pad, "");
  std::fflush(stderr);
  last_length_ = line.size();
  drawn_ = true;
}

void ProgressBar::finish() {
  if (drawn_) std::fprintf(stderr, "\r%*s\r", static_cast<int>(std::max(label_.size() + 48, last_length_)), "");
  drawn_ = false;
  last_length_ = 0;
}

std::string exact_number(double value) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, value);
  return std::string(buf, r.ptr);
}

}  // namespace tricept::app
