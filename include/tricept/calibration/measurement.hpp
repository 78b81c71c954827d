#pragma once
/// \file
/// Tool-point measurements of a machine (laser tracker, CMM): the rod lengths the controller
/// commanded and the tool point the instrument measured there. The measurement model of the
/// calibration (`tricept/calibration/calibrate.hpp`): the true rod lengths are
/// (1 + s_i) c_i + o_i (item g), the measured point is the exact forward kinematics of the true
/// machine plus noise of the stated standard uncertainty, in the machine's fixed frame or in the
/// instrument's own frame (then related to the machine's by a rigid registration).

#include <algorithm>
#include <array>
#include <string>

#include <Eigen/Cholesky>

#include <Eigen/Core>

#include "tricept/model/parameters.hpp"

namespace tricept {

/// One measurement.
/// The most thermal terms a calibration models: one a sensed element (rods, base, platform,
/// tool), each with its own temperature and expansion.
inline constexpr int kMaxThermalTerms = 4;

/// The thermal terms' directions [per K] of no term at all (every one zero).
inline std::array<ParameterVector<double>, kMaxThermalTerms> zero_thermal_directions() noexcept {
  std::array<ParameterVector<double>, kMaxThermalTerms> d;
  for (ParameterVector<double>& v : d) v.setZero();
  return d;
}

struct ToolPointMeasurement {
  /// c: the rod lengths the controller commanded, A_0, A_1, A_-1 [mm].
  Eigen::Vector3d commanded = Eigen::Vector3d::Zero();
  /// The measured tool point [mm], in the frame of `CalibrationOptions::frame`.
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
  /// Standard uncertainty of each coordinate of `point` [mm], all positive.
  Eigen::Vector3d sigma = Eigen::Vector3d::Constant(0.001);
  /// The measured point's full covariance [mm^2] in the frame of `point`, positive definite
  /// (a tracker's, `TrackerModel`); when given it replaces `sigma`: the residual is whitened by
  /// its Cholesky factor, r = L^-1 (P(Q) - y) with L L^T = covariance.
  bool has_covariance = false;
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
  /// The temperature deviation dT_k of each thermal term k of the machine from its reference
  /// temperature at this measurement [K] (the CSV's `T` column, or one `T_NAME` column per
  /// element, less `--reference-temperature`): term k moves the machine by dT_k times its
  /// direction (`CalibrationOptions::thermal_direction[k]`). Term 0 is the single sensor's.
  std::array<double, kMaxThermalTerms> temperature_deviation_K{};
  /// A name for messages (the CSV's `id` column, or the line number).
  std::string id;
  /// The source line, for messages (0 when not read from a file).
  int line = 0;
};

/// W with W^T W = Sigma^-1 of a measurement (W = L^-1, L L^T = Sigma; diag(1 / sigma) without a
/// covariance): residuals and Jacobian rows are multiplied by it. False when the covariance is
/// not finite, not symmetric or not positive definite.
inline bool whitening_of(const ToolPointMeasurement& m, Eigen::Matrix3d& W) noexcept {
  if (!m.has_covariance) {
    if (!(m.sigma.minCoeff() > 0.0) || !m.sigma.allFinite()) return false;
    W = m.sigma.cwiseInverse().asDiagonal();
    return true;
  }
  const Eigen::Matrix3d& S = m.covariance;
  if (!S.allFinite() || (S - S.transpose()).cwiseAbs().maxCoeff() > 1e-12 * S.cwiseAbs().maxCoeff()) return false;
  const Eigen::LLT<Eigen::Matrix3d> llt(S);
  if (llt.info() != Eigen::Success) return false;
  const Eigen::Matrix3d L = llt.matrixL();
  if (!(L.diagonal().minCoeff() > 0.0)) return false;
  W = L.triangularView<Eigen::Lower>().solve(Eigen::Matrix3d::Identity());
  return W.allFinite();
}

/// A laser tracker's uncertainty, as its datasheet states it: maximum permissible errors (MPE)
/// of the range, A + B d, and transverse to the beam, C + D d [um, um/m], d the distance of the
/// point from the station [m], with a coverage factor k (the MPE is k standard uncertainties).
/// A point y [mm] measured from the station s [mm] (both in the measuring frame) has the
/// covariance  Sigma = s_r^2 u u^T + s_t^2 (I - u u^T) [mm^2],  u = (y - s) / |y - s|,
/// s_r = (A + B d) / k, s_t = (C + D d) / k.
struct TrackerModel {
  Eigen::Vector3d station = Eigen::Vector3d::Zero();  ///< [mm], in the measuring frame
  double range_um = 0.0, range_um_per_m = 0.0;            ///< A [um], B [um/m]
  double transverse_um = 0.0, transverse_um_per_m = 0.0;  ///< C [um], D [um/m]
  double coverage_factor = 2.0;                           ///< k

  /// The covariance of a point measured at y [mm^2]; false when y is at the station (no beam
  /// direction) or the model gives a standard uncertainty that is not positive.
  bool covariance_at(const Eigen::Vector3d& y, Eigen::Matrix3d& Sigma) const noexcept {
    const Eigen::Vector3d v = y - station;
    const double d_mm = v.norm();
    if (!(d_mm > 1e-6) || !(coverage_factor > 0.0)) return false;
    const Eigen::Vector3d u = v / d_mm;
    const double s_r = 1e-3 * (range_um + range_um_per_m * 1e-3 * d_mm) / coverage_factor;           // mm
    const double s_t = 1e-3 * (transverse_um + transverse_um_per_m * 1e-3 * d_mm) / coverage_factor;  // mm
    if (!(s_r > 0.0) || !(s_t > 0.0)) return false;
    const Eigen::Matrix3d uu = u * u.transpose();
    Sigma = s_r * s_r * uu + s_t * s_t * (Eigen::Matrix3d::Identity() - uu);
    Sigma = 0.5 * (Sigma + Sigma.transpose()).eval();
    return true;
  }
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

/// d(R(w) v + t)/d(w, t) at w = 0 [mm/rad, 1]: (-[v]x, I). The registration's Jacobian at a
/// point v (relative to the rotation's centre) for the identifiability analysis and the plan,
/// whose results depend only on the span of these columns, not on the registration's value.
inline Eigen::Matrix<double, 3, 6> registration_jacobian_at_identity(const Eigen::Vector3d& v) noexcept {
  Eigen::Matrix<double, 3, 6> J;
  J << 0.0, v.z(), -v.y(), 1.0, 0.0, 0.0,  //
      -v.z(), 0.0, v.x(), 0.0, 1.0, 0.0,   //
      v.y(), -v.x(), 0.0, 0.0, 0.0, 1.0;
  return J;
}

}  // namespace tricept
