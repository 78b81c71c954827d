#include "io/config.hpp"
#include "io/yaml_checks.hpp"
#include "io/output.hpp"

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cstring>
#include <filesystem>
#include <cmath>
#include <fstream>
#include <initializer_list>
#include <numbers>
#include <sstream>

#include <yaml-cpp/yaml.h>

#include "paper_config_text.hpp"
#include "tricept/model/error_model.hpp"
#include "tricept/uncertainty/propagation.hpp"

namespace tricept::app {
namespace {

/// Fails unless U is a covariance matrix (finite, symmetric, positive semi-definite).
template <class Matrix>
void check_psd(const Reader& in, const YAML::Node& node, const std::string& key, const Matrix& U) {
  switch (check_covariance(U)) {
    case CovarianceCheck::ok: return;
    case CovarianceCheck::not_finite: in.fail(node, key, "not finite");
    case CovarianceCheck::not_symmetric: in.fail(node, key, "not symmetric");
    case CovarianceCheck::not_psd: in.fail(node, key, "not positive semi-definite (a negative eigenvalue)");
  }
}

}  // namespace

InputDistribution sampling_of(const InputTolerance& t) {
  return {t.distribution, t.distribution == Distribution::normal ? t.standard_uncertainty : t.tolerance};
}

InputTolerance read_input(const Reader& in, const YAML::Node& node, const std::string& key, int element) {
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
    t.standard_uncertainty = element < 0 ? in.non_negative(u, key + ".standard_uncertainty")
                                          : in.non_negative(u[element], key + ".standard_uncertainty[" + std::to_string(element) + "]");
    t.distribution = Distribution::normal;
    t.coverage_factor = 1.0;
    return t;
  }
  t.tolerance = element < 0 ? in.non_negative(tol, key + ".tolerance")
                            : in.non_negative(tol[element], key + ".tolerance[" + std::to_string(element) + "]");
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

namespace {


/// The paper's form of `inputs`: rods, platform_radius, base_radius, or a 5x5 covariance.
/// `circular`: the machine as the paper parameterises it (radii and joint angles), when it was
/// given so.
void read_paper_inputs(const Reader& in, const YAML::Node& inputs, const std::optional<CircularDesign>& circular, Config& c) {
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
    check_psd(in, cov, "inputs.covariance", c.U_x);
    c.covariance_given = true;
  }
  const char* names[3] = {"rods", "platform_radius", "base_radius"};
  int given = 0;
  for (const char* n : names) given += inputs[n].IsDefined() ? 1 : 0;
  if (given > 0 || !c.covariance_given) {
    std::array<InputTolerance, 3> t;
    std::vector<InputTolerance> five;
    for (int k = 0; k < 3; ++k) {
      const std::string key = std::string("inputs.") + names[k];
      const YAML::Node node = in.child(inputs, "inputs.", names[k], true);
      // rods: one tolerance for the three, or a list of three (A0, A1, A-1).
      const YAML::Node value = node.IsMap() ? (node["tolerance"].IsDefined() ? node["tolerance"] : node["standard_uncertainty"]) : YAML::Node();
      if (value.IsDefined() && value.IsSequence()) {
        if (k != 0) in.fail(value, key, "a list of tolerances only for rods (one each for A0, A1, A-1)");
        if (value.size() != 3) in.fail(value, key, "wrong size: expected 3 values, for the rods A0, A1, A-1 [mm]");
        for (int i = 0; i < 3; ++i) five.push_back(read_input(in, node, key, i));
        t[k] = five[0];
        continue;
      }
      t[k] = read_input(in, node, key);
      for (int i = 0; i < (k == 0 ? 3 : 1); ++i) five.push_back(t[k]);
    }
    c.tolerances = t;
    c.input_tolerances = five;
    if (!c.covariance_given)
      for (int i = 0; i < 5; ++i) c.U_x(i, i) = five[static_cast<std::size_t>(i)].standard_uncertainty * five[static_cast<std::size_t>(i)].standard_uncertainty;
  }
  if (circular) {
    const JointLimits limits = c.model.geometry.joint_limits;  // the design has none
    c.model = paper_error_model(*circular, c.U_x);
    c.model.geometry.joint_limits = limits;
  } else {
    // The same five inputs on joints given by coordinates: R and r move them radially.
    const Geometry<double> g = c.model.geometry;
    c.model = paper_error_model(CircularDesign{}, c.U_x);
    c.model.geometry = g;
    const char* generic[5] = {"rod.A.offset", "rod.B.offset", "rod.C.offset", "platform.radius", "base.radius"};
    for (int j = 0; j < 5; ++j) {
      const auto d = input_direction(g, generic[j]);
      if (!d) in.fail(inputs, "inputs", "the radii r and R need joints off the z axis");
      c.model.inputs[static_cast<std::size_t>(j)].direction = *d;
    }
  }
  // Monte Carlo: each input from its own distribution, or jointly normal with a covariance.
  c.distributions.assign(5, InputDistribution{});
  for (int j = 0; j < 5; ++j) {
    InputDistribution& x = c.distributions[static_cast<std::size_t>(j)];
    if (c.covariance_given || !c.tolerances) {
      x.distribution = Distribution::normal;
      x.scale = std::sqrt(std::max(c.U_x(j, j), 0.0));
    } else {
      x = sampling_of(c.input_tolerances[static_cast<std::size_t>(j)]);
    }
  }
}

/// The list form of `inputs` (docs/config.md, "The full error model"), then `correlations`.
/// The direction dtheta/dx of input `name` (list form): a thermal input from its expansion
/// coefficients (unit K), any other from its name (`input_direction`).
void read_direction(const Reader& in, const YAML::Node& item, const std::string& key, const YAML::Node& name_node,
                    const Geometry<double>& geometry, Input& x, Config& c) {
  const std::string& name = x.name;
  const bool thermal = name.rfind("thermal.", 0) == 0;
  if (thermal) {
    if (name.size() == 8) in.fail(name_node, key + ".name", "a thermal input needs a name after \"thermal.\"");
    in.only_keys(item, key + ".", {"name", "tolerance", "distribution", "coverage_factor", "standard_uncertainty", "expansion",
                                   "temperature_range", "reference_temperature", "sensor_uncertainty"});
    ThermalSensor sensor;
    sensor.name = name;
    if (const YAML::Node t = in.child(item, key + ".", "reference_temperature", false); t.IsDefined()) {
      sensor.reference_temperature = in.number(t, key + ".reference_temperature");
      if (!(sensor.reference_temperature >= -273.15 && sensor.reference_temperature <= 1000.0))
        in.fail(t, key + ".reference_temperature", "in degC: expected a temperature between -273.15 and 1000");
    }
    if (const YAML::Node t = in.child(item, key + ".", "sensor_uncertainty", false); t.IsDefined()) {
      const double u = in.number(t, key + ".sensor_uncertainty");
      if (!(u > 0.0 && u <= 100.0)) in.fail(t, key + ".sensor_uncertainty", "a standard uncertainty in K: expected above 0 and at most 100");
      sensor.sensor_uncertainty = u;
    }
    c.thermal_sensors.push_back(sensor);
    if (const YAML::Node t = in.child(item, key + ".", "temperature_range", false); t.IsDefined()) {
      const Eigen::Vector2d range = in.vector<2>(t, key + ".temperature_range");
      if (!(range[0] < range[1])) in.fail(t, key + ".temperature_range", "the lower temperature must be below the upper one");
      if (range[0] < -273.15 || range[1] > 1000.0)
        in.fail(t, key + ".temperature_range", "in degC: expected temperatures between -273.15 and 1000");
      c.temperature_ranges.push_back({name, {range[0], range[1]}});
    }
    const YAML::Node e = in.child(item, key + ".", "expansion", true);
    in.require_map(e, key + ".expansion");
    in.only_keys(e, key + ".expansion.", {"rods", "base", "platform", "tool"});
    ThermalExpansion a;
    double* slots[4] = {&a.rods, &a.base, &a.platform, &a.tool};
    const char* parts[4] = {"rods", "base", "platform", "tool"};
    for (int k = 0; k < 4; ++k)
      if (const YAML::Node v = e[parts[k]]; v.IsDefined()) {
        *slots[k] = in.number(v, key + ".expansion." + parts[k]);
        if (std::abs(*slots[k]) > 1e-3)
          in.fail(v, key + ".expansion." + parts[k], "an expansion coefficient is in 1/K: |alpha| must be below 1e-3");
      }
    x.direction = thermal_direction(geometry, a);
    x.unit = "K";
    c.expansions.emplace_back(name, a);
  } else {
    in.only_keys(item, key + ".", {"name", "tolerance", "distribution", "coverage_factor", "standard_uncertainty"});
    const auto d = input_direction(geometry, name, &x.unit);
    if (!d) {
      // A valid radial name fails only for a joint on the z axis.
      bool joint = false;
      for (const char* part : {"base.", "platform."}) {
        joint = joint || name == std::string(part) + "radius";
        for (const char* letter : {"A.", "B.", "C."})
          for (const char* dir : {"radial", "tangential"}) joint = joint || name == std::string(part) + letter + dir;
      }
      in.fail(name_node, key + ".name",
              joint ? "\"" + name + "\" needs a joint off the z axis"
                  : "unknown input \"" + name + "\" (see docs/config.md, \"The full error model\", for the names)");
    }
    x.direction = *d;
  }
}

/// `correlations`: coefficients or covariance blocks between named inputs, into U_x (whose
/// diagonal holds the inputs' variances u^2 already).
void read_correlations(const Reader& in, const YAML::Node& root, const std::vector<double>& u, ErrorModel& model) {
  const int n = model.size();
  const YAML::Node cor = root["correlations"];
  if (!cor.IsDefined() || cor.IsNull()) return;
  if (!cor.IsSequence()) in.fail(cor, "correlations", "wrong type: expected a list");
  std::vector<int> owner(static_cast<std::size_t>(n), -1);
  for (std::size_t g = 0; g < cor.size(); ++g) {
    const YAML::Node item = cor[g];
    const std::string key = "correlations[" + std::to_string(g) + "]";
    in.require_map(item, key);
    in.only_keys(item, key + ".", {"inputs", "coefficient", "covariance"});
    const YAML::Node names = in.child(item, key + ".", "inputs", true);
    if (!names.IsSequence() || names.size() < 2) in.fail(names, key + ".inputs", "expected a list of at least 2 input names");
    std::vector<int> idx;
    for (std::size_t a = 0; a < names.size(); ++a) {
      const std::string nk = key + ".inputs[" + std::to_string(a) + "]";
      if (!names[a].IsScalar()) in.fail(names[a], nk, "wrong type: expected an input name");
      int found = -1;
      for (int j = 0; j < n; ++j)
        if (model.inputs[static_cast<std::size_t>(j)].name == names[a].Scalar()) found = j;
      if (found < 0) in.fail(names[a], nk, "no input named \"" + names[a].Scalar() + "\" in inputs");
      if (owner[static_cast<std::size_t>(found)] >= 0)
        in.fail(names[a], nk, "\"" + names[a].Scalar() + "\" is already in correlations[" +
                                  std::to_string(owner[static_cast<std::size_t>(found)]) + "]");
      owner[static_cast<std::size_t>(found)] = static_cast<int>(g);
      idx.push_back(found);
    }
    const YAML::Node r = item["coefficient"], cov = item["covariance"];
    if (r.IsDefined() == cov.IsDefined()) in.fail(item, key, "give exactly one of 'coefficient' and 'covariance'");
    const int m = static_cast<int>(idx.size());
    if (r.IsDefined()) {
      const double rho = in.number(r, key + ".coefficient");
      if (!(rho >= -1.0 && rho <= 1.0)) in.fail(r, key + ".coefficient", "a correlation coefficient must be within [-1, 1]");
      for (int a = 0; a < m; ++a)
        for (int b = 0; b < m; ++b)
          if (a != b) model.U_x(idx[a], idx[b]) = rho * u[static_cast<std::size_t>(idx[a])] * u[static_cast<std::size_t>(idx[b])];
      Eigen::MatrixXd block(m, m);
      for (int a = 0; a < m; ++a)
        for (int b = 0; b < m; ++b) block(a, b) = model.U_x(idx[a], idx[b]);
      check_psd(in, r, key + ".coefficient", block);
    } else {
      if (!cov.IsSequence() || static_cast<int>(cov.size()) != m)
        in.fail(cov, key + ".covariance", "wrong size: expected a " + std::to_string(m) + "x" + std::to_string(m) +
                                              " matrix, one row per input");
      Eigen::MatrixXd block(m, m);
      for (int a = 0; a < m; ++a) {
        const std::string rk = key + ".covariance[" + std::to_string(a) + "]";
        if (!cov[a].IsSequence() || static_cast<int>(cov[a].size()) != m)
          in.fail(cov[a], rk, "wrong size: expected a row of " + std::to_string(m) + " numbers");
        for (int b = 0; b < m; ++b) block(a, b) = in.number(cov[a][b], rk + "[" + std::to_string(b) + "]");
      }
      check_psd(in, cov, key + ".covariance", block);
      for (int a = 0; a < m; ++a)
        for (int b = 0; b < m; ++b) model.U_x(idx[a], idx[b]) = block(a, b);
    }
  }
}

void read_inputs(const Reader& in, const YAML::Node& list, const YAML::Node& root, Config& c) {
  ErrorModel& model = c.model;
  std::vector<InputDistribution>& distributions = c.distributions;
  const int n = static_cast<int>(list.size());
  if (n == 0) in.fail(list, "inputs", "the list of inputs is empty");
  std::vector<double> u(static_cast<std::size_t>(n));
  std::vector<int> line(static_cast<std::size_t>(n));
  for (int j = 0; j < n; ++j) {
    const YAML::Node item = list[static_cast<std::size_t>(j)];
    const std::string key = "inputs[" + std::to_string(j) + "]";
    in.require_map(item, key);
    const YAML::Node name_node = in.child(item, key + ".", "name", true);
    if (!name_node.IsScalar()) in.fail(name_node, key + ".name", "wrong type: expected a name");
    const std::string name = name_node.Scalar();
    for (int i = 0; i < j; ++i)
      if (model.inputs[static_cast<std::size_t>(i)].name == name)
        in.fail(name_node, key + ".name", "duplicate input \"" + name + "\" (first given on line " +
                                               std::to_string(line[static_cast<std::size_t>(i)]) + ")");
    line[static_cast<std::size_t>(j)] = name_node.Mark().line + 1;
    Input x;
    x.name = name;
    read_direction(in, item, key, name_node, model.geometry, x, c);
    YAML::Node tol_node = item;
    tol_node.remove("name");
    tol_node.remove("expansion");
    tol_node.remove("temperature_range");
    tol_node.remove("reference_temperature");
    tol_node.remove("sensor_uncertainty");
    const InputTolerance t = read_input(in, tol_node, key);
    distributions.push_back(sampling_of(t));
    c.input_tolerances.push_back(t);
    u[static_cast<std::size_t>(j)] = t.standard_uncertainty;
    model.inputs.push_back(x);
  }
  model.U_x = Eigen::MatrixXd::Zero(n, n);
  for (int j = 0; j < n; ++j) model.U_x(j, j) = u[static_cast<std::size_t>(j)] * u[static_cast<std::size_t>(j)];
  read_correlations(in, root, u, model);
}

/// `machine.joint_limits`: the joints' largest tilts [deg] (open where not given: the strokes
/// alone bound the workspace) and, for a joint mounted askew, its own axis.
void read_joint_limits(const Reader& in, const YAML::Node& jl, Geometry<double>& geometry) {
  in.require_map(jl, "machine.joint_limits");
  in.only_keys(jl, "machine.joint_limits.", {"base", "platform", "central", "axes"});
  std::array<double, 3> rad{};
  bool any = false;
  for (std::size_t k = 0; k < 3; ++k) {
    rad[k] = std::numeric_limits<double>::infinity();
    const char* kind = to_string(kJointKinds[k]);
    const std::string key = std::string("machine.joint_limits.") + kind;
    if (const YAML::Node v = jl[kind]; v.IsDefined()) {
      const double deg = in.number(v, key);
      if (!(deg > 0.0 && deg <= 180.0))
        in.fail(v, key, format("the largest tilt %g is in degrees, above 0 and at most 180", deg));
      rad[k] = deg * std::numbers::pi / 180.0;
      any = true;
    }
  }
  if (!any) in.fail(jl, "machine.joint_limits", "give at least one of base, platform, central [deg]");
  geometry.joint_limits = JointLimits::of(rad[0], rad[1], rad[2]);
  // Each joint's own axis (a joint mounted askew): unit vectors, z of its frame unless given.
  if (const YAML::Node ax = jl["axes"]; ax.IsDefined()) {
    in.require_map(ax, "machine.joint_limits.axes");
    in.only_keys(ax, "machine.joint_limits.axes.", {"base", "platform", "central"});
    JointLimits& l = geometry.joint_limits;
    const auto unit = [&](const YAML::Node& n, const std::string& key) {
      const Eigen::Vector3d v = in.vector<3>(n, key);
      if (!(v.norm() > 1e-9)) in.fail(n, key, "an axis must not be zero");
      return Eigen::Vector3d(v / v.norm());
    };
    for (const char* kind : {"base", "platform"}) {
      const std::string key = std::string("machine.joint_limits.axes.") + kind;
      if (const YAML::Node list = ax[kind]; list.IsDefined()) {
        if (!list.IsSequence() || list.size() != 3) in.fail(list, key, "wrong size: expected 3 axes [x, y, z], for rods A, B, C");
        for (std::size_t i = 0; i < 3; ++i)
          (kind[0] == 'b' ? l.base_axis : l.platform_axis)[i] = unit(list[i], key + "[" + std::to_string(i) + "]");
      }
    }
    if (const YAML::Node c = ax["central"]; c.IsDefined()) l.central_axis = unit(c, "machine.joint_limits.axes.central");
    l.custom_axes = true;
  }
}

/// `machine`: the geometry, from the radii and joint angles (the paper's circular design) or
/// from the joints themselves (a general or calibrated machine), and the strokes.
struct MachineSection {
  Geometry<double> geometry;
  CircularDesign design;
  bool circular = true;  ///< given as the paper parameterises it (radii and joint angles)
};

MachineSection read_machine(const Reader& in, const YAML::Node& root) {
  MachineSection out;
  const YAML::Node m = in.child(root, "", "machine", true);
  in.require_map(m, "machine");
  in.only_keys(m, "machine.", {"base_radius", "platform_radius", "rod_length", "tool", "joint_angles", "base_joints",
                               "platform_joints", "central_joint", "rod_offset", "rod_scale", "joint_limits"});
  const bool joints_given = m["base_joints"].IsDefined() || m["platform_joints"].IsDefined();
  out.circular = !joints_given;
  CircularDesign& design = out.design;
  const bool circular = out.circular;
  if (joints_given) {
    for (const char* k : {"base_radius", "platform_radius", "joint_angles"})
      if (m[k].IsDefined())
        in.fail(m[k], std::string("machine.") + k, "give either base_joints and platform_joints, or the radii and joint_angles");
  } else {
    for (const char* k : {"central_joint", "rod_offset", "rod_scale"})
      if (m[k].IsDefined())
        in.fail(m[k], std::string("machine.") + k, "only with the joints given as base_joints and platform_joints");
  }
  if (circular) {
    design.base_radius = in.positive(in.child(m, "machine.", "base_radius", true), "machine.base_radius");
    design.platform_radius =
        in.positive(in.child(m, "machine.", "platform_radius", true), "machine.platform_radius");
  }
  const YAML::Node stroke = in.child(m, "machine.", "rod_length", true);
  const Eigen::Vector2d s = in.vector<2>(stroke, "machine.rod_length");
  if (!(s[0] > 0.0)) in.fail(stroke, "machine.rod_length", "stroke minimum must be positive");
  if (!(s[0] < s[1])) in.fail(stroke, "machine.rod_length", "stroke minimum must be less than maximum");
  design.stroke_min = s[0];
  design.stroke_max = s[1];
  if (const YAML::Node t = in.child(m, "machine.", "tool", false); t.IsDefined())
    design.tool = in.vector<3>(t, "machine.tool");
  Geometry<double>& geometry = out.geometry;
  if (circular) {
    if (const YAML::Node a = in.child(m, "machine.", "joint_angles", false); a.IsDefined()) {
      const Eigen::Vector3d deg = in.vector<3>(a, "machine.joint_angles");
      for (int i = 0; i < 3; ++i) {
        if (std::abs(deg[i]) > 360.0) in.fail(a, "machine.joint_angles", "angles are in degrees, within +-360");
        design.joint_angles[i] = deg[i] * std::numbers::pi / 180.0;
      }
      // 120 deg in degrees is exact, in radians it is rounded: keep the paper's angles bit-exact.
      const double t = 2.0 * std::numbers::pi / 3.0;
      for (int i = 0; i < 3; ++i) {
        if (deg[i] == 120.0) design.joint_angles[i] = t;
        if (deg[i] == -120.0) design.joint_angles[i] = -t;
      }
    }
    geometry = make_geometry(design);
  } else {
    for (const char* k : {"base_joints", "platform_joints"}) {
      const std::string key = std::string("machine.") + k;
      const YAML::Node j = in.child(m, "machine.", k, true);
      if (!j.IsSequence() || j.size() != 3)
        in.fail(j, key, "wrong size: expected 3 joints [x, y, z] [mm], for rods A, B, C");
      for (int i = 0; i < 3; ++i) {
        const Eigen::Vector3d v = in.vector<3>(j[i], key + "[" + std::to_string(i) + "]");
        (k[0] == 'b' ? geometry.base_joints : geometry.platform_joints)[i] = v;
      }
    }
    geometry.tool = design.tool;
    // A calibrated machine (tricept-unc calibrate): its central joint and rod calibration.
    if (const YAML::Node v = in.child(m, "machine.", "central_joint", false); v.IsDefined())
      geometry.central_joint = in.vector<3>(v, "machine.central_joint");
    if (const YAML::Node v = in.child(m, "machine.", "rod_offset", false); v.IsDefined())
      geometry.rod_offset = in.vector<3>(v, "machine.rod_offset");
    if (const YAML::Node v = in.child(m, "machine.", "rod_scale", false); v.IsDefined()) {
      geometry.rod_scale = in.vector<3>(v, "machine.rod_scale");
      if (!(geometry.rod_scale.cwiseAbs().maxCoeff() < 0.01))
        in.fail(v, "machine.rod_scale", "a scale error is dimensionless [mm/mm]: |s| must be below 0.01");
    }
    geometry.stroke_min = s[0];
    geometry.stroke_max = s[1];
  }
  if (const YAML::Node jl = in.child(m, "machine.", "joint_limits", false); jl.IsDefined()) read_joint_limits(in, jl, geometry);
  return out;
}

/// `repeatability`: the inputs redrawn at every move, a list as `inputs` has it but with neither
/// thermal terms nor correlations (so its own reader: `read_inputs` takes both).
void read_repeatability(const Reader& in, const YAML::Node& rep, Config& c) {
  if (!rep.IsSequence() || rep.size() == 0) in.fail(rep, "repeatability", "wrong type: expected a list of named inputs");
  c.repeatability.geometry = c.model.geometry;
  std::vector<double> u;
  for (std::size_t j = 0; j < rep.size(); ++j) {
    const YAML::Node item = rep[j];
    const std::string key = "repeatability[" + std::to_string(j) + "]";
    in.require_map(item, key);
    const YAML::Node name_node = in.child(item, key + ".", "name", true);
    if (!name_node.IsScalar()) in.fail(name_node, key + ".name", "wrong type: expected a name");
    Input x;
    x.name = name_node.Scalar();
    if (x.name.rfind("thermal.", 0) == 0) in.fail(name_node, key + ".name", "a temperature is not redrawn at every move");
    for (const Input& other : c.repeatability.inputs)
      if (other.name == x.name) in.fail(name_node, key + ".name", "duplicate input \"" + x.name + "\"");
    read_direction(in, item, key, name_node, c.model.geometry, x, c);
    YAML::Node tol_node = item;
    tol_node.remove("name");
    const InputTolerance t = read_input(in, tol_node, key);
    c.repeatability_distributions.push_back(sampling_of(t));
    u.push_back(t.standard_uncertainty);
    c.repeatability.inputs.push_back(x);
  }
  const int n = static_cast<int>(u.size());
  c.repeatability.U_x = Eigen::MatrixXd::Zero(n, n);
  for (int j = 0; j < n; ++j) c.repeatability.U_x(j, j) = u[static_cast<std::size_t>(j)] * u[static_cast<std::size_t>(j)];
}

/// A list of deviation names (parameter_name), none twice.
std::vector<std::string> deviation_names(const Reader& in, const YAML::Node& n, const std::string& key) {
  if (!n.IsSequence()) in.fail(n, key, "expected a list of deviation names");
  std::vector<std::string> names;
  for (std::size_t i = 0; i < n.size(); ++i) {
    const std::string name = n[i].IsScalar() ? n[i].Scalar() : "";
    bool known = false;
    for (int k = 0; k < kParameterCount; ++k) known = known || parameter_name(k) == name;
    if (!known) in.fail(n[i], key + "[" + std::to_string(i) + "]", "'" + name + "' is not a deviation (docs/config.md)");
    if (std::find(names.begin(), names.end(), name) != names.end()) in.fail(n[i], key, "'" + name + "' twice");
    names.push_back(name);
  }
  return names;
}

/// `calibration`'s fit: the identified deviations, their values and covariance from the fit
/// alone, those considered, and the fit's statistics.
CalibrationFit read_calibration_fit(const Reader& in, const YAML::Node& cal) {
  CalibrationFit f;
  f.identified = deviation_names(in, cal["identified"], "calibration.identified");
  const int p = static_cast<int>(f.identified.size());
  const YAML::Node values = in.child(cal, "calibration.", "values", true);
  if (!values.IsSequence() || static_cast<int>(values.size()) != p)
    in.fail(values, "calibration.values", "expected " + std::to_string(p) + " numbers, one an identified deviation");
  f.values.resize(p);
  for (int i = 0; i < p; ++i) f.values[i] = in.number(values[static_cast<std::size_t>(i)], "calibration.values");
  const YAML::Node cov = in.child(cal, "calibration.", "fit_covariance", true);
  if (!cov.IsSequence() || static_cast<int>(cov.size()) != p)
    in.fail(cov, "calibration.fit_covariance", "expected " + std::to_string(p) + " rows");
  f.fit_covariance.resize(p, p);
  for (int i = 0; i < p; ++i) {
    const YAML::Node row = cov[static_cast<std::size_t>(i)];
    if (!row.IsSequence() || static_cast<int>(row.size()) != p)
      in.fail(row, "calibration.fit_covariance", "expected rows of " + std::to_string(p) + " numbers");
    for (int j = 0; j < p; ++j) f.fit_covariance(i, j) = in.number(row[static_cast<std::size_t>(j)], "calibration.fit_covariance");
  }
  for (int i = 0; i < p; ++i)
    for (int j = 0; j < i; ++j)
      if (std::abs(f.fit_covariance(i, j) - f.fit_covariance(j, i)) > 1e-12 * std::sqrt(std::abs(f.fit_covariance(i, i) * f.fit_covariance(j, j))) + 1e-300)
        in.fail(cov, "calibration.fit_covariance", "not symmetric (rows " + std::to_string(j) + " and " + std::to_string(i) + ")");
  if (const YAML::Node n = cal["considered"]; n.IsDefined()) f.considered = deviation_names(in, n, "calibration.considered");
  for (const std::string& name : f.considered)
    if (std::find(f.identified.begin(), f.identified.end(), name) != f.identified.end())
      in.fail(cal["considered"], "calibration.considered", "'" + name + "' is identified too");
  if (const YAML::Node n = cal["measurements"]; n.IsDefined()) f.measurements = static_cast<int>(in.integer(n, "calibration.measurements", 0, 1000000000));
  if (const YAML::Node n = cal["chi2"]; n.IsDefined()) f.chi2 = in.number(n, "calibration.chi2");
  if (const YAML::Node n = cal["dof"]; n.IsDefined()) f.dof = static_cast<int>(in.integer(n, "calibration.dof", -1000000000, 1000000000));
  return f;
}

/// `calibration`: the nominal config a calibrated one was made from, and its SHA-256.
void read_calibration_record(const Reader& in, const YAML::Node& cal, Config& c) {
  in.require_map(cal, "calibration");
  in.only_keys(cal, "calibration.", {"nominal", "nominal_sha256", "identified", "values", "fit_covariance", "considered", "measurements", "chi2", "dof"});
  const auto text_of = [&](const char* key) {
    const YAML::Node n = in.child(cal, "calibration.", key, true);
    if (!n.IsScalar() || n.Scalar().empty()) in.fail(n, std::string("calibration.") + key, "expected a text");
    return n.Scalar();
  };
  c.calibration_nominal = text_of("nominal");
  c.calibration_nominal_sha256 = text_of("nominal_sha256");
  if (c.calibration_nominal_sha256.size() != 64 ||
      c.calibration_nominal_sha256.find_first_not_of("0123456789abcdef") != std::string::npos)
    in.fail(cal["nominal_sha256"], "calibration.nominal_sha256", "expected 64 lower-case hexadecimal digits");
  if (cal["identified"].IsDefined()) c.calibration_fit = read_calibration_fit(in, cal);
}

}  // namespace

