// libFuzzer target: the config loader, then the numerical paths on whatever config it accepts.
// Any crash, hang, leak, sanitizer report, exception other than ConfigError, or a non-finite
// result with an ok status is a finding.
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "io/config.hpp"
#include "tricept/autodiff/sensitivity.hpp"
#include "tricept/kinematics/forward.hpp"
#include "tricept/uncertainty/propagation.hpp"

using namespace tricept;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  app::Config c;
  try {
    c = app::parse_config(text, "fuzz.yaml");
  } catch (const app::ConfigError&) {
    return 0;
  }
  // The machine is the config's geometry (the paper's design recognised in it for the closed form).
  const Geometry<double>& g = c.model.geometry;
  const double mid = 0.5 * (g.stroke_min + g.stroke_max);
  const Eigen::Vector3d Q = c.cube ? c.cube->center : Eigen::Vector3d(0, 0, mid);
  const InverseResult<double> ik = inverse_kinematics(g, Q);
  if (has_pose(ik.status)) {
    if (!ik.rods.allFinite()) std::abort();
    const ForwardResult<double> fk = forward_kinematics(g, ik.rods, ik.pose);
    if ((has_pose(fk.status)) && !fk.point.allFinite()) std::abort();
    const std::optional<CircularDesign> d = app::closed_form_design(c);
    const Sensitivity A = d ? sensitivity_autodiff(*d, ik.pose, ik.rods) : Sensitivity{};
    if (d && A.status == Status::ok) {
      if (!A.J_Q_x.allFinite()) std::abort();
      if (check_covariance(c.U_x) != CovarianceCheck::ok) std::abort();  // the loader checked it
      if (!propagate(A.J_Q_x, c.U_x).allFinite()) std::abort();
    }
  }
  return 0;
}
