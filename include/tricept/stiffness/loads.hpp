#pragma once
/// \file
/// Loads on the platform and the tool point's deflection under them (issue 53), linear at the
/// commanded pose: K xi = w, dQ = G xi (stiffness/stiffness.hpp for K and G).
///
/// - A force F [N] at the tool point, a moment M [N mm] on the platform, point masses m_j [kg] at
///   points p_j of the platform frame [mm] under gravity g [m/s^2, fixed frame]: m_j g is a force
///   [N] at P0 + R p_j.
/// - The loads' geometric stiffness (the change of their lever arms as the platform turns, Chen
///   and Kao's conservative congruence transformation) is left out; docs/stiffness.md measures
///   what it changes against the nonlinear equilibrium.
/// - The sensitivities of the deflection to the springs and the loads are exact derivatives of
///   dQ = G K^-1 w: d dQ / dp = -G K^-1 (dK/dp) xi for a spring parameter p, G K^-1 dw/dp for a
///   load's. They feed the GUM propagation of the springs' and loads' tolerances.

#include <array>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Eigenvalues>

#include "tricept/kinematics/status.hpp"
#include "tricept/stiffness/parameters.hpp"
#include "tricept/stiffness/stiffness.hpp"

namespace tricept {

/// The generalized force (F, M about P0) of the loads on the platform at a pose [N, N mm];
/// `payload`: a mass beside the loads' under the same gravity (a tool or a workpiece a controller
/// is told of at run time: the LinuxCNC module's pin), none by default.
inline Eigen::Matrix<double, 6, 1> load_wrench(const PoseStiffness& k, const Eigen::Vector3d& tool, const Loads& loads,
                                               const PointMass& payload = PointMass{}) noexcept {
  Eigen::Matrix<double, 6, 1> w = platform_wrench(k.R * tool, loads.force);
  w.tail<3>() += loads.moment;
  for (const PointMass& m : loads.masses) w += platform_wrench(k.R * m.at, m.mass * loads.gravity);
  if (payload.mass != 0.0) w += platform_wrench(k.R * payload.at, payload.mass * loads.gravity);
  return w;
}

/// The platform's and the tool point's displacement under a generalized force, and what the
/// springs carry.
struct Deflection {
  Status status = Status::invalid_input;
  Eigen::Matrix<double, 6, 1> xi = Eigen::Matrix<double, 6, 1>::Zero();  ///< (dP0 [mm], dtheta [rad]), K xi = w
  Eigen::Vector3d tool = Eigen::Vector3d::Zero();            ///< dQ = G xi [mm], fixed frame
  Eigen::Vector3d rod_force = Eigen::Vector3d::Zero();       ///< k_i J_i xi [N], tension positive
  Eigen::Vector3d central_moment = Eigen::Vector3d::Zero();  ///< bending x, y and torsion z [N mm], platform axes
};

/// The deflection under the generalized force w at a pose whose stiffness is k.
inline Deflection deflection(const PoseStiffness& k, const Eigen::Matrix<double, 6, 1>& w) noexcept {
  Deflection d;
  d.status = k.status;
  if (!has_pose(k.status) || k.status == Status::singular) return d;
  d.xi = k.compliance_xi * w;
  d.tool = k.G_tool_xi * d.xi;
  for (int i = 0; i < kRodCount; ++i) d.rod_force[i] = k.rod_stiffness[i] * (k.J_rod_xi[static_cast<std::size_t>(i)] * d.xi)(0);
  d.central_moment = k.central_stiffness.cwiseProduct(k.J_central_xi * d.xi);
  return d;
}

/// The smallest and largest translational stiffness at the tool point: the eigenvalues of C^-1
/// (the platform free to rotate) [N/mm], and their directions (unit, fixed frame; each with its
/// largest component positive).
struct TranslationalStiffness {
  Eigen::Vector3d values = Eigen::Vector3d::Zero();       ///< ascending [N/mm]
  Eigen::Matrix3d directions = Eigen::Matrix3d::Zero();   ///< column j: values[j]'s
  double min() const noexcept { return values[0]; }
  double max() const noexcept { return values[2]; }
};

inline TranslationalStiffness translational_stiffness(const Eigen::Matrix3d& compliance) noexcept {
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> e(compliance);
  TranslationalStiffness t;
  for (int j = 0; j < 3; ++j) {
    // C's eigenvalues ascending: the stiffness 1/lambda descending, so reverse.
    const double lambda = e.eigenvalues()[2 - j];
    t.values[j] = lambda > 0.0 ? 1.0 / lambda : 0.0;
    Eigen::Vector3d v = e.eigenvectors().col(2 - j);
    Eigen::Index big = 0;
    v.cwiseAbs().maxCoeff(&big);
    if (v[big] < 0.0) v = -v;
    t.directions.col(j) = v;
  }
  return t;
}

/// The parameters of s in kSpringParameterNames' order.
inline std::array<double, kSpringParameterCount> spring_parameters(const StiffnessParameters& s) noexcept {
  return {s.drive[0], s.drive[1], s.drive[2], s.rod_E[0], s.rod_E[1], s.rod_E[2], s.rod_A[0], s.rod_A[1], s.rod_A[2],
          s.central_E, s.central_G, s.central_I, s.central_J};
}

/// d dQ / dp of the deflection d (under a fixed generalized force) for each spring parameter p,
/// in kSpringParameterNames' order [mm per the parameter's unit]: -G K^-1 (dK/dp) xi.
inline Eigen::Matrix<double, 3, kSpringParameterCount> deflection_spring_sensitivity(const StiffnessParameters& s,
                                                                                     const PoseStiffness& k,
                                                                                     const Deflection& d) noexcept {
  Eigen::Matrix<double, 3, kSpringParameterCount> S = Eigen::Matrix<double, 3, kSpringParameterCount>::Zero();
  const Eigen::Matrix<double, 3, 6> GKinv = k.G_tool_xi * k.compliance_xi;
  for (int i = 0; i < kRodCount; ++i) {
    const Eigen::Matrix<double, 1, 6>& J = k.J_rod_xi[static_cast<std::size_t>(i)];
    // d dQ / dk_i, then k_i = 1 / (1/k_drive + l/(E A)) by the chain rule.
    const Eigen::Vector3d per_k = -GKinv * J.transpose() * (J * d.xi)(0);
    const double ki = k.rod_stiffness[i], l = k.rod_length[i];
    const double E = s.rod_E[static_cast<std::size_t>(i)], A = s.rod_A[static_cast<std::size_t>(i)];
    const double kd = s.drive[static_cast<std::size_t>(i)];
    S.col(i) = per_k * (ki * ki / (kd * kd));
    S.col(kRodCount + i) = per_k * (ki * ki * l / (E * E * A));
    S.col(2 * kRodCount + i) = per_k * (ki * ki * l / (E * A * A));
  }
  const Eigen::Vector3d phi = k.J_central_xi * d.xi;
  const Eigen::Vector3d per_kb = -GKinv * (k.J_central_xi.topRows<2>().transpose() * phi.head<2>());
  const Eigen::Vector3d per_kt = -GKinv * (k.J_central_xi.row(2).transpose() * phi[2]);
  const double L = k.central_length;
  S.col(9) = per_kb * (3.0 * s.central_I / L);   // E: k_b = 3 E I / L
  S.col(10) = per_kt * (s.central_J / L);         // G: k_t = G J / L
  S.col(11) = per_kb * (3.0 * s.central_E / L);  // I
  S.col(12) = per_kt * (s.central_G / L);         // J
  return S;
}

/// d dQ / d(load): the tool force's components [mm/N], the moment's [mm/(N mm)], and each
/// mass's [mm/kg], in that order (3 + 3 + masses columns).
inline Eigen::Matrix<double, 3, Eigen::Dynamic> deflection_load_sensitivity(const PoseStiffness& k, const Loads& loads) {
  Eigen::Matrix<double, 3, Eigen::Dynamic> S(3, 6 + static_cast<Eigen::Index>(loads.masses.size()));
  const Eigen::Matrix<double, 3, 6> GKinv = k.G_tool_xi * k.compliance_xi;
  S.leftCols<3>() = k.compliance;
  S.middleCols<3>(3) = GKinv.rightCols<3>();
  for (std::size_t j = 0; j < loads.masses.size(); ++j)
    S.col(6 + static_cast<Eigen::Index>(j)) = GKinv * platform_wrench(k.R * loads.masses[j].at, loads.gravity);
  return S;
}

/// d dQ / d(entry) for every entry of the stiffness inputs' list (stiffness_input_count columns,
/// its order): the springs' columns, then the loads'.
inline Eigen::Matrix<double, 3, Eigen::Dynamic> deflection_input_sensitivity(const StiffnessParameters& s, const PoseStiffness& k,
                                                                             const Deflection& d, const Loads& loads) {
  Eigen::Matrix<double, 3, Eigen::Dynamic> S(3, stiffness_input_count(loads));
  S.leftCols<kSpringParameterCount>() = deflection_spring_sensitivity(s, k, d);
  S.rightCols(S.cols() - kSpringParameterCount) = deflection_load_sensitivity(k, loads);
  return S;
}

}  // namespace tricept