Config parse_config(std::string_view text, const std::string& source) {
  const Reader in(source);
  if (text.size() > kMaxConfigBytes)
    throw ConfigError(source + ": the config is larger than " + std::to_string(kMaxConfigBytes) + " bytes");
  YAML::Node root;
  try {
    root = load_yaml(std::string(text), source);
  } catch (const YAML::Exception& e) {
    throw ConfigError(yaml_error_message(e.msg, e.mark.line + 1, std::string(text), source));
  }
  if (!root.IsMap()) throw ConfigError(source + ": the config must be a YAML map with keys machine, inputs, workspace");
  Config c;
  c.text = std::string(text);
  c.source = source;
  try {
    in.only_keys(root, "", {"machine", "inputs", "correlations", "workspace", "calibration", "repeatability", "stiffness", "loads"});

    const MachineSection machine = read_machine(in, root);
    const bool circular = machine.circular;
    const CircularDesign& design = machine.design;
    c.model.geometry = machine.geometry;

    const YAML::Node inputs = in.child(root, "", "inputs", true);
    if (inputs.IsSequence()) {
      read_inputs(in, inputs, root, c);
    } else {
      in.require_map(inputs, "inputs");
      if (const YAML::Node r = root["correlations"]; r.IsDefined())
        in.fail(r, "correlations", "only with inputs given as a list of named inputs");
      read_paper_inputs(in, inputs, circular ? std::optional<CircularDesign>(design) : std::nullopt, c);
      c.paper_form = circular;
    }
    if (const YAML::Node rep = in.child(root, "", "repeatability", false); rep.IsDefined()) read_repeatability(in, rep, c);
    if (const YAML::Node cal = in.child(root, "", "calibration", false); cal.IsDefined()) read_calibration_record(in, cal, c);
    read_stiffness_sections(in, root, c);
    if (const YAML::Node ws = in.child(root, "", "workspace", false); ws.IsDefined()) {
      in.require_map(ws, "workspace");
      in.only_keys(ws, "workspace.", {"cube"});
      c.cube = read_cube(in, in.child(ws, "workspace.", "cube", true), "workspace.cube");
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
  const std::filesystem::file_status st = std::filesystem::status(path, ec);
  // The reason a file cannot be reached (a folder the process may not enter, as for LinuxCNC's
  // rtapi_app under its unprivileged uid), not "no such file" for every failure.
  if (ec && ec != std::errc::no_such_file_or_directory) throw ConfigError(path + ": cannot open the config file (" + ec.message() + ")");
  if (!std::filesystem::exists(st)) throw ConfigError(path + ": cannot open the config file (no such file)");
  if (!std::filesystem::is_regular_file(st)) throw ConfigError(path + ": the config must be a regular file");
  if (std::filesystem::file_size(path, ec) > kMaxConfigBytes)
    throw ConfigError(path + ": the config is larger than " + std::to_string(kMaxConfigBytes) + " bytes");
  std::ifstream f(path, std::ios::binary);
  if (!f) throw ConfigError(path + ": cannot open the config file (" + std::strerror(errno) + ")");
  std::ostringstream buf;
  buf << f.rdbuf();
  if (f.bad()) throw ConfigError(path + ": cannot read the config file");
  return parse_config(buf.str(), path);
}

std::string input_model_description(const Config& config) {
  bool any_correlated = false, all_correlated = true;
  for (int j = 0; j < config.model.size(); ++j) {
    any_correlated = any_correlated || config.model.correlated(j);
    all_correlated = all_correlated && config.model.correlated(j);
  }
  if (config.paper_form && config.covariance_given) return "joint normal N(0, U_x)";
  if (!any_correlated) return "independent type-B distributions";
  if (all_correlated) return "joint normal N(0, U_x)";
  return "correlated inputs joint normal N(0, U_x), the others independent type-B distributions";
}

std::string_view paper_config_text() { return kPaperConfigText; }

Config paper_config() { return parse_config(kPaperConfigText, "<built-in: data/tricept-paper.yaml>"); }

}  // namespace tricept::app
