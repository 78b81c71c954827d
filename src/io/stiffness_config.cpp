// The config's `stiffness` and `loads` sections (docs/config.md, "Stiffness and loads"; issue 53).
#include <string>

#include <yaml-cpp/yaml.h>

#include "io/config.hpp"
#include "io/output.hpp"
#include "io/yaml_checks.hpp"

namespace tricept::app {
namespace {

/// A value that may carry an uncertainty: a number, or a map {value, tolerance + distribution
/// (+ coverage_factor) | standard_uncertainty}, positive. `unit` is the config's, `scale` converts
/// it into the library's (N/um -> N/mm: 1000). An uncertain value becomes one input named `name`
/// (its tolerance scaled alike).
double uncertain_value(const Reader& in, const YAML::Node& node, const std::string& key, const std::string& name, const char* unit,
                       double scale, StiffnessSection& out) {
  if (!node.IsDefined() || node.IsNull()) in.fail(node, key, "missing key");
  if (node.IsScalar()) return scale * in.positive(node, key);
  if (!node.IsMap()) in.fail(node, key, "wrong type: expected a number or a map {value, tolerance, distribution}");
  const double v = scale * in.positive(in.child(node, key + ".", "value", true), key + ".value");
  YAML::Node tol = YAML::Clone(node);
  tol.remove("value");
  StiffnessInput x{name, v, read_input(in, tol, key), unit, scale};
  // A spring or a mass must stay positive over its distribution: a bounded one's half-width
  // below the value, a normal one's three standard uncertainties (its draws beyond 3u are 0.27%).
  if (x.tolerance.distribution != Distribution::normal && !(x.tolerance.tolerance < v / scale))
    in.fail(tol["tolerance"], key + ".tolerance",
            format("%g is not below the value %g: the value could reach zero", x.tolerance.tolerance, v / scale));
  if (x.tolerance.distribution == Distribution::normal && !(3.0 * x.tolerance.standard_uncertainty < v / scale))
    in.fail(tol["standard_uncertainty"].IsDefined() ? tol["standard_uncertainty"] : tol["tolerance"], key,
            format("three standard uncertainties (%g) are not below the value %g: the value could reach zero",
                   3.0 * x.tolerance.standard_uncertainty, v / scale));
  x.tolerance.tolerance *= scale;
  x.tolerance.standard_uncertainty *= scale;
  if (x.tolerance.standard_uncertainty > 0.0) out.inputs.push_back(x);
  return v;
}

/// A vector of three components: a list, or a map {value: [x, y, z], tolerance...} whose
/// uncertainty is each component's, drawn independently (inputs NAME.x, NAME.y, NAME.z).
Eigen::Vector3d uncertain_vector(const Reader& in, const YAML::Node& node, const std::string& key, const std::string& name,
                                 const char* unit, StiffnessSection& out) {
  if (node.IsSequence()) return in.vector<3>(node, key);
  if (!node.IsMap()) in.fail(node, key, "wrong type: expected a list of 3 numbers or a map {value: [x, y, z], standard_uncertainty}");
  const Eigen::Vector3d v = in.vector<3>(in.child(node, key + ".", "value", true), key + ".value");
  YAML::Node tol = YAML::Clone(node);
  tol.remove("value");
  const InputTolerance t = read_input(in, tol, key);
  if (t.standard_uncertainty > 0.0)
    for (int i = 0; i < 3; ++i) out.inputs.push_back({name + "." + "xyz"[i], v[i], t, unit, 1.0});
  return v;
}

void read_rod(const Reader& in, const YAML::Node& node, const std::string& key, int rod, StiffnessSection& out) {
  in.only_keys(node, key + ".", {"drive", "E", "A"});
  static const char* const kRod[3] = {"A0", "A1", "A-1"};
  const std::string name = std::string("stiffness.rods.") + kRod[rod] + ".";
  const auto r = static_cast<std::size_t>(rod);
  out.springs.drive[r] = uncertain_value(in, node["drive"], key + ".drive", name + "drive", "N/um", 1e3, out);  // -> N/mm
  out.springs.rod_E[r] = uncertain_value(in, node["E"], key + ".E", name + "E", "N/mm^2", 1.0, out);
  out.springs.rod_A[r] = uncertain_value(in, node["A"], key + ".A", name + "A", "mm^2", 1.0, out);
}

void read_springs(const Reader& in, const YAML::Node& st, StiffnessSection& out) {
  in.only_keys(st, "stiffness.", {"rods", "central"});
  const YAML::Node rods = in.child(st, "stiffness.", "rods", true);
  if (rods.IsSequence()) {
    if (rods.size() != 3) in.fail(rods, "stiffness.rods", "expected one map for all three rods or a list of three (A0, A1, A-1)");
    for (int i = 0; i < 3; ++i) read_rod(in, rods[static_cast<std::size_t>(i)], "stiffness.rods[" + std::to_string(i) + "]", i, out);
  } else {
    // One map for the three rods: three parts alike, each its own inputs (drawn independently).
    for (int i = 0; i < 3; ++i) read_rod(in, rods, "stiffness.rods", i, out);
  }
  const YAML::Node c = in.child(st, "stiffness.", "central", true);
  in.only_keys(c, "stiffness.central.", {"E", "G", "I", "J"});
  out.springs.central_E = uncertain_value(in, c["E"], "stiffness.central.E", "stiffness.central.E", "N/mm^2", 1.0, out);
  out.springs.central_G = uncertain_value(in, c["G"], "stiffness.central.G", "stiffness.central.G", "N/mm^2", 1.0, out);
  out.springs.central_I = uncertain_value(in, c["I"], "stiffness.central.I", "stiffness.central.I", "mm^4", 1.0, out);
  out.springs.central_J = uncertain_value(in, c["J"], "stiffness.central.J", "stiffness.central.J", "mm^4", 1.0, out);
}

Loads read_loads(const Reader& in, const YAML::Node& node, StiffnessSection& out) {
  in.only_keys(node, "loads.", {"gravity", "masses", "force", "moment"});
  Loads loads;
  if (const YAML::Node g = node["gravity"]; g.IsDefined()) loads.gravity = in.vector<3>(g, "loads.gravity");
  if (const YAML::Node f = node["force"]; f.IsDefined()) loads.force = uncertain_vector(in, f, "loads.force", "loads.force", "N", out);
  if (const YAML::Node m = node["moment"]; m.IsDefined()) loads.moment = uncertain_vector(in, m, "loads.moment", "loads.moment", "N mm", out);
  if (const YAML::Node ms = node["masses"]; ms.IsDefined()) {
    if (!ms.IsSequence()) in.fail(ms, "loads.masses", "wrong type: expected a list of {mass, at}");
    for (std::size_t j = 0; j < ms.size(); ++j) {
      const std::string key = "loads.masses[" + std::to_string(j) + "]";
      in.only_keys(ms[j], key + ".", {"mass", "at"});
      PointMass pm;
      pm.mass = uncertain_value(in, ms[j]["mass"], key + ".mass", key + ".mass", "kg", 1.0, out);
      pm.at = in.vector<3>(in.child(ms[j], key + ".", "at", true), key + ".at");
      loads.masses.push_back(pm);
    }
    if (ms.size() > 0 && !node["gravity"].IsDefined())
      in.fail(ms, "loads.gravity", "missing key: masses need gravity [m/s^2], a vector in the base frame (e.g. [0, 0, -9.81])");
  }
  return loads;
}

}  // namespace

void read_stiffness_sections(const Reader& in, const YAML::Node& root, Config& c) {
  const YAML::Node st = in.child(root, "", "stiffness", false);
  const YAML::Node loads = in.child(root, "", "loads", false);
  if (!st.IsDefined()) {
    if (loads.IsDefined()) in.fail(loads, "loads", "a load needs the machine's springs: add a stiffness section (docs/stiffness.md)");
    return;
  }
  StiffnessSection s;
  read_springs(in, st, s);
  if (loads.IsDefined()) s.loads = read_loads(in, loads, s);
  for (StiffnessInput& x : s.inputs) x.index = stiffness_input_index(x.name, s.loads ? *s.loads : Loads{});
  c.stiffness = std::move(s);
}

}  // namespace tricept::app
