#pragma once
/// \file
/// Machine parameters of a Tricept: joint positions, tool vector and rod strokes.
/// The frames follow the paper (Kurekova et al., Acta IMEKO 4(4) 2015, section 2):
/// the fixed frame has its origin at P, the centre of the fixed platform, where the passive
/// central rod passes; z points along the central rod towards the moving platform at zero tilt.
/// The platform frame has its origin at P' on the central rod, at distance z from P.

#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <optional>

#include <Eigen/Core>

#include "tricept/support/scalar.hpp"

namespace tricept {

/// Index of each driven rod: rod 0 is AA' (length A_0, joint angle 0), rod 1 is BB'
/// (A_1, +120 deg), rod 2 is CC' (A_-1, -120 deg), as in eqs. (2)-(4).
inline constexpr int kRodCount = 3;

/// A Tricept as the kinematics sees it (general joint positions, so later models can move
/// each joint on its own).
/// A 3-vector of zeros of any scalar (also nested Jets, which `Vec3::Zero()` cannot build).
template <class Scalar>
Eigen::Matrix<Scalar, 3, 1> zero_vector() {
  return Eigen::Matrix<Scalar, 3, 1>::Constant(constant<Scalar>(0.0));
}

/// The joints whose tilt a machine may limit: each driven rod's base joint (A, B, C) and
/// platform joint (A', B', C'), and the central rod's joint at the base.
enum class Joint : unsigned char { none = 0, base, platform, central };

/// A stable lower-case name for messages and JSON ("base", "platform", "central").
constexpr const char* to_string(Joint j) noexcept {
  switch (j) {
    case Joint::none: return "none";
    case Joint::base: return "base";
    case Joint::platform: return "platform";
    case Joint::central: return "central";
  }
  return "none";
}

/// The joint kinds in the order of `JointLimits::max_tilt` (index k is Joint(k + 1)).
inline constexpr Joint kJointKinds[3] = {Joint::base, Joint::platform, Joint::central};

/// The largest tilt each kind of joint allows (the config's `machine.joint_limits`): the angle
/// between the rod and the joint's axis, the fixed frame's z for the base joints and the central
/// joint, the platform frame's z for the platform joints. A limit of pi or more (the default,
/// infinity) leaves that joint open: the workspace is then bounded by the strokes alone. Plain
/// doubles: the limits are thresholds of the model, never differentiated.
struct JointLimits {
  /// Largest tilt [rad] of the base joints, the platform joints and the central joint.
  std::array<double, 3> max_tilt{std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity(),
                                 std::numeric_limits<double>::infinity()};
  /// cos(max_tilt), -2 for an open joint: a tilt is within its limit when its cosine is at least
  /// this (the kinematics compare cosines, no acos on the way).
  std::array<double, 3> cos_max_tilt{-2.0, -2.0, -2.0};
  /// The joints' axes (unit vectors) when the config gives them (`machine.joint_limits.axes`):
  /// each base joint's in the fixed frame, each platform joint's in the platform frame, the
  /// central joint's in the fixed frame. Without (`custom_axes` false) every axis is z of its frame.
  bool custom_axes = false;
  std::array<Eigen::Vector3d, 3> base_axis{Eigen::Vector3d::UnitZ(), Eigen::Vector3d::UnitZ(), Eigen::Vector3d::UnitZ()};
  std::array<Eigen::Vector3d, 3> platform_axis{Eigen::Vector3d::UnitZ(), Eigen::Vector3d::UnitZ(), Eigen::Vector3d::UnitZ()};
  Eigen::Vector3d central_axis = Eigen::Vector3d::UnitZ();

