// An analysis tool that links tricept::compiled: the full model's sensitivity and a coarse sweep
// of the paper's cube, through the installed static library (no Jet code compiled here).
#include <cstdio>

#include <tricept/tricept.hpp>

int main() {
  const tricept::CircularDesign design;
  const tricept::Geometry<double> g = tricept::make_geometry(design);
  const auto ik = tricept::inverse_kinematics(g, Eigen::Vector3d(2.0, 0.0, 685.0));
  const auto full = tricept::full_sensitivity(g, ik.trig, ik.pose.z, ik.rods);  // all 31 deviations
  if (full.status != tricept::Status::ok) return 1;
  tricept::SweepOptions options;
  options.grid = 8;
  options.samples = 6;
  const tricept::Cube cube{Eigen::Vector3d(2.0, 0.0, 685.0), 40.0};
  const auto sweep = tricept::sweep_cube(design, tricept::paper_input_covariance(), cube, options);
  if (sweep.status != tricept::Status::ok) return 2;
  Eigen::Matrix3d lo, hi;
  tricept::direct_method_bounds(sweep, lo, hi);
  if (!(lo(0, 0) > 0.0 && hi(0, 0) > lo(0, 0))) return 3;
  std::printf("analysis ok: u(Qx) over the cube %.4f to %.4f um\n", 1e3 * std::sqrt(lo(0, 0)), 1e3 * std::sqrt(hi(0, 0)));
  return 0;
}
