// --temperature (app/temperature.hpp, issue 54): the machine at a measured temperature against
// independent references: a uniform expansion is a similarity of the reference machine (the hot
// machine's commanded lengths at Q are the reference machine's joint lengths at Q / (1 + alpha
// dT)); expansions apart, the geometry of a config scaled by hand; the sensor's uncertainty in
// place of the shop's range; each refusal in one line.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>

#include <catch2/catch.hpp>

#include "support/cli_runner.hpp"
#include "app/analyses.hpp"
#include "app/budget.hpp"
#include "app/compensate.hpp"
#include "app/iso230_2.hpp"
#include "app/iso230_4.hpp"
#include "app/iso9283.hpp"
#include "app/mc.hpp"
#include "app/point.hpp"
#include "app/sweep.hpp"
#include "app/temperature.hpp"
#include "io/config.hpp"
#include "io/errors.hpp"
#include "io/output.hpp"
#include "tricept/compensation/compensate.hpp"
#include "tricept/kinematics/forward.hpp"
#include "tricept/kinematics/inverse.hpp"

using namespace tricept;
using app::format;

namespace {

/// The paper's joints as coordinates, a 100 mm tool, a thermal input and the radii's tolerances.
std::string thermal_config(double a_rods, double a_base, double a_platform, double a_tool, const std::string& extra = "") {
  return "machine:\n"
         "  base_joints: [[330, 0, 0], [-165, 285.788383248865, 0], [-165, -285.788383248865, 0]]\n"
         "  platform_joints: [[140, 0, 0], [-70, 121.243556529821, 0], [-70, -121.243556529821, 0]]\n"
         "  rod_length: [568, 858]\n"
         "  tool: [0, 0, 100]\n"
         "inputs:\n"
         "  - {name: base.radius, tolerance: 0.01, distribution: rectangular}\n"
         "  - {name: platform.radius, tolerance: 0.01, distribution: rectangular}\n"
         "  - name: thermal.shop\n"
         "    tolerance: 1.0\n"
         "    distribution: rectangular\n" +
         format("    expansion: {rods: %.17g, base: %.17g, platform: %.17g, tool: %.17g}\n", a_rods, a_base, a_platform, a_tool) +
         "    sensor_uncertainty: 0.05\n" + extra;
}

/// The same machine written out at dT from the reference: every joint, the tool and the rods'
/// lead scaled by their own (1 + alpha dT), the thermal input known to its sensor's 0.05 K.
std::string hand_config(double ar, double ab, double ap, double at, double dT) {
  const double sb = 1 + ab * dT, sp = 1 + ap * dT, st = 1 + at * dT;
  return
      "machine:\n" +
      format("  base_joints: [[%.17g, 0, 0], [%.17g, %.17g, 0], [%.17g, %.17g, 0]]\n", 330 * sb, -165 * sb, 285.788383248865 * sb,
             -165 * sb, -285.788383248865 * sb) +
      format("  platform_joints: [[%.17g, 0, 0], [%.17g, %.17g, 0], [%.17g, %.17g, 0]]\n", 140 * sp, -70 * sp, 121.243556529821 * sp,
             -70 * sp, -121.243556529821 * sp) +
      "  rod_length: [568, 858]\n" + format("  tool: [0, 0, %.17g]\n", 100 * st) +
      format("  rod_scale: [%.17g, %.17g, %.17g]\n", ar * dT, ar * dT, ar * dT) +
      "inputs:\n"
      "  - {name: base.radius, tolerance: 0.01, distribution: rectangular}\n"
      "  - {name: platform.radius, tolerance: 0.01, distribution: rectangular}\n"
      "  - name: thermal.shop\n"
      "    standard_uncertainty: 0.05\n" +
      format("    expansion: {rods: %.17g, base: %.17g, platform: %.17g, tool: %.17g}\n", ar, ab, ap, at);
}

Eigen::Vector3d vector_of(const nlohmann::ordered_json& j) { return Eigen::Vector3d(j[0].get<double>(), j[1].get<double>(), j[2].get<double>()); }

}  // namespace

