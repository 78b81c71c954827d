#include "io/errors.hpp"

#include "io/output.hpp"
#include "tricept/uncertainty/sensitivity.hpp"

namespace tricept::app {

std::string status_message(Status status) {
  switch (status) {
    case Status::ok: return "ok";
    case Status::out_of_stroke: return "a rod is out of its stroke";
    case Status::unreachable: return "unreachable (no pose of the platform reaches it)";
    case Status::singular: return "singular pose (the rod equations do not determine the pose)";
    case Status::ill_conditioned:
      return format("near-singular pose (the condition number of dQ/d(rods) exceeds %.0e)", kMaxCondition);
    case Status::not_converged: return "no forward solution (Newton's iteration did not converge on the working branch)";
    case Status::invalid_input: return "invalid input";
    case Status::cancelled: return "cancelled";
    case Status::behind_base:
      return "unreachable: the only pose that reaches it has the platform flipped through the base "
             "(the central rod pointing away from the workspace, |alpha| or |beta| of 90 deg or more)";
    case Status::joint_limit: return "a joint tilts beyond its limit (machine.joint_limits)";
  }
  return "unknown status";
}

const char* joint_tilts_phrase(Joint kind) {
  switch (kind) {
    case Joint::base: return "a base joint tilts";
    case Joint::platform: return "a platform joint tilts";
    case Joint::central: return "the central joint tilts";
    case Joint::none: break;
  }
  return "no joint tilts";
}

std::string joint_limit_message(const JointLimitHit& hit) {
  const double deg = kDegPerRad;
  static const char* rods[3] = {"A", "B", "C"};
  std::string joint = hit.joint == Joint::central ? std::string("the central joint")
                                                  : format("%s joint %s%s", to_string(hit.joint),
                                                           rods[hit.rod < 0 || hit.rod > 2 ? 0 : hit.rod],
                                                           hit.joint == Joint::platform ? "'" : "");
  return format("%s tilts %.3f deg, beyond its limit of %.3f deg (machine.joint_limits.%s)", joint.c_str(), hit.tilt * deg,
                hit.limit * deg, to_string(hit.joint));
}

void require_status(Status status, const std::string& what, bool allow_out_of_stroke, const JointLimitHit* joint) {
  if (status == Status::ok || (allow_out_of_stroke && has_pose(status))) return;
  if (status == Status::joint_limit && joint != nullptr && joint->joint != Joint::none)
    throw KinematicsError(what + ": " + joint_limit_message(*joint));
  throw KinematicsError(what + ": " + status_message(status));
}

void require_finite(const Eigen::MatrixXd& m, const char* what) {
  if (!m.allFinite()) throw std::runtime_error(std::string("internal error: non-finite ") + what);
}

}  // namespace tricept::app
