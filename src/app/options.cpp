#include "app/options.hpp"

#include <cmath>

#include "io/errors.hpp"
#include "io/output.hpp"
#include "tricept/workspace/inscribed_cube.hpp"

namespace tricept::app {

const Cube& require_cube(const Config& config, const std::string& command) {
  if (!config.cube) throw ConfigError(config.source + ": workspace.cube: missing key (" + command + " needs a cube)");
  return *config.cube;
}

const Cube& require_cube_in_workspace(const Config& config, const std::string& command) {
  const Cube& cube = require_cube(config, command);
  const Geometry<double>& g = config.model.geometry;
  const std::string where =
      format("%s: cube centre (%g, %g, %g) mm, side %g mm: the cube leaves the workspace", command.c_str(), cube.center[0],
             cube.center[1], cube.center[2], cube.side);
  const RodRanges r = rod_ranges_over_cube(g, cube);
  if (r.status != Status::ok)
    throw KinematicsError(where + format(": at Q = (%.3f, %.3f, %.3f) mm, ", r.failed_at[0], r.failed_at[1], r.failed_at[2]) +
                          status_message(r.status));
  int rod = 0;
  bool at_max = false;
  if (stroke_margin(g, r, &rod, &at_max) < 0.0) {
    const std::size_t i = static_cast<std::size_t>(rod);
    const double length = at_max ? r.max[i] : r.min[i];
    const Eigen::Vector3d& Q = at_max ? r.argmax[i] : r.argmin[i];
    throw KinematicsError(where + format(": rod %s reaches %.6f mm at Q = (%.3f, %.3f, %.3f) mm, outside the stroke [%g, %g] mm",
                                         kRodNames[rod], length, Q[0], Q[1], Q[2], g.stroke_min, g.stroke_max));
  }
  int kind = 0;
  if (joint_margin(g, r, &kind) < 0.0) {
    const std::size_t k = static_cast<std::size_t>(kind);
    const double deg = kDegPerRad;
    const Eigen::Vector3d& Q = r.argmax_tilt[k];
    throw KinematicsError(where + format(": %s %.3f deg at Q = (%.3f, %.3f, %.3f) mm, beyond its limit of %g deg "
                                         "(machine.joint_limits.%s)",
                                         joint_tilts_phrase(kJointKinds[k]), r.max_tilt[k] * deg, Q[0], Q[1], Q[2],
                                         g.joint_limits.max_tilt[k] * deg, to_string(kJointKinds[k])));
  }
  return cube;
}

std::vector<std::pair<std::string, std::string>> key_value_list(const std::string& text, const std::string& flag,
                                                                const char* example) {
  std::vector<std::pair<std::string, std::string>> out;
  for (std::size_t at = 0; !text.empty() && at <= text.size();) {
    const std::size_t end = std::min(text.find(',', at), text.size());
    const std::string item = text.substr(at, end - at);
    const std::size_t eq = item.find('=');
    if (eq == std::string::npos || eq == 0 || eq + 1 == item.size())
      throw UsageError(format("%s: '%s' is not KEY=VALUE (e.g. %s)", flag.c_str(), item.c_str(), example));
    out.emplace_back(item.substr(0, eq), item.substr(eq + 1));
    at = end + 1;
  }
  return out;
}

std::string range_violation(const std::string& text, double value, Bounds b) {
  if (value >= b.lo && value <= b.hi) return {};
  return "Value " + text + " not in range [" + exact_number(b.lo) + ", " + exact_number(b.hi) + "]";
}

void check_bounds(const char* flag, double value, Bounds b) {
  // As a user would type it: an integer's digits (20000000, not 2e+07).
  const bool integral = std::isfinite(value) && value == std::trunc(value) && std::fabs(value) < 1e15;
  const std::string text = integral ? format("%.0f", value) : exact_number(value);
  const std::string why = range_violation(text, value, b);
  if (!why.empty()) throw UsageError(std::string(flag) + ": " + why);
}

std::string positivity_violation(const std::string& text, double value) {
  if (value > 0.0 && std::isfinite(value)) return {};
  return "Value " + text + " must be positive and finite";
}

void check_positive(const char* flag, double value) {
  const std::string why = positivity_violation(exact_number(value), value);
  if (!why.empty()) throw UsageError(std::string(flag) + ": " + why);
}

void check_member(const char* flag, const std::string& value, const std::vector<std::string>& members) {
  for (const std::string& m : members)
    if (m == value) return;
  std::string list;
  for (const std::string& m : members) list += (list.empty() ? "" : ",") + m;
  throw UsageError(std::string(flag) + ": " + value + " not in {" + list + "}");
}

void check_finite(const Eigen::Vector3d& v, const std::string& command, const std::array<const char*, 3>& names) {
  for (int i = 0; i < 3; ++i)
    if (!std::isfinite(v[i])) throw UsageError(command + ": " + names[static_cast<std::size_t>(i)] + " '" + exact_number(v[i]) + "' is not a finite number");
}

void check_finite_value(const Eigen::Ref<const Eigen::VectorXd>& v, const std::string& command, const char* flag) {
  if (!v.allFinite())
    throw UsageError(command + ": " + flag + ": " + text_of_numbers(v.data(), static_cast<int>(v.size())) + " is not finite");
}

}  // namespace tricept::app