TEST_CASE("Temperature at run time: a uniform expansion is a similarity, the commanded lengths the reference machine's at Q / (1 + alpha dT)",
          "[temperature]") {
  const double alpha = 11.5e-6;
  const app::Config c = app::parse_config(thermal_config(alpha, alpha, alpha, alpha), "t.yaml");
  const Eigen::Vector3d Q = GENERATE(Eigen::Vector3d(2, 0, 785), Eigen::Vector3d(60, -50, 850), Eigen::Vector3d(-70, 60, 720));
  const double T = GENERATE(12.0, 26.5, 38.0);
  app::IkOptions o;
  o.point = Q;
  o.temperature = format("%.17g", T);
  o.json = true;
  const app::Result r = app::ik(c, o);
  REQUIRE(r.exit_code == 0);
  const double s = 1.0 + alpha * (T - 20.0);
  const InverseResult<double> reference = inverse_kinematics(c.model.geometry, Eigen::Vector3d(Q / s));
  REQUIRE(reference.status == Status::ok);
  INFO("Q (" << Q.transpose() << "), T " << T);
  // The IK's own residual: 1e-12 mm; the scale's rounding another 1e-12.
  CHECK((vector_of(r.document["commanded"]) - reference.rods).cwiseAbs().maxCoeff() <= 1e-9);
  CHECK((vector_of(r.document["rods"]) - s * reference.rods).cwiseAbs().maxCoeff() <= 1e-9);
  CHECK(std::abs(r.document["pose"]["z"].get<double>() - s * reference.pose.z) <= 1e-9);
  CHECK(std::abs(r.document["pose"]["beta"].get<double>() - reference.pose.beta) <= 1e-12);
  // The shift is no rounding: micrometres.
  CHECK((vector_of(r.document["rods"]) - inverse_kinematics(c.model.geometry, Q).rods).cwiseAbs().maxCoeff() > 1e-3);
  CHECK(r.document["temperature"][0]["dT_K"].get<double>() == T - 20.0);
}

TEST_CASE("Temperature at run time: expansions apart, the machine is a config scaled by hand, U_y holds the sensor's uncertainty", "[temperature]") {
  const double ar = 11.5e-6, ab = 12e-6, ap = 23e-6, at = 11.5e-6, T = 26.0, dT = T - 20.0;
  const app::Config c = app::parse_config(thermal_config(ar, ab, ap, at), "t.yaml");
  const app::Config h = app::parse_config(hand_config(ar, ab, ap, at, dT), "hand.yaml");
  for (const Eigen::Vector3d& Q : {Eigen::Vector3d(2, 0, 785), Eigen::Vector3d(60, -50, 850)}) {
    app::PointOptions o;
    o.point = Q;
    o.temperature = "26";
    const app::PointSummary hot = app::compute(c, o);
    o.temperature.clear();
    const app::PointSummary ref = app::compute(h, o);
    const app::PointSummary shop = app::compute(c, o);
    REQUIRE(hot.commanded);
    REQUIRE(ref.commanded);
    CHECK((*hot.commanded - *ref.commanded).cwiseAbs().maxCoeff() <= 1e-9);
    CHECK((hot.rods - ref.rods).cwiseAbs().maxCoeff() <= 1e-9);
    CHECK(hot.input_covariance(2, 2) == Approx(0.05 * 0.05).epsilon(1e-15));
    // The inputs' directions stay the reference machine's (first order in alpha dT): the
    // thermal column differs by 2 alpha_max dT = 2.8e-4 of it at most.
    const double tol = 2.0 * ap * dT * ref.covariance.norm();
    CHECK((hot.covariance - ref.covariance).norm() <= tol);
    // The shop's +-1 K (u = 0.577 K) against the sensor's 0.05 K.
    CHECK(hot.ellipsoid.largest_standard_uncertainty < shop.ellipsoid.largest_standard_uncertainty);
    CHECK(hot.temperatures.size() == 1);
  }
  // sweep at the temperature: the same statement over the cube.
  app::SweepAnalysisOptions so;
  so.grid = 6;
  so.samples = 6;
  const app::Config cube_config = app::parse_config(thermal_config(ar, ab, ap, at, "workspace: {cube: {center: [2, 0, 785], side: 120}}\n"), "t.yaml");
  const app::SweepSummary rigid = app::compute(cube_config, so);
  so.temperature = "thermal.shop=26";
  const app::SweepSummary warm = app::compute(cube_config, so);
  CHECK(warm.worst_case().value < rigid.worst_case().value);
  CHECK(app::to_json(warm)["temperature"][0]["temperature_C"].get<double>() == 26.0);
}

