// Calibration (issue 12): the identification Jacobian against central differences of the exact
// forward kinematics, the rod calibration in IK/FK, the synthetic protocol (normalised errors,
// covariance, chi-square), held-out predictions through the calibrated config, negative
// controls, the instrument registration and the measurement plan.
#include <algorithm>
#include <cmath>
#include <sstream>
#include <fstream>
#include <random>

#include <Eigen/SVD>
#include <boost/math/distributions/chi_squared.hpp>
#include <catch2/catch.hpp>

#include "io/calibrated_config.hpp"
#include "io/config.hpp"
#include "app/model.hpp"
#include "support/eigen_matchers.hpp"
#include "support/kabsch.hpp"
#include "support/random_machines.hpp"
#include "tricept/calibration.hpp"
#include "tricept/uncertainty/random.hpp"
#include "tricept/uncertainty/registration.hpp"
#include "tricept/compensation.hpp"
#include "app/measurement_input.hpp"

using namespace tricept;
using tricept::test::IsNear;

namespace {

app::Config full_config() { return app::load_config_file(std::string(TRICEPT_DATA_DIR) + "/tricept-full.yaml"); }

/// The mean of `v` and its standard error (the sample's sd over sqrt(size)).
std::pair<double, double> mean_se(const std::vector<double>& v) {
  double m = 0.0, q = 0.0;
  for (double x : v) m += x;
  m /= static_cast<double>(v.size());
  for (double x : v) q += (x - m) * (x - m);
  return {m, std::sqrt(q / (static_cast<double>(v.size()) - 1.0) / static_cast<double>(v.size()))};
}

/// Commanded lengths of `n` random points of the full config's cube.
std::vector<Eigen::Vector3d> poses(const app::Config& c, int n, std::uint64_t seed) { return app::commanded_in_cube(c, n, seed, "test"); }

/// A machine with every deviation of theta nonzero, a calibrated rod system and a moved central
/// joint: what the calibration must handle as a nominal machine too.
Geometry<double> calibrated_general_machine(std::mt19937_64& rng) {
  CircularDesign d = test::random_design(rng, false);
  d.stroke_min = 1.0;
  Geometry<double> g = make_geometry(d);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int i = 0; i < kRodCount; ++i)
    for (int k = 0; k < 3; ++k) {
      g.base_joints[i][k] += 20.0 * u(rng);
      g.platform_joints[i][k] += 20.0 * u(rng);
    }
  for (int k = 0; k < 3; ++k) {
    g.central_joint[k] = 3.0 * u(rng);
    g.rod_offset[k] = 2.0 * u(rng);
    g.rod_scale[k] = 1e-3 * u(rng);
  }
  return g;
}

/// A true machine as rich as a real one: every input of the config's geometric model drawn
/// from its own distribution (rectangular, normal), correlated groups jointly normal from their
/// block of U_x; theta = D x. Thermal inputs are left at zero (the measurements are taken at the
/// reference temperature).
ParameterVector<double> draw_truth(const app::Config& c, TrialRng& rng) {
  const ErrorModel& m = c.model;
  std::vector<int> joint;
  Eigen::VectorXd x = Eigen::VectorXd::Zero(m.size());
  for (int j = 0; j < m.size(); ++j) {
    if (m.inputs[static_cast<std::size_t>(j)].unit == "K") continue;
    if (m.correlated(j)) {
      joint.push_back(j);
      continue;
    }
    const InputDistribution& d = c.distributions[static_cast<std::size_t>(j)];
    x[j] = draw(rng, d.distribution, d.scale);
  }
  if (!joint.empty()) {
    const int nj = static_cast<int>(joint.size());
    Eigen::MatrixXd U(nj, nj);
    for (int a = 0; a < nj; ++a)
      for (int b = 0; b < nj; ++b) U(a, b) = m.U_x(joint[static_cast<std::size_t>(a)], joint[static_cast<std::size_t>(b)]);
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(U);
    Eigen::VectorXd z(nj);
    for (int a = 0; a < nj; ++a) z[a] = rng.normal();
    const Eigen::VectorXd e = eig.eigenvectors() * eig.eigenvalues().cwiseMax(0.0).cwiseSqrt().asDiagonal() * z;
    for (int a = 0; a < nj; ++a) x[joint[static_cast<std::size_t>(a)]] = e[a];
  }
  return m.directions() * x;
}

/// One trial of the synthetic protocol: a true machine with the whole prior drawn (stream
/// (stream, t)), measured at `commanded` with `so` (its seed seed_base + t) and calibrated with
/// `co`; the calibrated config as `point` reads it, its thermal input zeroed (the truth and
/// every check are at the reference temperature).
struct CalibratedTrial {
  Geometry<double> truth;
  app::Config calibrated;
};

CalibratedTrial calibrated_trial(const app::Config& config, const std::vector<Eigen::Vector3d>& commanded, const CalibrationOptions& co,
                                 SimulationOptions so, std::uint64_t stream, std::uint64_t seed_base, int t) {
  const Geometry<double>& nominal = config.model.geometry;
  TrialRng rng(stream, static_cast<std::uint64_t>(t));
  CalibratedTrial out{perturbed_geometry(nominal, draw_truth(config, rng)), {}};
  so.seed = seed_base + static_cast<std::uint64_t>(t);
  const SimulationResult sim = simulate_measurements(nominal, out.truth, commanded, so);
  REQUIRE(sim.status == Status::ok);
  const CalibrationResult r = calibrate(nominal, sim.measurements, co);
  REQUIRE(r.status == CalibrationStatus::ok);
  out.calibrated = app::parse_config(app::calibrated_config_yaml(config, r, "test"), "calibrated");
  app::Config& cal = out.calibrated;
  for (int j = 0; j < cal.model.size(); ++j)
    if (cal.model.inputs[static_cast<std::size_t>(j)].unit == "K") {
      cal.model.U_x.row(j).setZero();
      cal.model.U_x.col(j).setZero();
    }
  return out;
}

}  // namespace

TEST_CASE("IK returns, and FK takes, the commanded lengths of a rod calibration", "[calibration]") {
  std::mt19937_64 rng(GENERATE(1, 2, 3));
  const Geometry<double> g = calibrated_general_machine(rng);
  const ForwardResult<double> mid = forward_kinematics(g, Eigen::Vector3d(Eigen::Vector3d::Constant(1.6 * g.base_joints[0].norm())));
  REQUIRE(mid.status == Status::ok);
  const InverseResult<double> ik = inverse_kinematics(g, mid.point);
  REQUIRE(ik.status == Status::ok);
  // The joint-to-joint lengths are (1 + s) c + o of the commanded ones, and FK of them returns the point.
  const Eigen::Vector3d back = joint_lengths_of_commanded(g, ik.commanded);
  CHECK_THAT(Eigen::MatrixXd(back), IsNear(Eigen::MatrixXd(ik.rods), 1e-15, 1e-12));
  CHECK(!ik.commanded.isApprox(ik.rods, 1e-9));  // the calibration is not the identity here
  const ForwardResult<double> fk = forward_kinematics_commanded(g, ik.commanded);
  REQUIRE(fk.status == Status::ok);
  CHECK((fk.point - mid.point).norm() < 1e-9);
}

TEST_CASE("The identification Jacobian is the central difference of the exact FK", "[calibration]") {
  std::mt19937_64 rng(GENERATE(4, 5, 6, 7));
  const Geometry<double> g = calibrated_general_machine(rng);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  ParameterVector<double> theta;
  for (int k = 0; k < kParameterCount; ++k) theta[k] = (k >= parameter::rod_scale(0) ? 1e-4 : 0.5) * u(rng);
  const ForwardResult<double> mid = forward_kinematics(g, Eigen::Vector3d(Eigen::Vector3d::Constant(1.6 * g.base_joints[0].norm())));
  REQUIRE(mid.status == Status::ok);
  const double L0 = 1.6 * g.base_joints[0].norm();
  const Eigen::Vector3d c =
      commanded_of_joint_lengths(g, Eigen::Vector3d(L0 * (1 + 0.02 * u(rng)), L0 * (1 + 0.02 * u(rng)), L0 * (1 + 0.02 * u(rng))));
  const PredictedPoint p = predict_tool_point(g, theta, c, mid.pose);
  REQUIRE(p.status == Status::ok);
  // Central differences with h = 1e-4 mm (1e-8 for a scale): truncation O(h^2 |Q'''|) ~ 1e-9 mm,
  // rounding ~ 1e-12 mm / h ~ 1e-8: relative 1e-6 of the column is far above both.
  for (int k = 0; k < kParameterCount; ++k) {
    const double h = k >= parameter::rod_scale(0) ? 1e-8 : 1e-4;
    ParameterVector<double> tp = theta, tm = theta;
    tp[k] += h;
    tm[k] -= h;
    const PredictedPoint a = predict_tool_point(g, tp, c, mid.pose), b = predict_tool_point(g, tm, c, mid.pose);
    REQUIRE(a.status == Status::ok);
    REQUIRE(b.status == Status::ok);
    const Eigen::Vector3d fd = (a.point - b.point) / (2.0 * h);
    INFO("deviation " << parameter_name(k));
    CHECK((p.J_Q_theta.col(k) - fd).norm() <= 1e-6 * std::max(1.0, fd.norm()));
  }
}

