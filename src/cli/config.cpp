#include "config.hpp"

#include <charconv>
#include <filesystem>
#include <cmath>
#include <fstream>
#include <initializer_list>
#include <numbers>
#include <sstream>

#include <yaml-cpp/yaml.h>

#include "paper_config_text.hpp"
#include "tricept/uncertainty/propagation.hpp"

namespace tricept::cli {
namespace {

/// Error reporting bound to one source: every message is "SOURCE:LINE: KEY: REASON".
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

  void require_map(const YAML::Node& node, const std::string& key) const {
    if (!node.IsMap()) fail(node, key, "wrong type: expected a map of keys");
  }

  /// Rejects keys other than `allowed` (a likely typo).
  void only_keys(const YAML::Node& map, const std::string& path, std::initializer_list<const char*> allowed) const {
    for (const auto& kv : map) {
      const std::string k = kv.first.as<std::string>();
      bool ok = false;
      for (const char* a : allowed) ok = ok || k == a;
      if (!ok) {
        std::string list;
        for (const char* a : allowed) list += (list.empty() ? "" : ", ") + std::string(a);
        fail(kv.first, path + k, "unknown key (expected one of: " + list + ")");
      }
    }
  }

  double number(const YAML::Node& node, const std::string& key) const {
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
    if (std::abs(v) > kMaxConfigMagnitude) fail(node, key, "out of range: |value| must be at most 1e9, got " + s);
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

  template <int N>
  Eigen::Matrix<double, N, 1> vector(const YAML::Node& node, const std::string& key) const {
    if (!node.IsSequence() || node.size() != N)
      fail(node, key, "wrong type: expected a list of " + std::to_string(N) + " numbers");
    Eigen::Matrix<double, N, 1> v;
    for (int i = 0; i < N; ++i) v[i] = number(node[i], key + "[" + std::to_string(i) + "]");
    return v;
  }

 private:
  std::string source_;
};

InputTolerance read_input(const Reader& in, const YAML::Node& node, const std::string& key) {
  in.require_map(node, key);
  in.only_keys(node, key + ".", {"tolerance", "distribution", "coverage_factor", "standard_uncertainty"});
  InputTolerance t;
  const YAML::Node tol = node["tolerance"];
  const YAML::Node u = node["standard_uncertainty"];
  if (tol.IsDefined() == u.IsDefined())
    in.fail(node, key, "give exactly one of 'tolerance' (with 'distribution') and 'standard_uncertainty'");
  if (u.IsDefined()) {
    if (node["distribution"].IsDefined() || node["coverage_factor"].IsDefined())
      in.fail(node, key, "'standard_uncertainty' takes no 'distribution' or 'coverage_factor'");
    t.standard_uncertainty = in.non_negative(u, key + ".standard_uncertainty");
    t.distribution = Distribution::normal;
    t.coverage_factor = 1.0;
    return t;
  }
  t.tolerance = in.non_negative(tol, key + ".tolerance");
  const YAML::Node dist = in.child(node, key + ".", "distribution", true);
  if (!dist.IsScalar()) in.fail(dist, key + ".distribution", "wrong type: expected a name");
  const auto d = parse_distribution(dist.Scalar());
  if (!d) in.fail(dist, key + ".distribution",
                  "unknown distribution \"" + dist.Scalar() + "\" (expected rectangular, triangular, u_shaped or normal)");
  t.distribution = *d;
  if (const YAML::Node k = node["coverage_factor"]; k.IsDefined()) {
    if (t.distribution != Distribution::normal)
      in.fail(k, key + ".coverage_factor", "only the normal distribution takes a coverage factor");
    t.coverage_factor = in.positive(k, key + ".coverage_factor");
  }
  t.standard_uncertainty = standard_uncertainty(t.tolerance, t.distribution, t.coverage_factor);
  return t;
}

}  // namespace

Config parse_config(std::string_view text, const std::string& source) {
  const Reader in(source);
  if (text.size() > kMaxConfigBytes)
    throw ConfigError(source + ": the config is larger than " + std::to_string(kMaxConfigBytes) + " bytes");
  // yaml-cpp recurses once per nested flow collection: bound the depth before it parses.
  int depth = 0, line = 1;
  for (char ch : text) {
    if (ch == '\n') ++line;
    if (ch == '[' || ch == '{') ++depth;
    if (ch == ']' || ch == '}') --depth;
    if (depth > kMaxConfigNesting)
      throw ConfigError(source + ":" + std::to_string(line) + ": YAML nesting deeper than " +
                        std::to_string(kMaxConfigNesting) + " levels");
  }
  YAML::Node root;
  try {
    root = YAML::Load(std::string(text));
  } catch (const YAML::Exception& e) {
    std::ostringstream os;
    os << source << ':' << e.mark.line + 1 << ": YAML syntax error: " << e.msg;
    throw ConfigError(os.str());
  }
  if (!root.IsMap()) throw ConfigError(source + ": the config must be a YAML map with keys machine, inputs, workspace");
  Config c;
  c.source = source;
  try {
    in.only_keys(root, "", {"machine", "inputs", "workspace"});

    const YAML::Node m = in.child(root, "", "machine", true);
    in.require_map(m, "machine");
    in.only_keys(m, "machine.", {"base_radius", "platform_radius", "rod_length", "tool", "joint_angles"});
    c.design.base_radius = in.positive(in.child(m, "machine.", "base_radius", true), "machine.base_radius");
    c.design.platform_radius =
        in.positive(in.child(m, "machine.", "platform_radius", true), "machine.platform_radius");
    const YAML::Node stroke = in.child(m, "machine.", "rod_length", true);
    const Eigen::Vector2d s = in.vector<2>(stroke, "machine.rod_length");
    if (!(s[0] > 0.0)) in.fail(stroke, "machine.rod_length", "stroke minimum must be positive");
    if (!(s[0] < s[1])) in.fail(stroke, "machine.rod_length", "stroke minimum must be less than maximum");
    c.design.stroke_min = s[0];
    c.design.stroke_max = s[1];
    if (const YAML::Node t = in.child(m, "machine.", "tool", false); t.IsDefined())
      c.design.tool = in.vector<3>(t, "machine.tool");
    if (const YAML::Node a = in.child(m, "machine.", "joint_angles", false); a.IsDefined()) {
      const Eigen::Vector3d deg = in.vector<3>(a, "machine.joint_angles");
      for (int i = 0; i < 3; ++i) {
        if (std::abs(deg[i]) > 360.0) in.fail(a, "machine.joint_angles", "angles are in degrees, within +-360");
        c.design.joint_angles[i] = deg[i] * std::numbers::pi / 180.0;
      }
      // 120 deg in degrees is exact, in radians it is rounded: keep the paper's angles bit-exact.
      const double t = 2.0 * std::numbers::pi / 3.0;
      for (int i = 0; i < 3; ++i) {
        if (deg[i] == 120.0) c.design.joint_angles[i] = t;
        if (deg[i] == -120.0) c.design.joint_angles[i] = -t;
      }
    }

    const YAML::Node inputs = in.child(root, "", "inputs", true);
    in.require_map(inputs, "inputs");
    in.only_keys(inputs, "inputs.", {"rods", "platform_radius", "base_radius", "covariance"});
    if (const YAML::Node cov = in.child(inputs, "inputs.", "covariance", false); cov.IsDefined()) {
      if (!cov.IsSequence() || cov.size() != 5)
        in.fail(cov, "inputs.covariance", "wrong size: expected a 5x5 matrix (5 rows of 5 numbers) [mm^2]");
      for (int i = 0; i < 5; ++i) {
        if (!cov[i].IsSequence() || cov[i].size() != 5)
          in.fail(cov[i], "inputs.covariance[" + std::to_string(i) + "]", "wrong size: expected a row of 5 numbers");
        for (int j = 0; j < 5; ++j)
          c.U_x(i, j) = in.number(cov[i][j], "inputs.covariance[" + std::to_string(i) + "][" + std::to_string(j) + "]");
      }
      switch (check_covariance(c.U_x)) {
        case CovarianceCheck::ok: break;
        case CovarianceCheck::not_finite: in.fail(cov, "inputs.covariance", "not finite");
        case CovarianceCheck::not_symmetric: in.fail(cov, "inputs.covariance", "not symmetric");
        case CovarianceCheck::not_psd:
          in.fail(cov, "inputs.covariance", "not positive semi-definite (a negative eigenvalue)");
      }
      c.covariance_given = true;
    }
    const char* names[3] = {"rods", "platform_radius", "base_radius"};
    int given = 0;
    for (const char* n : names) given += inputs[n].IsDefined() ? 1 : 0;
    if (given > 0 || !c.covariance_given) {
      std::array<InputTolerance, 3> t;
      for (int k = 0; k < 3; ++k) {
        const std::string key = std::string("inputs.") + names[k];
        t[k] = read_input(in, in.child(inputs, "inputs.", names[k], true), key);
      }
      c.tolerances = t;
      if (!c.covariance_given) {
        const double u[5] = {t[0].standard_uncertainty, t[0].standard_uncertainty, t[0].standard_uncertainty,
                             t[1].standard_uncertainty, t[2].standard_uncertainty};
        for (int i = 0; i < 5; ++i) c.U_x(i, i) = u[i] * u[i];
      }
    }

    if (const YAML::Node ws = in.child(root, "", "workspace", false); ws.IsDefined()) {
      in.require_map(ws, "workspace");
      in.only_keys(ws, "workspace.", {"cube"});
      const YAML::Node cube = in.child(ws, "workspace.", "cube", true);
      in.require_map(cube, "workspace.cube");
      in.only_keys(cube, "workspace.cube.", {"center", "side"});
      Cube k;
      k.center = in.vector<3>(in.child(cube, "workspace.cube.", "center", true), "workspace.cube.center");
      k.side = in.positive(in.child(cube, "workspace.cube.", "side", true), "workspace.cube.side");
      c.cube = k;
    }
  } catch (const YAML::Exception& e) {
    std::ostringstream os;
    os << source << ':' << e.mark.line + 1 << ": " << e.msg;
    throw ConfigError(os.str());
  }
  return c;
}

Config load_config_file(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) {
    if (!std::filesystem::exists(path, ec)) throw ConfigError(path + ": cannot open the config file (no such file)");
    throw ConfigError(path + ": the config must be a regular file");
  }
  if (std::filesystem::file_size(path, ec) > kMaxConfigBytes)
    throw ConfigError(path + ": the config is larger than " + std::to_string(kMaxConfigBytes) + " bytes");
  std::ifstream f(path, std::ios::binary);
  if (!f) throw ConfigError(path + ": cannot open the config file");
  std::ostringstream buf;
  buf << f.rdbuf();
  if (f.bad()) throw ConfigError(path + ": cannot read the config file");
  return parse_config(buf.str(), path);
}

InputModel input_model(const Config& config) {
  InputModel m;
  m.U_x = config.U_x;
  if (config.covariance_given || !config.tolerances) {
    m.joint_normal = true;
    return m;
  }
  const auto& t = *config.tolerances;
  const int which[5] = {0, 0, 0, 1, 2};  // A0, A1, A-1 from "rods", then r, R
  for (int i = 0; i < 5; ++i) {
    const InputTolerance& in = t[which[i]];
    m.distribution[i] = in.distribution;
    m.scale[i] = in.distribution == Distribution::normal ? in.standard_uncertainty : in.tolerance;
  }
  return m;
}

std::string_view paper_config_text() { return kPaperConfigText; }

Config paper_config() { return parse_config(kPaperConfigText, "<built-in: data/tricept-paper.yaml>"); }

}  // namespace tricept::cli
