#pragma once
/// \file
/// Definitions of `tricept/compensation/compensate.hpp`: Newton's method on
/// FK_machine(IK_controller(Q_c)) = Q with the Jacobian from a Jet<double, 3> pass.

#include <cmath>

#include <Eigen/LU>

#include "tricept/autodiff/jet.hpp"
#include "tricept/autodiff/seed.hpp"
#include "tricept/compensation/compensate.hpp"
#include "tricept/kinematics/forward.hpp"
#include "tricept/kinematics/inverse.hpp"

namespace tricept {

TRICEPT_INLINE CompensationResult compensate_point(const Geometry<double>& controller, const Geometry<double>& machine,
                                                   const Eigen::Vector3d& Q, const CompensationOptions& options) noexcept {
  using J = ceres::Jet<double, 3>;
  CompensationResult out;
  if (!Q.allFinite()) return out;
  const Geometry<J> controller_j = geometry_cast<J>(controller), machine_j = geometry_cast<J>(machine);
  Eigen::Vector3d Qc = Q;
  Pose<J> start;
  bool have_start = false;
  for (int it = 1; it <= options.max_iterations; ++it) {
    out.iterations = it;
    const Eigen::Matrix<J, 3, 1> Qc_j(seed<J>(Qc[0], 0), seed<J>(Qc[1], 1), seed<J>(Qc[2], 2));
    const InverseResult<J> ik = inverse_kinematics(controller_j, Qc_j);
    if (!has_pose(ik.status)) {
      out.status = ik.status;
      return out;
    }
    // The machine's FK of the commanded lengths, warm-started from the last iterate's pose.
    const Eigen::Matrix<J, 3, 1> lengths = joint_lengths_of_commanded(machine_j, ik.commanded);
    const ForwardResult<J> fk = have_start ? forward_kinematics(machine_j, lengths, start) : forward_kinematics(machine_j, lengths);
    if (!has_pose(fk.status)) {
      out.status = fk.status;
      return out;
    }
    start = fk.pose;
    have_start = true;
    Eigen::Vector3d r;
    for (int k = 0; k < 3; ++k) r[k] = fk.point[k].a - Q[k];
    out.residual_mm = r.norm();
    out.commanded_point = Qc;
    for (int k = 0; k < 3; ++k) out.commanded_lengths[k] = ik.commanded[k].a;
    if (out.residual_mm <= options.tolerance_mm) {
      const bool in = ik.status == Status::ok && fk.status == Status::ok;
      out.status = in ? Status::ok : Status::out_of_stroke;
      return out;
    }
    const Eigen::Matrix3d J_Q_Qc = jacobian_of<3>(fk.point);
    const Eigen::FullPivLU<Eigen::Matrix3d> lu(J_Q_Qc);
    if (!lu.isInvertible()) {
      out.status = Status::singular;
      return out;
    }
    Qc -= lu.solve(r);
    if (!Qc.allFinite()) {
      out.status = Status::not_converged;
      return out;
    }
  }
  out.status = Status::not_converged;
  return out;
}

}  // namespace tricept
