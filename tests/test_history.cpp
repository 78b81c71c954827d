// The machine's history (issue 57, docs/history.md): the change test between two calibrations
// and the drift rates against synthetic machines whose every deviation is drawn from the prior,
// the next calibration's date against an independent computation, and the database through the
// command line (add, list, show, remove, export, trend; refusals).
#include <algorithm>
#include <cmath>
#include <fstream>
#include <random>

#include <boost/math/special_functions/gamma.hpp>
#include <catch2/catch.hpp>

#include "app/history.hpp"
#include "app/model.hpp"
#include "app/point.hpp"
#include "io/calibrated_config.hpp"
#include "io/config.hpp"
#include "support/cli_runner.hpp"
#include "tricept/calibration.hpp"
#include "tricept/kinematics.hpp"
#include "tricept/uncertainty/random.hpp"

using namespace tricept;
using test::Run;

namespace {

app::Config history_config() { return app::load_config_file(std::string(TRICEPT_DATA_DIR) + "/tricept-full.yaml"); }

/// A true machine with every geometric input of the config drawn (correlated ones jointly).
ParameterVector<double> drawn_truth(const app::Config& c, TrialRng& rng) {
  const ErrorModel& m = c.model;
  Eigen::VectorXd x = Eigen::VectorXd::Zero(m.size());
  for (int j = 0; j < m.size(); ++j) {
    if (m.inputs[static_cast<std::size_t>(j)].unit == "K") continue;
    const InputDistribution& d = c.distributions[static_cast<std::size_t>(j)];
    x[j] = draw(rng, d.distribution, d.scale);
  }
  return m.directions() * x;
}

/// One campaign as the history stores it: the truth measured at `n` poses of the cube (poses
/// and noise from `seed`), calibrated as `calibrate` does by default, the calibrated config
/// written and added as a record (record_of_file), read back as the trend reads it.
app::CalibrationEntry campaign(const app::Config& config, const ParameterVector<double>& truth, int n, std::uint64_t seed, long long id,
                               const std::string& date, double noise = 0.002) {
  const Geometry<double>& nominal = config.model.geometry;
  SimulationOptions so;
  so.noise_mm = noise;
  so.seed = seed;
  const std::vector<Eigen::Vector3d> commanded = app::commanded_in_cube(config, n, seed, "test");
  const SimulationResult sim = simulate_measurements(nominal, perturbed_geometry(nominal, truth), commanded, so);
  REQUIRE(sim.status == Status::ok);
  CalibrationOptions co;
  co.prior_covariance = app::prior_of_config(config);
  const CalibrationResult r = calibrate(nominal, sim.measurements, co);
  REQUIRE(r.status == CalibrationStatus::ok);
  const std::string path = test::write_temp("campaign-" + std::to_string(seed) + ".yaml", app::calibrated_config_yaml(config, r, "test"));
  app::HistoryRecord rec = app::record_of_file(path, "M", date);
  rec.id = id;
  std::vector<app::CalibrationEntry> e = app::calibrations_of({rec});
  REQUIRE(e.size() == 1);
  return e[0];
}

/// The Kolmogorov-Smirnov distance of a sample from the uniform distribution on [0, 1].
double ks_uniform(std::vector<double> p) {
  std::sort(p.begin(), p.end());
  const double n = static_cast<double>(p.size());
  double d = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) d = std::max({d, (static_cast<double>(i) + 1) / n - p[i], p[i] - static_cast<double>(i) / n});
  return d;
}

/// The calibration as if the considered deviations moved nothing it identified (K = 0).
app::CalibrationEntry without_K(app::CalibrationEntry e) {
  const Eigen::Index p = static_cast<Eigen::Index>(e.identified.size()), q = static_cast<Eigen::Index>(e.considered.size());
  e.machine_covariance.block(0, p, p, q).setZero();
  e.machine_covariance.block(p, 0, q, p).setZero();
  return e;
}

enum class Covariance { fit_alone, machine };

/// The change test's p-value with another covariance of the difference: F_a + F_b (the
/// considered deviations assumed to cancel exactly), or the machines' Sigma_11,a + Sigma_11,b.
double p_with(const app::CalibrationEntry& a, const app::CalibrationEntry& b, Covariance which) {
  const Eigen::VectorXd d = b.values - a.values;
  const Eigen::Index p = d.size();
  const Eigen::MatrixXd C = which == Covariance::fit_alone ? Eigen::MatrixXd(a.fit_covariance + b.fit_covariance)
                                                           : Eigen::MatrixXd(a.machine_covariance.topLeftCorner(p, p) + b.machine_covariance.topLeftCorner(p, p));
  return boost::math::gamma_q(0.5 * static_cast<double>(p), 0.5 * d.dot(C.ldlt().solve(d)));
}

}  // namespace

