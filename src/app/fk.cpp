// tricept-unc fk A0 A1 A-1: forward kinematics of rod lengths.
#include <numbers>

#include "app/analyses.hpp"
#include "app/temperature.hpp"
#include "io/errors.hpp"
#include "app/options.hpp"
#include "io/output.hpp"
#include "tricept/kinematics/forward.hpp"

namespace tricept::app {

Result fk(const Config& given, const FkOptions& o) {
  Result result;
  const AtTemperature hot = at_temperature(given, o.temperature, "fk");
  const Config& config = hot.config;
  check_finite(o.rods, "fk", {"A0", "A1", "A-1"});
  const Eigen::Vector3d& a = o.rods;
  for (int i = 0; i < 3; ++i)
    if (!(a[i] > 0.0)) throw UsageError(format("fk: rod length %s = %g mm must be positive", i == 0 ? "A0" : i == 1 ? "A1" : "A-1", a[i]));
  // The lengths the controller commands: joint-to-joint unless the machine has a rod calibration.
  const Eigen::Vector3d& rods = a;
  const Eigen::Vector3d joint_lengths = joint_lengths_of_commanded(config.model.geometry, rods);
  const ForwardResult<double> fk = forward_kinematics(config.model.geometry, joint_lengths);
  const std::string where = format("fk: rods (%g, %g, %g) mm", rods[0], rods[1], rods[2]);
  if (fk.status == Status::out_of_stroke) {
    const std::string which = out_of_stroke_rods(joint_lengths, fk.in_stroke);
    throw KinematicsError(where + format(": rod out of stroke [%g, %g] mm: ", config.model.geometry.stroke_min,
                                         config.model.geometry.stroke_max) + which);
  }
  if (fk.status != Status::ok) {
    // No pose: say so, and where the lengths are out of stroke too, that first (issue 51: fk of
    // 100 mm rods said only "singular").
    const std::array<bool, 3> in = rods_in_stroke(config.model.geometry, joint_lengths);
    if (!(in[0] && in[1] && in[2]))
      throw KinematicsError(where + format(": rod out of stroke [%g, %g] mm: ", config.model.geometry.stroke_min,
                                           config.model.geometry.stroke_max) + out_of_stroke_rods(joint_lengths, in) +
                            "; and no pose (" + std::string(to_string(fk.status)) + ")");
  }
  require_status(fk.status, where, false, &fk.joint);
  require_finite(fk.point, "end point");

  if (o.json) {
    nlohmann::ordered_json j;
    j["command"] = "fk";
    j["config"] = config.source;
    j["status"] = std::string(to_string(fk.status));
    j["rods"] = to_json_vector(rods);
    if (!hot.readings.empty()) j["temperature"] = temperature_json(hot.readings);
    j["pose"] = pose_json(fk.pose);
    j["point"] = to_json_vector(fk.point);
    j["iterations"] = fk.iterations;
    result.document = j;
  } else {
    const double deg = 180.0 / std::numbers::pi;
    std::string s = format("Forward kinematics, A0 = %g, A1 = %g, A-1 = %g mm, config %s\n", rods[0], rods[1],
                           rods[2], config.source.c_str());
    s += temperature_text(hot.readings);
    s += format("pose: alpha = %.9f deg (%.12f rad), beta = %.9f deg (%.12f rad), z = %.9f mm\n",
                fk.pose.alpha * deg, fk.pose.alpha, fk.pose.beta * deg, fk.pose.beta, fk.pose.z);
    s += format("end point Q = (%.9f, %.9f, %.9f) mm  (Newton: %d iterations)\n", fk.point[0], fk.point[1],
                fk.point[2], fk.iterations);
    result.text += (s);
  }
  return finish(result, kExitOk);
}

}  // namespace tricept::app
