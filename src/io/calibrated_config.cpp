#include "io/calibrated_config.hpp"

#include <yaml-cpp/yaml.h>

#include <filesystem>

#include "io/sha256.hpp"

#include <algorithm>
#include <sstream>

#include "io/output.hpp"

namespace tricept::app {
namespace {

std::string num(double v) { return format("%.17g", v); }

std::string vec(const Eigen::Vector3d& v) { return "[" + num(v[0]) + ", " + num(v[1]) + ", " + num(v[2]) + "]"; }

/// The list-form name of an input (the paper's five have names of their own).
std::string list_name(const std::string& name) {
  if (name == "A0") return "rod.A.offset";
  if (name == "A1") return "rod.B.offset";
  if (name == "A-1") return "rod.C.offset";
  if (name == "r") return "platform.radius";
  if (name == "R") return "base.radius";
  return name;
}

/// Which nominal config the controller holds (compensate's default controller model): "paper"
/// for the built-in one, else its absolute path, quoted for YAML.
std::string nominal_reference(const Config& nominal) {
  const bool built_in = nominal.source.rfind("<built-in", 0) == 0;
  const std::string where = built_in ? std::string("paper") : std::filesystem::absolute(nominal.source).lexically_normal().string();
  std::string quoted = "\"";
  for (char ch : where) {
    if (ch == '"' || ch == '\\') quoted += '\\';
    quoted += ch;
  }
  return quoted + "\"";
}

/// The fit as the history compares it (docs/history.md): the identified deviations, their values
/// and their covariance from the fit alone, those considered, and the fit's statistics.
void write_fit(std::ostream& os, const CalibrationResult& r) {
  const auto names = [&](const std::vector<int>& ks) {
    std::string t = "[";
    for (std::size_t a = 0; a < ks.size(); ++a) t += (a ? ", " : "") + parameter_name(ks[a]);
    return t + "]";
  };
  os << "  # The fit, as `history` compares two calibrations: the identified deviations, their values theta [mm, mm/mm]\n"
     << "  # (folded into `machine` above), their covariance from the fit alone, and those left out (considered).\n";
  os << "  identified: " << names(r.parameters) << "\n  values: [";
  for (std::size_t a = 0; a < r.parameters.size(); ++a) os << (a ? ", " : "") << num(r.theta[r.parameters[a]]);
  os << "]\n  fit_covariance:\n";
  for (Eigen::Index i = 0; i < r.covariance.rows(); ++i) {
    os << "    - [";
    for (Eigen::Index j = 0; j < r.covariance.cols(); ++j) os << (j ? ", " : "") << num(r.covariance(i, j));
    os << "]\n";
  }
  os << "  considered: " << names(r.considered) << "\n  measurements: " << r.measurements << "\n  chi2: " << num(r.chi2)
     << "\n  dof: " << r.dof << "\n";
}

}  // namespace

Eigen::Matrix<double, kParameterCount, kParameterCount> prior_of_config(const Config& config) {
  const ErrorModel& m = config.model;
  Eigen::Matrix<double, kParameterCount, Eigen::Dynamic> D = m.directions();
  Eigen::MatrixXd U = m.U_x;
  for (int j = 0; j < m.size(); ++j)
    if (m.inputs[static_cast<std::size_t>(j)].unit == "K") D.col(j).setZero();
  Eigen::Matrix<double, kParameterCount, kParameterCount> P = D * U * D.transpose();
  return 0.5 * (P + P.transpose());
}

std::vector<int> kept_inputs(const Config& config, const std::vector<int>& identified) {
  std::vector<int> kept;
  for (int j = 0; j < config.model.size(); ++j) {
    const Input& x = config.model.inputs[static_cast<std::size_t>(j)];
    bool touches = false;
    for (int k : identified) touches = touches || x.direction[k] != 0.0;
    if (x.unit == "K" || !touches) kept.push_back(j);
  }
  return kept;
}

std::string calibrated_config_yaml(const Config& nominal, const CalibrationResult& r, const std::string& header) {
  std::ostringstream os;
  std::istringstream h(header);
  for (std::string line; std::getline(h, line);) os << "# " << line << "\n";
  const Geometry<double>& g = r.calibrated;
  os << "machine:\n  base_joints:                # b_i in the fixed frame [mm]\n";
  for (int i = 0; i < kRodCount; ++i) os << "    - " << vec(g.base_joints[i]) << "\n";
  os << "  platform_joints:            # p_i in the platform frame [mm]\n";
  for (int i = 0; i < kRodCount; ++i) os << "    - " << vec(g.platform_joints[i]) << "\n";
  os << "  rod_length: [" << num(g.stroke_min) << ", " << num(g.stroke_max) << "]   # joint to joint [mm]\n";
  os << "  tool: " << vec(g.tool) << "   # q [mm]\n";
  os << "  central_joint: " << vec(g.central_joint) << "   # c in the fixed frame [mm]\n";
  os << "  rod_offset: " << vec(g.rod_offset) << "   # o_i: joint-to-joint = (1 + s_i) commanded + o_i [mm]\n";
  os << "  rod_scale: " << vec(g.rod_scale) << "   # s_i [mm/mm]\n";
  const JointLimits& jl = nominal.model.geometry.joint_limits;
  if (jl.any()) {
    os << "  joint_limits:               # the nominal config's largest tilts [deg]\n";
    for (std::size_t k = 0; k < 3; ++k)
      if (jl.cos_max_tilt[k] > -2.0) os << "    " << to_string(kJointKinds[k]) << ": " << format("%.15g", jl.max_tilt[k] * kDegPerRad) << "\n";
    if (jl.custom_axes) {
      os << "    axes:\n      base: [" << vec(jl.base_axis[0]) << ", " << vec(jl.base_axis[1]) << ", " << vec(jl.base_axis[2]) << "]\n";
      os << "      platform: [" << vec(jl.platform_axis[0]) << ", " << vec(jl.platform_axis[1]) << ", " << vec(jl.platform_axis[2]) << "]\n";
      os << "      central: " << vec(jl.central_axis) << "\n";
    }
  }
  // The calibrated machine's U_x: the identified deviations and those left out that have prior
  // uncertainty, jointly (the consider analysis of `CalibrationResult::machine_covariance`); a
  // result without it (a library caller's own) falls back to the fit's covariance alone.
  const bool joint = !r.machine_parameters.empty();
  const std::vector<int>& listed = joint ? r.machine_parameters : r.parameters;
  const Eigen::MatrixXd& C = joint ? r.machine_covariance : r.covariance;
  const int p = static_cast<int>(listed.size());
  const int identified = static_cast<int>(r.parameters.size());
  os << "calibration:   # the nominal config it was calibrated from, and its SHA-256 then\n  nominal: " << nominal_reference(nominal)
     << "\n  nominal_sha256: " << sha256_hex(nominal.text) << "\n";
  write_fit(os, r);
  os << "inputs:\n  # The identified deviations: standard uncertainties of the calibrated machine (consider analysis).\n";
  for (int a = 0; a < p; ++a) {
    if (a == identified) os << "  # Left out of the fit, held at nominal: their prior, and its effect on the identified values.\n";
    os << "  - {name: " << parameter_name(listed[static_cast<std::size_t>(a)])
       << ", standard_uncertainty: " << num(std::sqrt(std::max(C(a, a), 0.0))) << "}\n";
  }
  const std::vector<int> kept = kept_inputs(nominal, listed);
  if (!kept.empty()) os << "  # The nominal config's inputs that the calibration did not replace.\n";
  for (int j : kept) {
    const Input& x = nominal.model.inputs[static_cast<std::size_t>(j)];
    const InputDistribution& d = nominal.distributions[static_cast<std::size_t>(j)];
    os << "  - {name: " << list_name(x.name) << ", ";
    if (d.distribution == Distribution::normal)
      os << "standard_uncertainty: " << num(d.scale);
    else
      os << "tolerance: " << num(d.scale) << ", distribution: " << to_string(d.distribution);
    // An identified thermal term: the expansion (1 + kappa) times the config's.
    for (const auto& [name, nominal_e] : nominal.expansions)
      if (name == x.name) {
        const int t = thermal_term_of(nominal, name);
        const bool identified = t >= 0 && t < kMaxThermalTerms && r.thermal_identified[static_cast<std::size_t>(t)];
        const ThermalExpansion e = nominal_e.scaled(identified ? 1.0 + r.thermal_scale[static_cast<std::size_t>(t)] : 1.0);
        os << ", expansion: {rods: " << num(e.rods) << ", base: " << num(e.base) << ", platform: " << num(e.platform)
           << ", tool: " << num(e.tool) << "}";
      }
    for (const auto& [name, range] : nominal.temperature_ranges)
      if (name == x.name) os << ", temperature_range: [" << num(range[0]) << ", " << num(range[1]) << "]";
    for (const ThermalSensor& t : nominal.thermal_sensors)
      if (t.name == x.name) {
        os << ", reference_temperature: " << num(t.reference_temperature);
        if (t.sensor_uncertainty) os << ", sensor_uncertainty: " << num(*t.sensor_uncertainty);
      }
    os << "}\n";
  }
  // Correlations: the identified block, and the kept inputs correlated among themselves.
  std::vector<int> correlated;
  for (int a : kept)
    for (int b : kept)
      if (a != b && nominal.model.U_x(a, b) != 0.0 && std::find(correlated.begin(), correlated.end(), a) == correlated.end())
        correlated.push_back(a);
  if (p >= 2 || correlated.size() >= 2) os << "correlations:\n";
  if (p >= 2) {
    os << "  # The calibrated machine's covariance of these deviations [unit_i unit_j], cross terms included.\n  - inputs: [";
    for (int a = 0; a < p; ++a) os << (a ? ", " : "") << parameter_name(listed[static_cast<std::size_t>(a)]);
    os << "]\n    covariance:\n";
    for (int a = 0; a < p; ++a) {
      os << "      - [";
      for (int b = 0; b < p; ++b) os << (b ? ", " : "") << num(C(a, b));
      os << "]\n";
    }
  }
  if (correlated.size() >= 2) {
    os << "  - inputs: [";
    for (std::size_t a = 0; a < correlated.size(); ++a) os << (a ? ", " : "") << list_name(nominal.model.inputs[static_cast<std::size_t>(correlated[a])].name);
    os << "]\n    covariance:\n";
    for (int a : correlated) {
      os << "      - [";
      for (std::size_t b = 0; b < correlated.size(); ++b) os << (b ? ", " : "") << num(nominal.model.U_x(a, correlated[b]));
      os << "]\n";
    }
  }
  if (nominal.cube)
    os << "workspace:\n  cube: {center: " << vec(nominal.cube->center) << ", side: " << num(nominal.cube->side) << "}\n";
  // The nominal's springs and loads as written (the calibration identifies the geometry, not
  // them), so that the calibrated machine keeps its stiffness, its sag compensation included.
  if (nominal.stiffness) {
    const YAML::Node root = YAML::Load(nominal.text);
    for (const char* key : {"stiffness", "loads"}) {
      if (!root[key]) continue;
      YAML::Emitter e;
      e << YAML::BeginMap << YAML::Key << key << YAML::Value << root[key] << YAML::EndMap;
      os << "# The nominal config's " << key << " section, as given (not calibrated).\n" << e.c_str() << "\n";
    }
  }
  return os.str();
}

}  // namespace tricept::app
