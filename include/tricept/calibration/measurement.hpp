#pragma once
/// \file
/// Tool-point measurements of a machine (laser tracker, CMM): the rod lengths the controller
/// commanded and the tool point the instrument measured there. The measurement model of the
/// calibration (`tricept/calibration/calibrate.hpp`): the true rod lengths are
/// (1 + s_i) c_i + o_i (item g), the measured point is the exact forward kinematics of the true
/// machine plus noise of the stated standard uncertainty, in the machine's fixed frame or in the
/// instrument's own frame (then related to the machine's by a rigid registration).

#include <string>

#include <Eigen/Core>

namespace tricept {

/// One measurement.
struct ToolPointMeasurement {
  /// c: the rod lengths the controller commanded, A_0, A_1, A_-1 [mm].
  Eigen::Vector3d commanded = Eigen::Vector3d::Zero();
  /// The measured tool point [mm], in the frame of `CalibrationOptions::frame`.
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
  /// Standard uncertainty of each coordinate of `point` [mm], all positive.
  Eigen::Vector3d sigma = Eigen::Vector3d::Constant(0.001);
  /// A name for messages (the CSV's `id` column, or the line number).
  std::string id;
  /// The source line, for messages (0 when not read from a file).
  int line = 0;
};

/// The frame the measured points are given in.
enum class MeasurementFrame {
  machine,     ///< the machine's fixed frame (origin at the central joint, z along the rod)
  instrument,  ///< the instrument's own frame: a 6-DoF registration is identified with the machine
};

/// The rigid registration of the instrument: a point Q of the machine's fixed frame has the
/// instrument coordinates R(w) Q + t, with R(w) the rotation of the rotation vector w [rad]
/// (angle-axis) and t [mm]. Layout: (w_x, w_y, w_z, t_x, t_y, t_z).
using Registration = Eigen::Matrix<double, 6, 1>;

}  // namespace tricept