TEST_CASE("Temperature at run time: each refusal in one line", "[temperature]") {
  const app::Config c = app::parse_config(thermal_config(11.5e-6, 11.5e-6, 23e-6, 11.5e-6), "t.yaml");
  const auto refused = [&](const app::Config& config, const std::string& text) {
    try {
      (void)app::at_temperature(config, text, "point");
    } catch (const app::UsageError& e) {
      const std::string m = e.what();
      CHECK(m.find('\n') == std::string::npos);
      CHECK(m.rfind("point: --temperature: ", 0) == 0);
      return m;
    }
    FAIL("accepted: " << text);
    return std::string();
  };
  CHECK_THAT(refused(c, "warm"), Catch::Contains("'warm'"));
  CHECK_THAT(refused(c, "nan"), Catch::Contains("'nan'"));
  CHECK_THAT(refused(c, "45"), Catch::Contains("outside its temperature_range [10, 40]"));
  CHECK_THAT(refused(c, "rods=22"), Catch::Contains("no thermal input \"thermal.rods\"") && Catch::Contains("thermal.shop"));
  CHECK_THAT(refused(c, "shop=22,thermal.shop=23"), Catch::Contains("given twice"));
  CHECK_THAT(refused(app::parse_config(app::paper_config_text(), "p.yaml"), "22"), Catch::Contains("no thermal input"));
  std::string text = thermal_config(11.5e-6, 11.5e-6, 23e-6, 11.5e-6);
  text.replace(text.find("    sensor_uncertainty: 0.05\n"), std::string("    sensor_uncertainty: 0.05\n").size(), "");
  CHECK_THAT(refused(app::parse_config(text, "t.yaml"), "22"), Catch::Contains("no sensor_uncertainty"));
  CHECK_THAT(refused(app::parse_config(thermal_config(11.5e-6, 11.5e-6, 23e-6, 11.5e-6,
                                                      "correlations:\n  - {inputs: [base.radius, thermal.shop], coefficient: 0.3}\n"),
                                       "t.yaml"),
                     "22"),
             Catch::Contains("correlated"));
  // The config's own range and reference: 30 degC is refused in [15, 25]; a reference of 22 degC
  // leaves the machine unmoved at 22.
  const app::Config ranged = app::parse_config(
      thermal_config(11.5e-6, 11.5e-6, 23e-6, 11.5e-6, "").replace(
          thermal_config(11.5e-6, 11.5e-6, 23e-6, 11.5e-6, "").find("    sensor_uncertainty"), 0,
          "    temperature_range: [15, 25]\n    reference_temperature: 22\n"),
      "t.yaml");
  CHECK_THAT(refused(ranged, "30"), Catch::Contains("[15, 25]"));
  const app::AtTemperature at22 = app::at_temperature(ranged, "22", "point");
  CHECK(at22.config.model.geometry.base_joints[0][0] == ranged.model.geometry.base_joints[0][0]);
  CHECK(at22.readings[0].reference == 22.0);
  // No --temperature: the config as it is.
  CHECK(app::at_temperature(c, "", "point").readings.empty());
  // The config's keys checked: a sensor uncertainty that is not positive.
  std::string bad = thermal_config(11.5e-6, 11.5e-6, 23e-6, 11.5e-6);
  bad.replace(bad.find("0.05"), 4, "-1");
  CHECK_THROWS_WITH(app::parse_config(bad, "t.yaml"), Catch::Contains("sensor_uncertainty"));
}