TEST_CASE("Synthetic protocol: errors, covariance and chi-square are as the calibration states", "[calibration][statistics]") {
  const app::Config config = full_config();
  const Geometry<double>& nominal = config.model.geometry;
  const auto prior = app::prior_of_config(config);
  const std::vector<Eigen::Vector3d> commanded = poses(config, 60, 11);
  const std::vector<Eigen::Vector3d> held_out = poses(config, 1000, 12);
  const double noise = 0.002;  // mm
  // The deviations `auto` finds identifiable from these poses (noise-free measurements of the nominal machine).
  SimulationOptions so;
  so.noise_mm = noise;
  CalibrationOptions co;
  co.prior_covariance = prior;
  std::vector<int> params;
  {
    SimulationOptions exact = so;
    exact.noise_mm = 1e-12;
    SimulationResult sim = simulate_measurements(nominal, nominal, commanded, exact);
    for (auto& m : sim.measurements) m.sigma.setConstant(noise);
    const CalibrationResult r = calibrate(nominal, sim.measurements, co);
    REQUIRE(r.status == CalibrationStatus::ok);
    params = r.parameters;
  }
  const int p = static_cast<int>(params.size());
  REQUIRE(p >= 9);
  co.parameters = params;
  // This protocol's truth lives in the identified deviations only, and its prior says so (no
  // deviation left out has prior uncertainty: the calibrated machine's covariance is the fit's).
  // The truth drawn from the whole prior: the next test.
  for (int a = 0; a < kParameterCount; ++a)
    for (int b = 0; b < kParameterCount; ++b)
      if (!std::binary_search(params.begin(), params.end(), a) || !std::binary_search(params.begin(), params.end(), b))
        co.prior_covariance(a, b) = 0.0;
  // Trials: a true machine drawn from the prior on the identifiable deviations, measured with noise.
  const int T = 1000;
  double nees_sum = 0.0, chi2_sum = 0.0, held_sum = 0.0;
  int chi2_pass = 0, held_covered = 0, dof = 0, nees_inside = 0;
  Eigen::VectorXd err2 = Eigen::VectorXd::Zero(p), var_sum = Eigen::VectorXd::Zero(p);
  Eigen::MatrixXd err_outer = Eigen::MatrixXd::Zero(p, p), cov_sum = Eigen::MatrixXd::Zero(p, p);
  const double nees95 = boost::math::quantile(boost::math::chi_squared_distribution<double>(p), 0.95);
  for (int t = 0; t < T; ++t) {
    TrialRng rng(77, static_cast<std::uint64_t>(t));
    ParameterVector<double> truth = ParameterVector<double>::Zero();
    for (int k : params) truth[k] = std::sqrt(prior(k, k)) * rng.normal();
    const Geometry<double> true_machine = perturbed_geometry(nominal, truth);
    so.seed = 1000 + static_cast<std::uint64_t>(t);
    const SimulationResult sim = simulate_measurements(nominal, true_machine, commanded, so);
    REQUIRE(sim.status == Status::ok);
    const CalibrationResult r = calibrate(nominal, sim.measurements, co);
    REQUIRE(r.status == CalibrationStatus::ok);
    Eigen::VectorXd e(p);
    for (int a = 0; a < p; ++a) e[a] = r.theta[params[static_cast<std::size_t>(a)]] - truth[params[static_cast<std::size_t>(a)]];
    REQUIRE(r.considered.empty());
    CHECK_THAT(r.machine_covariance, IsNear(r.covariance, 1e-6 * r.covariance.cwiseAbs().maxCoeff(), 1e-6));
    const double nees_t = e.dot(r.covariance.ldlt().solve(e));
    nees_sum += nees_t;
    nees_inside += nees_t <= nees95 ? 1 : 0;
    err_outer += e * e.transpose();
    cov_sum += r.covariance;
    err2 += e.cwiseProduct(e);
    var_sum += r.covariance.diagonal();
    chi2_sum += r.chi2;
    chi2_pass += r.chi2_passed ? 1 : 0;
    dof = r.dof;
    // Held out: the calibrated config (as written and read back) predicts the true machine's
    // point at new commanded lengths within the U_y of `point`, which here holds the calibration's
    // covariance (the nominal inputs are all replaced: truth is only in the identified deviations).
    if (t % 5 == 0) {
      app::Config only = config;
      only.model.inputs.clear();
      only.distributions.clear();
      only.model.U_x = Eigen::MatrixXd::Zero(0, 0);
      for (int k : params) {
        Input x;
        x.name = parameter_name(k);
        x.unit = k >= parameter::rod_scale(0) ? "1" : "mm";
        x.direction[k] = 1.0;
        only.model.inputs.push_back(x);
        only.distributions.push_back({Distribution::normal, std::sqrt(prior(k, k))});
      }
      only.model.U_x = Eigen::MatrixXd::Zero(p, p);
      const app::Config cal = app::parse_config(app::calibrated_config_yaml(only, r, "test"), "calibrated");
      REQUIRE(cal.model.size() == p);
      const Eigen::Vector3d& c = held_out[static_cast<std::size_t>(t)];
      const ForwardResult<double> predicted = forward_kinematics_commanded(cal.model.geometry, c);
      const ForwardResult<double> actual = forward_kinematics_commanded(true_machine, c);
      REQUIRE(predicted.status == Status::ok);
      REQUIRE(actual.status == Status::ok);
      const InverseResult<double> ik = inverse_kinematics(cal.model.geometry, predicted.point);
      const app::ModelSensitivity s = app::model_sensitivity(cal, ik.trig, ik.pose.z, ik.rods, "held out");
      const Eigen::Vector3d d = actual.point - predicted.point;
      const double m2 = d.dot(s.U_y.ldlt().solve(d));
      held_sum += m2;
      held_covered += m2 <= 7.814727903251178 ? 1 : 0;  // chi-square 95 %, 3 degrees of freedom
    }
  }
  // Mean of T chi-square(p) draws: p +- 1.96 sqrt(2 p / T) at 95 %.
  const double nees = nees_sum / T;
  INFO("mean NEES " << nees << " for " << p << " parameters");
  CHECK(std::abs(nees - p) <= 1.96 * std::sqrt(2.0 * p / T));
  // The sample variance of each error against the mean reported variance: within 15 %
  // (its standard error is sqrt(2 / T) = 4.5 %).
  for (int a = 0; a < p; ++a) {
    INFO(parameter_name(params[static_cast<std::size_t>(a)]));
    CHECK(std::abs(err2[a] / var_sum[a] - 1.0) <= 0.15);
  }
  // The tail, not only the mean: 95 % of the NEES below chi-square(p)'s 95 % quantile (+- 3 se).
  INFO("NEES inside its 95 % quantile: " << nees_inside << " of " << T);
  CHECK(std::abs(nees_inside / double(T) - 0.95) <= 3.0 * std::sqrt(0.95 * 0.05 / T));
  // The correlations, not only the variances (they are -0.9 and beyond between a base height and
  // its rod's scale): each sample correlation of the errors against the mean reported one, within
  // 3 standard errors of a correlation, (1 - rho^2) / sqrt(T), plus 0.01 for the reported
  // correlation's own spread over the trials (each at its trial's solution; the mean is compared).
  // A covariance with its correlations zeroed fails this.
  for (int a = 0; a < p; ++a)
    for (int b = a + 1; b < p; ++b) {
      const double rho_reported = cov_sum(a, b) / std::sqrt(cov_sum(a, a) * cov_sum(b, b));
      const double rho_sample = err_outer(a, b) / std::sqrt(err_outer(a, a) * err_outer(b, b));
      INFO(parameter_name(params[static_cast<std::size_t>(a)]) << ", " << parameter_name(params[static_cast<std::size_t>(b)])
                                                                << ": reported " << rho_reported << ", sample " << rho_sample);
      CHECK(std::abs(rho_sample - rho_reported) <= 3.0 * (1.0 - rho_reported * rho_reported) / std::sqrt(double(T)) + 0.01);
    }
  // 2 cost = chi^2 follows chi-square(m - rank): its mean, and the test passes 95 % of the time.
  INFO("dof " << dof << ", mean chi2 " << chi2_sum / T << ", passed " << chi2_pass);
  CHECK(std::abs(chi2_sum / T - dof) <= 1.96 * std::sqrt(2.0 * dof / T));
  CHECK(std::abs(chi2_pass / double(T) - 0.95) <= 3.0 * std::sqrt(0.95 * 0.05 / T));
  // Held-out points: Mahalanobis distance^2 ~ chi-square(3): mean 3 +- 1.96 sqrt(6 / 200); 95 % covered.
  const int H = T / 5;
  INFO("held out: mean " << held_sum / H << ", covered " << held_covered << " of " << H);
  CHECK(std::abs(held_sum / H - 3.0) <= 1.96 * std::sqrt(6.0 / H));
  CHECK(std::abs(held_covered / double(H) - 0.95) <= 3.0 * std::sqrt(0.95 * 0.05 / H));
}

