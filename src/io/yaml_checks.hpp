#pragma once
// What every reader of YAML input shares (the config, the design spec): the error reporting bound
// to one source and the checked reading of maps and numbers (`Reader`), and the rejection of
// duplicate keys (yaml-cpp keeps a map's duplicate keys and a lookup returns the first, so a key
// given twice would be read without a word).
#include <charconv>
#include <cmath>
#include <initializer_list>
#include <sstream>
#include <string>
#include <unordered_map>

#include <Eigen/Core>
#include <yaml-cpp/yaml.h>

#include "io/config.hpp"
#include "tricept/workspace/cube.hpp"

namespace tricept::app {

/// Error reporting bound to one source: every message is "SOURCE:LINE: KEY: REASON" (a
/// ConfigError, exit 2 on the command line).
class Reader {
 public:
  explicit Reader(std::string source) : source_(std::move(source)) {}

  [[noreturn]] void fail(const YAML::Node& node, const std::string& key, const std::string& reason) const {
    std::ostringstream os;
    os << source_;
    if (node.IsDefined() && node.Mark().line >= 0) os << ':' << node.Mark().line + 1;
    os << ": " << key << ": " << reason;
    throw ConfigError(os.str());
  }

  /// The child `name` of a map; missing is an error when `required`.
  YAML::Node child(const YAML::Node& map, const std::string& path, const char* name, bool required) const {
    const YAML::Node c = map[name];
    if (!c.IsDefined() || c.IsNull()) {
      if (required) fail(map, path + name, "missing key");
      return YAML::Node(YAML::NodeType::Undefined);
    }
    return c;
  }

  // A node that a const lookup did not find is invalid: every query but IsDefined() throws on it
  // (yaml-cpp's InvalidNode), so each check below asks IsDefined() first.

  void require_map(const YAML::Node& node, const std::string& key) const {
    if (!node.IsDefined()) fail(node, key, "missing key");
    if (!node.IsMap()) fail(node, key, "wrong type: expected a map of keys");
  }

  /// Fails unless `map` is a map whose keys are all in `allowed` (another is a likely typo).
  /// `path` is the map's own key with a trailing dot ("" at the top level).
  void only_keys(const YAML::Node& map, const std::string& path, std::initializer_list<const char*> allowed) const {
    const std::string here = path.empty() ? "(top level)" : path.substr(0, path.size() - 1);
    require_map(map, here);
    for (const auto& kv : map) {
      // A key that is a list or a map (`{[1, 2]: 3}`) is not a name: yaml-cpp would throw.
      if (!kv.first.IsScalar()) fail(kv.first, here, "a key must be a plain name");
      const std::string k = kv.first.Scalar();
      bool ok = false;
      for (const char* a : allowed) ok = ok || k == a;
      if (!ok) {
        std::string list;
        for (const char* a : allowed) list += (list.empty() ? "" : ", ") + std::string(a);
        fail(kv.first, path + k, "unknown key (expected one of: " + list + ")");
      }
    }
  }

  /// A finite number of magnitude at most kMaxConfigMagnitude (1e9): not a quoted string, not
  /// YAML's .inf or .nan, not a number that overflows.
  double number(const YAML::Node& node, const std::string& key) const {
    const double v = finite_number(node, key);
    if (std::abs(v) > kMaxConfigMagnitude) fail(node, key, "out of range: |value| must be at most 1e9, got " + node.Scalar());
    return v;
  }

  double positive(const YAML::Node& node, const std::string& key) const {
    const double v = number(node, key);
    if (!(v > 0.0)) fail(node, key, "must be positive, got " + node.Scalar());
    return v;
  }

  double non_negative(const YAML::Node& node, const std::string& key) const {
    const double v = number(node, key);
    if (v < 0.0) fail(node, key, "must not be negative, got " + node.Scalar());
    return v;
  }

  /// A whole number in [lo, hi] (these bounds, not 1e9: a seed may be up to 2^32 - 1).
  long integer(const YAML::Node& node, const std::string& key, long lo, long hi) const {
    const double v = finite_number(node, key);
    if (v != std::floor(v) || v < static_cast<double>(lo) || v > static_cast<double>(hi))
      fail(node, key, "must be a whole number in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got " + node.Scalar());
    return static_cast<long>(v);
  }

  template <int N>
  Eigen::Matrix<double, N, 1> vector(const YAML::Node& node, const std::string& key) const {
    if (!node.IsDefined() || !node.IsSequence() || node.size() != N)
      fail(node, key, "wrong type: expected a list of " + std::to_string(N) + " numbers");
    Eigen::Matrix<double, N, 1> v;
    for (int i = 0; i < N; ++i) v[i] = number(node[i], key + "[" + std::to_string(i) + "]");
    return v;
  }

 private:
  double finite_number(const YAML::Node& node, const std::string& key) const {
    if (!node.IsDefined()) fail(node, key, "missing key");
    if (!node.IsScalar()) fail(node, key, "wrong type: expected a number");
    if (node.Tag() == "!") fail(node, key, "wrong type: expected a number, got the quoted string \"" + node.Scalar() + "\"");
    const std::string& s = node.Scalar();
    if (s == ".inf" || s == ".Inf" || s == ".INF" || s == "+.inf" || s == "-.inf" || s == "-.Inf" || s == "-.INF" ||
        s == ".nan" || s == ".NaN" || s == ".NAN")
      fail(node, key, "not a finite number: " + s);
    double v = 0.0;
    const char* first = s.data();
    const char* last = s.data() + s.size();
    if (first != last && *first == '+') ++first;
    const auto [ptr, ec] = std::from_chars(first, last, v);
    if (ec == std::errc::result_out_of_range) fail(node, key, "not a finite number: " + s);
    if (ec != std::errc() || ptr != last) fail(node, key, "wrong type: expected a number, got \"" + s + "\"");
    if (!std::isfinite(v)) fail(node, key, "not a finite number: " + s);
    return v;
  }

  std::string source_;
};

/// A cube `{center: [x, y, z], side: s}` [mm] at `key`: the config's `workspace.cube` and the
/// design spec's `constraints.cube`. A missing `center` or `side` is "missing key".
inline Cube read_cube(const Reader& in, const YAML::Node& node, const std::string& key) {
  in.only_keys(node, key + ".", {"center", "side"});
  Cube cube;
  cube.center = in.vector<3>(in.child(node, key + ".", "center", true), key + ".center");
  cube.side = in.positive(in.child(node, key + ".", "side", true), key + ".side");
  return cube;
}

/// Throws ConfigError "SOURCE:LINE: PATH: duplicate key (first on line L)" for the first key
/// that a map at any depth holds twice.
inline void reject_duplicate_keys(const YAML::Node& node, const std::string& source, const std::string& path = "") {
  if (node.IsMap()) {
    std::unordered_map<std::string, int> first_line;
    for (const auto& kv : node) {
      if (!kv.first.IsScalar()) continue;
      const std::string key = kv.first.Scalar();
      const int line = kv.first.Mark().line + 1;
      const auto [it, inserted] = first_line.emplace(key, line);
      if (!inserted)
        throw ConfigError(source + ":" + std::to_string(line) + ": " + path + key + ": duplicate key (first on line " +
                          std::to_string(it->second) + ")");
      reject_duplicate_keys(kv.second, source, path + key + ".");
    }
  } else if (node.IsSequence()) {
    int i = 0;
    for (const auto& item : node) reject_duplicate_keys(item, source, path.substr(0, path.empty() ? 0 : path.size() - 1) + "[" + std::to_string(i++) + "].");
  }
}

}  // namespace tricept::app
