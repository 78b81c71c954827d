#pragma once
/// \file
/// Definitions of `tricept/autodiff/full_sensitivity.hpp` (the Jet code): included by that header
/// in header-only mode, compiled once by src/lib/sensitivity.cpp in compiled mode.

#include "tricept/autodiff/full_sensitivity.hpp"
#include "tricept/autodiff/full_sensitivity_at_pose.hpp"
#include "tricept/kinematics/inverse.hpp"

namespace tricept {

TRICEPT_INLINE FullSensitivity full_sensitivity(const Geometry<double>& nominal, const PoseTrig<double>& trig, double z,
                                        const Eigen::Vector3d& rods) noexcept {
  FullSensitivity out;
  out.status = full_sensitivity_at_pose(nominal, trig, z, rods, out.J_Q_theta);
  if (out.status != Status::ok) return out;
  if (!out.J_Q_theta.allFinite()) {
    out.J_Q_theta.setZero();
    out.status = Status::invalid_input;
    return out;
  }
  out.condition = condition_number(out.J_Q_theta.middleCols<3>(parameter::rod_offset(0)).eval());
  out.status = condition_status(out.condition);
  if (out.status != Status::ok) out.J_Q_theta.setZero();
  return out;
}

TRICEPT_INLINE FullSensitivity full_sensitivity_at_point(const Geometry<double>& nominal, const Eigen::Vector3d& Q) noexcept {
  const InverseResult<double> ik = inverse_kinematics(nominal, Q);
  if (!has_pose(ik.status)) {
    FullSensitivity out;
    out.status = ik.status;
    return out;
  }
  FullSensitivity s = full_sensitivity(nominal, ik.trig, ik.pose.z, ik.rods);
  if (s.status == Status::ok) s.status = ik.status;
  return s;
}

}  // namespace tricept
