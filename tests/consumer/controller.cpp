// Controller-style use of the installed library: IK and FK at servo rate, failures as statuses,
// no heap allocation in them. It includes tricept/kinematics.hpp alone, which reaches no Ceres
// header: run_consumer.cmake checks this file's dependency list, as the compiler wrote it.
// Built by consumer_find_package with this build's compiler and by consumer_other_compiler with
// the other one (GCC for a Clang build): Eigen's EIGEN_RUNTIME_NO_MALLOC, with its assertions on
// whatever the project's NDEBUG, aborts on any allocation while it is forbidden.
#undef NDEBUG
#define EIGEN_RUNTIME_NO_MALLOC
#include <algorithm>
#include <cstdio>

#include <tricept/kinematics.hpp>

int main() {
  const tricept::CircularDesign design;  // the paper's machine
  const tricept::Geometry<double> g = tricept::make_geometry(design);
  const Eigen::Vector3d Q(2.0, 0.0, 685.0);
  // Servo cycles: a move along x, 0.05 mm a cycle, IK of the target and FK warm from the last
  // cycle's pose, nothing allocated.
  tricept::InverseResult<double> ik;
  tricept::ForwardResult<double> fk;
  double worst = 0.0;
  Eigen::internal::set_is_malloc_allowed(false);
  ik = tricept::inverse_kinematics(g, Q);
  tricept::Pose<double> last = ik.pose;
  for (int n = 0; n <= 2000 && ik.status == tricept::Status::ok; ++n) {
    const Eigen::Vector3d target = Q + Eigen::Vector3d(0.05 * n - 50.0, 0.0, 0.0);
    ik = tricept::inverse_kinematics(g, target);
    fk = tricept::forward_kinematics(g, ik.rods, last);  // warm start: last cycle's pose
    if (fk.status != tricept::Status::ok) break;
    last = fk.pose;
    worst = std::max(worst, (fk.point - target).norm());
  }
  // A point no pose reaches is a status, not an exception or a NaN.
  const auto far = tricept::inverse_kinematics(g, Eigen::Vector3d(0.0, 300.0, 0.0));
  Eigen::internal::set_is_malloc_allowed(true);
  if (ik.status != tricept::Status::ok) return 1;
  if (fk.status != tricept::Status::ok || worst > 1e-9) return 2;
  if (far.status == tricept::Status::ok) return 3;
  std::printf("controller ok: 2001 servo cycles without allocation, FK error at most %.3g mm, (0, 300, 0): %s\n", worst,
              std::string(tricept::to_string(far.status)).c_str());
  return 0;
}