TEST_CASE("Synthetic protocol, the whole prior drawn: the calibrated machine's uncertainty holds on held-out points",
          "[calibration][statistics]") {
  // Issue 29: a true machine with every deviation of the prior drawn (not only those identified),
  // 150 measurements of 5 um noise in the cube, the calibrated config written and read back as
  // `point` reads it; its U_y at held-out commanded lengths must cover the true machine's error.
  // Before the consider analysis the left-out deviations were written back as independent inputs
  // with their prior: the stated U_y was about 70 times too large (mean NEES 0.0006, not 3).
  const app::Config config = full_config();
  const Geometry<double>& nominal = config.model.geometry;
  const auto prior = app::prior_of_config(config);
  const std::vector<Eigen::Vector3d> commanded = poses(config, 150, 31);
  const double noise = 0.005;  // mm
  CalibrationOptions co;
  co.prior_covariance = prior;
  const int variant = GENERATE(0, 1, 2);
  std::string name = "auto";
  if (variant == 1) {  // an explicit list: the base joints' heights, the rod offsets and scales
    name = "explicit list";
    for (int i = 0; i < kRodCount; ++i)
      co.parameters.insert(co.parameters.end(), {parameter::base_joint(i, 2), parameter::rod_offset(i), parameter::rod_scale(i)});
  }
  if (variant == 2) {
    name = "auto with --prior";
    co.use_prior = true;
  }
  INFO(name);
  SimulationOptions so;
  so.noise_mm = noise;
  // Trials and held-out points a trial: 5000 points put the coverage's standard error near 0.4 %
  // (the 93-97 % is about 5 of them); measured with 3000 trials: mean 3.05, 3.02, 3.05
  // (standard error 0.026), covered 94.8 %, 95.1 %, 94.9 % for the three variants.
  const int T = 500, H = 10;
  const std::vector<Eigen::Vector3d> held_out = poses(config, T * H, 32);
  double nees_sum = 0.0, held_sum = 0.0;
  int held_covered = 0, chi2_pass = 0, p = 0, considered = 0, dof = 0, consider_pass = 0;
  std::vector<double> trial_mean(static_cast<std::size_t>(T));
  std::vector<double> chi2_consider, chi2_plain, z2;  // a trial's chi2_consider and chi2; the identified values over their prior spread
  for (int t = 0; t < T; ++t) {
    TrialRng rng(2900 + static_cast<std::uint64_t>(variant), static_cast<std::uint64_t>(t));
    const ParameterVector<double> truth = draw_truth(config, rng);
    const Geometry<double> true_machine = perturbed_geometry(nominal, truth);
    so.seed = 5000 + static_cast<std::uint64_t>(t);
    const SimulationResult sim = simulate_measurements(nominal, true_machine, commanded, so);
    REQUIRE(sim.status == Status::ok);
    const CalibrationResult r = calibrate(nominal, sim.measurements, co);
    REQUIRE(r.status == CalibrationStatus::ok);
    chi2_pass += r.chi2_passed ? 1 : 0;
    p = static_cast<int>(r.parameters.size());
    considered = static_cast<int>(r.considered.size());
    REQUIRE(considered > 0);
    dof = r.dof;
    chi2_consider.push_back(r.chi2_consider);
    chi2_plain.push_back(r.chi2);
    consider_pass += r.chi2_consider_passed ? 1 : 0;
    CHECK(r.chi2_consider <= r.chi2);
    CHECK(r.chi2_consider >= 0.0);
    REQUIRE(r.estimate_prior_sd.size() == p);
    for (int a = 0; a < p; ++a) z2.push_back(std::pow(r.theta[r.parameters[static_cast<std::size_t>(a)]] / r.estimate_prior_sd[a], 2));
    REQUIRE(r.machine_parameters.size() == r.parameters.size() + r.considered.size());
    // The identified deviations' remaining errors against their block of the machine's
    // covariance (N^-1 + K P_22 K^T): chi-square with p degrees of freedom. The whole covariance,
    // cross terms included, is tested through the held-out points below.
    Eigen::VectorXd e(p);
    for (int a = 0; a < p; ++a) e[a] = truth[r.parameters[static_cast<std::size_t>(a)]] - r.theta[r.parameters[static_cast<std::size_t>(a)]];
    const Eigen::MatrixXd S11 = r.machine_covariance.topLeftCorner(p, p);
    nees_sum += e.dot(S11.ldlt().solve(e));
    const app::Config cal = app::parse_config(app::calibrated_config_yaml(config, r, "test"), "calibrated");
    double m2_trial = 0.0;
    for (int h = 0; h < H; ++h) {
      const Eigen::Vector3d& c = held_out[static_cast<std::size_t>(H * t + h)];
      const ForwardResult<double> predicted = forward_kinematics_commanded(cal.model.geometry, c);
      const ForwardResult<double> actual = forward_kinematics_commanded(true_machine, c);
      REQUIRE(predicted.status == Status::ok);
      REQUIRE(actual.status == Status::ok);
      const InverseResult<double> ik = inverse_kinematics(cal.model.geometry, predicted.point);
      // The U_y `point` states on the calibrated config (its thermal input is not part of the
      // truth: the measurements and the check are at the reference temperature).
      app::Config geometric = cal;
      for (int j = 0; j < geometric.model.size(); ++j)
        if (geometric.model.inputs[static_cast<std::size_t>(j)].unit == "K") {
          geometric.model.U_x.row(j).setZero();
          geometric.model.U_x.col(j).setZero();
        }
      const app::ModelSensitivity s = app::model_sensitivity(geometric, ik.trig, ik.pose.z, ik.rods, "held out");
      const Eigen::Vector3d d = actual.point - predicted.point;
      const double m2 = d.dot(s.U_y.ldlt().solve(d));
      m2_trial += m2;
      held_sum += m2;
      held_covered += m2 <= 7.814727903251178 ? 1 : 0;  // chi-square 95 %, 3 degrees of freedom
    }
    trial_mean[static_cast<std::size_t>(t)] = m2_trial / H;
  }
  const double nees = nees_sum / T;
  INFO(p << " identified, " << considered << " considered; mean NEES of the identified " << nees << "; chi-square test passed "
         << chi2_pass << " of " << T);
  CHECK(std::abs(nees - p) <= 1.96 * std::sqrt(2.0 * p / T));
  // Held out: squared Mahalanobis distances ~ chi-square(3), mean 3. The 10 points of one trial
  // share its calibration error, so the standard error of the mean is taken from the T
  // independent trial means (batch means), and must itself be small enough to mean something.
  const double mean = held_sum / (T * H);
  double ss = 0.0;
  for (double v : trial_mean) ss += (v - mean) * (v - mean);
  const double se = std::sqrt(ss / (T - 1.0) / T);
  const double covered = held_covered / double(T * H);
  INFO("held out: mean squared Mahalanobis distance " << mean << " (standard error " << se << "), inside the 95 % ellipsoid "
                                                      << covered);
  CHECK(se <= 0.15);
  CHECK(std::abs(mean - 3.0) <= 1.96 * se);
  CHECK(covered >= 0.93);
  CHECK(covered <= 0.97);
  // chi2_consider: the residuals against the noise and the left-out deviations at their prior.
  // Its mean is the residual space's dimension (dof) for any distribution of the deviations with
  // that covariance (E r^T C^+ r = rank C), so it is checked against the trials' own standard
  // error (the rectangular priors make its spread differ from chi-square's).
  const auto [c_mean, c_se] = mean_se(chi2_consider);
  const auto [p_mean, p_se] = mean_se(chi2_plain);
  const auto [z_mean, z_se] = mean_se(z2);
  INFO("dof " << dof << ": chi2 mean " << p_mean << " (se " << p_se << "), chi2_consider mean " << c_mean << " (se " << c_se << "), passed "
              << consider_pass << " of " << T << " (chi2 " << chi2_pass << "); identified values over their prior spread: mean z^2 "
              << z_mean << " (se " << z_se << ")");
  CHECK(std::abs(c_mean - dof) <= 1.96 * c_se);
  CHECK(consider_pass >= 0.93 * T);
  // Each identified value over its spread: the prior's, what it absorbs and the noise; mean z^2 = 1.
  CHECK(std::abs(z_mean - 1.0) <= 1.96 * z_se);
}

TEST_CASE("chi2_consider: at 2 um of noise the left-out deviations show in chi2, and chi2_consider accounts for them",
          "[calibration][statistics]") {
  // What a shop's tracker campaign has (issue 51: calibrate refuses to write a fit that fails its
  // chi-square test): 60 poses, 2 um of noise, every deviation of the prior drawn. The deviations
  // left out leave a few um of unabsorbed signal, so chi2's mean exceeds dof by several of its
  // standard errors; chi2_consider's mean is dof, for any distribution of the deviations.
  const app::Config config = full_config();
  const Geometry<double>& nominal = config.model.geometry;
  const std::vector<Eigen::Vector3d> commanded = poses(config, 60, 51);
  CalibrationOptions co;
  co.prior_covariance = app::prior_of_config(config);
  SimulationOptions so;
  so.noise_mm = 0.002;
  const int T = 1000;
  std::vector<double> plain, consider;
  int dof = 0, consider_pass = 0, plain_high = 0, consider_high = 0;
  for (int t = 0; t < T; ++t) {
    TrialRng rng(5100, static_cast<std::uint64_t>(t));
    const Geometry<double> truth = perturbed_geometry(nominal, draw_truth(config, rng));
    so.seed = 51000 + static_cast<std::uint64_t>(t);
    const SimulationResult sim = simulate_measurements(nominal, truth, commanded, so);
    REQUIRE(sim.status == Status::ok);
    const CalibrationResult r = calibrate(nominal, sim.measurements, co);
    REQUIRE(r.status == CalibrationStatus::ok);
    REQUIRE_FALSE(r.considered.empty());
    dof = r.dof;
    plain.push_back(r.chi2);
    consider.push_back(r.chi2_consider);
    consider_pass += r.chi2_consider_passed ? 1 : 0;
    plain_high += r.chi2 > r.chi2_high ? 1 : 0;
    consider_high += r.chi2_consider > r.chi2_high ? 1 : 0;
  }
  const auto [p_mean, p_se] = mean_se(plain);
  const auto [c_mean, c_se] = mean_se(consider);
  INFO("dof " << dof << ": chi2 mean " << p_mean << " (se " << p_se << "), above the bound in " << plain_high << " of " << T
              << "; chi2_consider mean " << c_mean << " (se " << c_se << "), above in " << consider_high << ", passed " << consider_pass);
  CHECK(p_mean - dof > 5.0 * p_se);             // the left-out deviations show in chi2
  CHECK(std::abs(c_mean - dof) <= 1.96 * c_se);  // and chi2_consider explains them
  // Above the upper 2.5 % bound: what calibrate refuses. chi2_consider at its nominal rate
  // (25 of 1000, binomial sd 4.9: at most 3 sd above), chi2 well above it.
  CHECK(consider_high <= 40);
  CHECK(plain_high > consider_high);
  CHECK(consider_pass >= 0.92 * T);
  // With the prior and a robust loss (its down-weighted residuals out of r, the gradient not
  // zero): chi2_consider = r^T (I + G G^T)^-1 r stays in [0, chi2] (it came out at -80 when b
  // was taken as L^T J_2^T r alone).
  co.use_prior = true;
  co.loss = CalibrationLoss::huber;
  co.loss_scale = 3.0;
  for (int t = 0; t < 50; ++t) {
    TrialRng rng(5100, static_cast<std::uint64_t>(t));
    const Geometry<double> truth = perturbed_geometry(nominal, draw_truth(config, rng));
    so.seed = 51000 + static_cast<std::uint64_t>(t);
    const SimulationResult sim = simulate_measurements(nominal, truth, commanded, so);
    const CalibrationResult r = calibrate(nominal, sim.measurements, co);
    REQUIRE(r.status == CalibrationStatus::ok);
    CHECK(r.chi2_consider >= 0.0);
    CHECK(r.chi2_consider <= r.chi2);
    CHECK(std::abs(r.chi2_consider - r.dof) <= 5.0 * std::sqrt(2.0 * r.dof));
  }
}