  /// Limits of [rad] for the base, platform and central joints (pi or more, or infinity: open).
  static JointLimits of(double base, double platform, double central) noexcept {
    JointLimits l;
    l.max_tilt = {base, platform, central};
    for (int k = 0; k < 3; ++k) l.cos_max_tilt[k] = l.max_tilt[k] < std::numbers::pi ? std::cos(l.max_tilt[k]) : -2.0;
    return l;
  }
  /// The limit of joint kind `j` [rad] (infinity for `Joint::none`).
  double limit(Joint j) const noexcept {
    return j == Joint::none ? std::numeric_limits<double>::infinity() : max_tilt[static_cast<int>(j) - 1];
  }
  double cos_limit(Joint j) const noexcept { return j == Joint::none ? -2.0 : cos_max_tilt[static_cast<int>(j) - 1]; }
  /// True when some joint kind is limited (below pi).
  bool any() const noexcept { return cos_max_tilt[0] > -2.0 || cos_max_tilt[1] > -2.0 || cos_max_tilt[2] > -2.0; }
};

template <class Scalar>
struct Geometry {
  using Vec3 = Eigen::Matrix<Scalar, 3, 1>;
  /// b_i: fixed-platform joints A, B, C in the fixed frame [mm].
  std::array<Vec3, kRodCount> base_joints;
  /// p_i: moving-platform joints A', B', C' in the platform frame (origin P') [mm].
  std::array<Vec3, kRodCount> platform_joints;
  /// q: the reference point Q_q (tool end point) in the platform frame [mm].
  Vec3 tool = zero_vector<Scalar>();
  /// c: the centre of the central rod's passive joint in the fixed frame [mm] (section 3 item e).
  /// The fixed frame is defined with its origin there, so it is zero for a nominal machine; a
  /// perturbed machine (`tricept/model/parameters.hpp`) moves it. The platform frame's origin
  /// is P' = c + R z e3.
  Vec3 central_joint = zero_vector<Scalar>();
  /// The rods' length calibration (item g as the machine's own, e.g. identified by
  /// `tricept/calibration/`): when the controller commands c_i (what its measuring system reads),
  /// rod i's joint-to-joint length is (1 + rod_scale_i) c_i + rod_offset_i [mm]. Zero for a
  /// machine whose commanded lengths are its joint-to-joint lengths.
  Vec3 rod_offset = zero_vector<Scalar>();
  Vec3 rod_scale = zero_vector<Scalar>();  ///< [mm/mm]
  /// Stroke of every driven rod, joint to joint (not commanded), [stroke_min, stroke_max] [mm].
  Scalar stroke_min = constant<Scalar>(0.0);
  Scalar stroke_max = constant<Scalar>(0.0);
  /// The joints' tilt limits (open unless the config states them).
  JointLimits joint_limits;
};

/// The same machine with another scalar type, every coordinate a constant of `NewScalar`
/// (zero derivative parts; nested Jets and intervals too): the one scalar conversion of
/// tricept, as Sophus' and Pinocchio's `cast`.
template <class NewScalar>
Geometry<NewScalar> geometry_cast(const Geometry<double>& g) {
  Geometry<NewScalar> out;
  const auto lift = [](const Eigen::Vector3d& v) {
    return Eigen::Matrix<NewScalar, 3, 1>(constant<NewScalar>(v[0]), constant<NewScalar>(v[1]), constant<NewScalar>(v[2]));
  };
  for (int i = 0; i < kRodCount; ++i) {
    out.base_joints[i] = lift(g.base_joints[i]);
    out.platform_joints[i] = lift(g.platform_joints[i]);
  }
  out.tool = lift(g.tool);
  out.central_joint = lift(g.central_joint);
  out.rod_offset = lift(g.rod_offset);
  out.rod_scale = lift(g.rod_scale);
  out.stroke_min = constant<NewScalar>(g.stroke_min);
  out.stroke_max = constant<NewScalar>(g.stroke_max);
  out.joint_limits = g.joint_limits;
  return out;
}

/// The tool's axis in the platform frame: the unit vector along q, or the platform's z (e3) when
/// q = 0. A tool of another length (a tool table's, LinuxCNC's G43) lengthens q along it.
inline Eigen::Vector3d tool_axis(const Geometry<double>& g) noexcept {
  const double n = g.tool.norm();
  return n > 0.0 ? Eigen::Vector3d(g.tool / n) : Eigen::Vector3d::UnitZ();
}

/// The machine with its tool lengthened by `length` [mm] along `axis` (unit, platform frame;
/// `tool_axis` of the config's machine): q + length axis. A negative length shortens it. The
/// tool-length rule of the LinuxCNC module and of `path`/`compensate` with a tool table
/// (docs/controller.md, "Tool length along the tool axis").
inline Geometry<double> with_tool_length(Geometry<double> g, double length, const Eigen::Vector3d& axis) noexcept {
  g.tool += length * axis;
  return g;
}

/// True when the machine has a rod calibration: some rod's commanded length differs from its
/// joint-to-joint length (a nonzero zero offset or scale error).
inline bool has_rod_calibration(const Geometry<double>& g) noexcept {
  for (int i = 0; i < kRodCount; ++i)
    if (g.rod_offset[i] != 0.0 || g.rod_scale[i] != 0.0) return true;
  return false;
}

/// The paper's parameterisation: joints on two circles in the planes z = 0 of each frame
/// (section 3 items a, c), at the same angles on both platforms. A plain record of doubles:
/// the scalar type enters in `make_geometry`, where R and r may be seeded as Jets.
struct CircularDesign {
  /// R: radius of the circle of fixed joints [mm].
  double base_radius = 330.0;
  /// r: radius of the circle of platform joints [mm].
  double platform_radius = 140.0;
  /// Angles t_i of rods 0, 1, 2 about z [rad]; the paper's are 0, +120 deg, -120 deg.
  std::array<double, kRodCount> joint_angles = {0.0, 2.0 * std::numbers::pi / 3.0,
                                                -2.0 * std::numbers::pi / 3.0};
  /// Stroke limits of the driven rods [mm] (Table 1: 568 to 858 mm).
  double stroke_min = 568.0;
  double stroke_max = 858.0;
  /// q in the platform frame [mm].
  Eigen::Vector3d tool = Eigen::Vector3d::Zero();
  /// The joints' tilt limits (open by default), carried into the geometry by `make_geometry`, so
  /// that the closed-form routes and their batch kernels judge the same workspace.
  JointLimits joint_limits;
};

/// True when the joint angles are the paper's 0, +120, -120 deg (to 1e-12 rad); the
/// closed-form matrices of eqs. (7)-(20) hold only then.
inline bool has_paper_joint_angles(const CircularDesign& design) noexcept {
  const double t = 2.0 * std::numbers::pi / 3.0;
  const double want[kRodCount] = {0.0, t, -t};
  for (int i = 0; i < kRodCount; ++i) {
    if (std::abs(design.joint_angles[i] - want[i]) > 1e-12) return false;
  }
  return true;
}

/// Joint positions of a circular design with the radii given as `Scalar`:
/// b_i = R (cos t_i, sin t_i, 0), p_i = r (cos t_i, sin t_i, 0).
template <class Scalar>
Geometry<Scalar> make_geometry(const CircularDesign& design, const Scalar& base_radius,
                               const Scalar& platform_radius) {
  Geometry<Scalar> g;
  for (int i = 0; i < kRodCount; ++i) {
    const Scalar c(std::cos(design.joint_angles[i]));
    const Scalar s(std::sin(design.joint_angles[i]));
    g.base_joints[i] << base_radius * c, base_radius * s, Scalar(0);
    g.platform_joints[i] << platform_radius * c, platform_radius * s, Scalar(0);
  }
  for (int k = 0; k < 3; ++k) g.tool[k] = Scalar(design.tool[k]);
  g.stroke_min = Scalar(design.stroke_min);
  g.stroke_max = Scalar(design.stroke_max);
  g.joint_limits = design.joint_limits;
  return g;
}

/// Joint positions of a circular design at its nominal radii.
template <class Scalar = double>
Geometry<Scalar> make_geometry(const CircularDesign& design) {
  return make_geometry<Scalar>(design, Scalar(design.base_radius), Scalar(design.platform_radius));
}

/// The paper's parameterisation of `g` when `g` is one: its joints on two circles in the planes
/// z = 0 at the paper's angles 0, +120, -120 deg (those of `make_geometry`, to 1e-12 of the
/// radius, as `has_paper_joint_angles` allows 1e-12 rad), the central joint at the origin and no
/// rod calibration. The closed-form routes (eqs. 7-20) take it; any other geometry takes the
/// general ones. The one machine a config holds is its geometry: this recognises the paper's.
inline std::optional<CircularDesign> paper_design_of(const Geometry<double>& g) {
  CircularDesign d;  // the paper's joint angles
  d.base_radius = g.base_joints[0].x();
  d.platform_radius = g.platform_joints[0].x();
  d.stroke_min = g.stroke_min;
  d.stroke_max = g.stroke_max;
  d.tool = g.tool;
  d.joint_limits = g.joint_limits;
  if (!(d.base_radius > 0.0) || !(d.platform_radius > 0.0)) return std::nullopt;
  if (!g.central_joint.isZero(0.0) || !g.rod_offset.isZero(0.0) || !g.rod_scale.isZero(0.0)) return std::nullopt;
  const Geometry<double> m = make_geometry(d);
  for (int i = 0; i < kRodCount; ++i) {
    if ((g.base_joints[i] - m.base_joints[i]).cwiseAbs().maxCoeff() > 1e-12 * d.base_radius) return std::nullopt;
    if ((g.platform_joints[i] - m.platform_joints[i]).cwiseAbs().maxCoeff() > 1e-12 * d.platform_radius) return std::nullopt;
  }
  return d;
}

}  // namespace tricept