TEST_CASE("history: the change test's p-values are uniform on an unchanged machine, and an 80 um rod offset is seen", "[history][statistics]") {
  // Each trial: a machine with every deviation of the prior drawn, calibrated twice from
  // different poses (different plans: different K), then once more with rod A's offset moved by
  // 80 um (a re-homing error). The test's covariance F_a + F_b + dK P dK^T: without the dK term
  // (the considered deviations assumed to cancel exactly) the p-values are too small, which the
  // second check shows; with the machines' covariances (Sigma_11, the consider analysis' whole
  // uncertainty) they crowd near 1 and a change hides.
  const app::Config config = history_config();
  const int T = 150;
  std::vector<double> p, p_naive;
  int moved_seen = 0, moved_led_by_rod_a = 0, any_flagged = 0;
  double moved_p_max = 0.0;
  for (int t = 0; t < T; ++t) {
    TrialRng rng(5700, static_cast<std::uint64_t>(t));
    const ParameterVector<double> truth = drawn_truth(config, rng);
    const app::CalibrationEntry a = campaign(config, truth, 120, 10000 + 3 * static_cast<std::uint64_t>(t), 1, "2026-01-01");
    const app::CalibrationEntry b = campaign(config, truth, 120, 10001 + 3 * static_cast<std::uint64_t>(t), 2, "2026-02-01");
    const app::ChangeTest c = app::change_between(a, b, 0.01);
    any_flagged += std::any_of(c.deviations.begin(), c.deviations.end(), [](const app::DeviationChange& x) { return x.significant; }) ? 1 : 0;
    INFO("identified " << a.identified.size() << " and " << b.identified.size() << ", considered " << a.considered.size() << " and " << b.considered.size());
    REQUIRE(c.comparable);
    CHECK(c.dof == static_cast<int>(c.deviations.size()));
    p.push_back(c.p_value);
    // The same difference against F_a + F_b alone.
    if (a.identified == b.identified) p_naive.push_back(p_with(a, b, Covariance::machine));
    if (t < 30) {
      ParameterVector<double> moved = truth;
      moved[parameter::rod_offset(0)] += 0.080;
      const app::CalibrationEntry m = campaign(config, moved, 120, 10002 + 3 * static_cast<std::uint64_t>(t), 3, "2026-03-01");
      const app::ChangeTest cm = app::change_between(b, m, 0.01);
      moved_p_max = std::max(moved_p_max, cm.p_value);
      moved_seen += cm.significant ? 1 : 0;
      const std::string& lead = cm.deviations.front().name;
      moved_led_by_rod_a += lead == "base.A.z" || lead == "rod.A.scale" ? 1 : 0;
    }
  }
  const double ks = ks_uniform(p), ks_machine = ks_uniform(p_naive);
  const double below5 = static_cast<double>(std::count_if(p.begin(), p.end(), [](double x) { return x < 0.05; })) / T;
  double mean_machine = 0.0;
  for (double x : p_naive) mean_machine += x / static_cast<double>(p_naive.size());
  INFO("KS distance " << ks << " (with the machine covariances " << ks_machine << ", their mean p " << mean_machine << "), share below 0.05: "
                      << below5 << ", moved: largest p " << moved_p_max);
  // 1.36 / sqrt(150) = 0.111: the KS test's 5 % critical value.
  CHECK(ks < 0.111);
  CHECK(below5 < 0.10);
  CHECK(ks_machine > 0.111);  // the machines' covariances count the considered deviations twice: p crowds near 1
  CHECK(mean_machine > 0.6);
  CHECK(moved_seen == 30);
  CHECK(moved_led_by_rod_a == 30);
  // Each deviation's own flag at alpha / p (Bonferroni): on the unchanged machine at most about
  // alpha = 1 % of the pairs have any deviation flagged (1.5 of 150 expected; 12 tests at alpha
  // each would flag about 10 %).
  INFO("pairs with a deviation flagged: " << any_flagged << " of " << T);
  CHECK(any_flagged <= 5);
}

