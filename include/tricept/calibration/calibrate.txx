#pragma once
/// \file
/// Definitions of `tricept/calibration/calibrate.hpp`: included by that header in header-only
/// mode, compiled once into `tricept::compiled` otherwise (`tricept/support/compiled.hpp`).
/// The Ceres glue of the calibration is here and nowhere else.

#include <algorithm>
#include <array>
#include <chrono>
#include <cstdio>
#include <cmath>
#include <memory>
#include <numeric>
#include <set>

#include <Eigen/Dense>
#include <Eigen/Geometry>

#include <boost/math/distributions/chi_squared.hpp>
#include <ceres/ceres.h>
#include <ceres/rotation.h>

#include "tricept/autodiff/full_sensitivity_at_pose.hpp"
#include "tricept/calibration/calibrate.hpp"
#include "tricept/kinematics/forward.hpp"

namespace tricept {

TRICEPT_INLINE PredictedPoint predict_tool_point(const Geometry<double>& nominal, const ParameterVector<double>& theta,
                                                 const Eigen::Vector3d& commanded, const Pose<double>& start) noexcept {
  PredictedPoint out;
  const Geometry<double> g = perturbed_geometry(nominal, theta);
  const Eigen::Vector3d L = joint_lengths_of_commanded(g, commanded);
  const ForwardResult<double> fk = forward_kinematics(g, L, start);
  if (!has_pose(fk.status)) {
    out.status = fk.status;
    return out;
  }
  const Status s = full_sensitivity_at_pose(g, trig_of(fk.pose), fk.pose.z, L, out.J_Q_theta);
  if (s != Status::ok) {
    out.status = s;
    return out;
  }
  out.status = Status::ok;
  out.point = fk.point;
  out.pose = fk.pose;
  return out;
}

namespace detail {

/// y = R(w) Q + t, its derivative R(w) by Q and d y / d(w, t) (Ceres' angle-axis rotation, Jets).
inline void register_point(const double* registration, const Eigen::Vector3d& Q, Eigen::Vector3d& y,
                           Eigen::Matrix3d& R, Eigen::Matrix<double, 3, 6>& J_y_registration) noexcept {
  using J6 = ceres::Jet<double, 6>;
  J6 w[3], q[3], out[3];
  for (int k = 0; k < 3; ++k) {
    w[k] = J6(registration[k], k);
    q[k] = J6(Q[k]);
  }
  ceres::AngleAxisRotatePoint(w, q, out);
  J_y_registration.setZero();
  for (int k = 0; k < 3; ++k) {
    y[k] = out[k].a + registration[3 + k];
    for (int c = 0; c < 3; ++c) J_y_registration(k, c) = out[k].v[c];
    J_y_registration(k, 3 + k) = 1.0;
  }
  double R_colmajor[9];
  ceres::AngleAxisToRotationMatrix(registration, R_colmajor);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) R(r, c) = R_colmajor[r + 3 * c];
}

/// One measurement's weighted residual and its Jacobians: the model of the file comment.
struct WeightedResidual {
  Status status = Status::invalid_input;
  Eigen::Vector3d residual = Eigen::Vector3d::Zero();  ///< (P(Q) - y) / sigma
  Eigen::Vector3d residual_mm = Eigen::Vector3d::Zero();
  Eigen::Matrix<double, 3, kParameterCount> J_theta = Eigen::Matrix<double, 3, kParameterCount>::Zero();
  Eigen::Matrix<double, 3, 6> J_registration = Eigen::Matrix<double, 3, 6>::Zero();
  /// By kappa_k, term k's thermal expansion's relative error (a column a term).
  Eigen::Matrix<double, 3, kMaxThermalTerms> J_thermal = Eigen::Matrix<double, 3, kMaxThermalTerms>::Zero();
};

/// `registration` is (w, t') about `centroid`: y = R(w) (Q - centroid) + t' (the rotation about
/// the middle of the measured points, so that w and t' are nearly uncorrelated; t = t' - R(w) centroid).
/// The machine's deviations at the measurement are theta + sum_k (1 + kappa_k) dT_k d_k.
inline WeightedResidual weighted_residual(const Geometry<double>& nominal, const ParameterVector<double>& theta,
                                          const double* registration, bool instrument, const ToolPointMeasurement& m,
                                          const Pose<double>& start, const Eigen::Vector3d& centroid,
                                          const std::array<ParameterVector<double>, kMaxThermalTerms>& d_thermal,
                                          const double* kappa) noexcept {
  WeightedResidual out;
  ParameterVector<double> theta_at_T = theta;
  for (int k = 0; k < kMaxThermalTerms; ++k)
    if (m.temperature_deviation_K[k] != 0.0) theta_at_T += ((1.0 + kappa[k]) * m.temperature_deviation_K[k]) * d_thermal[k];
  const PredictedPoint p = predict_tool_point(nominal, theta_at_T, m.commanded, start);
  out.status = p.status;
  if (p.status != Status::ok) return out;
  Eigen::Vector3d y = p.point;
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  if (instrument) register_point(registration, p.point - centroid, y, R, out.J_registration);
  out.residual_mm = y - m.point;
  Eigen::Matrix3d W;
  if (!whitening_of(m, W)) {
    out.status = Status::invalid_input;
    return out;
  }
  out.residual = W * out.residual_mm;
  out.J_theta = W * (R * p.J_Q_theta);
  out.J_registration = (W * out.J_registration).eval();
  for (int k = 0; k < kMaxThermalTerms; ++k) out.J_thermal.col(k) = out.J_theta * (m.temperature_deviation_K[k] * d_thermal[k]);
  return out;
}

/// Ceres' view of one measurement: 3 residuals over theta (31), the registration (6) and the
/// thermal terms' expansions' relative errors kappa_k (kMaxThermalTerms).
class ToolPointCost final : public ceres::SizedCostFunction<3, kParameterCount, 6, kMaxThermalTerms> {
 public:
  ToolPointCost(const Geometry<double>* nominal, const ToolPointMeasurement* m, Pose<double> start, bool instrument,
                Eigen::Vector3d centroid, const std::array<ParameterVector<double>, kMaxThermalTerms>* d_thermal,
                const std::atomic<bool>* cancel)
      : nominal_(nominal), m_(m), start_(start), instrument_(instrument), centroid_(centroid), d_thermal_(d_thermal), cancel_(cancel) {}

  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override {
    // Once cancelled, every evaluation fails at once: Ceres skips the rest of the pass and ends
    // the iteration, whose callback aborts (a pass over 10^5 measurements is not waited for).
    if (cancel_ && cancel_->load(std::memory_order_relaxed)) return false;
    const Eigen::Map<const ParameterVector<double>> theta(parameters[0]);
    const WeightedResidual w =
        weighted_residual(*nominal_, theta, parameters[1], instrument_, *m_, start_, centroid_, *d_thermal_, parameters[2]);
    if (w.status != Status::ok) return false;  // Ceres shrinks the step
    for (int k = 0; k < 3; ++k) residuals[k] = w.residual[k];
    if (jacobians && jacobians[0]) {
      Eigen::Map<Eigen::Matrix<double, 3, kParameterCount, Eigen::RowMajor>> J_theta(jacobians[0]);
      J_theta = w.J_theta;
    }
    if (jacobians && jacobians[1]) {
      Eigen::Map<Eigen::Matrix<double, 3, 6, Eigen::RowMajor>> J_registration(jacobians[1]);
      J_registration = w.J_registration;
    }
    if (jacobians && jacobians[2]) {
      Eigen::Map<Eigen::Matrix<double, 3, kMaxThermalTerms, Eigen::RowMajor>> J_kappa(jacobians[2]);
      J_kappa = w.J_thermal;
    }
    return true;
  }

