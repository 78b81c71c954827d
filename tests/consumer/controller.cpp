// Controller-style use of the installed library: IK and FK at servo rate, failures as statuses.
// It includes tricept/kinematics.hpp alone, which reaches no Ceres header: run_consumer.cmake
// checks this file's dependency list, as the compiler wrote it.
#include <cstdio>

#include <tricept/kinematics.hpp>

int main() {
  const tricept::CircularDesign design;  // the paper's machine
  const tricept::Geometry<double> g = tricept::make_geometry(design);
  const Eigen::Vector3d Q(2.0, 0.0, 685.0);
  const auto ik = tricept::inverse_kinematics(g, Q);
  if (ik.status != tricept::Status::ok) return 1;
  const auto fk = tricept::forward_kinematics(g, ik.rods, ik.pose);  // warm start: last cycle's pose
  if (fk.status != tricept::Status::ok || (fk.point - Q).norm() > 1e-9) return 2;
  // A point no pose reaches is a status, not an exception or a NaN.
  const auto far = tricept::inverse_kinematics(g, Eigen::Vector3d(0.0, 300.0, 0.0));
  if (far.status == tricept::Status::ok) return 3;
  std::printf("controller ok: A0 = %.6f mm, FK error %.3g mm, (0, 300, 0): %s\n", ik.rods[0], (fk.point - Q).norm(),
              std::string(tricept::to_string(far.status)).c_str());
  return 0;
}