TEST_CASE("history: where the considered deviations' prior is wide, the two fits' different K count", "[history][statistics]") {
  // The platform's joints, the central joint and rod, the tool and the rod offsets given ten
  // times the full config's tolerances: what the calibration leaves out is then large, and two
  // plans absorb it differently (K_a != K_b). The test with dK P dK^T keeps its level; with the
  // fit covariances alone an unchanged machine looks changed.
  const app::Config base = history_config();
  std::vector<app::ToleranceChange> wide;
  for (const Input& x : base.model.inputs)
    if (x.name.rfind("platform.", 0) == 0 || x.name.rfind("central_", 0) == 0 || x.name.rfind("tool.", 0) == 0 || x.name.find(".offset") != std::string::npos)
      wide.push_back({x.name, 10.0 * base.input_tolerances[static_cast<std::size_t>(&x - base.model.inputs.data())].tolerance});
  const app::Config config = app::with_tolerances(base, wide);
  const int T = 150;
  std::vector<double> p, p_fit;
  for (int t = 0; t < T; ++t) {
    TrialRng rng(5701, static_cast<std::uint64_t>(t));
    const ParameterVector<double> truth = drawn_truth(config, rng);
    const app::CalibrationEntry a = campaign(config, truth, 40, 20000 + 2 * static_cast<std::uint64_t>(t), 1, "2026-01-01", 0.0005);
    const app::CalibrationEntry b = campaign(config, truth, 300, 20001 + 2 * static_cast<std::uint64_t>(t), 2, "2026-02-01", 0.0005);
    p.push_back(app::change_between(a, b, 0.01).p_value);
    p_fit.push_back(app::change_between(without_K(a), without_K(b), 0.01).p_value);
  }
  const double ks = ks_uniform(p), ks_fit = ks_uniform(p_fit);
  INFO("KS distance " << ks << ", with F_a + F_b alone " << ks_fit << " over " << p_fit.size());
  CHECK(ks < 0.111);
  CHECK(ks_fit > 0.111);
}

TEST_CASE("history: the drift rates of a linearly drifting machine are within their stated uncertainty", "[history][statistics]") {
  // Each trial: a machine with every deviation drawn, calibrated five times over four months
  // (120 poses of 2 um each, a plan each) while base.B.z drifts by 60 um/year and rod.C.scale by
  // 1e-5/year; the GLS rates' errors over their standard uncertainties must be N(0, 1), and the
  // lines' chi-square its degrees of freedom on average.
  const app::Config config = history_config();
  const std::vector<std::pair<std::string, int>> dates = {{"2026-01-05", 0}, {"2026-02-04", 30}, {"2026-03-07", 61}, {"2026-04-06", 91}, {"2026-05-07", 122}};
  const double rate_z = 0.060, rate_s = 1e-5;  // per year
  const int T = 40;
  std::vector<double> z;
  double chi2_sum = 0.0, dof_sum = 0.0;
  int drift_seen = 0, date_covered = 0;
  for (int t = 0; t < T; ++t) {
    TrialRng rng(5702, static_cast<std::uint64_t>(t));
    const ParameterVector<double> truth = drawn_truth(config, rng);
    std::vector<app::CalibrationEntry> cal;
    for (std::size_t k = 0; k < dates.size(); ++k) {
      ParameterVector<double> now = truth;
      const double years = dates[k].second / 365.25;
      now[parameter::base_joint(1, 2)] += rate_z * years;
      now[parameter::rod_scale(2)] += rate_s * years;
      cal.push_back(campaign(config, now, 120, 30000 + 10 * static_cast<std::uint64_t>(t) + k, static_cast<long long>(k + 1), dates[k].first));
    }
    const app::DriftFit f = app::drift_fit(cal);
    REQUIRE(f.computed);
    // The next calibration for a spec at twice today's figure: the date with the true rates (no
    // uncertainty) inside the 95 % interval of the date with the fitted ones.
    const app::Config latest = app::load_config_file(test::scratch_path("campaign-" + std::to_string(30000 + 10 * t + 4) + ".yaml"));
    app::DriftFit truth_drift = f;
    truth_drift.rate.setZero();
    truth_drift.rate_covariance.setZero();
    for (std::size_t i = 0; i < f.names.size(); ++i)
      truth_drift.rate[static_cast<Eigen::Index>(i)] = f.names[i] == "base.B.z" ? rate_z : f.names[i] == "rod.C.scale" ? rate_s : 0.0;
    const double spec_um = 2.0 * app::next_calibration(latest, f, 1.0).figure_now_um;
    const app::NextCalibration fitted = app::next_calibration(latest, f, spec_um), true_date = app::next_calibration(latest, truth_drift, spec_um);
    REQUIRE(fitted.computed);
    REQUIRE(true_date.computed);
    if (!true_date.date.empty() && !fitted.low.empty() && true_date.date >= fitted.low && (fitted.high.empty() || true_date.date <= fitted.high))
      ++date_covered;
    CHECK(f.last_days == Approx(app::days_of_date("2026-05-07", "test")));
    chi2_sum += f.chi2;
    dof_sum += f.dof;
    for (std::size_t i = 0; i < f.names.size(); ++i) {
      const auto k = static_cast<Eigen::Index>(i);
      const double truth_rate = f.names[i] == "base.B.z" ? rate_z : f.names[i] == "rod.C.scale" ? rate_s : 0.0;
      const double u = std::sqrt(f.rate_covariance(k, k));
      z.push_back((f.rate[k] - truth_rate) / u);
      if (f.names[i] == "base.B.z" && f.rate[k] / u > 3.0) ++drift_seen;
    }
  }
  double m = 0.0, q = 0.0;
  for (double x : z) m += x / static_cast<double>(z.size());
  for (double x : z) q += (x - m) * (x - m) / static_cast<double>(z.size() - 1);
  INFO("rates' z: mean " << m << ", sd " << std::sqrt(q) << " over " << z.size() << "; lines' chi2 " << chi2_sum << " for " << dof_sum
                         << " dof; base.B.z's drift beyond 3 u in " << drift_seen << " of " << T << "; the true date inside the 95 % interval in "
                         << date_covered << " of " << T);
  // Over ~480 z (12 a trial, correlated within one): the mean's standard error is about 0.05 to
  // 0.15; the sd within 20 %.
  CHECK(std::abs(m) < 0.3);
  CHECK(std::sqrt(q) > 0.8);
  CHECK(std::sqrt(q) < 1.2);
  CHECK(chi2_sum / dof_sum == Approx(1.0).margin(0.15));
  CHECK(drift_seen >= T / 2);
  // 95 % intervals: 38 of 40 expected; at least 34 (binomial: below 34 has probability 0.3 %).
  CHECK(date_covered >= 34);
}

