#pragma once
/// \file
/// Calibration: the deviations theta of the full error model (`tricept/model/parameters.hpp`)
/// identified from tool-point measurements (`tricept/calibration/measurement.hpp`) by weighted
/// least squares (Ceres, Levenberg-Marquardt), their covariance (`ceres::Covariance`, dense SVD)
/// as the calibrated machine's U_x, and what the measurements can and cannot tell apart.
///
/// Residual of measurement k (3 coordinates, each divided by its standard uncertainty):
///   r_k = (P(Q_k(theta)) - y_k) / sigma_k,   Q_k(theta) = FK of the machine perturbed by theta
///   at the true rod lengths (1 + s_i + ds_i) c_ki + o_i + do_i,
/// with P the identity (machine frame) or the registration R(w) Q + t (instrument frame). Its
/// Jacobian dQ/dtheta is the implicit function theorem of the rod equations at the solved pose
/// (`full_sensitivity_at_pose`, Ceres Jets), so no finite differences enter.
///
/// Declarations only: the definitions (Ceres' solver, a heavy include) are in `calibrate.txx`,
/// compiled once into `tricept::compiled` (`tricept/support/compiled.hpp`).

#include <atomic>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "tricept/calibration/measurement.hpp"
#include "tricept/kinematics/status.hpp"
#include "tricept/model/geometry.hpp"
#include "tricept/model/parameters.hpp"
#include "tricept/model/pose.hpp"
#include "tricept/support/compiled.hpp"