TEST_CASE("Temperature at run time: a program compensated at T lands on its targets on the machine at T, written out by hand",
          "[temperature][compensation]") {
  // The controller: the reference machine. The calibration: the same machine with rod zero
  // offsets. At 28 degC the calibrated machine is the config written out by hand (joints, tool
  // and lead scaled by their own 1 + alpha dT, the offsets kept); the controller's IK of each
  // compensated point, run through that machine's FK, lands on the target.
  const double ar = 11.5e-6, ab = 12e-6, ap = 23e-6, at = 11.5e-6, dT = 8.0;
  const std::string dir = test::scratch_path("tricept-temperature-compensate");
  std::filesystem::create_directories(dir);
  const auto write = [&](const std::string& name, const std::string& text) {
    std::ofstream(dir + "/" + name) << text;
    return dir + "/" + name;
  };
  const std::string offsets = "  rod_offset: [0.01, -0.005, 0.003]\n";
  std::string cal_text = thermal_config(ar, ab, ap, at);
  cal_text.insert(cal_text.find("inputs:"), offsets);
  const std::string ctl = write("ctl.yaml", thermal_config(ar, ab, ap, at)), cal = write("cal.yaml", cal_text);
  const double sb = 1 + ab * dT, sp = 1 + ap * dT, st = 1 + at * dT;
  const app::Config hand = app::parse_config(
      "machine:\n" +
          format("  base_joints: [[%.17g, 0, 0], [%.17g, %.17g, 0], [%.17g, %.17g, 0]]\n", 330 * sb, -165 * sb, 285.788383248865 * sb,
                 -165 * sb, -285.788383248865 * sb) +
          format("  platform_joints: [[%.17g, 0, 0], [%.17g, %.17g, 0], [%.17g, %.17g, 0]]\n", 140 * sp, -70 * sp,
                 121.243556529821 * sp, -70 * sp, -121.243556529821 * sp) +
          "  rod_length: [568, 858]\n" + format("  tool: [0, 0, %.17g]\n", 100 * st) +
          format("  rod_scale: [%.17g, %.17g, %.17g]\n", ar * dT, ar * dT, ar * dT) + offsets +
          "inputs:\n  - {name: base.radius, tolerance: 0.01, distribution: rectangular}\n",
      "hand.yaml");
  std::string csv = "x,y,z\n";
  std::vector<Eigen::Vector3d> targets;
  for (int k = 0; k < 8; ++k) {
    targets.emplace_back(-40.0 + 11.0 * k, 25.0 - 7.0 * k, 760.0 + 9.0 * k);
    csv += format("%.6f,%.6f,%.6f\n", targets.back()[0], targets.back()[1], targets.back()[2]);
  }
  const std::string program = write("prog.csv", csv);
  app::CompensateOptions o;
  o.program = program;
  o.calibration = cal;
  o.controller = ctl;
  o.out = dir + "/prog-28.csv";
  o.temperature = "28";
  const app::CompensateSummary s = app::compute(o);
  REQUIRE(s.temperatures.size() == 1);
  o.out = dir + "/prog-20.csv";
  o.temperature.clear();
  (void)app::compute(o);
  const app::Config controller = app::load_config_file(ctl);
  const auto landed = [&](const std::string& file) {
    std::ifstream in(file);
    std::string line;
    std::getline(in, line);
    double worst = 0.0;
    for (const Eigen::Vector3d& Q : targets) {
      REQUIRE(std::getline(in, line));
      Eigen::Vector3d Qc;
      REQUIRE(std::sscanf(line.c_str(), "%lf,%lf,%lf", &Qc[0], &Qc[1], &Qc[2]) == 3);
      const InverseResult<double> ik = inverse_kinematics(controller.model.geometry, Qc);
      REQUIRE(ik.status == Status::ok);
      const ForwardResult<double> fk = forward_kinematics_commanded(hand.model.geometry, ik.commanded);
      REQUIRE(fk.status == Status::ok);
      worst = std::max(worst, (fk.point - Q).norm());
    }
    return worst;
  };
  const double at_28 = landed(dir + "/prog-28.csv"), at_20 = landed(dir + "/prog-20.csv");
  INFO("compensated at 28 degC: lands within " << at_28 << " mm; compensated at the reference: " << at_20 << " mm");
  CHECK(at_28 <= 1.5e-6);  // the written 6 decimals
  CHECK(at_20 > 0.03);     // the expansion: 8 K x 11.5e-6 x ~700 mm
  std::filesystem::remove_all(dir);
}

