// Controller-style use of the installed library: IK, FK and the sensitivity at one point.
#include <cstdio>

#include <tricept/tricept.hpp>

int main() {
  const tricept::CircularDesign design;  // the paper's machine
  const tricept::Geometry<double> g = tricept::make_geometry(design);
  const Eigen::Vector3d Q(2.0, 0.0, 685.0);
  const auto ik = tricept::inverse_kinematics(g, Q);
  if (ik.status != tricept::Status::ok) return 1;
  const auto fk = tricept::forward_kinematics(g, ik.rods);
  if (fk.status != tricept::Status::ok || (fk.point - Q).norm() > 1e-9) return 2;
  const auto A = tricept::sensitivity_autodiff(design, ik.pose, ik.rods);
  if (A.status != tricept::Status::ok) return 3;
  const auto full = tricept::full_sensitivity(g, ik.trig, ik.pose.z, ik.rods);  // all 31 deviations
  if (full.status != tricept::Status::ok) return 4;
  std::printf("consumer ok: A0 = %.6f mm, dQx/dA0 = %.6f\n", ik.rods[0], A.J_Q_x(0, 0));
  return 0;
}