TEST_CASE("history: the next calibration's date is where an independent figure reaches the spec", "[history]") {
  // The latest calibration's config and a drift of base.B.z (50 um/year, u 5 um/year) and of
  // rod.C.scale (1e-5/year): at the date found, the largest sqrt(lambda_max) over the cube's 15
  // points of U_y (point's analysis) + tau^2 J (b b^T + U_b) J^T, J by central differences of
  // the exact forward kinematics at the commanded lengths, is the spec.
  const app::Config config = history_config();
  TrialRng rng(5703, 0);
  const app::CalibrationEntry e = campaign(config, drawn_truth(config, rng), 200, 40000, 1, "2026-05-07");
  const std::string path = test::scratch_path("campaign-40000.yaml");
  const app::Config latest = app::load_config_file(path);
  app::DriftFit drift;
  drift.computed = true;
  drift.names = e.identified;
  drift.last_days = e.days;
  const Eigen::Index p = static_cast<Eigen::Index>(e.identified.size());
  drift.rate = Eigen::VectorXd::Zero(p);
  drift.rate_covariance = Eigen::MatrixXd::Identity(p, p) * 1e-14;
  const auto at = [&](const std::string& n) { return static_cast<Eigen::Index>(std::find(e.identified.begin(), e.identified.end(), n) - e.identified.begin()); };
  REQUIRE(at("base.B.z") < p);
  REQUIRE(at("rod.C.scale") < p);
  drift.rate[at("base.B.z")] = 0.050;
  drift.rate_covariance(at("base.B.z"), at("base.B.z")) = 0.005 * 0.005;
  drift.rate[at("rod.C.scale")] = 1e-5;
  drift.rate_covariance(at("rod.C.scale"), at("rod.C.scale")) = 1e-12;
  const app::NextCalibration now = app::next_calibration(latest, drift, 1.0);  // 1 um: out already
  REQUIRE(now.computed);
  CHECK(now.outside_now);
  const double spec_um = 2.0 * now.figure_now_um;
  const app::NextCalibration n = app::next_calibration(latest, drift, spec_um);
  REQUIRE(n.computed);
  REQUIRE_FALSE(n.outside_now);
  REQUIRE(n.years > 0.0);
  double worst = 0.0, worst_now = 0.0;
  for (const auto& [label, Q] : app::cube_points(*latest.cube)) {
    app::PointOptions po;
    po.point = Q;
    const app::PointSummary ps = app::compute(latest, po);
    const Geometry<double>& g = latest.model.geometry;
    const InverseResult<double> ik = inverse_kinematics(g, Q);
    REQUIRE(ik.status == Status::ok);
    Eigen::MatrixXd J(3, p);
    for (Eigen::Index k = 0; k < p; ++k) {
      int theta_k = -1;
      for (int j = 0; j < kParameterCount; ++j)
        if (parameter_name(j) == e.identified[static_cast<std::size_t>(k)]) theta_k = j;
      const double h = e.identified[static_cast<std::size_t>(k)].find("scale") != std::string::npos ? 1e-7 : 1e-4;
      ParameterVector<double> d = ParameterVector<double>::Zero();
      d[theta_k] = h;
      const ForwardResult<double> plus = forward_kinematics_commanded(perturbed_geometry(g, d), ik.commanded);
      const ForwardResult<double> minus = forward_kinematics_commanded(perturbed_geometry(g, Eigen::Matrix<double, kParameterCount, 1>(-d)), ik.commanded);
      REQUIRE(plus.status == Status::ok);
      REQUIRE(minus.status == Status::ok);
      J.col(k) = (plus.point - minus.point) / (2.0 * h);
    }
    const Eigen::MatrixXd E = drift.rate * drift.rate.transpose() + drift.rate_covariance;
    const Eigen::Matrix3d M = ps.covariance + n.years * n.years * J * E * J.transpose();
    worst = std::max(worst, std::sqrt(Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(M).eigenvalues()[2]));
    worst_now = std::max(worst_now, std::sqrt(Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(ps.covariance).eigenvalues()[2]));
  }
  INFO("crossing after " << n.years << " years: " << n.date << " (" << n.low << " to " << n.high << ")");
  CHECK(worst_now * 1e3 == Approx(n.figure_now_um).epsilon(1e-9));
  // The bisection ends within a minute after the crossing: the figure there is the spec, or
  // above it by at most its relative growth over that minute, (1 min / tau) d ln f / d ln tau
  // <= 1 min / tau (f grows at most as tau). J by central differences: about 1e-8 relative.
  const double minute = 1.0 / (365.25 * 1440.0);
  CHECK(worst * 1e3 >= spec_um * (1.0 - 1e-8));
  CHECK(worst * 1e3 <= spec_um * (1.0 + minute / n.years + 1e-8));
  CHECK(n.date == app::date_of_days(e.days + n.years * 365.25));
  CHECK(n.low <= n.date);
  CHECK(n.date <= n.high);
}