TEST_CASE("The held-out check (validate): mean d^2 is 3 and its stated standard error is its spread over machines",
          "[calibration][statistics][validate]") {
  // Machines drawn from the whole prior, calibrated from 100 poses of 2 um noise, each checked
  // on 100 other measured poses (app::validate_calibration, what `validate` and `calibrate
  // --holdout` run). The points share the machine's calibration error, so one machine's mean d^2
  // scatters far more than sd / sqrt(N): the stated standard error must be that scatter.
  const app::Config config = full_config();
  const Geometry<double>& nominal = config.model.geometry;
  const int n_fit = GENERATE(30, 100);
  INFO(n_fit << " poses fitted");
  const std::vector<Eigen::Vector3d> fit_poses = poses(config, n_fit, 61), check_poses = poses(config, 100, 62);
  CalibrationOptions co;
  co.prior_covariance = app::prior_of_config(config);
  SimulationOptions so;
  so.noise_mm = 0.002;
  const int T = 200;
  std::vector<double> means, ses;
  double inside = 0.0;
  for (int t = 0; t < T; ++t) {
    TrialRng rng(6100, static_cast<std::uint64_t>(t));
    const Geometry<double> truth = perturbed_geometry(nominal, draw_truth(config, rng));
    so.seed = 61000 + static_cast<std::uint64_t>(t);
    const SimulationResult fit = simulate_measurements(nominal, truth, fit_poses, so);
    so.seed = 62000 + static_cast<std::uint64_t>(t);
    SimulationResult check = simulate_measurements(nominal, truth, check_poses, so);
    REQUIRE(fit.status == Status::ok);
    REQUIRE(check.status == Status::ok);
    const CalibrationResult r = calibrate(nominal, fit.measurements, co);
    REQUIRE(r.status == CalibrationStatus::ok);
    const app::Config cal = app::parse_config(app::calibrated_config_yaml(config, r, "test"), "calibrated");
    // At the reference temperature, known (dT = 0 a line): the thermal input is no part of the check.
    for (ToolPointMeasurement& m : check.measurements) m.temperature_deviation_K = {};
    const app::Validation v = app::validate_calibration(cal, check.measurements, true, 0.0, std::nullopt, "test");
    REQUIRE(v.points == 100);
    means.push_back(v.mean_d2);
    ses.push_back(v.mean_d2_se);
    inside += v.inside_95 / T;
  }
  double m = 0.0, q = 0.0, se_mean = 0.0;
  for (int t = 0; t < T; ++t) m += means[static_cast<std::size_t>(t)] / T, se_mean += ses[static_cast<std::size_t>(t)] / T;
  for (double x : means) q += (x - m) * (x - m);
  const double sd = std::sqrt(q / (T - 1.0));
  INFO("mean d^2 over machines " << m << " (sd " << sd << ", its standard error " << sd / std::sqrt(T) << "); stated standard error, mean "
                                 << se_mean << "; inside the 95 % ellipsoid " << inside);
  // The calibration's stated uncertainty holds to the few percent the whole-prior protocol above
  // measures (held-out mean 3.02-3.05 there).
  CHECK(std::abs(m - 3.0) <= 0.1);
  // The stated standard error against the machines' scatter (its own sampling error over 200
  // machines is about 5 %; the inputs are rectangular, the formula Gaussian). Measured: 1.00 at
  // 30 poses, 1.03 at 100; sd / sqrt(N) alone (the shared calibration error dropped) is 0.85 of
  // the scatter at 30 poses.
  CHECK(se_mean / sd >= 0.9);
  CHECK(se_mean / sd <= 1.1);
  CHECK(std::abs(inside - 0.95) <= 0.02);
}

TEST_CASE("simulate's tracker noise has the datasheet's spread along the beam and across it", "[calibration][statistics][tracker]") {
  // The drawn noise itself (the measured point less the true one, the truth the nominal machine),
  // against the datasheet's figures computed here: along the beam u its variance is
  // s_r^2 = ((A + B d) / k)^2, across it (two directions) s_t^2 = ((C + D d) / k)^2. 2000 points:
  // sample variance within 4 standard errors (sqrt(2 / n): 0.032 along, 0.022 across, relative).
  // Independent of the model's covariance (a range and transverse swapped in it, or k applied
  // twice, moves these by factors of 2 to 9 whatever the model's own formula says).
  const app::Config config = full_config();
  const Geometry<double>& nominal = config.model.geometry;
  const std::vector<Eigen::Vector3d> commanded = poses(config, 2000, 47);
  SimulationOptions so;
  so.use_tracker = true;
  so.tracker.station = Eigen::Vector3d(-1800.0, 2200.0, 300.0);
  so.tracker.range_um = 10.0;
  so.tracker.range_um_per_m = 0.3;
  so.tracker.transverse_um = 15.0;
  so.tracker.transverse_um_per_m = 6.0;
  so.tracker.coverage_factor = 2.0;
  so.seed = 4242;
  const SimulationResult sim = simulate_measurements(nominal, nominal, commanded, so);
  REQUIRE(sim.status == Status::ok);
  double along = 0.0, across = 0.0;
  const double n = static_cast<double>(commanded.size());
  for (std::size_t k = 0; k < commanded.size(); ++k) {
    const ForwardResult<double> fk = forward_kinematics_commanded(nominal, commanded[k]);
    REQUIRE(fk.status == Status::ok);
    const Eigen::Vector3d e = sim.measurements[k].point - fk.point;
    const Eigen::Vector3d u = (fk.point - so.tracker.station).normalized();
    const double d_m = 1e-3 * (fk.point - so.tracker.station).norm();
    const double s_r = 1e-3 * (10.0 + 0.3 * d_m) / 2.0, s_t = 1e-3 * (15.0 + 6.0 * d_m) / 2.0;
    const double a = u.dot(e);
    along += a * a / (s_r * s_r) / n;
    across += (e - a * u).squaredNorm() / (s_t * s_t) / (2.0 * n);
  }
  CHECK(along == Approx(1.0).margin(4.0 * std::sqrt(2.0 / n)));
  CHECK(across == Approx(1.0).margin(4.0 * std::sqrt(1.0 / n)));
}

TEST_CASE("A laser tracker's anisotropic noise: the per-point covariance whitens it, an isotropic sigma fails", "[calibration][statistics]") {
  // A tracker about 2.9 m from the cube, a datasheet's MPEs (10 um + 0.3 um/m along the
  // beam, 15 um + 6 um/m across, k = 2): across the beam the noise is about 1.6 times that along
  // it. The truth from the whole prior; 300 measurements a trial.
  const app::Config config = full_config();
  const Geometry<double>& nominal = config.model.geometry;
  const std::vector<Eigen::Vector3d> commanded = poses(config, 300, 41);
  TrackerModel tracker;
  tracker.station = Eigen::Vector3d(2500.0, -1500.0, 400.0);
  tracker.range_um = 10.0;
  tracker.range_um_per_m = 0.3;
  tracker.transverse_um = 15.0;
  tracker.transverse_um_per_m = 6.0;
  SimulationOptions so;
  so.use_tracker = true;
  so.tracker = tracker;
  CalibrationOptions co;
  co.prior_covariance = app::prior_of_config(config);
  const int T = 200;
  double nees_sum = 0.0, chi2_sum = 0.0;
  int pass = 0, iso_pass = 0, p = 0, dof = 0;
  for (int t = 0; t < T; ++t) {
    TrialRng rng(4100, static_cast<std::uint64_t>(t));
    const ParameterVector<double> truth = draw_truth(config, rng);
    so.seed = 7000 + static_cast<std::uint64_t>(t);
    const SimulationResult sim = simulate_measurements(nominal, perturbed_geometry(nominal, truth), commanded, so);
    REQUIRE(sim.status == Status::ok);
    // The simulated covariance is the model's at the true point: along the beam s_r^2, across
    // s_t^2. Checked at the measured point, which the noise moved by ~15 um of 2.9 m: d and so
    // the MPEs differ by ~5e-6 relative there (the direction's change is of second order).
    if (t == 0) {
      const ToolPointMeasurement& m = sim.measurements[0];
      REQUIRE(m.has_covariance);
      const Eigen::Vector3d u = (m.point - tracker.station).normalized();
      const double d_m = 1e-3 * (m.point - tracker.station).norm();
      const double s_r = 1e-3 * (10.0 + 0.3 * d_m) / 2.0, s_t = 1e-3 * (15.0 + 6.0 * d_m) / 2.0;
      CHECK(u.dot(m.covariance * u) == Approx(s_r * s_r).epsilon(2e-5));
      CHECK(m.covariance.trace() == Approx(s_r * s_r + 2.0 * s_t * s_t).epsilon(2e-5));
    }
    const CalibrationResult r = calibrate(nominal, sim.measurements, co);
    REQUIRE(r.status == CalibrationStatus::ok);
    p = static_cast<int>(r.parameters.size());
    dof = r.dof;
    Eigen::VectorXd e(p);
    for (int a = 0; a < p; ++a) e[a] = truth[r.parameters[static_cast<std::size_t>(a)]] - r.theta[r.parameters[static_cast<std::size_t>(a)]];
    nees_sum += e.dot(r.machine_covariance.topLeftCorner(p, p).ldlt().solve(e));
    chi2_sum += r.chi2;
    pass += r.chi2_passed ? 1 : 0;
    // Negative control: the same data with the isotropic sigma a datasheet's range figure gives.
    std::vector<ToolPointMeasurement> iso = sim.measurements;
    for (ToolPointMeasurement& m : iso) {
      m.has_covariance = false;
      m.sigma.setConstant(1e-3 * (10.0 + 0.3e-3 * (m.point - tracker.station).norm()) / 2.0);
    }
    const CalibrationResult ri = calibrate(nominal, iso, co);
    REQUIRE(ri.status == CalibrationStatus::ok);
    iso_pass += ri.chi2_passed ? 1 : 0;
  }
  INFO(p << " identified; mean NEES " << nees_sum / T << "; mean chi2 " << chi2_sum / T << " for " << dof << " dof; passed " << pass
         << " of " << T << "; isotropic sigma passed " << iso_pass);
  CHECK(std::abs(nees_sum / T - p) <= 1.96 * std::sqrt(2.0 * p / T));
  // The left-out deviations add a little unmodelled signal to the residuals: the chi-square's
  // mean may exceed dof by a few percent of its standard deviation, not more.
  CHECK(std::abs(chi2_sum / T - dof) <= 1.96 * std::sqrt(2.0 * dof / T) + 0.1 * std::sqrt(2.0 * dof));
  CHECK(pass >= 0.90 * T);
  CHECK(iso_pass == 0);
}

