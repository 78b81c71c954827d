#pragma once
/// \file
/// The statistics of a machine's history (docs/history.md): whether it changed between two
/// calibrations (a chi-square test of the difference against that difference's covariance), its
/// drift rates (generalised least squares over the calibrations), and the date it leaves a
/// specification. Pure functions of the calibrations as the history stores them.

#include <string>
#include <vector>

#include <Eigen/Core>

#include "io/config.hpp"

namespace tricept::app {

/// One calibration as the trend reads it (a record of kind calibration).
struct CalibrationEntry {
  long long id = 0;
  std::string date;   ///< YYYY-MM-DDTHH:MM
  double days = 0.0;  ///< the date in days since 1970-01-01 (UTC)
  std::vector<std::string> identified, considered;
  Eigen::VectorXd values;          ///< theta-hat of the identified deviations [mm, mm/mm]
  Eigen::MatrixXd fit_covariance;  ///< F: the fit alone, p x p
  /// The calibrated machine's covariance over (identified, considered): the consider analysis'
  /// [[F + K P K^T, -K P], [-P K^T, P]], P the considered deviations' prior.
  Eigen::MatrixXd machine_covariance;
  /// K = -Sigma_12 P^-1: how the identified values absorb the considered deviations (p x q).
  Eigen::MatrixXd K() const;
  Eigen::MatrixXd prior() const;  ///< P, q x q
};

/// Days since 1970-01-01 of "YYYY-MM-DD" or "YYYY-MM-DDTHH:MM" (proleptic Gregorian, UTC); throws
/// UsageError naming `what` for another text or an impossible date.
double days_of_date(const std::string& date, const std::string& what);
/// The date of `days` as YYYY-MM-DD.
std::string date_of_days(double days);

/// One deviation's difference between two calibrations.
struct DeviationChange {
  std::string name;
  double difference = 0.0;            ///< later minus earlier [mm, mm/mm]
  double standard_uncertainty = 0.0;  ///< of the difference
  double z = 0.0;                     ///< difference / its standard uncertainty
  double p_value = 1.0;               ///< two-sided, of z under no change
  bool significant = false;           ///< p_value < alpha / p (Bonferroni over the p deviations)
};

/// Whether the machine changed between two calibrations `from` and `to`: d = theta_to -
/// theta_from against C = F_from + F_to + (K_from - K_to) P (K_from - K_to)^T (the considered
/// deviations, the same on the unchanged machine, cancel but for the two fits' different K);
/// chi2 = d^T C^+ d with rank(C) degrees of freedom.
struct ChangeTest {
  long long from = 0, to = 0;
  std::string from_date, to_date;
  bool comparable = false;
  std::string reason;  ///< why not comparable
  double chi2 = 0.0;
  int dof = 0;
  double p_value = 1.0;
  bool significant = false;  ///< p_value < alpha
  std::vector<DeviationChange> deviations;  ///< largest |z| first
};
ChangeTest change_between(const CalibrationEntry& from, const CalibrationEntry& to, double alpha);

/// The drift rates: theta_i = a + b (t_i - t_last) + e_i over the calibrations of one set of
/// identified and considered deviations, by generalised least squares with Cov(e_i, e_j) =
/// delta_ij F_i + K_i P K_j^T (Woodbury: O(n) in the records).
struct DriftFit {
  bool computed = false;
  std::string reason;       ///< why not computed
  std::vector<std::string> names;
  std::vector<long long> records;  ///< the calibrations fitted
  double last_days = 0.0;   ///< t_last: the latest calibration's date
  Eigen::VectorXd rate;     ///< b [unit / year]
  Eigen::MatrixXd rate_covariance;  ///< of b [unit^2 / year^2]
  Eigen::VectorXd current;  ///< a: the value at t_last [unit]
  double chi2 = 0.0;        ///< of the residuals about the lines
  int dof = 0;              ///< n p - 2 p
  double p_value = 1.0;     ///< of chi2: small when the drift is not linear in time
};
DriftFit drift_fit(const std::vector<CalibrationEntry>& calibrations);

/// When the machine leaves a specification: at each point Q of the latest calibration's cube
/// (its 8 corners, 6 face centres and centre) the calibrated machine's U_y(Q) plus what the drift
/// since adds, J_Q d(t) d(t)^T J_Q^T with d(t) = b (t - t_last); the figure is the largest
/// sqrt(lambda_max) over the points. The date it reaches the spec with the fitted b, and the 95 %
/// interval of that date over b ~ N(b, U_b) (Monte Carlo, 2000 draws, a fixed seed).
struct NextCalibration {
  bool computed = false;
  std::string reason;
  double spec_um = 0.0;
  double figure_now_um = 0.0;  ///< at t_last
  bool outside_now = false;
  std::string date, low, high;  ///< YYYY-MM-DD; low/high "" where beyond the horizon
  double years = 0.0;           ///< after t_last
  double horizon_years = 100.0;
};
NextCalibration next_calibration(const Config& latest, const DriftFit& drift, double spec_um);

/// When a measured figure reaches its specification, by weighted least squares over its
/// evaluations: value_i = a + b (t_i - t_last) with weights 1/u_i^2, the covariance of (a, b)
/// scaled by the Birge ratio chi2/dof where the values scatter more than their uncertainties
/// (machines vary between tests). The date a + b tau = spec, and its 95 % interval over
/// (a, b) ~ N(fit, covariance) (Monte Carlo, 2000 draws, a fixed seed).
struct FigureCrossing {
  bool computed = false;
  std::string reason;
  std::string figure;  ///< what was fitted ("iso9283 AP_P, the largest of the poses")
  double spec = 0.0;   ///< in the figure's unit
  int evaluations = 0;
  double current = 0.0, current_u = 0.0;  ///< a and its standard uncertainty, at t_last
  double rate = 0.0, rate_u = 0.0;        ///< b a year, and its standard uncertainty
  double birge = 1.0;                     ///< sqrt(chi2 / dof), at least 1
  bool outside_now = false;
  std::string date, low, high;  ///< YYYY-MM-DD; "" where beyond the horizon (or never: not rising)
  double horizon_years = 100.0;
};
struct FigurePoint {
  double days, value, u;
};
FigureCrossing figure_crossing(const std::vector<FigurePoint>& points, double spec, const std::string& figure);

}  // namespace tricept::app
