#pragma once
/// \file
/// The full geometric error model (paper section 3, items a-g): a vector theta of 31 deviations
/// from the nominal machine, and the perturbed machine they describe. Every input of an
/// uncertainty model (`tricept/model/error_model.hpp`) is a direction in this space.

#include <array>
#include <string>

#include <Eigen/Core>

#include "tricept/model/geometry.hpp"
#include "tricept/support/scalar.hpp"

namespace tricept {

/// Number of deviations in theta.
inline constexpr int kParameterCount = 31;

/// Deviations from the nominal machine, all zero for the nominal machine. Layout of theta:
///  - [0, 9): fixed-platform joint b_i, rod i = 0, 1, 2, axis x, y, z, fixed frame [mm] (items a, b)
///  - [9, 18): moving-platform joint p_i, platform frame [mm] (items c, d)
///  - [18, 21): centre c of the central rod's passive joint, fixed frame [mm]
///  - 21: offset e of the platform frame along the central rod [mm] (item e)
///  - [22, 25): tool vector q, platform frame [mm] (item f)
///  - [25, 28): zero offset o_i of rod i's length [mm] (item g)
///  - [28, 31): scale (lead) error s_i of rod i's length, dimensionless [mm/mm] (item g)
namespace parameter {
inline constexpr int base_joint(int rod, int axis) noexcept { return 3 * rod + axis; }
inline constexpr int platform_joint(int rod, int axis) noexcept { return 9 + 3 * rod + axis; }
inline constexpr int central_joint(int axis) noexcept { return 18 + axis; }
inline constexpr int platform_offset = 21;
inline constexpr int tool(int axis) noexcept { return 22 + axis; }
inline constexpr int rod_offset(int rod) noexcept { return 25 + rod; }
inline constexpr int rod_scale(int rod) noexcept { return 28 + rod; }
}  // namespace parameter

template <class T>
using ParameterVector = Eigen::Matrix<T, kParameterCount, 1>;

/// Letters of the rods and their joints: rod 0 is AA' (A_0), rod 1 BB' (A_1), rod 2 CC' (A_-1).
inline constexpr std::array<char, kRodCount> kRodLetters = {'A', 'B', 'C'};

/// Name of deviation k of theta, e.g. "base.A.x", "platform.C.z", "central_joint.y",
/// "central_rod.offset", "tool.z", "rod.B.offset", "rod.C.scale".
inline std::string parameter_name(int k) {
  static const char* const axes[3] = {"x", "y", "z"};
  const auto rod = [](int i) { return std::string(1, kRodLetters[static_cast<std::size_t>(i)]); };
  if (k < 9) return "base." + rod(k / 3) + "." + axes[k % 3];
  if (k < 18) return "platform." + rod((k - 9) / 3) + "." + axes[(k - 9) % 3];
  if (k < 21) return std::string("central_joint.") + axes[k - 18];
  if (k == 21) return "central_rod.offset";
  if (k < 25) return std::string("tool.") + axes[k - 22];
  if (k < 28) return "rod." + rod(k - 25) + ".offset";
  return "rod." + rod(k - 28) + ".scale";
}

/// The machine with deviations theta applied (Scalar is double, or a Jet seeded on theta):
///   b_i + db_i,  p_i + dp_i + e e3,  c + dc,  q + dq + e e3, and the rods' calibration
///   o_i + do_i, s_i + ds_i (so `joint_lengths_of_commanded` of the result gives item g's true
///   lengths, also on a calibrated nominal machine).
/// The offset e moves the whole platform frame (joints and tool) along the rod. Since z is not
/// measured (the central rod is passive), the forward kinematics absorbs e into z: Q does not
/// depend on it, and its sensitivity is zero (a test checks this).
template <class Scalar>
Geometry<Scalar> perturbed_geometry(const Geometry<double>& nominal, const ParameterVector<Scalar>& theta) noexcept {
  Geometry<Scalar> g;
  const Scalar& e = theta[parameter::platform_offset];
  for (int i = 0; i < kRodCount; ++i) {
    for (int k = 0; k < 3; ++k) {
      g.base_joints[i][k] = constant<Scalar>(nominal.base_joints[i][k]) + theta[parameter::base_joint(i, k)];
      g.platform_joints[i][k] = constant<Scalar>(nominal.platform_joints[i][k]) + theta[parameter::platform_joint(i, k)];
    }
    g.platform_joints[i][2] += e;
  }
  for (int k = 0; k < 3; ++k) {
    g.central_joint[k] = constant<Scalar>(nominal.central_joint[k]) + theta[parameter::central_joint(k)];
    g.tool[k] = constant<Scalar>(nominal.tool[k]) + theta[parameter::tool(k)];
  }
  g.tool[2] += e;
  for (int i = 0; i < kRodCount; ++i) {
    g.rod_offset[i] = constant<Scalar>(nominal.rod_offset[i]) + theta[parameter::rod_offset(i)];
    g.rod_scale[i] = constant<Scalar>(nominal.rod_scale[i]) + theta[parameter::rod_scale(i)];
  }
  g.stroke_min = constant<Scalar>(nominal.stroke_min);
  g.stroke_max = constant<Scalar>(nominal.stroke_max);
  g.joint_limits = nominal.joint_limits;
  return g;
}

/// Item g: the true joint-to-joint length of rod i when the controller commands (and its
/// measuring system reads) `commanded`: (1 + s_i) commanded_i + o_i [mm], for a nominal machine
/// without rod calibration (else `joint_lengths_of_commanded(perturbed_geometry(...), ...)`).
template <class Scalar, class Lengths>
Eigen::Matrix<Scalar, 3, 1> actual_rod_lengths(const Lengths& commanded, const ParameterVector<Scalar>& theta) noexcept {
  Eigen::Matrix<Scalar, 3, 1> L;
  for (int i = 0; i < kRodCount; ++i) {
    L[i] = (constant<Scalar>(1.0) + theta[parameter::rod_scale(i)]) * commanded[i] + theta[parameter::rod_offset(i)];
  }
  return L;
}

}  // namespace tricept