TEST_CASE("Thermal expansion identified from per-line temperatures: a known coefficient recovered", "[calibration][statistics]") {
  // The shop's temperature over a range of 8 K (dT in [-3, 5] K about the reference), the true
  // machine expanding 25 % more than the config's coefficients say (kappa = 0.25: the rods at
  // 14.4e-6/K for 11.5e-6/K), every deviation of the prior drawn, 150 measurements of 2 um.
  const app::Config config = full_config();
  const Geometry<double>& nominal = config.model.geometry;
  ParameterVector<double> d_thermal = ParameterVector<double>::Zero();
  for (const Input& x : config.model.inputs)
    if (x.unit == "K") d_thermal = x.direction;
  REQUIRE(!d_thermal.isZero(0.0));
  const std::vector<Eigen::Vector3d> commanded = poses(config, 150, 51);
  const double kappa_true = 0.25;
  CalibrationOptions co;
  co.prior_covariance = app::prior_of_config(config);
  co.thermal_direction[0] = d_thermal;
  co.identify_thermal[0] = true;
  SimulationOptions so;
  so.noise_mm = 0.002;
  so.thermal_direction[0] = (1.0 + kappa_true) * d_thermal;
  const int T = 500;  // measured: mean z^2 1.090, largest |z| 3.33, the chi-square test passed in 474
  double z2_sum = 0.0, worst = 0.0;
  int fixed_pass = 0, ignored_pass = 0, pass = 0;
  for (int t = 0; t < T; ++t) {
    TrialRng rng(5100, static_cast<std::uint64_t>(t));
    const ParameterVector<double> truth = draw_truth(config, rng);
    so.temperature_deviation_K.clear();
    for (std::size_t k = 0; k < commanded.size(); ++k) so.temperature_deviation_K.push_back({-3.0 + 8.0 * rng.uniform(), 0.0, 0.0, 0.0});
    so.seed = 9000 + static_cast<std::uint64_t>(t);
    const SimulationResult sim = simulate_measurements(nominal, perturbed_geometry(nominal, truth), commanded, so);
    REQUIRE(sim.status == Status::ok);
    const CalibrationResult r = calibrate(nominal, sim.measurements, co);
    REQUIRE(r.status == CalibrationStatus::ok);
    REQUIRE(r.thermal_identified[0]);
    REQUIRE(r.thermal_scale_variance[0] > 0.0);
    const double z = (r.thermal_scale[0] - kappa_true) / std::sqrt(r.thermal_scale_variance[0]);
    z2_sum += z * z;
    worst = std::max(worst, std::abs(z));
    pass += r.chi2_passed ? 1 : 0;
    // Negative controls: the temperatures applied with the config's coefficient (kappa held at
    // 0), and the temperatures ignored: the unmodelled expansion (up to 0.25 x 5 K x 11.5e-6/K x
    // 785 mm = 11 um) fails the chi-square test.
    CalibrationOptions fixed = co;
    fixed.identify_thermal[0] = false;
    const CalibrationResult rf = calibrate(nominal, sim.measurements, fixed);
    REQUIRE(rf.status == CalibrationStatus::ok);
    fixed_pass += rf.chi2_passed ? 1 : 0;
    CalibrationOptions ignored = fixed;
    ignored.thermal_direction[0].setZero();
    const CalibrationResult ri = calibrate(nominal, sim.measurements, ignored);
    REQUIRE(ri.status == CalibrationStatus::ok);
    ignored_pass += ri.chi2_passed ? 1 : 0;
  }
  INFO("mean z^2 " << z2_sum / T << ", largest |z| " << worst << "; chi-square passed " << pass << ", with kappa held " << fixed_pass
                   << ", temperatures ignored " << ignored_pass << " of " << T);
  // (kappa - kappa_true)^2 / var ~ chi-square(1): mean 1 +- 1.96 sqrt(2 / T).
  CHECK(std::abs(z2_sum / T - 1.0) <= 1.96 * std::sqrt(2.0 / T));
  CHECK(worst <= 4.0);  // P(|z| > 4) = 6.3e-5 a trial: 3 % that one of 500 exceeds it by chance
  CHECK(pass >= 0.92 * T);  // 95 % +- 3 standard errors (1 % each)
  CHECK(fixed_pass == 0);
  CHECK(ignored_pass == 0);
}

namespace {

/// The full config with one thermal input an element instead of the shop's one, each with its
/// sensor: the rods (and their lead), the base (its joints and the central joint), the platform
/// (its joints and the tool).
app::Config elements_config() {
  std::ifstream in(std::string(TRICEPT_DATA_DIR) + "/tricept-full.yaml");
  std::stringstream ss;
  ss << in.rdbuf();
  std::string text = ss.str();
  const std::string shop = "    expansion: {rods: 11.5e-6, base: 11.5e-6, platform: 23.0e-6, tool: 11.5e-6}   # [1/K]\n";
  const std::size_t at = text.find(shop);
  REQUIRE(at != std::string::npos);
  const std::size_t begin = text.rfind("  - name: thermal.shop", at);
  REQUIRE(begin != std::string::npos);
  text.replace(begin, at + shop.size() - begin,
               "  - {name: thermal.rods, tolerance: 1.0, distribution: rectangular, expansion: {rods: 11.5e-6}}\n"
               "  - {name: thermal.base, tolerance: 1.0, distribution: rectangular, expansion: {base: 11.5e-6}}\n"
               "  - {name: thermal.platform, tolerance: 1.0, distribution: rectangular, expansion: {platform: 23.0e-6, tool: 11.5e-6}}\n");
  return app::parse_config(text, "elements.yaml");
}

}  // namespace

TEST_CASE("Thermal expansion an element: each element's kappa recovered from its own temperatures, within its stated uncertainty",
          "[calibration][statistics][temperature]") {
  // Three thermal inputs (rods, base, platform), each element's temperature drawn on its own
  // over 10 K, the true machine expanding by (1 + kappa_k) times the config's coefficients with
  // kappa = (0.2, -0.15, 0.1); every deviation of the prior drawn, 150 measurements of 2 um. The
  // rods' and the base's kappa identified (the platform's expansion applied as the config states
  // it, a known error of 0.1 of it: 0.1 x 5 K x 23e-6/K x 140 mm = 1.6 um at most, below the noise).
  const app::Config config = elements_config();
  REQUIRE(config.thermal_sensors.size() == 3);
  const Geometry<double>& nominal = config.model.geometry;
  std::array<ParameterVector<double>, kMaxThermalTerms> d = zero_thermal_directions();
  for (std::size_t k = 0; k < 3; ++k)
    for (const Input& x : config.model.inputs)
      if (x.name == config.thermal_sensors[k].name) d[k] = x.direction;
  const double kappa_true[3] = {0.2, -0.15, 0.1};
  const std::vector<Eigen::Vector3d> commanded = poses(config, 150, 61);
  CalibrationOptions co;
  co.prior_covariance = app::prior_of_config(config);
  co.thermal_direction = d;
  co.identify_thermal = {true, true, false, false};
  SimulationOptions so;
  so.noise_mm = 0.002;
  for (int k = 0; k < 3; ++k) so.thermal_direction[static_cast<std::size_t>(k)] = (1.0 + kappa_true[k]) * d[static_cast<std::size_t>(k)];
  const int T = 200;
  double z2[2] = {0.0, 0.0}, worst = 0.0;
  int pass = 0, one_kappa_pass = 0;
  for (int t = 0; t < T; ++t) {
    TrialRng rng(5400, static_cast<std::uint64_t>(t));
    const ParameterVector<double> truth = draw_truth(config, rng);
    so.temperature_deviation_K.clear();
    for (std::size_t i = 0; i < commanded.size(); ++i)
      so.temperature_deviation_K.push_back({-5.0 + 10.0 * rng.uniform(), -5.0 + 10.0 * rng.uniform(), -5.0 + 10.0 * rng.uniform(), 0.0});
    so.seed = 9400 + static_cast<std::uint64_t>(t);
    const SimulationResult sim = simulate_measurements(nominal, perturbed_geometry(nominal, truth), commanded, so);
    REQUIRE(sim.status == Status::ok);
    const CalibrationResult r = calibrate(nominal, sim.measurements, co);
    REQUIRE(r.status == CalibrationStatus::ok);
    for (int k = 0; k < 2; ++k) {
      REQUIRE(r.thermal_identified[static_cast<std::size_t>(k)]);
      const double z = (r.thermal_scale[static_cast<std::size_t>(k)] - kappa_true[k]) /
                       std::sqrt(r.thermal_scale_variance[static_cast<std::size_t>(k)]);
      z2[k] += z * z;
      worst = std::max(worst, std::abs(z));
    }
    CHECK_FALSE(r.thermal_identified[2]);
    pass += r.chi2_passed ? 1 : 0;
    // Negative control: the base's kappa alone identified, the rods' held at 0: their 20 % error
    // (up to 0.2 x 5 K x 11.5e-6/K x 760 mm = 8.7 um a rod) fails the chi-square test.
    if (t < 40) {
      CalibrationOptions one = co;
      one.identify_thermal[0] = false;
      const CalibrationResult r1 = calibrate(nominal, sim.measurements, one);
      REQUIRE(r1.status == CalibrationStatus::ok);
      one_kappa_pass += r1.chi2_passed ? 1 : 0;
    }
  }
  INFO("mean z^2: rods " << z2[0] / T << ", base " << z2[1] / T << "; largest |z| " << worst << "; chi-square passed " << pass << " of " << T
                         << "; with the rods' kappa held " << one_kappa_pass << " of 40");
  for (int k = 0; k < 2; ++k) CHECK(std::abs(z2[k] / T - 1.0) <= 3.0 * std::sqrt(2.0 / T));
  CHECK(worst <= 4.5);
  CHECK(pass >= 0.88 * T);
  CHECK(one_kappa_pass <= 2);
}