 private:
  const Geometry<double>* nominal_;
  const ToolPointMeasurement* m_;
  Pose<double> start_;
  bool instrument_;
  Eigen::Vector3d centroid_;
  const std::array<ParameterVector<double>, kMaxThermalTerms>* d_thermal_;
  const std::atomic<bool>* cancel_;
};

/// The Gaussian prior of the identified deviations: r = W theta_sel with W^T W = Sigma_sel^-1.
class PriorCost final : public ceres::CostFunction {
 public:
  PriorCost(Eigen::MatrixXd W, std::vector<int> selected) : W_(std::move(W)), selected_(std::move(selected)) {
    set_num_residuals(static_cast<int>(selected_.size()));
    mutable_parameter_block_sizes()->push_back(kParameterCount);
  }
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override {
    const int p = static_cast<int>(selected_.size());
    Eigen::VectorXd x(p);
    for (int j = 0; j < p; ++j) x[j] = parameters[0][selected_[static_cast<std::size_t>(j)]];
    Eigen::Map<Eigen::VectorXd>(residuals, p) = W_ * x;
    if (jacobians && jacobians[0]) {
      Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, kParameterCount, Eigen::RowMajor>> J(jacobians[0], p, kParameterCount);
      J.setZero();
      for (int j = 0; j < p; ++j) J.col(selected_[static_cast<std::size_t>(j)]) = W_.col(j);
    }
    return true;
  }

 private:
  Eigen::MatrixXd W_;
  std::vector<int> selected_;
};

/// Stops the solver when the caller's cancel flag is set.
class CancelCallback final : public ceres::IterationCallback {
 public:
  explicit CancelCallback(const std::atomic<bool>* flag) : flag_(flag) {}
  ceres::CallbackReturnType operator()(const ceres::IterationSummary&) override {
    return flag_ && flag_->load(std::memory_order_relaxed) ? ceres::SOLVER_ABORT : ceres::SOLVER_CONTINUE;
  }