TEST_CASE("Temperature at run time: mc's GUM and budget's variances at T are point's at T, and the Monte Carlo agrees", "[temperature]") {
  const app::Config c = app::parse_config(thermal_config(11.5e-6, 12e-6, 23e-6, 11.5e-6), "t.yaml");
  const Eigen::Vector3d Q(40, -30, 800);
  app::PointOptions po;
  po.point = Q;
  po.temperature = "27";
  const app::PointSummary p = app::compute(c, po);
  app::McOptions mo;
  mo.point = Q;
  mo.trials = 200000;
  mo.threads = 2;
  mo.temperature = "27";
  const app::McSummary m = app::compute(c, mo);
  REQUIRE(m.points.size() == 1);
  CHECK(m.temperatures.size() == 1);
  CHECK((m.points[0].U_y - p.covariance).norm() <= 1e-15 * p.covariance.norm());
  // The estimate is Q itself and the sample covariance U_y's within its standard error (2e5
  // trials: sqrt(2 / N) = 0.3 % of each variance; 5 of them), the inputs drawn as at 27 degC.
  for (int i = 0; i < 3; ++i) CHECK(m.points[0].mc.covariance(i, i) == Approx(p.covariance(i, i)).epsilon(5 * std::sqrt(2.0 / 2e5)));
  app::BudgetOptions bo;
  bo.point = Q;
  bo.temperature = "27";
  const app::BudgetSummary b = app::compute(c, bo);
  REQUIRE(b.at_point);
  for (int i = 0; i < 3; ++i) CHECK(b.at_point->budget.variance[i] == Approx(p.covariance(i, i)).epsilon(1e-12));
  CHECK(b.temperatures.size() == 1);
  // Against the shop's range the thermal input's share falls.
  bo.temperature.clear();
  const app::BudgetSummary shop = app::compute(c, bo);
  CHECK(b.at_point->budget.share(2, 2) < shop.at_point->budget.share(2, 2));
}

TEST_CASE("Temperature at run time: the acceptance tests predicted at T are the machine written out at T, the sensor's u in place of the shop's",
          "[temperature][iso230][iso9283]") {
  const double ar = 11.5e-6, ab = 12e-6, ap = 23e-6, at = 11.5e-6, T = 26.0;
  const app::Config c = app::parse_config(thermal_config(ar, ab, ap, at), "t.yaml");
  const app::Config h = app::parse_config(hand_config(ar, ab, ap, at, T - 20.0), "hand.yaml");
  // The same seeds draw the same machines (the thermal input normal with u = 0.05 K in both); the
  // inputs' directions differ by 2 alpha_max dT = 2.8e-4 relative (first order), the figures alike.
  app::Iso230Options o;
  o.through = Eigen::Vector3d(2, 0, 785);
  o.length = 100;
  o.machines = 300;
  o.temperature = "26";
  const app::Iso230Summary hot = app::compute(c, o);
  o.temperature.clear();
  const app::Iso230Summary ref = app::compute(h, o);
  const app::Iso230Summary shop = app::compute(c, o);
  REQUIRE(hot.predicted);
  for (const auto& [name, a, b] : {std::tuple{"E", hot.predicted->prediction.E, ref.predicted->prediction.E},
                                   std::tuple{"M", hot.predicted->prediction.M, ref.predicted->prediction.M}}) {
    INFO(name << ": at 26 degC " << a.median << ", written out " << b.median);
    CHECK(std::abs(a.median - b.median) <= 3e-4 * b.median + 1e-9);
    CHECK(std::abs(a.p95 - b.p95) <= 3e-4 * b.p95 + 1e-9);
  }
  CHECK(hot.temperatures.size() == 1);
  CHECK_THAT(app::to_text(hot), Catch::Contains("at the measured temperature: thermal.shop 26 degC"));
  // The shop's +-1 K spreads E wider than the sensor's 0.05 K.
  CHECK(shop.predicted->prediction.E.p95 > hot.predicted->prediction.E.p95);
  // ISO 9283 and ISO 230-4 likewise.
  app::Iso9283Options n;
  n.cube = "config";
  n.machines = 200;
  n.temperature = "26";
  const app::Config cc = app::parse_config(thermal_config(ar, ab, ap, at, "workspace: {cube: {center: [2, 0, 785], side: 120}}\n"), "t.yaml");
  const app::Config hc = app::parse_config(hand_config(ar, ab, ap, at, T - 20.0) + "workspace: {cube: {center: [2, 0, 785], side: 120}}\n", "h.yaml");
  const app::Iso9283Summary n_hot = app::compute(cc, n);
  n.temperature.clear();
  const app::Iso9283Summary n_ref = app::compute(hc, n);
  for (std::size_t k = 0; k < kIsoPoses; ++k)
    CHECK(std::abs(n_hot.prediction.AP_P[k].median - n_ref.prediction.AP_P[k].median) <= 3e-4 * n_ref.prediction.AP_P[k].median);
  app::Iso230_4Options b;
  b.cube = "config";
  b.machines = 100;
  b.points = 90;
  b.temperature = "26";
  const app::Iso230_4Summary b_hot = app::compute(cc, b);
  b.temperature.clear();
  const app::Iso230_4Summary b_ref = app::compute(hc, b);
  CHECK(std::abs(b_hot.predicted->prediction.G_b.median - b_ref.predicted->prediction.G_b.median) <= 3e-4 * b_ref.predicted->prediction.G_b.median);
  CHECK(std::abs(b_hot.predicted->prediction.F_max.median - b_ref.predicted->prediction.F_max.median) <=
        3e-4 * std::abs(b_ref.predicted->prediction.F_max.median) + 1e-9);
}