TEST_CASE("Negative controls: rank deficiency, an unmodelled error, mis-scaled sigma, outliers", "[calibration]") {
  const app::Config config = full_config();
  const Geometry<double>& nominal = config.model.geometry;
  const auto prior = app::prior_of_config(config);
  CalibrationOptions co;
  co.prior_covariance = prior;
  const std::vector<Eigen::Vector3d> commanded = poses(config, 80, 21);
  ParameterVector<double> truth = ParameterVector<double>::Zero();
  for (int i = 0; i < 3; ++i) {
    truth[parameter::base_joint(i, 2)] = 0.01 * (i + 1);
    truth[parameter::rod_scale(i)] = 1e-5 * (i - 1);
  }
  const Geometry<double> true_machine = perturbed_geometry(nominal, truth);
  SimulationOptions so;
  so.noise_mm = 0.002;
  so.seed = 5;

  SECTION("a parameter the measurements cannot see is flagged, not solved silently") {
    const SimulationResult sim = simulate_measurements(nominal, true_machine, commanded, so);
    co.parameters = {parameter::base_joint(0, 2), parameter::platform_offset};
    const CalibrationResult r = calibrate(nominal, sim.measurements, co);
    CHECK(r.status == CalibrationStatus::rank_deficient);
    REQUIRE(!r.identifiability.null_space.empty());
    CHECK(r.identifiability.null_space[0].components[0].first == parameter::platform_offset);
    CHECK(r.covariance.allFinite());
  }
  SECTION("one pose measured over and over identifies no more than 3 combinations") {
    // At one pose every one of these acts through one rod's length only: 3 combinations.
    const std::vector<Eigen::Vector3d> same(40, commanded[0]);
    const SimulationResult sim = simulate_measurements(nominal, true_machine, same, so);
    co.parameters = {parameter::base_joint(0, 2), parameter::base_joint(1, 2), parameter::base_joint(2, 2), parameter::rod_scale(0)};
    const CalibrationResult r = calibrate(nominal, sim.measurements, co);
    CHECK(r.status == CalibrationStatus::rank_deficient);
    CHECK(r.identifiability.rank == 3);
  }
  SECTION("the true model passes the chi-square test; a backlash of one rod fails it") {
    SimulationResult sim = simulate_measurements(nominal, true_machine, commanded, so);
    const CalibrationResult good = calibrate(nominal, sim.measurements, co);
    REQUIRE(good.status == CalibrationStatus::ok);
    CHECK(good.chi2_passed);
    // Backlash: rod A is 20 um longer than commanded when it arrived from below (every other pose).
    std::vector<Eigen::Vector3d> shifted = commanded;
    for (std::size_t k = 0; k < shifted.size(); k += 2) shifted[k][0] += 0.020;
    SimulationResult bl = simulate_measurements(nominal, true_machine, shifted, so);
    for (std::size_t k = 0; k < bl.measurements.size(); ++k) bl.measurements[k].commanded = commanded[k];
    const CalibrationResult bad = calibrate(nominal, bl.measurements, co);
    REQUIRE(bad.status == CalibrationStatus::ok);
    CHECK(!bad.chi2_passed);
    CHECK(bad.chi2 > bad.chi2_high);
  }
  SECTION("sigma stated at half the real noise shows as s0^2 near 4") {
    SimulationResult sim = simulate_measurements(nominal, true_machine, commanded, so);
    for (auto& m : sim.measurements) m.sigma /= 2.0;
    const CalibrationResult r = calibrate(nominal, sim.measurements, co);
    REQUIRE(r.status == CalibrationStatus::ok);
    CHECK(!r.chi2_passed);
    // s0^2 ~ 4 chi2(dof)/dof: within 4 (1 +- 3 sqrt(2 / dof)).
    CHECK(std::abs(r.s0_squared / 4.0 - 1.0) <= 3.0 * std::sqrt(2.0 / r.dof));
    // The covariance is from the stated sigmas, not scaled by s0^2: exactly a quarter of the one
    // from the true sigmas (the same points; the fit itself does not depend on a common scale).
    // (`auto` sees more above its threshold with the smaller sigma: the same deviations are asked for.)
    const SimulationResult right = simulate_measurements(nominal, true_machine, commanded, so);
    CalibrationOptions same = co;
    same.parameters = r.parameters;
    const CalibrationResult rr = calibrate(nominal, right.measurements, same);
    REQUIRE(rr.status == CalibrationStatus::ok);
    REQUIRE(rr.parameters == r.parameters);
    CHECK_THAT(r.covariance, IsNear(Eigen::MatrixXd(rr.covariance / 4.0), 1e-6 * rr.covariance.cwiseAbs().maxCoeff() / 4.0, 1e-6));
  }
  SECTION("2 % gross outliers: a robust loss lists them and the fit stays within 3 sigma") {
    const std::vector<Eigen::Vector3d> many = poses(config, 200, 22);
    SimulationOptions o2 = so;
    o2.outlier_fraction = 0.02;
    o2.seed = 9;
    const SimulationResult sim = simulate_measurements(nominal, true_machine, many, o2);
    const int outliers = static_cast<int>(std::count(sim.outlier.begin(), sim.outlier.end(), 1));
    REQUIRE(outliers >= 2);
    // K applies to the norm of the 3 normalised coordinates (chi, 3 degrees of freedom): a good
    // point exceeds 4 with probability 0.1 %, a 50-sigma outlier always.
    co.loss = CalibrationLoss::huber;
    co.loss_scale = 4.0;
    const CalibrationResult r = calibrate(nominal, sim.measurements, co);
    REQUIRE(r.status == CalibrationStatus::ok);
    int good_listed = 0;
    for (std::size_t k = 0; k < sim.outlier.size(); ++k) {
      INFO("measurement " << k);
      if (sim.outlier[k]) CHECK(r.residuals[k].down_weighted);
      good_listed += !sim.outlier[k] && r.residuals[k].down_weighted ? 1 : 0;
    }
    CHECK(good_listed <= 2);
    for (std::size_t a = 0; a < r.parameters.size(); ++a) {
      const int k = r.parameters[a];
      INFO(parameter_name(k));
      CHECK(std::abs(r.theta[k] - truth[k]) <= 3.0 * std::sqrt(r.covariance(static_cast<Eigen::Index>(a), static_cast<Eigen::Index>(a))));
    }
    // Without the loss the outliers drag the fit: the chi-square test fails.
    co.loss = CalibrationLoss::none;
    CHECK(!calibrate(nominal, sim.measurements, co).chi2_passed);
  }
  SECTION("bad input is a status with a message") {
    SimulationResult sim = simulate_measurements(nominal, true_machine, commanded, so);
    std::vector<ToolPointMeasurement> few(sim.measurements.begin(), sim.measurements.begin() + 3);
    for (int k = 0; k < 9; ++k) co.parameters.push_back(k);  // 9 unknowns, 9 residuals
    const CalibrationResult r = calibrate(nominal, few, co);
    CHECK(r.status == CalibrationStatus::invalid_input);
    CHECK(r.message.find("too few measurements") != std::string::npos);
    sim.measurements[4].point[1] = std::nan("");
    const CalibrationResult n = calibrate(nominal, sim.measurements, co);
    CHECK(n.status == CalibrationStatus::invalid_input);
    CHECK(n.message.find("measurement p5") != std::string::npos);
    sim.measurements[4].point[1] = 0.0;
    sim.measurements[6].commanded = Eigen::Vector3d(100.0, 2000.0, 100.0);
    const CalibrationResult s = calibrate(nominal, sim.measurements, co);
    CHECK(s.status == CalibrationStatus::invalid_input);  // beyond the stroke [568, 858]
    CHECK(s.message.find("rod A0 commanded to 100") != std::string::npos);
    Geometry<double> wide = nominal;  // strokes that never bind: no assembly reaches those lengths
    wide.stroke_min = 1.0;
    wide.stroke_max = 1e5;
    CHECK(calibrate(wide, sim.measurements, co).status == CalibrationStatus::no_forward_solution);
  }
}

TEST_CASE("The instrument's registration is identified with the machine", "[calibration]") {
  const app::Config config = full_config();
  const Geometry<double>& nominal = config.model.geometry;
  CalibrationOptions co;
  co.prior_covariance = app::prior_of_config(config);
  co.frame = MeasurementFrame::instrument;
  ParameterVector<double> truth = ParameterVector<double>::Zero();
  for (int i = 0; i < 3; ++i) truth[parameter::rod_scale(i)] = 1e-5 * (i - 1);
  SimulationOptions so;
  so.noise_mm = 0.002;
  so.seed = 31;
  so.frame = MeasurementFrame::instrument;
  so.registration << 0.3, -0.2, 1.1, 2500.0, -1200.0, 300.0;  // a tracker 2.8 m away, turned
  const SimulationResult sim = simulate_measurements(nominal, perturbed_geometry(nominal, truth), poses(config, 120, 32), so);
  REQUIRE(sim.status == Status::ok);
  const CalibrationResult r = calibrate(nominal, sim.measurements, co);
  REQUIRE(r.status == CalibrationStatus::ok);
  CHECK(r.chi2_passed);
  for (int k = 0; k < 6; ++k) {
    INFO("registration " << k << ": " << r.registration[k] << " vs " << so.registration[k]);
    CHECK(std::abs(r.registration[k] - so.registration[k]) <= 4.0 * std::sqrt(r.registration_covariance(k, k)));
  }
  // The registration absorbs a rigid motion of the machine: the base joints' common shift is not
  // identifiable, and rank analysis says so by name.
  bool base_left_out = false;
  for (int k : r.identifiability.not_identifiable) base_left_out = base_left_out || k < 9;
  CHECK(base_left_out);
}