 private:
  const std::atomic<bool>* flag_;
};

/// A number as printf's %g.
inline std::string g_format(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

inline std::string measurement_label(const ToolPointMeasurement& m, std::size_t k) {
  std::string s = "measurement " + (m.id.empty() ? std::to_string(k + 1) : m.id);
  if (m.line > 0) s += " (line " + std::to_string(m.line) + ")";
  return s;
}

/// The calibrated machine's covariance by a consider analysis (`CalibrationResult::machine_covariance`).
/// J_theta (m x 31) and J_registration (m x 6 or m x 0) are the weighted Jacobians at the
/// solution (rows already scaled by the robust loss' sqrt(weight)); `identified` and `considered`
/// index theta; `prior` is the prior covariance of theta; with `use_prior` the fit had the prior
/// of the identified deviations as residuals. Returns (identified, considered) x (identified,
/// considered), or an empty matrix when N is singular.
/// With `extras`: `residual`, the weighted residuals in the rows of J_theta (zero for those left
/// out of chi^2), gives `chi2_reduction` (CalibrationResult::chi2_consider = chi2 - it), and the
/// identified values' spread over the prior `estimate_prior_sd` (CalibrationResult's).
struct ConsiderExtras {
  const Eigen::VectorXd* residual = nullptr;
  const ParameterVector<double>* theta = nullptr;  ///< the fit's values (the prior's rows W theta_1, with use_prior)
  double chi2_reduction = 0.0;
  Eigen::VectorXd estimate_prior_sd;
};

inline Eigen::MatrixXd consider_covariance(const Eigen::MatrixXd& J_theta, const Eigen::MatrixXd& J_registration,
                                           const std::vector<int>& identified, const std::vector<int>& considered,
                                           const Eigen::Matrix<double, kParameterCount, kParameterCount>& prior, bool use_prior,
                                           const std::vector<double>& scale, Eigen::MatrixXd* nuisance_covariance = nullptr,
                                           ConsiderExtras* extras = nullptr) {
  const Eigen::Index m = J_theta.rows();
  const int p = static_cast<int>(identified.size()), c = static_cast<int>(considered.size());
  const int nr = static_cast<int>(J_registration.cols()), q = p + nr;
  // Columns scaled by the parameters' scales (a rod scale of 1e-5 beside joints of 0.01 mm), so
  // that N is well scaled for its factorisation; unscaled at the end.
  Eigen::VectorXd s1(q), s2(c);
  Eigen::MatrixXd J1(m, q), J2(m, c);
  for (int a = 0; a < p; ++a) {
    s1[a] = scale[static_cast<std::size_t>(identified[static_cast<std::size_t>(a)])];
    J1.col(a) = J_theta.col(identified[static_cast<std::size_t>(a)]) * s1[a];
  }
  for (int a = 0; a < nr; ++a) {
    s1[p + a] = 1.0;
    J1.col(p + a) = J_registration.col(a);
  }
  for (int a = 0; a < c; ++a) {
    s2[a] = scale[static_cast<std::size_t>(considered[static_cast<std::size_t>(a)])];
    J2.col(a) = J_theta.col(considered[static_cast<std::size_t>(a)]) * s2[a];
  }
  // The prior over (identified, considered), scaled.
  std::vector<int> all = identified;
  all.insert(all.end(), considered.begin(), considered.end());
  const int n = p + c;
  Eigen::VectorXd s_all(n);
  s_all << s1.head(p), s2;
  Eigen::MatrixXd P(n, n);
  for (int a = 0; a < n; ++a)
    for (int b = 0; b < n; ++b)
      P(a, b) = prior(all[static_cast<std::size_t>(a)], all[static_cast<std::size_t>(b)]) / (s_all[a] * s_all[b]);
  // Lambda: the information the fit's prior added (identified block only).
  Eigen::MatrixXd Lambda = Eigen::MatrixXd::Zero(q, q);
  if (use_prior && p > 0) {
    const Eigen::LLT<Eigen::MatrixXd> llt(P.topLeftCorner(p, p));
    if (llt.info() != Eigen::Success) return {};
    Lambda.topLeftCorner(p, p) = llt.solve(Eigen::MatrixXd::Identity(p, p));
  }
  Eigen::MatrixXd N = J1.transpose() * J1 + Lambda;
  const Eigen::LLT<Eigen::MatrixXd> llt(N);
  if (llt.info() != Eigen::Success) return {};
  const Eigen::MatrixXd Ninv = llt.solve(Eigen::MatrixXd::Identity(q, q));
  const Eigen::MatrixXd A12 = J1.transpose() * J2;  // q x c
  const Eigen::MatrixXd K = Ninv * A12;              // q x c
  // delta = G (theta_1, theta_2) + noise: G = [Ninv Lambda_(:,1) , -K ; 0 , I].
  Eigen::MatrixXd G = Eigen::MatrixXd::Zero(q + c, n);
  G.topLeftCorner(q, p) = (Ninv * Lambda).leftCols(p);
  G.topRightCorner(q, c) = -K;
  G.bottomRightCorner(c, c).setIdentity();
  Eigen::MatrixXd S = G * P * G.transpose();
  // The noise: Ninv J1^T J1 Ninv = Ninv - Ninv Lambda Ninv.
  S.topLeftCorner(q, q) += Ninv - Ninv * Lambda * Ninv;
  if (nuisance_covariance) *nuisance_covariance = S.block(p, p, nr, nr);
  if (extras) {
    // The identified values over the prior: theta_hat_1 = (I - N^-1 Lambda) theta_1 + K theta_2 + N^-1 J_1^T e.
    Eigen::MatrixXd E = Eigen::MatrixXd::Zero(p, n);
    E.leftCols(p) = Eigen::MatrixXd::Identity(p, p) - (Ninv * Lambda).topLeftCorner(p, p);
    E.rightCols(c) = K.topRows(p);
    const Eigen::MatrixXd V = E * P * E.transpose() + (Ninv - Ninv * Lambda * Ninv).topLeftCorner(p, p);
    extras->estimate_prior_sd.resize(p);
    for (int a = 0; a < p; ++a) extras->estimate_prior_sd[a] = std::sqrt(std::max(V(a, a), 0.0)) * s1[a];
    // chi2's reduction: L L^T = P_22 (an eigendecomposition: P_22 may be singular), G = (I - H) J_2 L.
    // With the prior, its rows W theta_1 (W^T W = Lambda) are residuals too: the augmented
    // problem [J_1; W] has N as its normal matrix, its hat matrix H is a projection, and J_2's
    // prior rows are zero, so G^T G = L^T (J_2^T J_2 - A^T N^-1 A) L with A = J_1^T J_2, and
    // b = G^T r = L^T (J_2^T r - K^T (J_1^T r + Lambda theta_1)) (near zero the second term, the
    // gradient at the solution; not with a robust loss, whose down-weighted residuals are left
    // out of r). Then chi2 - b^T (I + G^T G)^-1 b = r^T (I + G G^T)^-1 r lies in [0, chi2].
    // From the small products only (m may be 3e5).
    extras->chi2_reduction = 0.0;
    if (c > 0 && extras->residual) {
      const Eigen::VectorXd& r = *extras->residual;
      const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(P.bottomRightCorner(c, c));
      const Eigen::MatrixXd L = es.eigenvectors() * es.eigenvalues().cwiseMax(0.0).cwiseSqrt().asDiagonal();
      const Eigen::MatrixXd GtG = L.transpose() * (J2.transpose() * J2 - A12.transpose() * K) * L;
      Eigen::VectorXd gradient = J1.transpose() * r;  // the augmented J_1^T r
      if (use_prior && extras->theta) {
        Eigen::VectorXd x = Eigen::VectorXd::Zero(q);
        for (int a = 0; a < p; ++a) x[a] = (*extras->theta)[identified[static_cast<std::size_t>(a)]] / s1[a];
        gradient += Lambda * x;
      }
      const Eigen::VectorXd b = L.transpose() * (J2.transpose() * r - K.transpose() * gradient);
      const Eigen::MatrixXd M = Eigen::MatrixXd::Identity(c, c) + 0.5 * (GtG + GtG.transpose());
      extras->chi2_reduction = std::max(b.dot(M.llt().solve(b)), 0.0);
    }
  }
  // The registration is the instrument's, not the machine's: marginalised out (rows dropped).
  Eigen::MatrixXd out(n, n);
  std::vector<Eigen::Index> keep;
  for (int a = 0; a < p; ++a) keep.push_back(a);
  for (int a = 0; a < c; ++a) keep.push_back(q + a);
  for (int a = 0; a < n; ++a)
    for (int b = 0; b < n; ++b) out(a, b) = S(keep[static_cast<std::size_t>(a)], keep[static_cast<std::size_t>(b)]) * s_all[a] * s_all[b];
  return 0.5 * (out + out.transpose());
}

}  // namespace detail

TRICEPT_INLINE Identifiability analyse_identifiability(const Eigen::MatrixXd& J_theta, const Eigen::MatrixXd& J_registration,
                                                       const std::vector<int>& candidates,
                                                       const std::vector<double>& scales, double rank_tolerance,
                                                       double min_singular_value) {
  Identifiability out;
  out.candidates = candidates;
  const Eigen::Index m = J_theta.rows();
  const int p = static_cast<int>(candidates.size());
  if (p == 0 || m == 0) return out;
  Eigen::MatrixXd A(m, p);
  for (int j = 0; j < p; ++j) A.col(j) = J_theta.col(candidates[static_cast<std::size_t>(j)]) * scales[static_cast<std::size_t>(j)];
  if (J_registration.cols() > 0) {  // what the registration cannot explain
    const Eigen::HouseholderQR<Eigen::MatrixXd> qr(J_registration);
    const Eigen::MatrixXd Q = qr.householderQ() * Eigen::MatrixXd::Identity(m, J_registration.cols());
    A -= Q * (Q.transpose() * A);
  }
  // A P = Q R: the pivots order the columns by what each adds; the singular values of R are A's.
  const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(A);
  const Eigen::Index k = std::min<Eigen::Index>(m, p);
  Eigen::MatrixXd R = Eigen::MatrixXd::Zero(p, p);
  R.topRows(k) = qr.matrixR().topRows(k).template triangularView<Eigen::Upper>();
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(R, Eigen::ComputeFullV);
  out.singular_values = svd.singularValues();
  const double smax = out.singular_values.size() > 0 ? out.singular_values[0] : 0.0;
  out.rank = 0;
  for (Eigen::Index i = 0; i < out.singular_values.size(); ++i)
    if (smax > 0.0 && out.singular_values[i] > rank_tolerance * smax && out.singular_values[i] > min_singular_value) ++out.rank;
  const auto& perm = qr.colsPermutation().indices();
  for (int j = 0; j < p; ++j) {
    const int c = candidates[static_cast<std::size_t>(perm[j])];
    (j < out.rank ? out.identifiable : out.not_identifiable).push_back(c);
  }
  std::sort(out.identifiable.begin(), out.identifiable.end());
  std::sort(out.not_identifiable.begin(), out.not_identifiable.end());
  // Null space of A: V of R, back in the candidates' order (A = Q R P^T).
  const Eigen::MatrixXd V = qr.colsPermutation() * svd.matrixV();
  for (int i = out.rank; i < p; ++i) {
    NullDirection d;
    d.singular_value = smax > 0.0 ? out.singular_values[i] / smax : 0.0;
    d.scaled_singular_value = out.singular_values[i];
    Eigen::VectorXd v = V.col(i);
    Eigen::Index big = 0;
    v.cwiseAbs().maxCoeff(&big);
    if (v[big] < 0.0) v = -v;
    for (int j = 0; j < p; ++j)
      if (std::abs(v[j]) >= 0.05) d.components.emplace_back(candidates[static_cast<std::size_t>(j)], v[j]);
    std::sort(d.components.begin(), d.components.end(),
              [](const auto& a, const auto& b) { return std::abs(a.second) > std::abs(b.second); });
    out.null_space.push_back(std::move(d));
  }
  return out;
}

namespace detail {

/// `calibrate`'s state and its phases, in the order `calibrate` runs them. Each phase returns
/// false when the calibration stops there (the result's status and message set by `fail`), true
/// to go on. Lives only in this file: Ceres' problem is a member.
class CalibrationProblem {
 public:
  using Clock = std::chrono::steady_clock;