TEST_CASE("history through the command line: add, list, show, remove, export, trend, and what it refuses", "[history][cli]") {
  const std::string data = TRICEPT_DATA_DIR;
  static int pass = 0;  // Catch runs the case once a section: a database of its own each time
  const std::string db = test::scratch_path("cli-history-" + std::to_string(++pass) + ".sqlite");
  const std::string moved = test::write_temp("moved-truth.yaml", [&] {
    std::string t = test::slurp(data + "/tricept-full-deviated.yaml");
    const std::string from = "rod_offset: [0.004, -0.003, 0.005]";
    REQUIRE(t.find(from) != std::string::npos);
    return t.replace(t.find(from), from.size(), "rod_offset: [0.084, -0.003, 0.005]");
  }());
  // Three campaigns of the deviated machine, then one with rod A's offset moved by 80 um.
  for (int k = 1; k <= 4; ++k) {
    const std::string meas = test::scratch_path("h" + std::to_string(k) + ".csv"), cal = test::scratch_path("h" + std::to_string(k) + ".yaml");
    const std::string truth = k == 4 ? moved : data + "/tricept-full-deviated.yaml";
    REQUIRE(test::run("simulate -c " + data + "/tricept-full.yaml --truth " + truth + " --poses 200 --noise 0.002 --seed " + std::to_string(20 + k) +
                      " --out " + meas).code == 0);
    // --force: the moved machine's fit is refused (base.A.z beyond the prior's 5 sd) but is what the machine is.
    REQUIRE(test::run("calibrate " + meas + " -c " + data + "/tricept-full.yaml --force --out " + cal).code == 0);
    const Run add = test::run("history add " + cal + " --machine M1 --date 2026-0" + std::to_string(k) + "-01 --db " + db);
    INFO(add.err);
    REQUIRE(add.code == 0);
    CHECK(add.out.find("record " + std::to_string(k) + ": calibration of machine M1") != std::string::npos);
    CHECK((add.err.find("made " + db) != std::string::npos) == (k == 1));  // said on the first write only
  }
  // An evaluated ISO 9283 test of the same machine.
  const std::string cycles = test::scratch_path("h-iso.csv");
  REQUIRE(test::run("simulate -c " + data + "/tricept-full.yaml --truth " + data + "/tricept-full-deviated.yaml --iso9283 --seed 5 --out " + cycles).code == 0);
  const Run iso = test::run("iso9283 -c " + data + "/tricept-full.yaml --evaluate " + cycles + " --machines 200 --json");
  const std::string iso_json = test::write_temp("h-iso.json", iso.out);
  REQUIRE(test::run("history add " + iso_json + " --machine M1 --date 2026-04-02 --db " + db).code == 0);

  SECTION("trend: the unchanged pairs pass, the moved one is flagged and led by rod A's deviations") {
    const Run t = test::run("history trend --machine M1 --json --db " + db + " --spec-um 30");
    REQUIRE(t.code == 0);
    const nlohmann::json j = nlohmann::json::parse(t.out)["trend"];
    REQUIRE(j["changes"].size() == 3);
    CHECK_FALSE(j["changes"][0]["significant"].get<bool>());
    CHECK_FALSE(j["changes"][1]["significant"].get<bool>());
    CHECK(j["changes"][2]["significant"].get<bool>());
    CHECK(j["changes"][2]["p_value"].get<double>() < 1e-10);
    const std::string lead = j["changes"][2]["deviations"][0]["name"];
    CHECK((lead == "base.A.z" || lead == "rod.A.scale"));
    CHECK(t.err.find("changed between records 3 and 4") != std::string::npos);
    // A step, not a drift: the four do not lie on lines, and one calibration since the step is too few.
    CHECK_FALSE(j["drift"]["computed"].get<bool>());
    CHECK(j["drift"]["since_record"] == 4);
    CHECK(j["drift"]["reason"].get<std::string>().find("since the change between records 3 and 4") != std::string::npos);
    CHECK_FALSE(j["next_calibration"]["computed"].get<bool>());
    CHECK(j["deviations"]["base.A.z"].size() == 4);
    const nlohmann::json na =
        nlohmann::json::parse(test::run("history trend --machine M1 --json --db " + db + " --spec-ap-um 100").out)["trend"]["next_acceptance"];
    CHECK_FALSE(na["computed"].get<bool>());
    CHECK(na["evaluations"] == 1);
    CHECK(na["reason"] == "fewer than two evaluations on different dates");
    bool iso_figure = false;
    for (const auto& f : j["figures"]) iso_figure = iso_figure || (f["kind"] == "iso9283" && f["points"].size() == 1);
    CHECK(iso_figure);
  }
  SECTION("report --history: the trend's section, its plots") {
    const std::string page = test::scratch_path("history-report.html");
    const Run r = test::run("report -c " + data + "/tricept-full.yaml --mc-trials 1000 --out " + page + " --history " + db + " --machine M1");
    INFO(r.err);
    REQUIRE(r.code == 0);
    const std::string html = test::slurp(page);
    CHECK(html.find("4 calibrations of machine M1 from 2026-01-01T00:00 to 2026-04-01T00:00") != std::string::npos);
    CHECK(html.find("1 of the 3 changes between consecutive calibrations significant") != std::string::npos);
    CHECK(html.find("<span class=\"fail\">changed</span>") != std::string::npos);
    // The moved deviation's plot: its title in the SVG.
    const std::string lead = nlohmann::json::parse(test::run("history trend --machine M1 --json --db " + db).out)["trend"]["changes"][2]["deviations"][0]["name"];
    CHECK(html.find("<title>" + lead + "</title>") != std::string::npos);
    const Run no_machine = test::run("report -c " + data + "/tricept-full.yaml --out " + page + " --history " + db);
    CHECK(no_machine.code == 2);
    CHECK(no_machine.err.find("give --machine") != std::string::npos);
  }
  SECTION("list, show, remove (kept), export") {
    const Run l = test::run("history list --db " + db);
    REQUIRE(l.code == 0);
    CHECK(l.out.find("iso9283") != std::string::npos);
    REQUIRE(test::run("history remove 4 --db " + db).code == 0);
    const Run again = test::run("history remove 4 --db " + db);
    CHECK(again.code == 2);
    CHECK(again.err.find("removed already") != std::string::npos);
    const nlohmann::json shown = nlohmann::json::parse(test::run("history show 4 --json --db " + db).out)["record"];
    CHECK(shown["removed"].is_string());
    CHECK(shown["payload"]["identified"].size() >= 10);
    const nlohmann::json t = nlohmann::json::parse(test::run("history trend --machine M1 --json --db " + db).out)["trend"];
    CHECK(t["changes"].size() == 2);  // record 4 left out
    CHECK(t["drift"]["computed"].get<bool>());
    CHECK(t["drift"]["since_record"].is_null());
    CHECK(t["drift"]["records"].size() == 3);
    CHECK(test::run("history list --db " + db).out.find("(removed") == std::string::npos);
    CHECK(test::run("history list --removed --db " + db).out.find("(removed") != std::string::npos);
    const Run csv = test::run("history export --machine M1 --db " + db);
    REQUIRE(csv.code == 0);
    CHECK(csv.out.rfind("record,machine,date,kind,removed,source,sha256,quantity,name,role,value,standard_uncertainty,text\n", 0) == 0);
    CHECK(csv.out.find(",deviation,base.A.z,identified,") != std::string::npos);
    const Run js = test::run("history export --machine M1 --format json --db " + db);
    CHECK(nlohmann::json::parse(js.out)["records"].size() == 4);  // the removed one is not exported without --removed
  }
  SECTION("refusals: one line, exit 2, the database untouched") {
    const std::string before = test::slurp(db);
    const auto refused = [&](const std::string& args, const std::string& words) {
      const Run r = test::run(args);
      INFO(args << "\n" << r.err);
      CHECK(r.code == 2);
      CHECK(r.err.find(words) != std::string::npos);
      CHECK(std::count(r.err.begin(), r.err.end(), '\n') == 1);
    };
    refused("history add " + test::scratch_path("h1.yaml") + " --machine M1 --db " + db, "stored already, as record 1");
    refused("history add " + test::scratch_path("h1.csv") + " --machine M1 --db " + db, "neither a calibrated config nor");
    refused("history add " + test::scratch_path("h2.yaml") + " --machine M1 --date 2026-02-30 --db " + db, "is no such day");
    refused("history add " + test::scratch_path("h2.yaml") + " --db " + db, "--machine");
    const Run cal_json = test::run("calibrate " + test::scratch_path("h1.csv") + " -c " + data + "/tricept-full.yaml --json");
    refused("history add " + test::write_temp("h-cal.json", cal_json.out) + " --machine M1 --db " + db, "calibrate's --json");
    const Run predicted = test::run("iso9283 -c " + data + "/tricept-full.yaml --machines 200 --json");
    refused("history add " + test::write_temp("h-pred.json", predicted.out) + " --machine M1 --db " + db, "prediction, not a measured test");
    refused("history add " + test::write_temp("h1-copy.yaml", test::slurp(test::scratch_path("h1.yaml"))) + " --machine M2 --db " + db,
            "stored already, as record 1");  // the same bytes under another name and machine
    refused("history show 99 --db " + db, "no record 99");
    refused("history trend --db " + db, "--machine");
    refused("history list --db " + test::scratch_path("none.sqlite"), "no such file");
    CHECK_FALSE(std::filesystem::exists(test::scratch_path("none.sqlite")));
    const std::string garbage = "this is not a database, and must stay as it is\n";
    const std::string bad = test::write_temp("bad.sqlite", garbage);
    refused("history add " + test::scratch_path("h2.yaml") + " --machine M1 --date 2026-02-01 --db " + bad, "not a history database (left as it is)");
    refused("history list --db " + bad, "not a history database");
    CHECK(test::slurp(bad) == garbage);
    CHECK(test::slurp(db) == before);
  }
}