TEST_CASE("The registration's stated covariance is its scatter over repeated campaigns", "[calibration][statistics][registration]") {
  // One true machine with every deviation of the prior drawn, measured in the instrument frame
  // (a tracker 2.7 m away, turned) by 60 campaigns that differ only in their noise (2 um). The
  // registration (w [rad], t [mm]: the instrument's rotation vector and its origin's translation)
  // is biased by what the machine cannot tell from a rigid motion (the base joints' common shift,
  // fixed by this truth: the same in every campaign), so its scatter about its own mean, not its
  // distance from the true registration, is what the stated covariance must give. Per block
  // (rotation, translation) the mean over its 3 components of sample variance / stated variance
  // is 1 within its sampling error (59 degrees of freedom a component: about 0.18 relative,
  // correlated components; bounds [0.6, 1.6]). The translation of the origin is dominated by the
  // lever arm of the rotation's uncertainty over the points' centroid (d(R c)/dw, |c| ~ 700 mm):
  // T Cr T^T; the transposed product T^T Cr T misses it by orders of magnitude.
  const app::Config config = full_config();
  const Geometry<double>& nominal = config.model.geometry;
  CalibrationOptions co;
  co.prior_covariance = app::prior_of_config(config);
  co.frame = MeasurementFrame::instrument;
  SimulationOptions so;
  so.noise_mm = 0.002;
  so.frame = MeasurementFrame::instrument;
  so.registration << -0.2, 0.3, 0.9, 2500.0, -800.0, 400.0;
  TrialRng rng(3600, 1);
  const Geometry<double> truth = perturbed_geometry(nominal, draw_truth(config, rng));
  const std::vector<Eigen::Vector3d> commanded = poses(config, 120, 43);
  const int trials = 60;
  std::vector<Eigen::Matrix<double, 6, 1>> estimates;
  Eigen::Matrix<double, 6, 1> stated = Eigen::Matrix<double, 6, 1>::Zero();
  for (int t = 0; t < trials; ++t) {
    so.seed = 9100 + static_cast<std::uint64_t>(t);
    const SimulationResult sim = simulate_measurements(nominal, truth, commanded, so);
    REQUIRE(sim.status == Status::ok);
    const CalibrationResult r = calibrate(nominal, sim.measurements, co);
    REQUIRE(r.status == CalibrationStatus::ok);
    estimates.push_back(r.registration);
    stated += r.registration_covariance.diagonal() / trials;
  }
  Eigen::Matrix<double, 6, 1> mean = Eigen::Matrix<double, 6, 1>::Zero();
  for (const auto& e : estimates) mean += e / trials;
  Eigen::Matrix<double, 6, 1> scatter = Eigen::Matrix<double, 6, 1>::Zero();
  for (const auto& e : estimates) scatter += (e - mean).cwiseAbs2() / (trials - 1);
  for (int block = 0; block < 2; ++block) {
    double ratio = 0.0;
    for (int k = 3 * block; k < 3 * block + 3; ++k) ratio += scatter[k] / stated[k] / 3.0;
    INFO((block == 0 ? "rotation" : "translation") << ": scatter " << scatter.segment<3>(3 * block).transpose() << ", stated "
                                                   << stated.segment<3>(3 * block).transpose());
    CHECK(ratio > 0.6);
    CHECK(ratio < 1.6);
  }
}

TEST_CASE("A D-optimal plan beats random plans of the same size", "[calibration][plan]") {
  const app::Config config = full_config();
  const auto prior = app::prior_of_config(config);
  const std::vector<Eigen::Vector3d> candidates = poses(config, 400, 41);
  PlanOptions po;
  po.poses = 20;
  for (int k = 0; k < 9; ++k) po.parameters.push_back(k);
  for (int i = 0; i < 3; ++i) po.parameters.push_back(parameter::rod_scale(i));
  for (int k : po.parameters) po.scales.push_back(std::sqrt(prior(k, k)));
  po.sigma_mm = 0.002;
  const PlanResult r = plan_measurements(config.model.geometry, candidates, po);
  REQUIRE(r.ok);
  REQUIRE(r.chosen.size() == 20);
  REQUIRE(r.random_criteria.size() == 20);
  CHECK(r.criterion > *std::max_element(r.random_criteria.begin(), r.random_criteria.end()));
  // And it is what it says: the calibration from the plan's poses has a smaller covariance
  // determinant than from a random plan's (same poses count, same noise).
  std::vector<Eigen::Vector3d> planned, random_set(candidates.begin(), candidates.begin() + 20);
  for (int c : r.chosen) planned.push_back(candidates[static_cast<std::size_t>(c)]);
  CalibrationOptions co;
  co.prior_covariance = prior;
  co.parameters = po.parameters;
  SimulationOptions so;
  so.noise_mm = 0.002;
  const auto logdet = [&](const std::vector<Eigen::Vector3d>& set) {
    const SimulationResult sim = simulate_measurements(config.model.geometry, config.model.geometry, set, so);
    const CalibrationResult cr = calibrate(config.model.geometry, sim.measurements, co);
    REQUIRE(cr.status == CalibrationStatus::ok);
    return std::log(cr.covariance.determinant());
  };
  CHECK(logdet(planned) < logdet(random_set));
  // The other criteria run and improve on the greedy start's random comparison too.
  for (PlanCriterion c : {PlanCriterion::A, PlanCriterion::E, PlanCriterion::O1, PlanCriterion::O4}) {
    po.criterion = c;
    po.max_exchanges = 20;
    const PlanResult rc = plan_measurements(config.model.geometry, candidates, po);
    REQUIRE(rc.ok);
    INFO(to_string(c));
    if (c == PlanCriterion::A)
      CHECK(rc.criterion < *std::min_element(rc.random_criteria.begin(), rc.random_criteria.end()));
    else
      CHECK(rc.criterion > *std::max_element(rc.random_criteria.begin(), rc.random_criteria.end()));
  }
}
TEST_CASE("A plan in the instrument frame predicts the calibration's covariance with the registration identified", "[calibration][plan]") {
  // The plan's information of the deviations with the registration eliminated (its Schur
  // complement) is the inverse of the covariance `calibrate --frame instrument` states on the
  // chosen poses: criterion A (trace of M^-1, in the prior's scaled units) must agree with the
  // calibration's sum of var_j / scale_j^2. Noise-free measurements of the nominal machine put
  // the solution at theta = 0, where the plan's Jacobians were taken: agreement to rounding.
  const app::Config config = full_config();
  const Geometry<double>& nominal = config.model.geometry;
  const auto prior = app::prior_of_config(config);
  const std::vector<Eigen::Vector3d> candidates = poses(config, 200, 43);
  const double sigma = 0.002;
  // The deviations identifiable in the instrument frame from all candidates (as `plan` picks them).
  Eigen::MatrixXd J(3 * candidates.size(), kParameterCount), Jr(3 * candidates.size(), 6);
  for (std::size_t c = 0; c < candidates.size(); ++c) {
    const ForwardResult<double> fk = forward_kinematics_commanded(nominal, candidates[c]);
    const PredictedPoint p = predict_tool_point(nominal, ParameterVector<double>::Zero(), candidates[c], fk.pose);
    REQUIRE(p.status == Status::ok);
    J.middleRows(static_cast<Eigen::Index>(3 * c), 3) = p.J_Q_theta / sigma;
    Jr.middleRows(static_cast<Eigen::Index>(3 * c), 3) = registration_jacobian_at_identity(p.point) / sigma;
  }
  std::vector<int> cand;
  std::vector<double> sc;
  for (int k = 0; k < kParameterCount; ++k)
    if (prior(k, k) > 0.0) {
      cand.push_back(k);
      sc.push_back(std::sqrt(prior(k, k)));
    }
  const Identifiability id = analyse_identifiability(J, Jr, cand, sc, 1e-6, 1.0);
  REQUIRE(id.identifiable.size() >= 3);
  PlanOptions po;
  po.poses = 25;
  po.criterion = PlanCriterion::A;
  po.parameters = id.identifiable;
  for (int k : po.parameters) po.scales.push_back(std::sqrt(prior(k, k)));
  po.sigma_mm = sigma;
  po.instrument = true;
  po.max_exchanges = 30;
  const PlanResult r = plan_measurements(nominal, candidates, po);
  REQUIRE(r.ok);
  CHECK(r.criterion < *std::min_element(r.random_criteria.begin(), r.random_criteria.end()));
  std::vector<Eigen::Vector3d> planned;
  for (int c : r.chosen) planned.push_back(candidates[static_cast<std::size_t>(c)]);
  SimulationOptions so;
  so.noise_mm = 1e-12;
  so.frame = MeasurementFrame::instrument;
  so.registration << 0.3, -0.2, 1.1, 2500.0, -1500.0, 400.0;
  SimulationResult sim = simulate_measurements(nominal, nominal, planned, so);
  REQUIRE(sim.status == Status::ok);
  for (auto& m : sim.measurements) m.sigma.setConstant(sigma);
  CalibrationOptions co;
  co.prior_covariance = prior;
  co.parameters = po.parameters;
  co.frame = MeasurementFrame::instrument;
  const CalibrationResult cr = calibrate(nominal, sim.measurements, co);
  REQUIRE(cr.status == CalibrationStatus::ok);
  double a = 0.0;
  for (std::size_t j = 0; j < po.parameters.size(); ++j) a += cr.covariance(static_cast<Eigen::Index>(j), static_cast<Eigen::Index>(j)) / (po.scales[j] * po.scales[j]);
  INFO("plan A " << r.criterion << ", calibration " << a);
  CHECK(a == Approx(r.criterion).epsilon(1e-6));
  // A plan of the machine frame does better (for any set of poses the machine frame knows at
  // least as much): the registration costs information.
  PlanOptions pm = po;
  pm.instrument = false;
  pm.max_exchanges = 0;
  pm.random_plans = 0;
  const PlanResult rm = plan_measurements(nominal, candidates, pm);
  REQUIRE(rm.ok);
  CHECK(rm.criterion < r.criterion);
}

TEST_CASE("The protocol's true machines have the prior's covariance", "[calibration][statistics]") {
  // draw_truth is the synthetic truth of the protocol above: its deviations must have the
  // covariance the calibration is told (D U_x D^T), or the protocol proves nothing. 20000 draws:
  // the standard error of a variance is below sqrt(2 / 20000) = 1 % of it, of a correlation 0.7 %.
  const app::Config config = full_config();
  const auto prior = app::prior_of_config(config);
  Eigen::MatrixXd C = Eigen::MatrixXd::Zero(kParameterCount, kParameterCount);
  const int T = 20000;
  for (int t = 0; t < T; ++t) {
    TrialRng rng(1, static_cast<std::uint64_t>(t));
    const ParameterVector<double> theta = draw_truth(config, rng);
    C += theta * theta.transpose();
  }
  C /= T;
  for (int a = 0; a < kParameterCount; ++a)
    for (int b = 0; b < kParameterCount; ++b) {
      const double d = std::sqrt(prior(a, a) * prior(b, b));
      INFO(parameter_name(a) << ", " << parameter_name(b));
      if (d == 0.0) {
        CHECK(C(a, b) == 0.0);
        continue;
      }
      CHECK(std::abs(C(a, b) - prior(a, b)) <= (a == b ? 0.04 : 0.03) * d);
    }
}