  CalibrationProblem(const Geometry<double>& nominal, const std::vector<ToolPointMeasurement>& measurements,
                     const CalibrationOptions& options)
      : nominal_(nominal), measurements_(measurements), options_(options), n_(static_cast<int>(measurements.size())) {
    out.calibrated = nominal;
    out.measurements = n_;
  }

  CalibrationResult out;

  /// Every measurement finite, positive lengths within the stroke, positive uncertainties or a
  /// positive definite covariance.
  bool validate_measurements() {
    if (n_ == 0) return fail(CalibrationStatus::invalid_input, "no measurements");
    for (std::size_t k = 0; k < measurements_.size(); ++k) {
      const ToolPointMeasurement& m = measurements_[k];
      if (!m.commanded.allFinite() || !m.point.allFinite() || !m.sigma.allFinite() || !m.covariance.allFinite() ||
          !std::all_of(m.temperature_deviation_K.begin(), m.temperature_deviation_K.end(), [](double t) { return std::isfinite(t); }))
        return fail(CalibrationStatus::invalid_input, measurement_label(m, k) + ": a value is not a finite number");
      if (!(m.commanded.minCoeff() > 0.0))
        return fail(CalibrationStatus::invalid_input, measurement_label(m, k) + ": a commanded rod length is not positive");
      if (!m.has_covariance && !(m.sigma.minCoeff() > 0.0))
        return fail(CalibrationStatus::invalid_input, measurement_label(m, k) + ": a standard uncertainty is not positive");
      Eigen::Matrix3d W;
      if (m.has_covariance && !whitening_of(m, W))
        return fail(CalibrationStatus::invalid_input,
                    measurement_label(m, k) + ": the point's covariance is not symmetric positive definite");
      // A machine cannot have been measured with a rod beyond its stroke: a wrong file or column.
      const Eigen::Vector3d L = joint_lengths_of_commanded(nominal_, m.commanded);
      const std::array<bool, kRodCount> in = rods_in_stroke(nominal_, L);
      for (int i = 0; i < kRodCount; ++i)
        if (!in[static_cast<std::size_t>(i)]) {
          static const char* const rods[kRodCount] = {"A0", "A1", "A-1"};
          return fail(CalibrationStatus::invalid_input,
                      measurement_label(m, k) + ": rod " + rods[i] + " commanded to " + g_format(m.commanded[i]) +
                          " mm, outside the stroke [" + g_format(nominal_.stroke_min) + ", " + g_format(nominal_.stroke_max) +
                          "] mm (joint to joint)");
        }
    }
    return true;
  }