TEST_CASE("history: the date an acceptance figure reaches its spec, by weighted least squares over the tests", "[history][statistics]") {
  SECTION("exact values on a line: the date where the line meets the spec") {
    std::vector<app::FigurePoint> pts;
    for (int k = 0; k < 4; ++k) pts.push_back({20000.0 + 100.0 * k, 0.030 + 0.010 * (100.0 * k - 300.0) / 365.25, 0.001});
    const app::FigureCrossing c = app::figure_crossing(pts, 0.050, "AP_P");
    REQUIRE(c.computed);
    CHECK(c.current == Approx(0.030).margin(1e-12));
    CHECK(c.rate == Approx(0.010).epsilon(1e-10));
    CHECK(c.birge == 1.0);  // no scatter beyond the uncertainties
    CHECK(c.date == app::date_of_days(20300.0 + 2.0 * 365.25));
    CHECK(c.low <= c.date);
    CHECK(c.date <= c.high);
    CHECK_FALSE(c.outside_now);
    CHECK(app::figure_crossing(pts, 0.020, "AP_P").outside_now);  // the last value is beyond it
    std::vector<app::FigurePoint> falling = pts;
    for (app::FigurePoint& p : falling) p.value = 0.060 - p.value;
    CHECK(app::figure_crossing(falling, 0.050, "AP_P").date.empty());  // not rising: no date
    CHECK_FALSE(app::figure_crossing({pts[0]}, 0.05, "AP_P").computed);
  }
  SECTION("noisy tests: the true date inside the 95 % interval about 95 % of the time") {
    // Six tests over a year, each with u = 2 um, of a machine whose AP_P grows by 10 um/year
    // from 30 um; spec 50 um (two years after the last test).
    std::mt19937_64 rng(5704);
    std::normal_distribution<double> z;
    const int T = 400;
    int covered = 0;
    for (int t = 0; t < T; ++t) {
      std::vector<app::FigurePoint> pts;
      for (int k = 0; k < 6; ++k) {
        const double years = (73.0 * k - 365.0) / 365.25;
        pts.push_back({20000.0 + 73.0 * k, 0.030 + 0.010 * years + 0.002 * z(rng), 0.002});
      }
      const app::FigureCrossing c = app::figure_crossing(pts, 0.050, "AP_P");
      REQUIRE(c.computed);
      const std::string truth = app::date_of_days(20365.0 + 365.25 * (0.050 - 0.030) / 0.010);
      if (!c.low.empty() && truth >= c.low && (c.high.empty() || truth <= c.high)) ++covered;
    }
    INFO("covered " << covered << " of " << T);
    // 95 % expected (the Birge ratio, at least 1, only widens it): 380; binomial sd 4.4.
    CHECK(covered >= 366);
    CHECK(covered <= 396);
  }
  SECTION("tests that scatter three times their stated uncertainty: the Birge ratio keeps the interval's coverage") {
    // The machine varies between tests by 6 um while each test states u = 2 um: the interval
    // from the stated u alone would be a third as wide and cover far less than 95 %.
    std::mt19937_64 rng(5706);
    std::normal_distribution<double> z;
    const int T = 400;
    int covered = 0;
    double birge = 0.0;
    for (int t = 0; t < T; ++t) {
      std::vector<app::FigurePoint> pts;
      for (int k = 0; k < 8; ++k) {
        const double years = (52.0 * k - 364.0) / 365.25;
        pts.push_back({20000.0 + 52.0 * k, 0.030 + 0.010 * years + 0.006 * z(rng), 0.002});
      }
      const app::FigureCrossing c = app::figure_crossing(pts, 0.050, "AP_P");
      REQUIRE(c.computed);
      birge += c.birge / T;
      const std::string truth = app::date_of_days(20364.0 + 365.25 * (0.050 - 0.030) / 0.010);
      if (!c.low.empty() && truth >= c.low && (c.high.empty() || truth <= c.high)) ++covered;
    }
    INFO("covered " << covered << " of " << T << ", mean Birge ratio " << birge);
    CHECK(birge == Approx(3.0).epsilon(0.15));
    // With 6 degrees of freedom the scaled interval is a little narrow (a t quantile would widen
    // it): 367 of 400 measured (92 %).
    CHECK(covered >= 340);
  }
}

