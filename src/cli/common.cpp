#include "common.hpp"

#include "tricept/autodiff/full_sensitivity.hpp"
#include "tricept/uncertainty/propagation.hpp"

#include <charconv>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <iostream>
#include <numbers>

#include <unistd.h>

namespace tricept::cli {

void add_common_options(CLI::App& sub, CommonOptions& options) {
  sub.add_option("--config,-c", options.config_path,
                 "YAML config of the machine and its inputs (default: the paper's machine, built in)");
  sub.add_flag("--json", options.json, "print one JSON object instead of a table");
}

Config load_config(const CommonOptions& options) {
  return options.config_path.empty() ? paper_config() : load_config_file(options.config_path);
}

const Cube& require_cube(const Config& config, const std::string& command) {
  if (!config.cube) throw ConfigError(config.source + ": workspace.cube: missing key (" + command + " needs a cube)");
  return *config.cube;
}

template <std::size_t N>
std::array<double, N> parse_numbers(const std::vector<std::string>& args, const std::array<const char*, N>& names,
                                    const std::string& command) {
  if (args.size() != N) throw UsageError(command + ": expected " + std::to_string(N) + " numbers");
  std::array<double, N> out{};
  for (std::size_t i = 0; i < N; ++i) {
    const std::string& s = args[i];
    const char* first = s.data();
    const char* last = s.data() + s.size();
    if (first != last && *first == '+') ++first;
    double v = 0.0;
    const auto [ptr, ec] = std::from_chars(first, last, v);
    if (ec == std::errc() && ptr == last && !std::isfinite(v))
      throw UsageError(command + ": " + names[i] + " '" + s + "' is not a finite number");
    if (ec == std::errc::result_out_of_range)
      throw UsageError(command + ": " + names[i] + " '" + s + "' is out of the range of a double");
    if (ec != std::errc() || ptr != last || s.empty())
      throw UsageError(command + ": " + names[i] + " '" + s + "' is not a number");
    out[i] = v;
  }
  return out;
}
template std::array<double, 3> parse_numbers<3>(const std::vector<std::string>&, const std::array<const char*, 3>&,
                                                const std::string&);

void write_stdout(const std::string& text) {
  std::fwrite(text.data(), 1, text.size(), stdout);
  if (std::fflush(stdout) != 0 || std::ferror(stdout)) throw std::runtime_error("cannot write to standard output");
}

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

void require_status(Status status, const std::string& what, bool allow_out_of_stroke) {
  if (status == Status::ok || (allow_out_of_stroke && status == Status::out_of_stroke)) return;
  std::string why;
  switch (status) {
    case Status::out_of_stroke: why = "a rod is out of its stroke"; break;
    case Status::unreachable: why = "unreachable (no pose of the platform reaches it)"; break;
    case Status::singular: why = "singular pose (the rod equations do not determine the pose)"; break;
    case Status::not_converged: why = "no forward solution (Newton's iteration did not converge on the working branch)"; break;
    case Status::invalid_input: why = "invalid input"; break;
    case Status::cancelled: why = "cancelled"; break;
    case Status::ok: break;
  }
  throw KinematicsError(what + ": " + why);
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

void ProgressBar::finish() {
  if (drawn_) std::fprintf(stderr, "\r%*s\r", static_cast<int>(label_.size()) + 48, "");
  drawn_ = false;
}

void require_finite(const Eigen::MatrixXd& m, const char* what) {
  if (!m.allFinite()) throw std::runtime_error(std::string("internal error: non-finite ") + what);
}

}  // namespace tricept::cli

namespace tricept::cli {

std::vector<std::pair<std::string, Eigen::Vector3d>> cube_points(const Cube& cube) {
  std::vector<std::pair<std::string, Eigen::Vector3d>> points;
  for (int k = 0; k < 8; ++k)
    points.emplace_back(format("corner %c%c%c", k & 1 ? '+' : '-', k & 2 ? '+' : '-', k & 4 ? '+' : '-'), cube.corner(k));
  const char* axis = "xyz";
  for (int f = 0; f < 6; ++f) {
    Eigen::Vector3d c = cube.center;
    c[f / 2] += (f % 2 == 0 ? -0.5 : 0.5) * cube.side;
    points.emplace_back(format("face %c%c", axis[f / 2], f % 2 == 0 ? '-' : '+'), c);
  }
  points.emplace_back("centre", cube.center);
  return points;
}

ModelSensitivity model_sensitivity(const Config& config, const PoseTrig<double>& trig, double z,
                                   const Eigen::Vector3d& rods, const std::string& where) {
  const FullSensitivity s = full_sensitivity(config.model.geometry, trig, z, rods);
  if (s.status == Status::singular && s.condition > kMaxCondition)
    throw KinematicsError(where + format(": near-singular pose: condition number %.3g of dQ/d(rods) exceeds %.0e",
                                         s.condition, kMaxCondition));
  require_status(s.status, where);
  ModelSensitivity out;
  out.condition = s.condition;
  out.A = s.J_Q_theta * config.model.directions();
  out.U_y = propagate(out.A, config.model.U_x);
  require_finite(out.A, "sensitivity");
  require_finite(out.U_y, "covariance");
  return out;
}

SweepModel sweep_model(const Config& config, bool base_matrices) {
  if (config.paper_form && has_paper_joint_angles(config.design)) return paper_sweep_model(config.design, config.U_x);
  return general_sweep_model(config.model, base_matrices);
}

std::vector<std::string> input_names(const Config& config) {
  std::vector<std::string> names;
  for (const Input& x : config.model.inputs) names.push_back(x.name);
  return names;
}

std::string sensitivity_unit(const Config& config, int j) {
  const std::string& u = config.model.inputs[static_cast<std::size_t>(j)].unit;
  return u == "mm" ? "mm/mm" : "mm/" + u;
}

}  // namespace tricept::cli