  /// The options: the parameter list, the prior, the tolerances, the thermal term's span.
  bool validate_options() {
    explicit_list_ = !options_.parameters.empty();
    std::set<int> seen;
    for (int k : options_.parameters) {
      if (k < 0 || k >= kParameterCount) return fail(CalibrationStatus::invalid_input, "parameter index out of range");
      if (!seen.insert(k).second) return fail(CalibrationStatus::invalid_input, "parameter " + parameter_name(k) + " given twice");
    }
    if (!options_.prior_covariance.allFinite()) return fail(CalibrationStatus::invalid_input, "the prior covariance is not finite");
    if (!(options_.rank_tolerance > 0.0 && options_.rank_tolerance < 1.0))
      return fail(CalibrationStatus::invalid_input, "the rank tolerance must be within (0, 1)");
    if (!(options_.loss_scale > 0.0) || !std::isfinite(options_.loss_scale))
      return fail(CalibrationStatus::invalid_input, "the loss scale must be positive");
    instrument_ = options_.frame == MeasurementFrame::instrument;
    thermal_terms_.clear();  // the nuisance columns: each identified kappa_k, then the registration's 6
    for (int t = 0; t < kMaxThermalTerms; ++t) {
      const std::string term = t == 0 ? std::string("the thermal term") : "thermal term " + std::to_string(t);
      if (!options_.thermal_direction[t].allFinite()) return fail(CalibrationStatus::invalid_input, term + "'s direction is not finite");
      if (!options_.identify_thermal[t]) continue;
      if (options_.thermal_direction[t].isZero(0.0))
        return fail(CalibrationStatus::invalid_input, "no thermal term to identify (the thermal input has no expansion)");
      double lo = measurements_.front().temperature_deviation_K[t], hi = lo;
      for (const ToolPointMeasurement& m : measurements_) {
        lo = std::min(lo, m.temperature_deviation_K[t]);
        hi = std::max(hi, m.temperature_deviation_K[t]);
      }
      if (!(hi - lo >= 0.1))
        return fail(CalibrationStatus::invalid_input, (t == 0 ? std::string("the temperatures span ") : term + ": its temperatures span ") +
                                                          g_format(hi - lo) +
                                                          " K: at least 0.1 K is needed to tell the thermal expansion from the deviations");
      thermal_terms_.push_back(t);
    }
    thermal_ = !thermal_terms_.empty();
    nk_ = static_cast<int>(thermal_terms_.size());
    return true;
  }

  /// The nominal machine's poses: Newton's start for every later evaluation, so a residual does
  /// not depend on the order Ceres evaluates in.
  bool nominal_poses() {
    start_.resize(static_cast<std::size_t>(n_));
    Q_nominal_.resize(static_cast<std::size_t>(n_));
    for (std::size_t k = 0; k < measurements_.size(); ++k) {
      if (cancelled()) return fail(CalibrationStatus::cancelled, "cancelled");
      const ToolPointMeasurement& m = measurements_[k];
      const ForwardResult<double> fk = forward_kinematics(nominal_, joint_lengths_of_commanded(nominal_, m.commanded));
      if (!has_pose(fk.status))
        return fail(CalibrationStatus::no_forward_solution,
                    measurement_label(m, k) + ": the commanded lengths have no forward solution on the nominal machine (" +
                        std::string(to_string(fk.status)) + ")");
      start_[k] = fk.pose;
      Q_nominal_[k] = fk.point;
    }
    return true;
  }

  /// The instrument's registration from the nominal points (Umeyama's closed form), solved for
  /// as (w, t') about the points' centroid.
  bool initial_registration() {
    if (!instrument_) return true;
    if (n_ < 3) return fail(CalibrationStatus::invalid_input, "the instrument frame needs at least 3 measurements");
    Eigen::Matrix3Xd src(3, n_), dst(3, n_);
    for (int k = 0; k < n_; ++k) {
      src.col(k) = Q_nominal_[static_cast<std::size_t>(k)];
      dst.col(k) = measurements_[static_cast<std::size_t>(k)].point;
    }
    const Eigen::Matrix4d T = Eigen::umeyama(src, dst, false);
    const Eigen::AngleAxisd aa(Eigen::Matrix3d(T.topLeftCorner<3, 3>()));
    centroid_ = src.rowwise().mean();
    registration_.head<3>() = aa.angle() * aa.axis();
    registration_.tail<3>() = T.topLeftCorner<3, 3>() * centroid_ + T.topRightCorner<3, 1>();
    return true;
  }

  /// The deviations to identify: the list given, or those the nominal machine's Jacobian
  /// determines better than their prior (analyse_identifiability); the unknowns' count.
  bool choose_parameters() {
    scale_.resize(kParameterCount);
    for (int k = 0; k < kParameterCount; ++k) {
      const double v = options_.prior_covariance(k, k);
      scale_[static_cast<std::size_t>(k)] = v > 0.0 ? std::sqrt(v) : default_parameter_scale(k);
    }
    if (!jacobians(ParameterVector<double>::Zero()))
      return cancelled() ? fail(CalibrationStatus::cancelled, "cancelled")
                         : fail(CalibrationStatus::no_forward_solution, "a measurement's pose is singular on the nominal machine");
    std::vector<int> candidates, no_prior;
    if (explicit_list_) {
      candidates = options_.parameters;
      std::sort(candidates.begin(), candidates.end());
    } else {
      for (int k = 0; k < kParameterCount; ++k) (options_.prior_covariance(k, k) > 0.0 ? candidates : no_prior).push_back(k);
      if (candidates.empty())
        return fail(CalibrationStatus::invalid_input,
                    "no deviation has prior uncertainty to choose the identifiable ones from (give --params, or inputs in the config)");
    }
    std::vector<double> candidate_scale;
    for (int k : candidates) candidate_scale.push_back(scale_[static_cast<std::size_t>(k)]);
    out.identifiability = analyse_identifiability(J_, Jr_, candidates, candidate_scale, options_.rank_tolerance,
                                                  explicit_list_ ? 0.0 : options_.min_singular_value);
    out.identifiability.no_prior = no_prior;
    if (cancelled()) return fail(CalibrationStatus::cancelled, "cancelled");
    params_ = explicit_list_ ? candidates : out.identifiability.identifiable;
    // With the prior every combination is determined (the prior's where the data say nothing).
    rank_deficient_ = explicit_list_ && !options_.use_prior && out.identifiability.rank < static_cast<int>(params_.size());
    p_ = static_cast<int>(params_.size());
    if (p_ == 0) {
      const double s = out.identifiability.singular_values.size() > 0 ? out.identifiability.singular_values[0] : 0.0;
      return fail(CalibrationStatus::rank_deficient,
                  "the measurements determine no deviation better than its prior uncertainty (largest scaled singular value " +
                      std::to_string(s) + ", at most " + std::to_string(options_.min_singular_value) + ")");
    }
    out.parameters = params_;
    // A rank-deficient fit determines `rank` combinations (the chi-square's degrees of freedom).
    const int nuisance = (instrument_ ? 6 : 0) + nk_;
    out.unknowns = (rank_deficient_ ? out.identifiability.rank : p_) + nuisance;
    if (3 * n_ + (options_.use_prior ? p_ : 0) <= p_ + nuisance)
      return fail(CalibrationStatus::invalid_input,
                  "too few measurements: " + std::to_string(n_) + " give " + std::to_string(3 * n_) + " residuals for " +
                      std::to_string(p_ + nuisance) + " unknowns (at least one more residual than unknowns is needed)");
    return true;
  }