namespace tricept {

/// Outcome of a calibration.
enum class CalibrationStatus {
  ok = 0,
  /// The parameters asked for cannot all be told apart by these measurements: the scaled
  /// identification Jacobian has a rank below their number. The fit holds the parameters that
  /// the pivoted QR leaves out at nominal (`identifiability.not_identifiable`: minimal
  /// constraints), and is reported with the null-space directions; it must not be used as a
  /// calibration. Also for `auto` when no combination is known better than its prior (nothing
  /// identified; `identifiability` says what the measurements do see).
  rank_deficient,
  /// Levenberg-Marquardt did not converge within its iterations.
  not_converged,
  /// Bad input: no measurements, a non-finite value, a sigma that is not positive, a commanded
  /// length outside the stroke, an unknown parameter, fewer residuals than unknowns, a prior
  /// without uncertainty (`message` says which).
  invalid_input,
  /// A measurement's commanded lengths have no forward solution on the nominal machine
  /// (`message` names it).
  no_forward_solution,
  /// The caller's cancel flag was set.
  cancelled,
};

/// A stable lower-case name for messages and JSON.
constexpr const char* to_string(CalibrationStatus s) noexcept {
  switch (s) {
    case CalibrationStatus::ok: return "ok";
    case CalibrationStatus::rank_deficient: return "rank_deficient";
    case CalibrationStatus::not_converged: return "not_converged";
    case CalibrationStatus::invalid_input: return "invalid_input";
    case CalibrationStatus::no_forward_solution: return "no_forward_solution";
    case CalibrationStatus::cancelled: return "cancelled";
  }
  return "unknown";
}

/// A robust loss on each measurement's squared normalised residual |r_k|^2.
enum class CalibrationLoss { none, huber, cauchy };

/// Index of the registration's 6 parameters after the 31 deviations, in the identifiability
/// analysis and in names (`calibration_parameter_name`).
inline constexpr int kRegistrationOffset = kParameterCount;

/// "base.A.x" ... "rod.C.scale" for k < 31; "registration.wx" ... "registration.tz" after.
inline std::string calibration_parameter_name(int k) {
  static const char* const registration[6] = {"wx", "wy", "wz", "tx", "ty", "tz"};
  if (k < kParameterCount) return parameter_name(k);
  return std::string("registration.") + registration[k - kParameterCount];
}

/// Settings of `calibrate`.
struct CalibrationOptions {
  /// Deviations to identify (indices into theta); empty: the identifiable subset (`auto`).
  std::vector<int> parameters;
  MeasurementFrame frame = MeasurementFrame::machine;
  /// Prior covariance of theta (e.g. D U_x D^T of the nominal config's inputs) [unit_i unit_j].
  /// Its diagonal scales the Jacobian's columns for the identifiability analysis (a deviation
  /// without prior uncertainty gets the default scale below, and `auto` leaves it out).
  Eigen::Matrix<double, kParameterCount, kParameterCount> prior_covariance =
      Eigen::Matrix<double, kParameterCount, kParameterCount>::Zero();
  /// Add the prior as Gaussian residuals (maximum a posteriori); every identified deviation
  /// then needs prior uncertainty.
  bool use_prior = false;
  CalibrationLoss loss = CalibrationLoss::none;
  /// The loss' scale K in units of the normalised residual (points with |r_k| > K are down-weighted).
  double loss_scale = 3.0;
  /// A direction of the scaled Jacobian is identifiable when its singular value exceeds this
  /// fraction of the largest one (numerical rank) ...
  double rank_tolerance = 1e-6;
  /// ... and, for `auto`, when it exceeds this absolute value: with columns in units of the prior
  /// standard uncertainties and rows in units of the measurement's, a singular value s means
  /// the measurements determine that combination to 1/s of its prior uncertainty, so the
  /// default 1 keeps exactly the combinations the measurements know better than the prior does
  /// (estimating the others would amplify the noise beyond the deviations themselves).
  double min_singular_value = 1.0;
  int max_iterations = 500;
  /// The machine's thermal terms (a config's thermal inputs, one an element with its own sensor;
  /// `thermal_direction[k]` [per K], zero for no term k): at a measurement of temperature
  /// deviations dT_k (`temperature_deviation_K[k]`) the machine's deviations are
  /// theta + sum_k (1 + kappa_k) dT_k d_k. Always applied (the measurements are referred to the
  /// reference temperature); with `identify_thermal[k]`, kappa_k, the relative error of term k's
  /// expansion coefficients, is identified with the deviations (its covariance with the
  /// registration's and the consider analysis', `thermal_scale_variance[k]`).
  std::array<ParameterVector<double>, kMaxThermalTerms> thermal_direction = zero_thermal_directions();
  std::array<bool, kMaxThermalTerms> identify_thermal{};
  /// Set by another thread to stop (the result is then `cancelled`).
  const std::atomic<bool>* cancel = nullptr;
};

/// The default scale of a deviation without prior uncertainty: 0.01 mm, or 1e-5 for a rod scale.
inline double default_parameter_scale(int k) noexcept { return k >= parameter::rod_scale(0) ? 1e-5 : 0.01; }

/// A combination of parameters that the measurements do not determine (or, for `auto`, know
/// less well than the prior does): a right singular vector
/// of the scaled Jacobian, as (parameter, coefficient) pairs in units of each parameter's scale,
/// largest first (coefficients below 0.05 left out).
struct NullDirection {
  double singular_value = 0.0;  ///< relative to the largest
  double scaled_singular_value = 0.0;  ///< absolute: the combination is known to 1/s of its prior
  std::vector<std::pair<int, double>> components;
};

/// What a set of measurements can identify (columns scaled by the parameters' scales, the
/// registration projected out in the instrument frame).
struct Identifiability {
  std::vector<int> candidates;        ///< the deviations analysed
  std::vector<int> identifiable;      ///< a largest independent subset (pivoted QR), ascending
  std::vector<int> not_identifiable;  ///< the candidates left out by the pivoted QR
  std::vector<int> no_prior;          ///< `auto`: deviations left out for lack of prior uncertainty
  Eigen::VectorXd singular_values;    ///< of the scaled Jacobian of the candidates, descending
  int rank = 0;
  std::vector<NullDirection> null_space;
};

/// One measurement's fit.
struct MeasurementResidual {
  Eigen::Vector3d residual_mm = Eigen::Vector3d::Zero();  ///< predicted minus measured [mm]
  double normalised = 0.0;  ///< |r_k|, the norm of the residual in units of its sigmas
  double weight = 1.0;      ///< the robust loss' weight rho'(|r_k|^2) (1 without a loss)
  bool down_weighted = false;  ///< |r_k| above the loss' scale K
};

/// Result of `calibrate`.
struct CalibrationResult {
  CalibrationStatus status = CalibrationStatus::invalid_input;
  std::string message;  ///< why, for a status other than ok
  /// The identified deviations (zero for those held fixed).
  ParameterVector<double> theta = ParameterVector<double>::Zero();
  /// The identified deviations' indices, ascending; `covariance` is in this order.
  std::vector<int> parameters;
  /// Covariance of the identified deviations [unit_i unit_j] from the stated sigmas (not scaled
  /// by s0^2), p x p: what the measurement noise alone leaves (and the prior, with `use_prior`).
  /// It holds for the machine only when the deviations left out are truly zero; the calibrated
  /// machine's uncertainty is `machine_covariance`.
  Eigen::MatrixXd covariance;
  /// The calibrated machine's U_x: the joint covariance [unit_i unit_j] of what remains of each
  /// deviation after the calibration, delta = theta_true - theta_calibrated, over
  /// `machine_parameters` (the identified deviations, then the `considered` ones). A consider
  /// analysis (Schmidt) of the subset fit: the deviations left out are held at nominal in the fit,
  /// but a real machine has them too, and the identified values absorb their effect. With
  /// J_1 (identified and registration) and J_2 (considered) the weighted Jacobians at the
  /// solution, N = J_1^T J_1 + Lambda (Lambda the prior's information with `use_prior`, else 0),
  /// K = N^-1 J_1^T J_2 and the prior P over (identified, considered):
  ///   delta_1 = N^-1 Lambda theta_1 - K theta_2 - N^-1 J_1^T e,   delta_2 = theta_2,
  /// whose covariance is, without the prior, Sigma_11 = N^-1 + K P_22 K^T, Sigma_12 = -K P_22,
  /// Sigma_22 = P_22 (the registration's rows marginalised out). Empty unless the status is ok.
  std::vector<int> machine_parameters;
  std::vector<int> considered;  ///< left out of the fit, with prior uncertainty; ascending
  Eigen::MatrixXd machine_covariance;
  /// For each term with `identify_thermal[k]`: kappa_k, the identified relative error of its
  /// thermal expansion (the element expands by (1 + kappa_k) times the config's coefficients),
  /// and its variance (consider analysis, the left-out deviations included).
  std::array<bool, kMaxThermalTerms> thermal_identified{};
  std::array<double, kMaxThermalTerms> thermal_scale{}, thermal_scale_variance{};
  /// The registration (instrument frame) and its covariance; zero in the machine frame.
  Registration registration = Registration::Zero();
  Eigen::Matrix<double, 6, 6> registration_covariance = Eigen::Matrix<double, 6, 6>::Zero();
  /// The nominal machine with theta folded in (`perturbed_geometry`).
  Geometry<double> calibrated;
  Identifiability identifiability;
  std::vector<MeasurementResidual> residuals;  ///< in the order of the measurements
  int measurements = 0;
  int residual_count = 0;  ///< 3 per measurement (those not down-weighted), plus the prior's
  int unknowns = 0;        ///< identified deviations plus the registration's 6 (and the thermal scale)
  int dof = 0;             ///< residual_count - unknowns
  /// chi^2 = sum of the squared normalised residuals (not down-weighted; with the prior's), and
  /// the a-posteriori variance factor s0^2 = chi^2 / dof (2 cost / (m - rank)).
  double chi2 = 0.0, s0_squared = 0.0;
  /// The two-sided 95 % bounds of chi^2 with `dof` degrees of freedom, and the test's verdict.
  double chi2_low = 0.0, chi2_high = 0.0;
  bool chi2_passed = false;
  /// The chi-square of the residuals against what explains them in the consider analysis: the
  /// noise and the deviations left out at their prior (their share of the residuals that the
  /// identified ones did not absorb). With r the weighted residuals (those not down-weighted),
  /// H the fit's hat matrix and G = (I - H) J_2 L, L L^T = P_22, the residuals' covariance is
  /// (I - H) + G G^T on the residual space, and by Woodbury
  ///   chi2_consider = chi2 - b^T (I + G^T G)^-1 b,   b = G^T r,
  /// with `dof` degrees of freedom and the same bounds. Equal to chi2 when nothing is considered.
  /// What `calibrate` judges a fit by before writing it: chi2 alone counts the left-out
  /// deviations' unabsorbed effect as misfit, although the stated uncertainty includes it.
  double chi2_consider = 0.0;
  bool chi2_consider_passed = false;
  /// Each identified value's standard deviation over machines built to the prior [unit]: its own
  /// deviation, what it absorbs of those left out (K theta_2) and the noise, sqrt of the diagonal
  /// of E P E^T + N^-1 J_1^T J_1 N^-1 with E = [I - N^-1 Lambda, K] (the identified rows). A
  /// fitted value many of these from zero is not a machine's; in the order of `parameters`.
  Eigen::VectorXd estimate_prior_sd;
  double rms_residual_mm = 0.0;  ///< RMS of the residuals' coordinates (not down-weighted) [mm]
  /// Of the scaled Jacobian of the identified deviations (registration projected out):
  /// condition number and the observability indices of Borm and Menq, O1 = (prod s_i)^(1/L) /
  /// sqrt(m), O2 = s_min / s_max, O3 = s_min, O4 = s_min^2 / s_max.
  double condition = 0.0;
  double observability[4] = {0.0, 0.0, 0.0, 0.0};
  int iterations = 0;
  double solve_seconds = 0.0, covariance_seconds = 0.0;
};

/// The predicted tool point of the machine `nominal` perturbed by theta at commanded lengths, and
/// dQ/dtheta there. `start` is the pose Newton starts from (the nominal pose, say).
struct PredictedPoint {
  Status status = Status::invalid_input;
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
  Pose<double> pose;
  Eigen::Matrix<double, 3, kParameterCount> J_Q_theta = Eigen::Matrix<double, 3, kParameterCount>::Zero();
};
TRICEPT_INLINE PredictedPoint predict_tool_point(const Geometry<double>& nominal, const ParameterVector<double>& theta,
                                                 const Eigen::Vector3d& commanded, const Pose<double>& start) noexcept;

/// The identifiability of `candidates` from measurements whose weighted identification Jacobian
/// (rows: residuals divided by their sigmas) is `J_theta` (m x 31) and, in the instrument frame,
/// `J_registration` (m x 6, else empty), with columns scaled by `scales` (one per candidate).
/// The rank counts the singular values above both `rank_tolerance` times the largest and
/// `min_singular_value`.
TRICEPT_INLINE Identifiability analyse_identifiability(const Eigen::MatrixXd& J_theta, const Eigen::MatrixXd& J_registration,
                                                       const std::vector<int>& candidates,
                                                       const std::vector<double>& scales, double rank_tolerance,
                                                       double min_singular_value = 0.0);

/// Identifies the deviations of `nominal` from `measurements` (see the file comment).
TRICEPT_INLINE CalibrationResult calibrate(const Geometry<double>& nominal,
                                           const std::vector<ToolPointMeasurement>& measurements,
                                           const CalibrationOptions& options = {});

}  // namespace tricept

#if !defined(TRICEPT_COMPILED)
#include "tricept/calibration/calibrate.txx"
#endif
