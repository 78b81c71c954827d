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
  }
  return "unknown status";
}

void require_status(Status status, const std::string& what, bool allow_out_of_stroke) {
  if (status == Status::ok || (allow_out_of_stroke && status == Status::out_of_stroke)) return;
  throw KinematicsError(what + ": " + status_message(status));
}

void require_finite(const Eigen::MatrixXd& m, const char* what) {
  if (!m.allFinite()) throw std::runtime_error(std::string("internal error: non-finite ") + what);
}

}  // namespace tricept::app