  /// The prior of the identified deviations, whitened: W = L^-1 with L L^T = Sigma_sel.
  bool whiten_prior() {
    if (!options_.use_prior) return true;
    Eigen::MatrixXd S(p_, p_);
    for (int a = 0; a < p_; ++a) {
      if (!(options_.prior_covariance(params_[static_cast<std::size_t>(a)], params_[static_cast<std::size_t>(a)]) > 0.0))
        return fail(CalibrationStatus::invalid_input,
                    "parameter " + parameter_name(params_[static_cast<std::size_t>(a)]) + " has no prior uncertainty for --prior");
      for (int b = 0; b < p_; ++b)
        S(a, b) = options_.prior_covariance(params_[static_cast<std::size_t>(a)], params_[static_cast<std::size_t>(b)]);
    }
    const Eigen::LLT<Eigen::MatrixXd> llt(S);
    if (llt.info() != Eigen::Success)
      return fail(CalibrationStatus::invalid_input, "the prior covariance of the identified deviations is not positive definite");
    W_ = llt.matrixL().solve(Eigen::MatrixXd::Identity(p_, p_));
    return true;
  }

  /// The problem (Ceres owns the cost functions and the shared loss), solved by
  /// Levenberg-Marquardt; the identified values and the registration at the origin.
  bool solve() {
    ceres::LossFunction* loss = nullptr;
    if (options_.loss == CalibrationLoss::huber) loss = new ceres::HuberLoss(options_.loss_scale);
    if (options_.loss == CalibrationLoss::cauchy) loss = new ceres::CauchyLoss(options_.loss_scale);
    for (int k = 0; k < n_; ++k)
      problem_.AddResidualBlock(new ToolPointCost(&nominal_, &measurements_[static_cast<std::size_t>(k)], start_[static_cast<std::size_t>(k)],
                                                  instrument_, centroid_, &options_.thermal_direction, options_.cancel),
                                loss, theta_.data(), registration_.data(), kappa_.data());
    if (options_.use_prior) problem_.AddResidualBlock(new PriorCost(W_, params_), nullptr, theta_.data());
    // Held at nominal: the deviations not asked for and, in a rank-deficient fit, those the pivoted
    // QR leaves out (minimal constraints: a gauge that fixes the null-space combinations, so that
    // Levenberg-Marquardt does not wander along them).
    std::vector<int> fixed;
    const std::vector<int>& left_out = out.identifiability.not_identifiable;
    for (int k = 0; k < kParameterCount; ++k) {
      const bool asked = std::binary_search(params_.begin(), params_.end(), k);
      if (!asked || (rank_deficient_ && std::find(left_out.begin(), left_out.end(), k) != left_out.end())) fixed.push_back(k);
    }
    if (!fixed.empty()) problem_.SetManifold(theta_.data(), new ceres::SubsetManifold(kParameterCount, fixed));
    if (!instrument_) problem_.SetParameterBlockConstant(registration_.data());
    if (!thermal_) {
      problem_.SetParameterBlockConstant(kappa_.data());
    } else if (nk_ < kMaxThermalTerms) {  // the terms not identified held at kappa_k = 0
      std::vector<int> held;
      for (int t = 0; t < kMaxThermalTerms; ++t)
        if (std::find(thermal_terms_.begin(), thermal_terms_.end(), t) == thermal_terms_.end()) held.push_back(t);
      problem_.SetManifold(kappa_.data(), new ceres::SubsetManifold(kMaxThermalTerms, held));
    }

    ceres::Solver::Options so;
    so.linear_solver_type = ceres::DENSE_QR;
    so.max_num_iterations = options_.max_iterations;
    so.function_tolerance = 1e-10;
    so.parameter_tolerance = 1e-10;
    so.gradient_tolerance = 1e-14;
    so.num_threads = 1;
    so.logging_type = ceres::SILENT;
    CancelCallback cancel(options_.cancel);
    so.callbacks.push_back(&cancel);
    ceres::Solver::Summary summary;
    const auto t0 = Clock::now();
    ceres::Solve(so, &problem_, &summary);
    out.solve_seconds = std::chrono::duration<double>(Clock::now() - t0).count();
    out.iterations = static_cast<int>(summary.iterations.size());
    if (cancelled()) return fail(CalibrationStatus::cancelled, "cancelled");
    if (summary.termination_type == ceres::FAILURE || summary.termination_type == ceres::NO_CONVERGENCE ||
        summary.termination_type == ceres::USER_FAILURE || !theta_.allFinite())
      return fail(CalibrationStatus::not_converged, "Levenberg-Marquardt: " + summary.message);
    out.theta = theta_;
    if (instrument_) {  // t = t' - R(w) centroid
      Eigen::Vector3d y;
      Eigen::Matrix3d R;
      Eigen::Matrix<double, 3, 6> J;
      register_point(registration_.data(), -centroid_, y, R, J);
      out.registration.head<3>() = registration_.head<3>();
      out.registration.tail<3>() = y;
    }
    out.calibrated = perturbed_geometry(nominal_, theta_);
    return true;
  }