TEST_CASE("Temperature at run time: a table per temperature, interpolated linearly in T, gives the exact correction at T within its printed error",
          "[temperature][compensation][table]") {
  // The controller: the reference machine; the calibration: rod offsets. Tables at 18, 22 and 26
  // degC: each block is --temperature T's table to the byte; read as a controller would
  // (trilinear in space, linear in T), at random points and temperatures, they give the exact
  // correction of the machine at that T within the printed error; a single table at 22 degC is
  // off by the expansion.
  const double ar = 11.5e-6, ab = 12e-6, ap = 23e-6, at = 11.5e-6;
  const std::string dir = test::scratch_path("tricept-temperature-tables");
  std::filesystem::create_directories(dir);
  const auto write = [&](const std::string& name, const std::string& text) {
    std::ofstream(dir + "/" + name) << text;
    return dir + "/" + name;
  };
  const std::string cube = "workspace:\n  cube: {center: [0, 0, 785], side: 150}\n";
  std::string cal_text = thermal_config(ar, ab, ap, at, cube);
  cal_text.insert(cal_text.find("inputs:"), "  rod_offset: [0.01, -0.005, 0.003]\n");
  const std::string ctl = write("ctl.yaml", thermal_config(ar, ab, ap, at, cube)), cal = write("cal.yaml", cal_text);
  const std::string tables = dir + "/tables.csv";
  const test::Run r = test::run("compensate --calibration " + cal + " --controller " + ctl + " --table " + tables +
                                " --temperatures 18,22,26 --step 50 --json");
  INFO(r.err);
  REQUIRE(r.code == 0);
  const auto doc = nlohmann::json::parse(r.out);
  const double printed = doc["interpolation_error_mm"].get<double>();
  CHECK(doc["temperatures_C"].size() == 3);
  CHECK(printed == std::max(doc["spatial_interpolation_error_mm"].get<double>(), doc["temperature_interpolation_error_mm"].get<double>()));
  const int n = doc["nodes_per_side"].get<int>();
  REQUIRE(n == 4);
  // Each temperature's block is --temperature T's table, row for row.
  std::vector<std::string> rows;
  {
    std::istringstream in(test::slurp(tables));
    for (std::string line; std::getline(in, line);)
      if (!line.empty() && line[0] != '#' && line[0] != 'T') rows.push_back(line);
  }
  REQUIRE(rows.size() == 3u * n * n * n);
  const double temps[3] = {18, 22, 26};
  for (int b = 0; b < 3; ++b) {
    const std::string one = dir + "/one.csv";
    REQUIRE(test::run("compensate --calibration " + cal + " --controller " + ctl + " --table " + one + " --temperature " +
                      format("%g", temps[b]) + " --step 50").code == 0);
    std::istringstream in(test::slurp(one));
    std::size_t k = static_cast<std::size_t>(b) * n * n * n;
    int same = 0;
    for (std::string line; std::getline(in, line);)
      if (!line.empty() && line[0] != '#' && line[0] != 'x') same += rows[k++] == format("%g,", temps[b]) + line;
    CHECK(same == n * n * n);
  }
  // Read as a controller would: T, x, y, z, dx, dy, dz; T slowest, then z, y, x.
  std::vector<Eigen::Vector3d> d;
  for (const std::string& line : rows) {
    double v[7];
    REQUIRE(std::sscanf(line.c_str(), "%lf,%lf,%lf,%lf,%lf,%lf,%lf", &v[0], &v[1], &v[2], &v[3], &v[4], &v[5], &v[6]) == 7);
    d.emplace_back(v[4], v[5], v[6]);
  }
  const app::Config calibrated = app::load_config_file(cal), controller = app::load_config_file(ctl);
  const Eigen::Vector3d lower(-75, -75, 710);
  const double h = 50.0;
  const auto table_at = [&](int b, const Eigen::Vector3d& Q) {
    const Eigen::Vector3d s = (Q - lower) / h;
    int c[3];
    double f[3];
    for (int a = 0; a < 3; ++a) {
      c[a] = std::min(n - 2, static_cast<int>(std::floor(s[a])));
      f[a] = s[a] - c[a];
    }
    Eigen::Vector3d out = Eigen::Vector3d::Zero();
    for (int corner = 0; corner < 8; ++corner) {
      const int di = corner & 1, dj = (corner >> 1) & 1, dk = (corner >> 2) & 1;
      out += (di ? f[0] : 1 - f[0]) * (dj ? f[1] : 1 - f[1]) * (dk ? f[2] : 1 - f[2]) *
             d[static_cast<std::size_t>(b * n * n * n + ((c[2] + dk) * n + c[1] + dj) * n + c[0] + di)];
    }
    return out;
  };
  std::mt19937_64 rng(54);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  double worst = 0.0, single = 0.0;
  for (int t = 0; t < 300; ++t) {
    const Eigen::Vector3d Q = lower + 150.0 * Eigen::Vector3d(u(rng), u(rng), u(rng));
    const double T = 18.0 + 8.0 * u(rng);
    const int b = T < 22.0 ? 0 : 1;
    const double w = (T - temps[b]) / 4.0;
    const Eigen::Vector3d interpolated = (1 - w) * table_at(b, Q) + w * table_at(b + 1, Q);
    const Geometry<double> hot = app::at_temperature(calibrated, format("%.17g", T), "test").config.model.geometry;
    const CompensationResult exact = compensate_point(controller.model.geometry, hot, Q);
    REQUIRE(exact.status == Status::ok);
    worst = std::max(worst, (interpolated - (exact.commanded_point - Q)).norm());
    single = std::max(single, (table_at(1, Q) - (exact.commanded_point - Q)).norm());
  }
  INFO("printed " << printed << " mm; at random points and temperatures " << worst << " mm; the 22 degC table alone " << single << " mm");
  CHECK(worst <= printed + 2e-9);  // the 9 decimals
  CHECK(single > 100.0 * printed);  // the temperature matters: 4 K of expansion
  // Refused: one temperature, not increasing, with --temperature, without --table, out of range.
  const std::string base = "compensate --calibration " + cal + " --controller " + ctl + " --table " + dir + "/x.csv --step 50";
  for (const std::string& bad : {std::string(" --temperatures 22"), std::string(" --temperatures 22,20"),
                                 std::string(" --temperatures 18,22 --temperature 20"), std::string(" --temperatures 18,45")}) {
    const test::Run b = test::run(base + bad);
    INFO(bad << ": " << b.err);
    CHECK(b.code == 2);
    CHECK(std::count(b.err.begin(), b.err.end(), '\n') == 1);
  }
  CHECK(test::run("compensate " + write("p.csv", "x,y,z\n0,0,785\n") + " --calibration " + cal + " --controller " + ctl + " -o " + dir +
                  "/p-out.csv --temperatures 18,22").code == 2);
  std::filesystem::remove_all(dir);
}
