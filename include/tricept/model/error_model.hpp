#pragma once
/// \file
/// An uncertainty model of a machine: its nominal geometry and a list of named inputs, each a
/// direction in the space of deviations theta (`tricept/model/parameters.hpp`), with the input
/// covariance U_x. The paper's five inputs (A_0, A_1, A_-1, r, R) are one such list.

#include <cmath>
#include <optional>
#include <string>
#include <string_view>
#include <tuple>
#include <vector>

#include <Eigen/Core>

#include "tricept/model/geometry.hpp"
#include "tricept/model/parameters.hpp"

namespace tricept {

/// Linear thermal expansion coefficients [1/K] of the parts a temperature deviation acts on.
/// A temperature deviation dT scales every length of a part about its frame's origin:
/// b_i by (1 + alpha_base dT), p_i by (1 + alpha_platform dT), q by (1 + alpha_tool dT), and
/// every rod's joint-to-joint length by (1 + alpha_rods dT) (the rods' measuring scales).
struct ThermalExpansion {
  double rods = 0.0;
  double base = 0.0;
  double platform = 0.0;
  double tool = 0.0;
  /// Every coefficient times f (a calibrated expansion: f = 1 + kappa).
  ThermalExpansion scaled(double f) const noexcept { return {f * rods, f * base, f * platform, f * tool}; }
};

/// One input x_j of the model: dtheta/dx_j is `direction`; its error has expectation zero
/// (a known deviation belongs in the nominal geometry, i.e. is corrected by the controller).
/// How Monte Carlo draws it is not part of the model (`MonteCarloOptions::distributions`).
struct Input {
  std::string name;            ///< e.g. "rod.A.offset", "base.B.radial", "thermal.shop", "A0"
  std::string unit;            ///< "mm", "1" (dimensionless) or "K"
  ParameterVector<double> direction = ParameterVector<double>::Zero();
};

/// A machine and its uncertain inputs.
struct ErrorModel {
  Geometry<double> geometry;   ///< the nominal machine
  std::vector<Input> inputs;
  /// U_x: covariance of the inputs [unit_i unit_j], n x n in the order of `inputs`.
  Eigen::MatrixXd U_x;

