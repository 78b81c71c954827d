#pragma once
/// \file
/// Synthetic tool-point measurements of a machine whose deviations are known: for planning
/// (`tricept-unc simulate`) and for the calibration's tests. The controller commands the lengths
/// its nominal model gives; the true machine goes where its own forward kinematics takes it; the
/// instrument adds noise (and, on request, gross errors) and measures in its own frame.

#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "tricept/calibration/measurement.hpp"
#include "tricept/kinematics/forward.hpp"
#include "tricept/kinematics/inverse.hpp"
#include "tricept/uncertainty/random.hpp"
#include "tricept/workspace/cube.hpp"

namespace tricept {

/// Settings of `simulate_measurements`.
struct SimulationOptions {
  /// Standard uncertainty of each measured coordinate [mm] (normal noise), written as `sigma`.
  double noise_mm = 0.001;
  /// Fraction of the measurements that get a gross error of `outlier_sigmas` x noise along a
  /// random direction.
  double outlier_fraction = 0.0;
  double outlier_sigmas = 50.0;
  std::uint64_t seed = 1;
  MeasurementFrame frame = MeasurementFrame::machine;
  /// The instrument's registration (instrument frame only): y = R(w) Q + t.
  Registration registration = Registration::Zero();
  /// A laser tracker (station in the measuring frame): the noise of each point is drawn from the
  /// tracker's covariance there (anisotropic: along and across the beam) instead of N(0,
  /// noise^2 I), and each measurement carries that covariance.
  bool use_tracker = false;
  TrackerModel tracker;
  /// Temperature deviations of the poses from the reference [K] (empty: all 0, or one a pose),
  /// one a thermal term: the true machine at pose i is the truth perturbed by sum_k dT_ik times
  /// `thermal_direction[k]` (the truth's own thermal terms, per K; zero: no term k), and
  /// measurement i carries them.
  std::vector<std::array<double, kMaxThermalTerms>> temperature_deviation_K;
  std::array<ParameterVector<double>, kMaxThermalTerms> thermal_direction = zero_thermal_directions();
};

/// Result of `simulate_measurements`.
struct SimulationResult {
  Status status = Status::invalid_input;
  std::string message;
  std::vector<ToolPointMeasurement> measurements;
  std::vector<char> outlier;  ///< 1 where a gross error was added
};

/// The rotation of a rotation vector w [rad] (Ceres' angle-axis convention).
inline Eigen::Matrix3d rotation_of_vector(const Eigen::Vector3d& w) noexcept {
  const double angle = w.norm();
  if (!(angle > 0.0)) return Eigen::Matrix3d::Identity();
  return Eigen::AngleAxisd(angle, w / angle).toRotationMatrix();
}

/// `count` points uniform in `cube` [mm], point k from its own stream (seed, k).
inline std::vector<Eigen::Vector3d> random_points_in_cube(const Cube& cube, int count, std::uint64_t seed) {
  std::vector<Eigen::Vector3d> out;
  for (int k = 0; k < count; ++k) {
    TrialRng rng(seed, static_cast<std::uint64_t>(k));
    const Eigen::Vector3d u = rng.uniform3();
    out.push_back(cube.center + cube.side * (u - Eigen::Vector3d::Constant(0.5)));
  }
  return out;
}

/// Measurements of `truth` at the lengths `commanded` [mm]: Q = FK of the truth (from the nominal
/// machine's pose), plus N(0, noise^2) per coordinate, in the frame of the options.
inline SimulationResult simulate_measurements(const Geometry<double>& nominal, const Geometry<double>& truth,
                                              const std::vector<Eigen::Vector3d>& commanded,
                                              const SimulationOptions& options) {
  SimulationResult out;
  if (!options.use_tracker && (!(options.noise_mm > 0.0) || !std::isfinite(options.noise_mm))) {
    out.message = "the noise must be a positive standard uncertainty [mm]";
    return out;
  }
  if (!(options.outlier_fraction >= 0.0 && options.outlier_fraction <= 1.0)) {
    out.message = "the outlier fraction must be within [0, 1]";
    return out;
  }
  if (!options.temperature_deviation_K.empty() && options.temperature_deviation_K.size() != commanded.size()) {
    out.message = "one temperature a pose is needed";
    return out;
  }
  const Eigen::Matrix3d R = rotation_of_vector(options.registration.head<3>());
  const bool instrument = options.frame == MeasurementFrame::instrument;
  for (std::size_t k = 0; k < commanded.size(); ++k) {
    const ForwardResult<double> fk_nominal = forward_kinematics_commanded(nominal, commanded[k]);
    if (!has_pose(fk_nominal.status)) {
      out.status = fk_nominal.status;
      out.message = "pose " + std::to_string(k + 1) + ": no forward solution on the nominal machine";
      return out;
    }
    std::array<double, kMaxThermalTerms> dT{};
    if (!options.temperature_deviation_K.empty()) dT = options.temperature_deviation_K[k];
    ParameterVector<double> thermal = ParameterVector<double>::Zero();
    bool warm = false;
    for (int t = 0; t < kMaxThermalTerms; ++t)
      if (dT[t] != 0.0) thermal += dT[t] * options.thermal_direction[t], warm = true;
    const Geometry<double> at_T = warm ? perturbed_geometry(truth, thermal) : truth;
    const ForwardResult<double> fk = forward_kinematics(at_T, joint_lengths_of_commanded(at_T, commanded[k]), fk_nominal.pose);
    if (!has_pose(fk.status)) {
      out.status = fk.status;
      out.message = "pose " + std::to_string(k + 1) + ": no forward solution on the true machine";
      return out;
    }
    TrialRng rng(options.seed ^ 0x5EEDCA1B0ULL, static_cast<std::uint64_t>(k));
    ToolPointMeasurement m;
    Eigen::Vector3d y = fk.point;
    if (options.use_tracker) {  // in the measuring frame, where the station is
      if (instrument) y = R * y + options.registration.tail<3>();
      if (!options.tracker.covariance_at(y, m.covariance)) {
        out.message = "pose " + std::to_string(k + 1) + ": the tracker model gives no covariance there (the point at the station?)";
        return out;
      }
      m.has_covariance = true;
      const Eigen::LLT<Eigen::Matrix3d> llt(m.covariance);
      const Eigen::Vector3d z = rng.normal3();
      y += llt.matrixL() * z;
      m.sigma = m.covariance.diagonal().cwiseSqrt();
      const bool gross = rng.uniform() < options.outlier_fraction;
      if (gross) {
        const Eigen::Vector3d d = rng.normal3();
        y += options.outlier_sigmas * std::sqrt(m.covariance.trace() / 3.0) * d.normalized();
      }
      out.outlier.push_back(gross ? 1 : 0);
    } else {
      for (int i = 0; i < 3; ++i) y[i] += options.noise_mm * rng.normal();
      const bool gross = rng.uniform() < options.outlier_fraction;
      if (gross) {
        const Eigen::Vector3d d = rng.normal3();
        y += options.outlier_sigmas * options.noise_mm * d.normalized();
      }
      if (instrument) y = R * y + options.registration.tail<3>();
      m.sigma = Eigen::Vector3d::Constant(options.noise_mm);
      out.outlier.push_back(gross ? 1 : 0);
    }
    m.commanded = commanded[k];
    m.point = y;
    m.temperature_deviation_K = dT;
    m.id = "p" + std::to_string(k + 1);
    out.measurements.push_back(m);
  }
  out.status = Status::ok;
  return out;
}

}  // namespace tricept