  /// The fit: residuals and robust weights, chi-square and its test, the variance factor.
  bool fit_statistics() {
    const double K = options_.loss_scale;
    double chi2 = 0.0, sum_mm2 = 0.0;
    int kept = 0;
    residual_vectors_.reserve(static_cast<std::size_t>(n_));
    for (int k = 0; k < n_; ++k) {
      const WeightedResidual w = residual_at(theta_, k);
      if (w.status != Status::ok)
        return fail(CalibrationStatus::no_forward_solution,
                    measurement_label(measurements_[static_cast<std::size_t>(k)], static_cast<std::size_t>(k)) +
                        ": no forward solution on the calibrated machine");
      MeasurementResidual r;
      r.residual_mm = w.residual_mm;
      r.normalised = w.residual.norm();
      residual_vectors_.push_back(w.residual);
      const double s = r.normalised * r.normalised;
      if (options_.loss == CalibrationLoss::huber) r.weight = s <= K * K ? 1.0 : K / std::sqrt(s);
      if (options_.loss == CalibrationLoss::cauchy) r.weight = 1.0 / (1.0 + s / (K * K));
      r.down_weighted = options_.loss != CalibrationLoss::none && r.normalised > K;
      if (!r.down_weighted) {
        chi2 += s;
        sum_mm2 += w.residual_mm.squaredNorm();
        ++kept;
      }
      out.residuals.push_back(r);
    }
    if (options_.use_prior) {
      Eigen::VectorXd x(p_);
      for (int j = 0; j < p_; ++j) x[j] = theta_[params_[static_cast<std::size_t>(j)]];
      chi2 += (W_ * x).squaredNorm();
    }
    out.residual_count = 3 * kept + (options_.use_prior ? p_ : 0);
    out.dof = out.residual_count - out.unknowns;
    out.chi2 = chi2;
    out.rms_residual_mm = kept > 0 ? std::sqrt(sum_mm2 / (3.0 * kept)) : 0.0;
    if (out.dof >= 1) {
      out.s0_squared = chi2 / out.dof;
      const boost::math::chi_squared_distribution<double> dist(out.dof);
      out.chi2_low = boost::math::quantile(dist, 0.025);
      out.chi2_high = boost::math::quantile(dist, 0.975);
      out.chi2_passed = chi2 >= out.chi2_low && chi2 <= out.chi2_high;
    }
    out.chi2_consider = chi2;  // until the consider analysis reduces it
    out.chi2_consider_passed = out.chi2_passed;
    return true;
  }

  /// The covariance of the identified deviations (and the registration) from Ceres; zero rows
  /// and columns for those a rank-deficient fit held at nominal.
  bool deviation_covariance() {
    const auto t1 = Clock::now();
    ceres::Covariance::Options co;
    co.algorithm_type = ceres::DENSE_SVD;
    co.null_space_rank = -1;  // a pseudo-inverse where the Jacobian is rank-deficient
    co.num_threads = 1;
    ceres::Covariance covariance(co);
    std::vector<std::pair<const double*, const double*>> blocks = {{theta_.data(), theta_.data()}};
    if (instrument_) blocks.emplace_back(registration_.data(), registration_.data());
    if (thermal_) blocks.emplace_back(kappa_.data(), kappa_.data());
    if (!covariance.Compute(blocks, &problem_))
      return fail(CalibrationStatus::not_converged, "the covariance of the identified deviations could not be computed");
    Eigen::Matrix<double, kParameterCount, kParameterCount, Eigen::RowMajor> C;
    covariance.GetCovarianceBlock(theta_.data(), theta_.data(), C.data());
    out.covariance.resize(p_, p_);
    for (int a = 0; a < p_; ++a)
      for (int b = 0; b < p_; ++b) out.covariance(a, b) = C(params_[static_cast<std::size_t>(a)], params_[static_cast<std::size_t>(b)]);
    out.covariance = 0.5 * (out.covariance + out.covariance.transpose()).eval();
    if (instrument_) {
      Eigen::Matrix<double, 6, 6, Eigen::RowMajor> Cr;
      covariance.GetCovarianceBlock(registration_.data(), registration_.data(), Cr.data());
      // (w, t) = (w, t' - R(w) c): d(w, t)/d(w, t') = [I 0; -d(R c)/dw I].
      Eigen::Vector3d y;
      Eigen::Matrix3d R;
      Eigen::Matrix<double, 3, 6> Jc;
      register_point(registration_.data(), centroid_, y, R, Jc);
      Eigen::Matrix<double, 6, 6> T = Eigen::Matrix<double, 6, 6>::Identity();
      T.block<3, 3>(3, 0) = -Jc.leftCols<3>();
      out.registration_covariance = T * Eigen::Matrix<double, 6, 6>(Cr) * T.transpose();
    }
    out.covariance_seconds = std::chrono::duration<double>(Clock::now() - t1).count();
    if (cancelled()) return fail(CalibrationStatus::cancelled, "cancelled");
    have_jacobians_ = jacobians(theta_);  // the weighted Jacobians at the solution, for the two phases below
    if (cancelled()) return fail(CalibrationStatus::cancelled, "cancelled");
    return true;
  }