TEST_CASE("history: a steady drift is fitted over all calibrations, though each step between them is a significant change", "[history][statistics]") {
  // base.B.z drifts by 600 um/year (50 um a month): each consecutive pair is a significant
  // change, yet a straight line explains the five, so the drift is not cut at the last change.
  const app::Config config = history_config();
  TrialRng rng(5705, 0);
  const ParameterVector<double> truth = drawn_truth(config, rng);
  std::vector<app::HistoryRecord> records;
  for (int k = 0; k < 5; ++k) {
    ParameterVector<double> now = truth;
    now[parameter::base_joint(1, 2)] += 0.600 * (30.0 * k) / 365.25;
    const std::string date = app::date_of_days(20400.0 + 30.0 * k);
    (void)campaign(config, now, 200, 50000 + static_cast<std::uint64_t>(k), k + 1, date);
    app::HistoryRecord r = app::record_of_file(test::scratch_path("campaign-" + std::to_string(50000 + k) + ".yaml"), "M", date);
    r.id = k + 1;
    records.push_back(std::move(r));
  }
  const app::HistoryTrend t = app::trend_of("M", records, 0.01, 0.0);
  REQUIRE(t.changes.size() == 4);
  for (const app::ChangeTest& c : t.changes) CHECK(c.significant);
  REQUIRE(t.drift.computed);
  CHECK(t.drift_since == 0);
  CHECK(t.drift.records.size() == 5);
  CHECK(t.drift.p_value >= 0.01);
  const auto k = static_cast<Eigen::Index>(std::find(t.drift.names.begin(), t.drift.names.end(), "base.B.z") - t.drift.names.begin());
  REQUIRE(k < static_cast<Eigen::Index>(t.drift.names.size()));
  CHECK(std::abs(t.drift.rate[k] - 0.600) < 3.0 * std::sqrt(t.drift.rate_covariance(k, k)));
}