TEST_CASE("Instrument frame, the whole prior drawn: the covariance after a rigid registration holds on the cube's grid",
          "[calibration][statistics][registration]") {
  // A true machine with every deviation of the prior drawn, 150 measurements of 2 um in the
  // instrument frame (a tracker 2.9 m away, turned), calibrated with --params auto. On the
  // cube's 3x3x3 grid (not the measured poses) the controller commands the calibrated IK, the
  // true machine goes to its FK of those lengths; the errors, registered by Kabsch's SVD (the
  // exact rigid fit, not the first-order projection), against the registered covariance
  // `calibrate` states (its thermal input zeroed: the truth is at the reference temperature).
  // NEES with the pseudo-inverse on its rank m: mean m over the trials, the standard error from
  // the trial values. Negative control: the same errors against the unregistered covariance's
  // blocks (what the instrument frame cannot see is most of it) give a far smaller NEES.
  const app::Config config = full_config();
  CalibrationOptions co;
  co.prior_covariance = app::prior_of_config(config);
  co.frame = MeasurementFrame::instrument;
  SimulationOptions so;
  so.noise_mm = 0.002;
  so.frame = MeasurementFrame::instrument;
  so.registration << 0.1, 0.2, 1.2, 2800.0, 100.0, -300.0;
  const std::vector<Eigen::Vector3d> commanded = poses(config, 150, 41);
  const Cube cube = *config.cube;
  std::vector<Eigen::Vector3d> points;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < 3; ++k) points.push_back(cube.lower() + 0.5 * cube.side * Eigen::Vector3d(i, j, k));
  const int N = 27, T = 200;
  std::vector<double> nees(static_cast<std::size_t>(T));
  int rank0 = -1;
  double raw_sum = 0.0;
  for (int t = 0; t < T; ++t) {
    const CalibratedTrial trial = calibrated_trial(config, commanded, co, so, 3500, 7000, t);
    const Geometry<double>& true_machine = trial.truth;
    const app::Config& cal = trial.calibrated;
    Eigen::MatrixXd J(3 * N, cal.model.size());
    std::vector<Eigen::Vector3d> reached;
    for (int i = 0; i < N; ++i) {
      const InverseResult<double> ik = inverse_kinematics(cal.model.geometry, points[static_cast<std::size_t>(i)]);
      REQUIRE(ik.status == Status::ok);
      const ForwardResult<double> fk = forward_kinematics_commanded(true_machine, ik.commanded);
      REQUIRE(fk.status == Status::ok);
      reached.push_back(fk.point);
      J.middleRows(3 * i, 3) = app::model_sensitivity(cal, ik.trig, ik.pose.z, ik.rods, "grid").A;
    }
    const Eigen::MatrixXd C = J * cal.model.U_x * J.transpose();
    const Eigen::MatrixXd Creg = registered_covariance(points, C);
    const Eigen::VectorXd res = test::kabsch_residuals(points, reached);
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(Creg);
    const double top = eig.eigenvalues().maxCoeff();
    const Eigen::VectorXd z = eig.eigenvectors().transpose() * res;
    double q = 0.0;
    int rank = 0;
    for (int k = 0; k < 3 * N; ++k)
      if (eig.eigenvalues()[k] > 1e-9 * top) q += z[k] * z[k] / eig.eigenvalues()[k], ++rank;
    if (rank0 < 0) rank0 = rank;
    REQUIRE(rank == rank0);
    nees[static_cast<std::size_t>(t)] = q;
    // The negative control: each registered residual against its point's raw 3x3 block.
    for (int i = 0; i < N; ++i) {
      const Eigen::Vector3d d = res.segment<3>(3 * i);
      raw_sum += d.dot(C.block<3, 3>(3 * i, 3 * i).ldlt().solve(d)) / N;
    }
  }
  double mean = 0.0, ss = 0.0;
  for (double v : nees) mean += v / T;
  for (double v : nees) ss += (v - mean) * (v - mean);
  const double se = std::sqrt(ss / (T - 1.0) / T);
  INFO("rank " << rank0 << ", mean NEES " << mean << " (standard error " << se << "); raw per point " << raw_sum / T << " (3 if it were the right covariance)");
  CHECK(std::abs(mean - rank0) <= 3.0 * se);
  CHECK(se <= 0.05 * rank0);
  CHECK(raw_sum / T < 0.5);
}

TEST_CASE("A robust fit's covariance weighs each measurement by its loss weight rho' (IRLS), as Ceres' covariance does",
          "[calibration][robust]") {
  // Huber at K = 1: with Gaussian noise about half of the measurements (|r_k| > 1 in 3D: chi-square(3)
  // above 1, 80 %) lie in the loss' linear part with weights K / |r_k| between about 0.3 and 1, so
  // the information of rho' J^T J and of rho'^2 J^T J (rows scaled by the weight instead of its
  // square root) differ by tens of percent. Nothing considered (no prior): the calibrated machine's
  // covariance is then the identified deviations' own, which Ceres computes independently from the
  // robustified problem (its Huber correction: rows scaled by sqrt(rho'), rho'' = 0 there).
  const app::Config config = full_config();
  const Geometry<double>& nominal = config.model.geometry;
  CalibrationOptions co;
  for (int i = 0; i < kRodCount; ++i)
    co.parameters.insert(co.parameters.end(), {parameter::base_joint(i, 2), parameter::rod_offset(i), parameter::rod_scale(i)});
  std::sort(co.parameters.begin(), co.parameters.end());
  co.loss = CalibrationLoss::huber;
  co.loss_scale = 1.0;
  ParameterVector<double> truth = ParameterVector<double>::Zero();
  for (int i = 0; i < kRodCount; ++i) {
    truth[parameter::rod_offset(i)] = 0.004 * (i - 1);
    truth[parameter::rod_scale(i)] = 1e-5 * (1 - i);
    truth[parameter::base_joint(i, 2)] = 0.01 * (i == 1);
  }
  SimulationOptions so;
  so.noise_mm = 0.002;
  so.seed = 77;
  const SimulationResult sim = simulate_measurements(nominal, perturbed_geometry(nominal, truth), poses(config, 200, 78), so);
  REQUIRE(sim.status == Status::ok);
  const CalibrationResult r = calibrate(nominal, sim.measurements, co);
  REQUIRE(r.status == CalibrationStatus::ok);
  REQUIRE(r.considered.empty());
  int down = 0;
  double lightest = 1.0;
  for (const auto& m : r.residuals) {
    down += m.down_weighted;
    lightest = std::min(lightest, m.weight);
  }
  INFO(down << " of " << r.residuals.size() << " down-weighted, the lightest weight " << lightest);
  CHECK(down > 80);
  const int p = static_cast<int>(r.parameters.size());
  REQUIRE(r.machine_covariance.rows() == p);
  for (int a = 0; a < p; ++a)
    for (int b = 0; b < p; ++b) {
      INFO(calibration_parameter_name(r.parameters[static_cast<std::size_t>(a)]) << ", "
           << calibration_parameter_name(r.parameters[static_cast<std::size_t>(b)]));
      CHECK(std::abs(r.machine_covariance(a, b) - r.covariance(a, b)) <=
            1e-6 * std::sqrt(r.covariance(a, a) * r.covariance(b, b)));
    }
}

TEST_CASE("A compensated program lands on its targets within the calibration's stated uncertainty", "[calibration][compensation][statistics]") {
  // Issue 30: the controller keeps the nominal kinematics; the program's points are corrected for
  // the calibrated machine (compensate_point). A true machine with the whole prior drawn, 150
  // measurements of 2 um, calibrated; at held-out targets in the cube the true machine driven by
  // the nominal IK of the corrected points misses by what the calibrated config's U_y states
  // (squared Mahalanobis distance ~ chi-square(3), mean 3), where the uncorrected program misses
  // by the deviations themselves.
  const app::Config config = full_config();
  const Geometry<double>& nominal = config.model.geometry;
  CalibrationOptions co;
  co.prior_covariance = app::prior_of_config(config);
  SimulationOptions so;
  so.noise_mm = 0.002;
  const std::vector<Eigen::Vector3d> commanded = poses(config, 150, 51);
  const int T = 200, H = 10;
  const Cube cube = *config.cube;
  std::mt19937_64 targets(52);
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  double held_sum = 0.0, plain_sum = 0.0;
  int covered = 0;
  std::vector<double> trial_mean;
  for (int t = 0; t < T; ++t) {
    const CalibratedTrial trial = calibrated_trial(config, commanded, co, so, 5200, 9000, t);
    const Geometry<double>& true_machine = trial.truth;
    const app::Config& cal = trial.calibrated;
    double m2_trial = 0.0;
    for (int h = 0; h < H; ++h) {
      const Eigen::Vector3d Q = cube.center + cube.side * Eigen::Vector3d(u(targets), u(targets), u(targets));
      const CompensationResult c = compensate_point(nominal, cal.model.geometry, Q);
      REQUIRE(c.status == Status::ok);
      const ForwardResult<double> reached = forward_kinematics_commanded(true_machine, inverse_kinematics(nominal, c.commanded_point).commanded);
      const ForwardResult<double> plain = forward_kinematics_commanded(true_machine, inverse_kinematics(nominal, Q).commanded);
      REQUIRE(reached.status == Status::ok);
      const InverseResult<double> ik = inverse_kinematics(cal.model.geometry, Q);
      const Eigen::Matrix3d U = app::model_sensitivity(cal, ik.trig, ik.pose.z, ik.rods, "target").U_y;
      const Eigen::Vector3d e = reached.point - Q, e0 = plain.point - Q;
      const double m2 = e.dot(U.ldlt().solve(e));
      m2_trial += m2;
      held_sum += m2;
      covered += m2 <= 7.814727903251178 ? 1 : 0;
      plain_sum += e0.dot(U.ldlt().solve(e0));
    }
    trial_mean.push_back(m2_trial / H);
  }
  const double mean = held_sum / (T * H);
  double ss = 0.0;
  for (double v : trial_mean) ss += (v - mean) * (v - mean);
  const double se = std::sqrt(ss / (T - 1.0) / T);
  INFO("compensated: mean squared Mahalanobis distance " << mean << " (standard error " << se << "), covered "
                                                         << covered / double(T * H) << "; uncompensated mean " << plain_sum / (T * H));
  CHECK(std::abs(mean - 3.0) <= 3.0 * se);
  CHECK(se <= 0.2);
  CHECK(std::abs(covered / double(T * H) - 0.95) <= 0.02);
  CHECK(plain_sum / (T * H) > 100.0);  // the uncompensated program misses by far more than the stated uncertainty
}
