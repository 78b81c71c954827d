// tricept-unc ik X Y Z: inverse kinematics of an end point.
#include <numbers>

#include "app/analyses.hpp"
#include "app/temperature.hpp"
#include "io/errors.hpp"
#include "app/options.hpp"
#include "io/output.hpp"
#include "tricept/kinematics/inverse.hpp"
#include "tricept/kinematics/joints.hpp"

namespace tricept::app {

Result ik(const Config& given, const IkOptions& o) {
  Result result;
  const AtTemperature hot = at_temperature(given, o.temperature, "ik");
  const Config& config = hot.config;
  check_finite(o.point, "ik", {"X", "Y", "Z"});
  const Eigen::Vector3d& Q = o.point;
  const InverseResult<double> ik = inverse_kinematics(config.model.geometry, Q);
  const std::string where = format("ik: point (%g, %g, %g) mm", Q[0], Q[1], Q[2]);
  require_status(ik.status, where, /*allow_out_of_stroke=*/true);
  require_finite(ik.rods, "rod lengths");
  // A calibrated machine's controller commands other lengths than the joint-to-joint ones.
  const Geometry<double>& g = config.model.geometry;
  const bool calibrated = has_rod_calibration(g);

  if (o.json) {
    nlohmann::ordered_json j;
    j["command"] = "ik";
    j["config"] = config.source;
    j["status"] = std::string(to_string(ik.status));
    j["point"] = to_json_vector(Q);
    if (!hot.readings.empty()) j["temperature"] = temperature_json(hot.readings);
    j["pose"] = pose_json(ik.pose);
    j["rods"] = to_json_vector(ik.rods);
    if (calibrated) j["commanded"] = to_json_vector(ik.commanded);
    j["in_stroke"] = {ik.in_stroke[0], ik.in_stroke[1], ik.in_stroke[2]};
    j["stroke"] = {config.model.geometry.stroke_min, config.model.geometry.stroke_max};
    if (g.joint_limits.any()) {
      const std::array<double, 3> t = largest_tilts(joint_cosines(g, ik.trig, ik.pose.z, ik.rods));
      nlohmann::ordered_json tilt, limit;
      for (std::size_t k = 0; k < 3; ++k) {
        tilt[to_string(kJointKinds[k])] = t[k] * kDegPerRad;
        if (g.joint_limits.cos_max_tilt[k] > -2.0) limit[to_string(kJointKinds[k])] = g.joint_limits.max_tilt[k] * kDegPerRad;
      }
      j["joint_tilts_deg"] = tilt;
      j["joint_limits_deg"] = limit;
      if (ik.joint.joint != Joint::none) j["joint_limit"] = joint_limit_message(ik.joint);
    }
    result.document = j;
  } else {
    const double deg = 180.0 / std::numbers::pi;
    std::string s = format("Inverse kinematics, Q = (%g, %g, %g) mm, config %s\n", Q[0], Q[1], Q[2],
                           config.source.c_str());
    s += temperature_text(hot.readings);
    s += format("pose: alpha = %.9f deg (%.12f rad), beta = %.9f deg (%.12f rad), z = %.9f mm\n",
                ik.pose.alpha * deg, ik.pose.alpha, ik.pose.beta * deg, ik.pose.beta, ik.pose.z);
    s += format("%-5s %16s%s  stroke [%g, %g] mm\n", "rod", "length [mm]", calibrated ? "   commanded [mm]" : "",
                config.model.geometry.stroke_min, config.model.geometry.stroke_max);
    const char* names[3] = {"A0", "A1", "A-1"};
    for (int i = 0; i < 3; ++i)
      s += format("%-5s %16.9f%s  %s\n", names[i], ik.rods[i], calibrated ? format(" %16.9f", ik.commanded[i]).c_str() : "",
                  ik.in_stroke[i] ? "in stroke" : "OUT OF STROKE");
    if (g.joint_limits.any()) {
      const std::array<double, 3> t = largest_tilts(joint_cosines(g, ik.trig, ik.pose.z, ik.rods));
      const auto lim = [&](int k) {
        return g.joint_limits.cos_max_tilt[static_cast<std::size_t>(k)] > -2.0
                   ? format("%g deg", g.joint_limits.max_tilt[static_cast<std::size_t>(k)] * deg)
                   : std::string("open");
      };
      s += format("largest joint tilts: base %.3f deg (limit %s), platform %.3f deg (limit %s), central %.3f deg (limit %s)\n",
                  t[0] * deg, lim(0).c_str(), t[1] * deg, lim(1).c_str(), t[2] * deg, lim(2).c_str());
    }
    result.text += (s);
  }
  if (ik.status == Status::out_of_stroke) {
    const std::string which = out_of_stroke_rods(ik.rods, ik.in_stroke);
    result.warnings.push_back(format("%s: rod out of stroke [%g, %g] mm: %s", where.c_str(),
                 config.model.geometry.stroke_min, config.model.geometry.stroke_max, which.c_str()));
    if (ik.joint.joint != Joint::none) result.warnings.push_back(where + ": " + joint_limit_message(ik.joint));
    return finish(result, kExitKinematics);
  }
  if (ik.status == Status::joint_limit) {
    result.warnings.push_back(where + ": " + joint_limit_message(ik.joint));
    return finish(result, kExitKinematics);
  }
  return finish(result, kExitOk);
}

}  // namespace tricept::app