namespace tricept {

/// The point to aim at so that the machine, deflected under the loads there, lands on the target.
struct SagAim {
  Status status = Status::invalid_input;  ///< ok; else the stiffness's status at an iterate
  Eigen::Vector3d aim = Eigen::Vector3d::Zero();         ///< [mm]: aim + d(aim) = Q
  Eigen::Vector3d deflection = Eigen::Vector3d::Zero();  ///< d(aim) [mm]
  int iterations = 0;
};

/// The sag compensation of a target Q [mm] (what a controller's sag compensation does): the
/// fixed point aim = Q - d(aim), d the tool point's deflection under `loads` at the pose that
/// reaches `aim` on `machine`. Each iteration shrinks the error by |dd/dQ| (about 1e-4 for a
/// deflection of tens of um over lever arms of 100 mm), so a few reach `tolerance`.
/// Allocation-free, never throws.
/// `payload`: as load_wrench's.
inline SagAim sag_compensated_target(const Geometry<double>& machine, const StiffnessParameters& springs, const Loads& loads,
                                     const Eigen::Vector3d& Q, double tolerance = 1e-12, int max_iterations = 20,
                                     const PointMass& payload = PointMass{}) noexcept {
  SagAim out;
  out.aim = Q;
  for (out.iterations = 1; out.iterations <= max_iterations; ++out.iterations) {
    const PoseStiffness k = pose_stiffness(machine, springs, out.aim);
    if (k.status != Status::ok && k.status != Status::out_of_stroke) {
      out.status = k.status;
      return out;
    }
    out.deflection = deflection(k, load_wrench(k, machine.tool, loads, payload)).tool;
    const Eigen::Vector3d next = Q - out.deflection;
    const double step = (next - out.aim).norm();
    out.aim = next;
    if (step <= tolerance) {
      out.status = Status::ok;
      return out;
    }
  }
  out.status = Status::not_converged;
  out.iterations = max_iterations;
  return out;
}

}  // namespace tricept