  int size() const noexcept { return static_cast<int>(inputs.size()); }
  /// D = dtheta/dx, kParameterCount x n: column j is input j's direction.
  Eigen::Matrix<double, kParameterCount, Eigen::Dynamic> directions() const {
    Eigen::Matrix<double, kParameterCount, Eigen::Dynamic> D(kParameterCount, size());
    for (int j = 0; j < size(); ++j) D.col(j) = inputs[static_cast<std::size_t>(j)].direction;
    return D;
  }
  /// True when input j is correlated with some other input (a nonzero off-diagonal in U_x).
  bool correlated(int j) const noexcept {
    for (int i = 0; i < size(); ++i)
      if (i != j && U_x(i, j) != 0.0) return true;
    return false;
  }
};

/// The nonzeros of a model that the analyses loop over: D = dtheta/dx as (parameter k, input j,
/// value), and the upper triangle (i <= j) of U_x as (i, j, value), each in the order of j.
struct ModelNonzeros {
  std::vector<std::tuple<int, int, double>> direction, covariance;
};

/// The nonzeros of `model`'s directions and covariance.
inline ModelNonzeros nonzeros_of(const ErrorModel& model) {
  ModelNonzeros out;
  for (int j = 0; j < model.size(); ++j) {
    const ParameterVector<double>& d = model.inputs[static_cast<std::size_t>(j)].direction;
    for (int k = 0; k < kParameterCount; ++k)
      if (d[k] != 0.0) out.direction.emplace_back(k, j, d[k]);
    for (int i = 0; i <= j; ++i)
      if (model.U_x(i, j) != 0.0) out.covariance.emplace_back(i, j, model.U_x(i, j));
  }
  return out;
}

/// Unit vector from the z axis towards a joint, in the joint's xy plane; nothing for a joint on
/// the z axis, where "radial" has no meaning.
inline std::optional<Eigen::Vector3d> radial_direction(const Eigen::Vector3d& joint) noexcept {
  const double n = std::hypot(joint[0], joint[1]);
  if (!(n > 1e-9 * (1.0 + std::abs(joint[2])))) return std::nullopt;
  return Eigen::Vector3d(joint[0] / n, joint[1] / n, 0.0);
}

/// The direction dtheta/dx of a named geometric input, or nothing for an unknown name (or a
/// radial or tangential input of a joint on the z axis). `unit` receives "mm" or "1". Names:
///  - every deviation of theta (`parameter_name`): base.A.x ... rod.C.scale;
///  - base.A.radial, base.A.tangential (likewise B, C, and platform.*): the joint moved along
///    the unit vector from the z axis towards it, or along z x that vector (items a-d);
///  - base.radius, platform.radius: all three joints moved radially together, the paper's R, r.
inline std::optional<ParameterVector<double>> input_direction(const Geometry<double>& geometry, std::string_view name,
                                                              std::string* unit = nullptr) {
  ParameterVector<double> d = ParameterVector<double>::Zero();
  if (unit) *unit = "mm";
  for (int k = 0; k < kParameterCount; ++k) {
    if (name == parameter_name(k)) {
      d[k] = 1.0;
      if (unit && k >= parameter::rod_scale(0)) *unit = "1";
      return d;
    }
  }
  for (int part = 0; part < 2; ++part) {
    const std::string prefix = part == 0 ? "base." : "platform.";
    const auto& joints = part == 0 ? geometry.base_joints : geometry.platform_joints;
    const auto slot = [&](int i, int k) { return part == 0 ? parameter::base_joint(i, k) : parameter::platform_joint(i, k); };
    if (name == prefix + "radius") {
      for (int i = 0; i < kRodCount; ++i) {
        const auto u = radial_direction(joints[i]);
        if (!u) return std::nullopt;
        for (int k = 0; k < 3; ++k) d[slot(i, k)] = (*u)[k];
      }
      return d;
    }
    for (int i = 0; i < kRodCount; ++i) {
      const std::string joint = prefix + kRodLetters[static_cast<std::size_t>(i)] + ".";
      const bool radial = name == joint + "radial", tangential = name == joint + "tangential";
      if (!radial && !tangential) continue;
      const auto u = radial_direction(joints[i]);
      if (!u) return std::nullopt;
      const Eigen::Vector3d v = radial ? *u : Eigen::Vector3d(-(*u)[1], (*u)[0], 0.0);
      for (int k = 0; k < 3; ++k) d[slot(i, k)] = v[k];
      return d;
    }
  }
  return std::nullopt;
}

/// The direction dtheta/d(dT) [per K] of a temperature deviation dT acting with `alpha`: it moves
/// all lengths together, so a single input carries the full correlation of its effects.
inline ParameterVector<double> thermal_direction(const Geometry<double>& geometry, const ThermalExpansion& alpha) noexcept {
  ParameterVector<double> d = ParameterVector<double>::Zero();
  for (int i = 0; i < kRodCount; ++i) {
    for (int k = 0; k < 3; ++k) {
      d[parameter::base_joint(i, k)] = alpha.base * geometry.base_joints[i][k];
      d[parameter::platform_joint(i, k)] = alpha.platform * geometry.platform_joints[i][k];
    }
    d[parameter::rod_scale(i)] = alpha.rods;
  }
  for (int k = 0; k < 3; ++k) {
    d[parameter::central_joint(k)] = alpha.base * geometry.central_joint[k];
    d[parameter::tool(k)] = alpha.tool * geometry.tool[k];
  }
  return d;
}

/// The paper's model (eqs. 6, 22): inputs A0, A1, A-1 (the rods' zero offsets), r and R (the
/// platform and base radii) with covariance U_x [mm^2].
inline ErrorModel paper_error_model(const CircularDesign& design, const Eigen::Matrix<double, 5, 5>& U_x) {
  ErrorModel m;
  m.geometry = make_geometry(design);
  static const char* const names[5] = {"A0", "A1", "A-1", "r", "R"};
  for (int j = 0; j < 5; ++j) {
    Input in;
    in.name = names[j];
    in.unit = "mm";
    if (j < 3) in.direction[parameter::rod_offset(j)] = 1.0;
    // dr, dR move every joint along (cos t_i, sin t_i, 0), also when r = 0.
    for (int i = 0; j >= 3 && i < kRodCount; ++i) {
      const double c = std::cos(design.joint_angles[i]), s = std::sin(design.joint_angles[i]);
      const int x = j == 3 ? parameter::platform_joint(i, 0) : parameter::base_joint(i, 0);
      in.direction[x] = c;
      in.direction[x + 1] = s;
    }
    m.inputs.push_back(in);
  }
  m.U_x = U_x;
  return m;
}

}  // namespace tricept