  /// The calibrated machine's covariance by the consider analysis over the deviations left at
  /// their prior (consider_covariance), chi2_consider, the thermal term's value and variance.
  bool machine_covariance() {
    if (!have_jacobians_ || rank_deficient_) return true;
    // A down-weighted measurement informs the fit by its robust weight (IRLS).
    Eigen::MatrixXd Jw = J_, Jrw = Jr_;
    for (int k = 0; k < n_; ++k) {
      const double w = std::sqrt(out.residuals[static_cast<std::size_t>(k)].weight);
      Jw.middleRows(3 * k, 3) *= w;
      if (Jrw.cols() > 0) Jrw.middleRows(3 * k, 3) *= w;
    }
    for (int k = 0; k < kParameterCount; ++k)
      if (!std::binary_search(params_.begin(), params_.end(), k) && options_.prior_covariance(k, k) > 0.0) out.considered.push_back(k);
    Eigen::MatrixXd nuisance;
    // The weighted residuals of chi^2 (the down-weighted ones left out), in Jw's rows.
    Eigen::VectorXd r_w = Eigen::VectorXd::Zero(3 * n_);
    for (int k = 0; k < n_; ++k) {
      const MeasurementResidual& res = out.residuals[static_cast<std::size_t>(k)];
      if (!res.down_weighted) r_w.segment<3>(3 * k) = residual_vectors_[static_cast<std::size_t>(k)];
    }
    ConsiderExtras extras;
    extras.residual = &r_w;
    extras.theta = &out.theta;
    out.machine_covariance = consider_covariance(Jw, Jrw, params_, out.considered, options_.prior_covariance, options_.use_prior,
                                                 scale_, &nuisance, &extras);
    out.estimate_prior_sd = extras.estimate_prior_sd;
    out.chi2_consider = out.chi2 - extras.chi2_reduction;
    out.chi2_consider_passed = out.dof >= 1 && out.chi2_consider >= out.chi2_low && out.chi2_consider <= out.chi2_high;
    if (thermal_ && nuisance.rows() >= nk_)
      for (int j = 0; j < nk_; ++j) {
        const int t = thermal_terms_[static_cast<std::size_t>(j)];
        out.thermal_identified[t] = true;
        out.thermal_scale[t] = kappa_[t];
        out.thermal_scale_variance[t] = nuisance(j, j);
      }
    if (out.machine_covariance.size() == 0)
      return fail(CalibrationStatus::not_converged, "the covariance of the calibrated machine could not be computed (singular information matrix)");
    out.machine_parameters = params_;
    out.machine_parameters.insert(out.machine_parameters.end(), out.considered.begin(), out.considered.end());
    return true;
  }

  /// The conditioning of the identified deviations at the solution, then the final status.
  bool conditioning_and_status() {
    if (have_jacobians_) {
      std::vector<double> s;
      for (int k : params_) s.push_back(scale_[static_cast<std::size_t>(k)]);
      const Identifiability id = analyse_identifiability(J_, Jr_, params_, s, options_.rank_tolerance);
      const Eigen::VectorXd& sv = id.singular_values;
      if (sv.size() > 0 && sv[sv.size() - 1] > 0.0) {
        const double smax = sv[0], smin = sv[sv.size() - 1];
        out.condition = smax / smin;
        out.observability[0] = std::exp(sv.array().log().mean()) / std::sqrt(static_cast<double>(n_));
        out.observability[1] = smin / smax;
        out.observability[2] = smin;
        out.observability[3] = smin * smin / smax;
      } else {
        out.condition = std::numeric_limits<double>::infinity();
      }
    }
    if (cancelled()) return fail(CalibrationStatus::cancelled, "cancelled");
    if (rank_deficient_)
      return fail(CalibrationStatus::rank_deficient, "the measurements cannot tell the parameters apart: rank " +
                                                         std::to_string(out.identifiability.rank) + " of " + std::to_string(p_));
    out.status = CalibrationStatus::ok;
    return true;
  }

 private:
  bool fail(CalibrationStatus s, std::string message) {
    out.status = s;
    out.message = std::move(message);
    return false;
  }
  bool cancelled() const { return options_.cancel && options_.cancel->load(std::memory_order_relaxed); }
  WeightedResidual residual_at(const ParameterVector<double>& theta, int k) const {
    return weighted_residual(nominal_, theta, registration_.data(), instrument_, measurements_[static_cast<std::size_t>(k)],
                             start_[static_cast<std::size_t>(k)], centroid_, options_.thermal_direction, kappa_.data());
  }
  /// The weighted Jacobians of all measurements at theta into J_ (by theta) and Jr_ (by the
  /// nuisance parameters: kappa when identified, then the registration); false when cancelled or
  /// a pose is singular.
  bool jacobians(const ParameterVector<double>& theta) {
    J_.resize(3 * n_, kParameterCount);
    Jr_.resize(3 * n_, nk_ + (instrument_ ? 6 : 0));
    for (int k = 0; k < n_; ++k) {
      if (cancelled()) return false;
      const WeightedResidual w = residual_at(theta, k);
      if (w.status != Status::ok) return false;
      J_.middleRows(3 * k, 3) = w.J_theta;
      for (int j = 0; j < nk_; ++j) Jr_.block(3 * k, j, 3, 1) = w.J_thermal.col(thermal_terms_[static_cast<std::size_t>(j)]);
      if (instrument_) Jr_.block(3 * k, nk_, 3, 6) = w.J_registration;
    }
    return true;
  }

  const Geometry<double>& nominal_;
  const std::vector<ToolPointMeasurement>& measurements_;
  const CalibrationOptions& options_;
  const int n_;
  bool explicit_list_ = false, instrument_ = false, thermal_ = false, rank_deficient_ = false, have_jacobians_ = false;
  int nk_ = 0, p_ = 0;
  std::vector<Pose<double>> start_;
  std::vector<Eigen::Vector3d> Q_nominal_;
  Registration registration_ = Registration::Zero();
  Eigen::Vector3d centroid_ = Eigen::Vector3d::Zero();
  std::array<double, kMaxThermalTerms> kappa_{};
  std::vector<int> thermal_terms_;  ///< the identified terms, in the nuisance columns' order
  std::vector<double> scale_;
  std::vector<int> params_;
  Eigen::MatrixXd J_, Jr_, W_;
  ParameterVector<double> theta_ = ParameterVector<double>::Zero();
  ceres::Problem problem_;
  std::vector<Eigen::Vector3d> residual_vectors_;  ///< the weighted residuals at the solution, for chi2_consider
};

}  // namespace detail

TRICEPT_INLINE CalibrationResult calibrate(const Geometry<double>& nominal,
                                           const std::vector<ToolPointMeasurement>& measurements,
                                           const CalibrationOptions& options) {
  // The phases, in order; each stops the calibration with a status and a message (false), or
  // goes on (detail::CalibrationProblem).
  detail::CalibrationProblem c(nominal, measurements, options);
  (void)(c.validate_measurements() && c.validate_options() && c.nominal_poses() && c.initial_registration() &&
         c.choose_parameters() && c.whiten_prior() && c.solve() && c.fit_statistics() && c.deviation_covariance() &&
         c.machine_covariance() && c.conditioning_and_status());
  return std::move(c.out);
}

}  // namespace tricept
