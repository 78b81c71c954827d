// tricept-unc simulate, calibrate and plan as a user runs them: the calibrated config in every
// command, the JSON, and bad input (one line, the documented exit code, no output file).
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <algorithm>
#include <fstream>
#include <sstream>
#include <iterator>
#include <string>
#include <utility>
#include <vector>

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include <Eigen/Eigenvalues>
#include <Eigen/SVD>

#include "io/output.hpp"
#include "io/config.hpp"
#include "support/cli_runner.hpp"
#include "tricept/autodiff/full_sensitivity.hpp"
#include "tricept/kinematics/forward.hpp"
#include "tricept/kinematics/inverse.hpp"
#include "tricept/uncertainty/registration.hpp"
#include "tricept/compensation.hpp"

using Catch::Matchers::Contains;
using namespace tricept::test;

namespace {

const std::string kFull = std::string(TRICEPT_DATA_DIR) + "/tricept-full.yaml";

/// The full config's machine with known deviations, a moved central joint and a rod calibration.
std::string truth_config() { return std::string(TRICEPT_DATA_DIR) + "/tricept-full-deviated.yaml"; }

bool exists(const std::string& p) { return std::filesystem::exists(p); }

}  // namespace

TEST_CASE("simulate, calibrate --out, then every command takes the calibrated config", "[cli][calibration]") {
  const std::string truth = truth_config();
  const std::string meas = write_temp("meas.csv", "");
  std::filesystem::remove(meas);
  const Run sim = run("simulate --config " + kFull + " --truth " + truth + " --poses 150 --noise 0.002 --seed 4 --out " + meas);
  REQUIRE(sim.code == 0);
  CHECK_THAT(slurp(meas), Contains("id,A0,A1,A-1,x,y,z,sigma"));
  const std::string cal = write_temp("cal.yaml", "");
  std::filesystem::remove(cal);
  const Run c = run("calibrate " + meas + " --config " + kFull + " --json --out " + cal);
  REQUIRE(c.code == 0);
  const auto j = nlohmann::json::parse(c.out);
  CHECK(j["status"] == "ok");
  CHECK(j["fit"]["chi2_passed"] == true);
  CHECK(j["parameters"].size() >= 9);
  CHECK(j["identifiability"]["not_identifiable"].size() >= 2);
  CHECK(j["fit"]["dof"] == 3 * 150 - static_cast<int>(j["parameters"].size()));
  REQUIRE(exists(cal));
  // ik gives the commanded lengths beside the joint-to-joint ones, and fk of them returns the point.
  const Run ik = run("ik 2 0 785 --json --config " + cal);
  REQUIRE(ik.code == 0);
  const auto ji = nlohmann::json::parse(ik.out);
  REQUIRE(ji.contains("commanded"));
  const Run fk = run("fk " + ji["commanded"][0].dump() + " " + ji["commanded"][1].dump() + " " + ji["commanded"][2].dump() +
                     " --json --config " + cal);
  REQUIRE(fk.code == 0);
  const auto jf = nlohmann::json::parse(fk.out);
  for (int k = 0; k < 3; ++k) CHECK(std::abs(jf["point"][k].get<double>() - ji["point"][k].get<double>()) < 1e-9);
  for (const char* cmd : {"point 2 0 785", "sweep --grid 8 --samples 8", "budget 2 0 785", "mc 2 0 785 --trials 2000",
                          "cube --check"}) {  // certify of a full model: issue 18
    INFO(cmd);
    const Run r = run(std::string(cmd) + " --config " + cal);
    CHECK(r.code == 0);
    CHECK(r.err.empty());
  }
  // The budget of a calibrated machine (its deviations strongly correlated): the terms' shares
  // are non-negative and add up to 100 % (issue 51: per-input shares of 33,381 %), the raw
  // per-input terms beside them.
  const auto bud = nlohmann::json::parse(run("budget 2 0 785 --json --config " + cal).out);
  REQUIRE(bud.contains("terms_method"));
  double raw_max = 0.0;
  for (const auto& c : bud["budget"]) {
    double sum = 0.0;
    for (const auto& t : c["terms"]) {
      CHECK(t["share"].get<double>() >= 0.0);
      sum += t["share"].get<double>();
    }
    CHECK(sum == Approx(1.0).epsilon(1e-9));
    for (const auto& r : c["inputs"]) raw_max = std::max(raw_max, r["share"].get<double>());
  }
  CHECK(raw_max > 1.0);  // what the raw per-input terms of correlated inputs look like
  const auto cube_bud = nlohmann::json::parse(run("budget --cube --grid 3 --json --config " + cal).out);
  for (const auto& c : cube_bud["budget"])
    for (const auto& t : c["terms"]) {
      CHECK(t["share_min"].get<double>() >= 0.0);
      CHECK(t["share_max"].get<double>() <= 1.0 + 1e-12);
    }
  // The calibrated machine's uncertainty is below the nominal one's where the calibration replaced inputs.
  const auto before = nlohmann::json::parse(run("point 2 0 785 --json --config " + kFull).out);
  const auto after = nlohmann::json::parse(run("point 2 0 785 --json --config " + cal).out);
  CHECK(after["largest_standard_uncertainty"].get<double>() < before["largest_standard_uncertainty"].get<double>());
  // calibrate's own before and after at the cube's centre are what `point` states on the two configs.
  const auto centre = j["uncertainty_at_cube_centre"];
  const auto point_before = nlohmann::json::parse(run("point 2 0 785 --json --config " + kFull).out);
  CHECK(centre["point_mm"] == nlohmann::json::array({2.0, 0.0, 785.0}));
  CHECK(centre["before"]["largest_standard_uncertainty_mm"].get<double>() ==
        Approx(point_before["largest_standard_uncertainty"].get<double>()).epsilon(1e-12));
  CHECK(centre["after"]["largest_standard_uncertainty_mm"].get<double>() ==
        Approx(after["largest_standard_uncertainty"].get<double>()).epsilon(1e-12));
  for (int k = 0; k < 3; ++k)
    CHECK(centre["after"]["standard_uncertainty_mm"][k].get<double>() == Approx(after["standard_uncertainty"][k].get<double>()).epsilon(1e-12));
  // The calibrated machine's covariance holds the identified and the considered deviations: the
  // config lists each of them once, and a considered deviation keeps its prior (platform.A.z:
  // rectangular 0.010 mm, u = 0.010 / sqrt(3)).
  const std::size_t identified = j["parameters"].size(), considered = j["considered"].size();
  CHECK(considered >= 10);
  CHECK(j["machine_covariance"]["parameters"].size() == identified + considered);
  CHECK(j["machine_covariance"]["matrix"].size() == identified + considered);
  bool seen = false;
  for (const auto& c : j["considered"])
    if (c["name"] == "platform.A.z") {
      seen = true;
      CHECK(c["standard_uncertainty"].get<double>() == Approx(0.010 / std::sqrt(3.0)).epsilon(1e-12));
    }
  CHECK(seen);
  // The fit alone is smaller than what the calibrated machine states for each identified one.
  for (const auto& q : j["parameters"]) CHECK(q["standard_uncertainty_fit"].get<double>() <= q["standard_uncertainty"].get<double>() * (1 + 1e-12));
  const std::string text = slurp(cal);
  CHECK_THAT(text, Contains("  - {name: platform.A.z, standard_uncertainty: "));
  CHECK_THAT(text, Contains("{name: thermal.shop, tolerance: 1, distribution: rectangular, expansion:"));
}

TEST_CASE("calibrate in the instrument frame with an instrument model, a robust loss and the prior", "[cli][calibration]") {
  const std::string truth = truth_config();
  const Run sim = run("simulate --config " + kFull + " --truth " + truth +
                      " --poses 120 --noise 0.002 --outliers 0.03 --seed 8 --frame instrument --registration 0.1,0.2,-0.3,1500,200,-100");
  REQUIRE(sim.code == 0);
  // Drop the sigma column: the instrument model gives it (2 um + 0 um/m).
  std::string csv;
  std::istringstream in(sim.out);
  for (std::string line; std::getline(in, line);) csv += line.substr(0, line.rfind(',')) + "\n";
  const std::string meas = write_temp("meas-instrument.csv", csv);
  const Run c = run("calibrate " + meas + " --config " + kFull + " --frame instrument --instrument 2,0 --loss huber:4 --prior --json");
  REQUIRE(c.code == 0);
  const auto j = nlohmann::json::parse(c.out);
  CHECK(j["fit"]["chi2_passed"] == true);
  CHECK(j["down_weighted"].size() >= 2);
  // A tracker's 15 um against deviations of a few um: nothing is known better than the prior,
  // which calibrate says (exit 4) instead of fitting noise.
  const Run sim15 = run("simulate --config " + kFull + " --truth " + truth + " --poses 120 --noise 0.015 --seed 8");
  const Run c15 = run("calibrate " + write_temp("meas15.csv", sim15.out) + " --config " + kFull + " --frame instrument");
  CHECK(c15.code == 4);
  CHECK_THAT(c15.err, Contains("no deviation better than its prior"));
  // The truth's rigid-motion-like deviations (central joint, base joints: up to 15 um) go into
  // the registration, so it is recovered to that size here (to 4 sigma where the truth has no
  // such deviation: test_calibration.cpp).
  for (int k = 0; k < 3; ++k) {
    const double want_t[3] = {1500, 200, -100}, want_w[3] = {0.1, 0.2, -0.3};
    CHECK(std::abs(j["registration"]["translation_mm"][k].get<double>() - want_t[k]) <= 0.05);
    CHECK(std::abs(j["registration"]["rotation_vector_rad"][k].get<double>() - want_w[k]) <= 1e-4);
  }
}

TEST_CASE("plan: chosen poses better than random, and simulate --plan uses them", "[cli][calibration][plan]") {
  const std::string plan = write_temp("plan.csv", "");
  std::filesystem::remove(plan);
  const Run p = run("plan --config " + kFull + " --poses 30 --candidates 300 --json --out " + plan);
  REQUIRE(p.code == 0);
  const auto j = nlohmann::json::parse(p.out);
  CHECK(j["value"].get<double>() > j["random"]["best"].get<double>());
  REQUIRE(exists(plan));
  const Run s = run("simulate --config " + kFull + " --truth " + kFull + " --plan " + plan);
  REQUIRE(s.code == 0);
  CHECK(std::count(s.out.begin(), s.out.end(), '\n') == 32);  // comment, header, 30 poses
  const Run g = run("plan --config " + kFull + " --poses 20 --candidates 100 --criterion G --random-plans 5");
  CHECK(g.code == 0);
  CHECK_THAT(g.out, Contains("smaller is better"));
}

const std::string kCovHeader = "id,A0,A1,A-1,x,y,z,sxx,sxy,sxz,syy,syz,szz\n";
const std::string kNoSigma = "id,A0,A1,A-1,x,y,z\np1,710.0,711.3,711.3,2.0,0.0,785.0\n";
constexpr const char* kTracker = "--tracker 2500,-1500,400 --tracker-range 10,0.3 --tracker-transverse 15,6";

/// Simulate's tracker CSV (id,A0,A1,A-1,x,y,z,sxx..szz) without its comments and covariance
/// columns: what a tracker's export without uncertainties looks like.
std::string without_covariance_columns(const std::string& csv) {
  std::string out;
  for (std::size_t pos = 0; pos < csv.size();) {
    const std::size_t end = csv.find('\n', pos);
    const std::string line = csv.substr(pos, end - pos);
    pos = end + 1;
    if (line.rfind('#', 0) == 0) continue;
    std::size_t cut = 0;
    for (int commas = 0; commas < 7 && cut != std::string::npos; ++commas) cut = line.find(',', cut + 1);
    out += line.substr(0, cut) + "\n";
  }
  return out;
}

TEST_CASE("A tracker: simulate draws from its model, calibrate reads the covariance columns or the model alike", "[cli][calibration]") {
  const std::string tr = std::string(" ") + kTracker;
  const Run sim = run("simulate --config " + kFull + " --truth " + truth_config() + " --poses 120 --seed 9" + tr);
  REQUIRE(sim.code == 0);
  CHECK_THAT(sim.out, Contains("id,A0,A1,A-1,x,y,z,sxx,sxy,sxz,syy,syz,szz\n"));
  CHECK_THAT(sim.out, Contains("tracker at (2500, -1500, 400) mm, MPE range 10 um + 0.3 um/m, transverse 15 um + 6 um/m, k = 2"));
  const auto with_columns = nlohmann::json::parse(run("calibrate " + write_temp("tr.csv", sim.out) + " --config " + kFull + " --json").out);
  // The same points without the columns, their covariance from --tracker: the same fit.
  const std::string stripped = without_covariance_columns(sim.out);
  CHECK_THAT(stripped, Contains("id,A0,A1,A-1,x,y,z\np1,"));
  const Run model = run("calibrate " + write_temp("tr-model.csv", stripped) + " --config " + kFull + " --json" + tr);
  REQUIRE(model.code == 0);
  const auto with_model = nlohmann::json::parse(model.out);
  CHECK(with_columns["fit"]["chi2_passed"] == true);
  // simulate evaluates the model at the true point, calibrate at the measured one (the noise moved
  // it by ~15 um of 2.9 m: the MPEs differ by ~5e-6 relative), and the columns hold 9 digits.
  CHECK(with_model["fit"]["chi2"].get<double>() == Approx(with_columns["fit"]["chi2"].get<double>()).epsilon(2e-5));
  CHECK(with_model["parameters"].size() == with_columns["parameters"].size());
  // The range figure as an isotropic sigma (what a datasheet's headline suggests) fails the test.
  const Run iso = run("calibrate " + write_temp("tr-iso.csv", stripped) + " --config " + kFull + " --instrument 5,0.15");
  CHECK(iso.code == 0);
  CHECK_THAT(iso.err, Contains("the chi-square test failed"));
  // simulate's own bad input for the tracker: one line, exit 2.
  const Run bad = run("simulate --config " + kFull + " --truth " + kFull + " --poses 3 --tracker 1,2 --tracker-range 10,0.3 --tracker-transverse 15,6");
  CHECK(bad.code == 2);
  CHECK_THAT(bad.err, Contains("simulate: --tracker: expected X,Y,Z [mm], got '1,2'"));
  CHECK(bad.out.empty());
}

/// A CSV line's fields (no quoting: simulate's files have none).
std::vector<std::string> fields_of(const std::string& line) {
  std::vector<std::string> f;
  for (std::size_t a = 0, b; a <= line.size(); a = b + 1) {
    b = line.find(',', a);
    if (b == std::string::npos) b = line.size();
    f.push_back(line.substr(a, b - a));
  }
  return f;
}

/// The simulated measurement file `csv` split as a shop has it: the controller's log (id,A0,A1,A-1)
/// and the instrument's export (Point,X,Y,Z in another order, in `scale` units of mm, `sigma`
/// scaled too), the points' rows reversed.
std::pair<std::string, std::string> split_files(const std::string& csv, double scale) {
  std::string poses = "ID,A0,A1,A-1\n", points;
  std::vector<std::string> rows;
  bool header = true;
  for (std::size_t pos = 0; pos < csv.size();) {
    const std::size_t end = csv.find('\n', pos);
    const std::string line = csv.substr(pos, end - pos);
    pos = end + 1;
    if (line.empty() || line[0] == '#') continue;
    if (header) {
      header = false;
      continue;
    }
    std::vector<std::string> f = fields_of(line);
    poses += f[0] + "," + f[1] + "," + f[2] + "," + f[3] + "\n";
    char buf[256];
    std::snprintf(buf, sizeof buf, "%s,%.12g,%.12g,%.12g,%.12g\n", f[0].c_str(), std::stod(f[6]) / scale, std::stod(f[4]) / scale,
                  std::stod(f[5]) / scale, std::stod(f[7]) / scale);
    rows.push_back(buf);
  }
  points = "Point,Z,X,Y,Sigma\n";
  for (auto it = rows.rbegin(); it != rows.rend(); ++it) points += *it;
  return {poses, points};
}

TEST_CASE("calibrate --poses --points: two files joined on their ids, in any unit, give the one file's fit", "[cli][calibration]") {
  const Run sim = run("simulate --config " + kFull + " --truth " + truth_config() + " --poses 80 --noise 0.002 --seed 12");
  REQUIRE(sim.code == 0);
  const auto one = nlohmann::json::parse(run("calibrate " + write_temp("one.csv", sim.out) + " --config " + kFull + " --json").out);
  for (const auto& [unit, scale] : std::vector<std::pair<std::string, double>>{{"mm", 1.0}, {"m", 1000.0}, {"in", 25.4}}) {
    INFO(unit);
    const auto [poses, points] = split_files(sim.out, scale);
    const std::string pp = write_temp("poses.csv", poses), qp = write_temp("points-" + unit + ".csv", points);
    const Run two = run("calibrate --poses " + pp + " --points " + qp + " --points-unit " + unit + " --config " + kFull + " --json");
    REQUIRE(two.code == 0);
    const auto j = nlohmann::json::parse(two.out);
    CHECK(j["poses_file"] == pp);
    CHECK(j["points_file"] == qp);
    // The same fit: 12 significant digits of the points survive the unit's round trip.
    CHECK(j["fit"]["chi2"].get<double>() == Approx(one["fit"]["chi2"].get<double>()).epsilon(1e-6));
    REQUIRE(j["parameters"].size() == one["parameters"].size());
    for (std::size_t a = 0; a < j["parameters"].size(); ++a) {
      CHECK(j["parameters"][a]["name"] == one["parameters"][a]["name"]);
      CHECK(j["parameters"][a]["value"].get<double>() ==
            Approx(one["parameters"][a]["value"].get<double>()).margin(1e-6 * one["parameters"][a]["standard_uncertainty"].get<double>()));
    }
    // The largest residual is named by the poses' id, whatever order the points came in.
    CHECK(j["largest_residuals"][0]["id"] == one["largest_residuals"][0]["id"]);
    if (unit != "mm") {  // the same file read as mm: refused as a unit mismatch, naming the unit that fits
      const Run wrong = run("calibrate --poses " + pp + " --points " + qp + " --config " + kFull);
      CHECK(wrong.code == 2);
      CHECK_THAT(wrong.err, Contains("a unit mismatch?"));
      CHECK_THAT(wrong.err, Contains("--points-unit " + unit + " would fit"));
    }
  }
}

/// `text` with every `from` replaced by `to`.
std::string replaced(std::string text, const std::string& from, const std::string& to) {
  for (std::size_t pos = 0; (pos = text.find(from, pos)) != std::string::npos; pos += to.size()) text.replace(pos, from.size(), to);
  return text;
}

const std::string kExpansion = "expansion: {rods: 11.5e-6, base: 11.5e-6, platform: 23.0e-6, tool: 11.5e-6}";

TEST_CASE("calibrate with temperatures: the thermal expansion identified, and written", "[cli][calibration]") {
  // The deviated machine expanding 25 % more than the full config says, measured from 17 to 25 degC.
  const std::string hot = write_temp("hot.yaml", replaced(slurp(truth_config()), kExpansion,
                                                          "expansion: {rods: 14.375e-6, base: 14.375e-6, platform: 28.75e-6, tool: 14.375e-6}"));
  const Run sim = run("simulate --config " + kFull + " --truth " + hot + " --poses 150 --noise 0.002 --seed 3 --temperature-range 17,25");
  REQUIRE(sim.code == 0);
  CHECK_THAT(sim.out, Contains("id,A0,A1,A-1,x,y,z,sigma,T\n"));
  const std::string meas = write_temp("thermal.csv", sim.out), cal = write_temp("thermal-cal.yaml", "");
  std::filesystem::remove(cal);
  const Run c = run("calibrate " + meas + " --config " + kFull + " --params auto,thermal.shop --json --out " + cal);
  REQUIRE(c.code == 0);
  const auto j = nlohmann::json::parse(c.out);
  CHECK(j["fit"]["chi2_passed"] == true);
  const auto& th = j["thermal"];
  CHECK(th["input"] == "thermal.shop");
  CHECK(th["identified"] == true);
  CHECK(th["temperature_range_C"][0].get<double>() >= 17.0);
  CHECK(th["temperature_range_C"][1].get<double>() <= 25.0);
  const double kappa = th["scale"].get<double>(), u = th["standard_uncertainty"].get<double>();
  INFO("kappa " << kappa << " +- " << u);
  CHECK(u > 0.0);
  CHECK(u < 0.05);
  CHECK(std::abs(kappa - 0.25) <= 4.0 * u);
  CHECK(th["expansion_calibrated"]["platform"].get<double>() == Approx(23.0e-6 * (1.0 + kappa)).epsilon(1e-12));
  // The calibrated config carries the identified expansion.
  char rods[64];
  std::snprintf(rods, sizeof rods, "%.17g", 11.5e-6 * (1.0 + kappa));
  CHECK_THAT(slurp(cal), Contains(std::string("{name: thermal.shop, tolerance: 1, distribution: rectangular, expansion: {rods: ") + rods));
  CHECK(run("point 2 0 785 --config " + cal).code == 0);
  // The expansion held at the config's: the unmodelled 25 % fails the chi-square test.
  const Run held = run("calibrate " + meas + " --config " + kFull);
  CHECK(held.code == 0);
  CHECK_THAT(held.err, Contains("the chi-square test failed"));
}

/// Simulate's CSV with each row's last field (column T) or its x, y, z mapped: `t(T)`, or the
/// points divided by `scale` (and the file's other columns as they are).
std::string mapped_rows(const std::string& csv, double (*t)(double), double scale = 1.0) {
  std::string out;
  bool header = true;
  for (std::size_t pos = 0; pos < csv.size();) {
    const std::size_t end = csv.find('\n', pos);
    const std::string line = csv.substr(pos, end - pos);
    pos = end + 1;
    if (line.empty() || line[0] == '#' || header) {
      header = header && (line.empty() || line[0] == '#');
      out += line + "\n";
      continue;
    }
    std::vector<std::string> f = fields_of(line);
    char buf[64];
    for (int k = 4; k < 7; ++k) {
      std::snprintf(buf, sizeof buf, "%.12g", std::stod(f[static_cast<std::size_t>(k)]) / scale);
      f[static_cast<std::size_t>(k)] = buf;
    }
    if (t) {
      std::snprintf(buf, sizeof buf, "%.9g", t(std::stod(f.back())));
      f.back() = buf;
    }
    for (std::size_t k = 0; k < f.size(); ++k) out += (k ? "," : "") + f[k];
    out += "\n";
  }
  return out;
}

TEST_CASE("calibrate --out: a fit that fails its checks is not written (exit 3, the reason, its likely cause) unless forced",
          "[cli][calibration][errors]") {
  // The deviated machine measured from 17 to 25 degC: a fit that passes its checks, written.
  const Run sim = run("simulate --config " + kFull + " --truth " + truth_config() + " --poses 150 --noise 0.002 --seed 3 --temperature-range 17,25");
  REQUIRE(sim.code == 0);
  const std::string good = write_temp("checks-good.csv", sim.out), cal = scratch_path("checks-cal.yaml");
  std::filesystem::remove(cal);
  const Run ok = run("calibrate " + good + " -c " + kFull + " --json -o " + cal);
  REQUIRE(ok.code == 0);
  CHECK(ok.err.empty());
  const auto jok = nlohmann::json::parse(ok.out);
  CHECK(jok["checks"]["passed"] == true);
  CHECK(jok["checks"]["failed"].empty());
  CHECK(jok["out"] == cal);
  CHECK(slurp(cal).rfind("# Calibrated machine, written by", 0) == 0);
  const std::string out = scratch_path("checks-refused.yaml");
  std::filesystem::remove(out);

  SECTION("temperatures in degF: refused, the unit named; --force writes it and says so") {
    const std::string f = write_temp("checks-degF.csv", mapped_rows(sim.out, [](double T) { return 1.8 * T + 32.0; }));
    const Run r = run("calibrate " + f + " -c " + kFull + " --json -o " + out);
    CHECK(r.code == 3);
    INFO(r.err);
    CHECK(std::count(r.err.begin(), r.err.end(), '\n') == 1);
    CHECK_THAT(r.err, Contains("calibrate: not written to " + out + ": ") && Contains("--force writes it anyway"));
    CHECK_THAT(r.err, Contains("the temperatures 62.6") && Contains("degC leave the range 10 to 40 degC assumed where the config states none"));
    CHECK_THAT(r.err, Contains("likely cause: temperatures in degF: column T is in degC"));
    CHECK_FALSE(exists(out));
    // The report is printed all the same, and says why nothing was written.
    const auto j = nlohmann::json::parse(r.out);
    CHECK(j["checks"]["passed"] == false);
    CHECK(j["checks"]["forced"] == false);
    CHECK_FALSE(j.contains("out"));
    // What the user of issue 51 saw: the expansion of ~50 K moved the tool point by ~0.4 mm, which
    // the fit put into the deviations (far beyond their tolerances) and the chi-square test.
    CHECK(j["fit"]["chi2_passed"] == false);
    CHECK(j["checks"]["failed"].size() == 3);
    CHECK_THAT(j["checks"]["failed"][1].get<std::string>(), Contains("beyond 5 standard deviations of what the config's prior allows"));
    // Without --out nothing is refused: the report and the warnings, exit 0.
    const Run plain = run("calibrate " + f + " -c " + kFull);
    CHECK(plain.code == 0);
    CHECK_THAT(plain.out, Contains("checks FAILED: the chi-square test failed"));
    CHECK_THAT(plain.err, Contains("the chi-square test failed") && Contains("temperatures in degF"));
    // Forced: written, its header and the warning say so, and it is a config every command takes.
    const Run forced = run("calibrate " + f + " -c " + kFull + " -o " + out + " --force");
    CHECK(forced.code == 0);
    CHECK_THAT(forced.err, Contains(out + " written with --force although the fit failed its checks"));
    REQUIRE(exists(out));
    CHECK(slurp(out).rfind("# FORCED: written with --force although the fit failed its checks: the chi-square test failed", 0) == 0);
    CHECK_THAT(forced.out, Contains("calibrated config written to " + out + " (forced)"));
    CHECK(run("point 2 0 785 -c " + out).code == 0);
  }

  SECTION("temperatures outside the config's stated range") {
    const std::string narrow = write_temp("checks-narrow.yaml", replaced(slurp(kFull), kExpansion, kExpansion + "\n    temperature_range: [18, 22]"));
    const Run r = run("calibrate " + good + " -c " + narrow + " -o " + out);
    CHECK(r.code == 3);
    CHECK_THAT(r.err, Contains("degC leave the range 18 to 22 degC that the config states for thermal.shop; --force"));
    CHECK_FALSE(exists(out));
    // A range that holds them: written, and the calibrated config keeps it.
    const std::string wide = write_temp("checks-wide.yaml", replaced(slurp(kFull), kExpansion, kExpansion + "\n    temperature_range: [15, 30]"));
    REQUIRE(run("calibrate " + good + " -c " + wide + " -o " + out).code == 0);
    CHECK_THAT(slurp(out), Contains(", temperature_range: [15, 30], reference_temperature: 20}"));
    const tricept::app::Config back = tricept::app::load_config_file(out);
    CHECK(tricept::app::temperature_range_of(back, "thermal.shop") == std::array<double, 2>{15.0, 30.0});
  }

  SECTION("a deviation far beyond its tolerance") {
    // The tool 200 um longer than the presetter's 4 um (k = 2) allow: a mix-up of tools, not a machine.
    const std::string truth = write_temp("checks-long-tool.yaml", replaced(slurp(truth_config()), "tool: [0.003, -0.002, 100.004]",
                                                                           "tool: [0.003, -0.002, 100.204]"));
    const Run s = run("simulate --config " + kFull + " --truth " + truth + " --poses 150 --noise 0.002 --seed 3");
    REQUIRE(s.code == 0);
    const Run r = run("calibrate " + write_temp("checks-long-tool.csv", s.out) + " -c " + kFull + " -o " + out);
    CHECK(r.code == 3);
    // The tool's length and the base joints' heights move the tool point alike: the fit puts the
    // 200 um into the base joints' z (tool.z is not identifiable beside them), 12 to 15 times
    // their spread over the prior (13 um: their tolerance, the tool's that they absorb, the noise).
    CHECK_THAT(r.err, Contains("5 identified deviations beyond 5 standard deviations of what the config's prior allows: base.A.z = 0.196") &&
                          Contains("(14.6 sd, sd = 0.0134 mm), base.C.z = 0.18") && Contains(", and 2 more; --force writes it anyway"));
    CHECK_FALSE(exists(out));
  }
}

TEST_CASE("calibrate: the tracker's station in the points' unit, and one in another unit named when the fit fails", "[cli][calibration]") {
  const Run sim = run("simulate --config " + kFull + " --truth " + truth_config() + " --poses 120 --seed 9 " + kTracker);
  REQUIRE(sim.code == 0);
  // The points without their covariance columns, in mm and in m.
  const std::string mm = without_covariance_columns(sim.out);
  const std::string model = " --tracker-range 10,0.3 --tracker-transverse 15,6";
  const Run in_mm = run("calibrate " + write_temp("station-mm.csv", mm) + " -c " + kFull + " --json --tracker 2500,-1500,400" + model);
  REQUIRE(in_mm.code == 0);
  const auto a = nlohmann::json::parse(in_mm.out);
  CHECK(a["checks"]["passed"] == true);
  const std::string in_m_csv = write_temp("station-m.csv", mapped_rows(mm, nullptr, 1000.0));
  const Run in_m = run("calibrate " + in_m_csv + " -c " + kFull + " --json --points-unit m --tracker 2.5,-1.5,0.4" + model);
  REQUIRE(in_m.code == 0);
  const auto b = nlohmann::json::parse(in_m.out);
  CHECK(b["fit"]["chi2"].get<double>() == Approx(a["fit"]["chi2"].get<double>()).epsilon(1e-6));
  // The station in metres beside points in mm: refused, the station named as the likely cause.
  const std::string out = scratch_path("station-cal.yaml");
  std::filesystem::remove(out);
  const Run wrong = run("calibrate " + write_temp("station-mm2.csv", mm) + " -c " + kFull + " -o " + out + " --tracker 2.5,-1.5,0.4" + model);
  CHECK(wrong.code == 3);
  CHECK_THAT(wrong.err, Contains("the chi-square test failed") &&
                            Contains("likely cause: the tracker station (2.5, -1.5, 0.4) mm lies within 20 mm of the fixed frame's origin"));
  CHECK_FALSE(exists(out));
}

/// Simulate's tracker CSV with its points in `scale` mm (x, y, z divided by it) and its covariance
/// columns sxx..szz in `scale`^2 mm^2 (divided by its square), as an export in metres has them.
std::string covariance_rows_in(const std::string& csv, double scale) {
  std::string out;
  bool header = true;
  for (std::size_t pos = 0; pos < csv.size();) {
    const std::size_t end = csv.find('\n', pos);
    const std::string line = csv.substr(pos, end - pos);
    pos = end + 1;
    if (line.empty() || line[0] == '#' || header) {
      header = header && (line.empty() || line[0] == '#');
      out += line + "\n";
      continue;
    }
    std::vector<std::string> f = fields_of(line);
    REQUIRE(f.size() == 13);
    char buf[64];
    for (std::size_t k = 4; k < 13; ++k) {
      std::snprintf(buf, sizeof buf, "%.15g", std::stod(f[k]) / (k < 7 ? scale : scale * scale));
      f[k] = buf;
    }
    for (std::size_t k = 0; k < f.size(); ++k) out += (k ? "," : "") + f[k];
    out += "\n";
  }
  return out;
}

TEST_CASE("calibrate --points-unit: the covariance columns in the points' unit squared give the mm file's fit", "[cli][calibration]") {
  // A tracker's campaign with per-point covariances (anisotropic: the whitening matters), exported
  // in metres (m, m^2) and in inches (in, in^2): the same chi-square, deviations and uncertainties
  // as in mm. A covariance scaled by the unit once (not squared) would be 1000 (25.4) times too
  // large, chi-square as much too small.
  const Run sim = run("simulate --config " + kFull + " --truth " + truth_config() + " --poses 120 --seed 9 " + kTracker);
  REQUIRE(sim.code == 0);
  const auto mm = nlohmann::json::parse(run("calibrate " + write_temp("cov-mm.csv", sim.out) + " -c " + kFull + " --json").out);
  for (const auto& [unit, scale] : std::vector<std::pair<std::string, double>>{{"m", 1000.0}, {"in", 25.4}}) {
    INFO(unit);
    const Run r = run("calibrate " + write_temp("cov-" + unit + ".csv", covariance_rows_in(sim.out, scale)) + " -c " + kFull +
                      " --json --points-unit " + unit);
    REQUIRE(r.code == 0);
    const auto j = nlohmann::json::parse(r.out);
    // 15 significant digits written: the same numbers to rounding.
    CHECK(j["fit"]["chi2"].get<double>() == Approx(mm["fit"]["chi2"].get<double>()).epsilon(1e-9));
    REQUIRE(j["parameters"].size() == mm["parameters"].size());
    for (std::size_t a = 0; a < j["parameters"].size(); ++a) {
      const auto &p = j["parameters"][a], &q = mm["parameters"][a];
      CHECK(p["value"].get<double>() == Approx(q["value"].get<double>()).margin(1e-6 * q["standard_uncertainty"].get<double>()));
      CHECK(p["standard_uncertainty"].get<double>() == Approx(q["standard_uncertainty"].get<double>()).epsilon(1e-9));
    }
  }
}

TEST_CASE("validate and calibrate --holdout: a calibration checked on measurements it was not fitted to", "[cli][calibration][validate]") {
  const Run sim = run("simulate --config " + kFull + " --truth " + truth_config() + " --poses 150 --noise 0.002 --seed 4");
  REQUIRE(sim.code == 0);
  const std::string meas = write_temp("holdout.csv", sim.out), cal = scratch_path("holdout-cal.yaml");
  std::filesystem::remove(cal);
  const Run c = run("calibrate " + meas + " -c " + kFull + " --holdout 0.2 --json -o " + cal);
  REQUIRE(c.code == 0);
  const auto j = nlohmann::json::parse(c.out);
  CHECK(j["holdout"]["fitted"] == 120);
  CHECK(j["holdout"]["held_out"] == 30);
  CHECK(j["fit"]["measurements"] == 120);
  const auto& v = j["holdout"]["validation"];
  CHECK(v["points"] == 30);
  CHECK(v["verdict"] == "holds");
  // validate on the held-out lines (every 5th) gives the same check of the written calibration.
  std::string held;
  {
    std::istringstream in(sim.out);
    std::string line;
    int k = 0;
    while (std::getline(in, line)) {
      if (line.empty() || line[0] == '#') continue;
      if (line.rfind("id,", 0) == 0) {
        held += line + "\n";
        continue;
      }
      if (k++ % 5 == 4) held += line + "\n";
    }
  }
  const Run val = run("validate " + cal + " " + write_temp("held.csv", held) + " --json");
  REQUIRE(val.code == 0);
  const auto jv = nlohmann::json::parse(val.out)["validation"];
  CHECK(jv["points"] == 30);
  CHECK(jv["mean_d2"].get<double>() == Approx(v["mean_d2"].get<double>()).epsilon(1e-12));
  CHECK(jv["mean_d2_standard_error"].get<double>() == Approx(v["mean_d2_standard_error"].get<double>()).epsilon(1e-12));
  CHECK(jv["worst"][0]["id"] == v["worst"][0]["id"]);
  // The same calibration on another machine's points (its tool 200 um longer): understated, exit 3.
  const std::string other = write_temp("holdout-other.yaml", replaced(slurp(truth_config()), "tool: [0.003, -0.002, 100.004]",
                                                                      "tool: [0.003, -0.002, 100.204]"));
  const Run sim2 = run("simulate --config " + kFull + " --truth " + other + " --poses 40 --noise 0.002 --seed 5");
  REQUIRE(sim2.code == 0);
  const Run bad = run("validate " + cal + " " + write_temp("holdout-other.csv", sim2.out));
  CHECK(bad.code == 3);
  CHECK_THAT(bad.out, Contains("held-out check on 40 points") && Contains("the stated uncertainty is UNDERSTATED"));
  CHECK_THAT(bad.err, Contains("validate: the calibration's stated uncertainty does not hold on these points: mean d^2 = "));
  CHECK(std::count(bad.err.begin(), bad.err.end(), '\n') == 1);
  // Bad input: one line, exit 2.
  for (const auto& [args, message] : std::vector<std::pair<std::string, std::string>>{
           {"validate " + cal + " " + meas + " --frame instrument", "--frame instrument needs --registration"},
           {"validate " + cal + " " + meas + " --registration 0,0,0,1,2,3", "--registration needs --frame instrument"},
           {"validate " + cal, "give the measurements as one file MEAS.csv or as --poses POSES.csv --points POINTS.csv"},
           {"calibrate " + meas + " -c " + kFull + " --holdout 0.6", "--holdout: Value 0.6 not in range [0, 0.5]"},
           {"calibrate " + write_temp("two.csv", "id,A0,A1,A-1,x,y,z,sigma\np1,710,711.3,711.3,2,0,785,0.002\n") + " -c " + kFull +
                " --holdout 0.3",
            "--holdout 0.3 of 1 measurements holds none out"}}) {
    INFO(args);
    const Run r = run(args);
    CHECK(r.code == 2);
    CHECK_THAT(r.err, Contains(message));
    CHECK(std::count(r.err.begin(), r.err.end(), '\n') == 1);
  }
}

TEST_CASE("calibrate: bad input is one line, the documented exit code, no output file", "[cli][calibration][errors]") {
  const std::string out = write_temp("never.yaml", "");
  std::filesystem::remove(out);
  const std::string header = "id,A0,A1,A-1,x,y,z,sigma\n";
  const std::string good = "p1,710.0,711.3,711.3,2.0,0.0,785.0,0.002\n";
  struct Case {
    const char* what;
    std::string csv, extra;
    int code;
    const char* message;
  };
  const Case cases[] = {
      {"a bad number", header + "p1,710.0,71x,711.3,2.0,0.0,785.0,0.002\n", "", 2, ":2: column A1: not a number: \"71x\""},
      // Every field is checked to be a number before any measurement is built (a 100 MB file with
      // a bad last line peaked at 1.0 GB, now 0.17 GB): the last line's bad number is named
      // before the first line's negative length.
      {"a bad number after other faults", header + "p1,-710.0,711.3,711.3,2.0,0.0,785.0,0.002\n" + good +
                                              "p3,710.0,711.3,711.3,2.0,0.0,785.0,bad\n", "", 2, ":4: column sigma: not a number: \"bad\""},
      {"NaN", header + "p1,710.0,711.3,711.3,nan,0.0,785.0,0.002\n", "", 2, ":2: column x: not a finite number"},
      {"a missing column", "id,A0,A1,x,y,z,sigma\np1,1,2,3,4,5,6\n", "", 2, "missing column 'A-1'"},
      {"an empty file", "", "", 2, "empty: no header row"},
      {"a short row", header + "p1,710.0,711.3\n", "", 2, ":2: 3 fields, the header has 8"},
      {"no sigma", "A0,A1,A-1,x,y,z\n710,711,711,2,0,785\n", "", 2, "no standard uncertainty"},
      {"a zero sigma", header + "p1,710.0,711.3,711.3,2.0,0.0,785.0,0\n", "", 2, "column sigma: a standard uncertainty must be positive"},
      {"fewer measurements than parameters", header + good + good, "--params base.A.x,base.A.y,base.A.z,base.B.x,base.B.y,base.B.z", 2,
       "too few measurements: 2 give 6 residuals for 6 unknowns"},
      {"an unknown parameter", header + good, "--params base.D.x", 2, "unknown parameter 'base.D.x'"},
      {"lengths beyond the stroke", header + "p1,100,2000,100,0,0,785,0.002\n" + good, "", 2, "rod A0 commanded to 100 mm, outside the stroke [568, 858] mm"},
      {"a bad loss", header + good, "--loss huber:-1", 2, "the scale K must be positive"},
      {"a line over 64 KiB", header + "p1," + std::string(70000, '7') + "\n", "", 2, ":2: line longer than 65536 bytes"},
      // Per-point covariance columns and the tracker model (issue 29).
      {"a covariance that is not positive definite", kCovHeader + "p1,710.0,711.3,711.3,2.0,0.0,785.0,1e-6,2e-6,0,1e-6,0,1e-6\n", "", 2,
       ":2: columns sxx..szz: the covariance is not positive definite"},
      {"a covariance with a negative variance", kCovHeader + "p1,710.0,711.3,711.3,2.0,0.0,785.0,-1e-6,0,0,1e-6,0,1e-6\n", "", 2,
       ":2: columns sxx..szz: the covariance is not positive definite"},
      {"some covariance columns only", "id,A0,A1,A-1,x,y,z,sxx,syy,szz\np1,710,711,711,2,0,785,1e-6,1e-6,1e-6\n", "", 2,
       "give all of the columns sxx, sxy, sxz, syy, syz, szz, or none"},
      {"covariance and sigma columns", "id,A0,A1,A-1,x,y,z,sxx,sxy,sxz,syy,syz,szz,sigma\np1,710,711,711,2,0,785,1e-6,0,0,1e-6,0,1e-6,0.001\n",
       "", 2, "give the covariance columns sxx..szz or the columns sx, sy, sz or sigma, not both"},
      {"--tracker on a file with sigma", header + good, kTracker, 2, "the file gives the uncertainty of its points; --tracker is for a file without"},
      {"--tracker and --instrument", kNoSigma, std::string(kTracker) + " --instrument 15,6", 2, "give --instrument or --tracker, not both"},
      {"--tracker without its range", kNoSigma, "--tracker 2500,-1500,400 --tracker-transverse 15,6", 2,
       "calibrate: --tracker needs --tracker-range A,B [um, um/m]"},
      {"--tracker-range without --tracker", header + good, "--tracker-range 10,0.3", 2, "need --tracker X,Y,Z (the station)"},
      {"a station of two numbers", kNoSigma, "--tracker 2500,-1500 --tracker-range 10,0.3 --tracker-transverse 15,6", 2,
       "calibrate: --tracker: expected X,Y,Z [mm], got '2500,-1500'"},
      {"a negative MPE slope", kNoSigma, "--tracker 2500,-1500,400 --tracker-range 10,-0.3 --tracker-transverse 15,6", 2,
       "calibrate: --tracker-range: A must be positive and B not negative"},
      {"a point at the station", kNoSigma, "--tracker 2,0,785 --tracker-range 10,0.3 --tracker-transverse 15,6", 2,
       ":2: the tracker model gives no covariance here (the point at the station)"},
      {"a coverage factor of 0", kNoSigma, std::string(kTracker) + " --tracker-k 0", 2, "--tracker-k"},
  };
  // Two files (--poses, --points): what is wrong with the join.
  struct TwoFiles {
    const char* what;
    std::string poses, points, extra;
    const char* message;
  };
  const std::string poses2 = "id,A0,A1,A-1\np1,710.0,711.3,711.3\np2,712.0,711.3,709.3\np3,711.0,712.3,711.3\n";
  const TwoFiles two[] = {
      {"an id in one file only", poses2, "Point,X,Y,Z,sigma\np1,2,0,785,0.002\np2,2,1,785,0.002\np4,2,2,785,0.002\np5,1,1,785,0.002\n", "",
       "the ids do not match: 1 only in the poses (p3 (line 4)); 2 only in the points (p4 (line 4), p5 (line 5))"},
      {"an id given twice", poses2, "Point,X,Y,Z,sigma\np1,2,0,785,0.002\np2,2,1,785,0.002\np1,2,2,785,0.002\n", "",
       ":4: id 'p1' given twice (first on line 2)"},
      {"no id column", poses2, "X,Y,Z,sigma\n2,0,785,0.002\n", "", "no id column (id, Point or Name) to join the points on"},
      {"a bad commanded length", "id,A0,A1,A-1\np1,710.0,7x1.3,711.3\n", "Point,X,Y,Z,sigma\np1,2,0,785,0.002\n", "",
       "poses.csv:2: column A1: not a number: \"7x1.3\""},
      {"a bad point", poses2, "Point,X,Y,Z,sigma\np1,2,0,785,0.002\np2,2,q,785,0.002\np3,2,1,785,0.002\n", "",
       "points.csv:3: column y: not a number: \"q\""},
      {"a unit that does not exist", poses2, "Point,X,Y,Z,sigma\np1,2,0,785,0.002\n", "--points-unit ft", "--points-unit: ft not in {mm,m,in,um}"},
      {"--poses without --points", poses2, "", "", "--poses needs --points POINTS.csv"},
  };
  for (const TwoFiles& c : two) {
    INFO(c.what);
    const std::string pp = write_temp("poses.csv", c.poses), qp = write_temp("points.csv", c.points);
    const Run r = run("calibrate --poses " + pp + (c.points.empty() ? std::string() : " --points " + qp) + " --config " + kFull + " " +
                      c.extra + " --out " + out);
    CHECK(r.code == 2);
    CHECK_THAT(r.err, Contains(c.message));
    CHECK(std::count(r.err.begin(), r.err.end(), '\n') == 1);
    CHECK(r.out.empty());
    CHECK(!exists(out));
  }
  {
    const Run both = run("calibrate " + write_temp("bad.csv", header + good) + " --poses " + write_temp("poses.csv", poses2) + " --config " + kFull);
    CHECK(both.code == 2);
    CHECK_THAT(both.err, Contains("give the measurements as one file MEAS.csv or as --poses POSES.csv --points POINTS.csv"));
  }
  // Temperatures (column T) and the thermal term.
  {
    const std::string hdrT = "id,A0,A1,A-1,x,y,z,sigma,T\n";
    const std::string noThermal =
        write_temp("no-thermal.yaml", replaced(replaced(slurp(kFull), "  - name: thermal.shop\n    tolerance: 1.0\n    distribution: rectangular\n", ""),
                                               "    " + kExpansion + "   # [1/K]\n", ""));
    REQUIRE(slurp(noThermal).find("thermal.") == std::string::npos);
    struct Thermal {
      const char* what;
      std::string csv, args;
      const char* message;
    };
    const Thermal thermal[] = {
        {"a temperature that is not a number", hdrT + "p1,710.0,711.3,711.3,2.0,0.0,785.0,0.002,2x\n", "", ":2: column T: not a number: \"2x\""},
        {"a temperature below absolute zero", hdrT + "p1,710.0,711.3,711.3,2.0,0.0,785.0,0.002,-300\n", "",
         ":2: column T: a temperature in degC within [-273.15, 1000], got -300"},
        {"thermal.shop without temperatures", header + good, "--params auto,thermal.shop",
         "'thermal.shop': identifying a thermal term needs a temperature a line (column T, degC; or T_NAME an element)"},
        {"another thermal input's name", hdrT + good.substr(0, good.size() - 1) + ",21\n", "--params auto,thermal.spindle",
         "'thermal.spindle': the config's thermal input is thermal.shop"},
        {"a deviation after auto", header + good, "--params auto,base.A.x", "after auto only a thermal term (thermal.NAME) may follow"},
        {"a thermal term alone", header + good, "--params thermal.shop", "a thermal term alone: add the deviations, or auto"},
        {"one temperature for all", hdrT + good.substr(0, good.size() - 1) + ",21\n" + "p2,712.0,711.3,709.3,2.0,1.0,785.0,0.002,21\n" +
                                        "p3,711.0,712.3,711.3,1.0,1.0,785.0,0.002,21\n",
         "--params base.A.z,thermal.shop", "the temperatures span 0 K: at least 0.1 K is needed"},
    };
    for (const Thermal& c : thermal) {
      INFO(c.what);
      const Run r = run("calibrate " + write_temp("bad.csv", c.csv) + " --config " + kFull + " " + c.args + " --out " + out);
      CHECK(r.code == 2);
      CHECK_THAT(r.err, Contains(c.message));
      CHECK(std::count(r.err.begin(), r.err.end(), '\n') == 1);
      CHECK(!exists(out));
    }
    const Run none = run("calibrate " + write_temp("bad.csv", hdrT + good.substr(0, good.size() - 1) + ",21\n") + " --config " + noThermal);
    CHECK(none.code == 2);
    CHECK_THAT(none.err, Contains("the measurements have temperatures (column T) but the config has no thermal input"));
    const Run sim = run("simulate --config " + kFull + " --truth " + kFull + " --poses 3 --temperature-range 25,17");
    CHECK(sim.code == 2);
    CHECK_THAT(sim.err, Contains("simulate: --temperature-range: expected T1 <= T2 within [-273.15, 1000] degC, got '25,17'"));
  }
  for (const Case& c : cases) {
    INFO(c.what);
    const std::string path = write_temp("bad.csv", c.csv);
    const Run r = run("calibrate " + path + " --config " + kFull + " " + c.extra + " --out " + out);
    CHECK(r.code == c.code);
    CHECK_THAT(r.err, Contains(c.message));
    CHECK(std::count(r.err.begin(), r.err.end(), '\n') == 1);
    CHECK(r.out.empty());
    CHECK(!exists(out));
  }
  {
    // Lengths inside a wide stroke that no pose realises: exit 3, the measurement named.
    std::ifstream paper(std::string(TRICEPT_DATA_DIR) + "/tricept-paper.yaml");
    std::string yaml((std::istreambuf_iterator<char>(paper)), std::istreambuf_iterator<char>());
    const std::string from = "rod_length: [568.0, 858.0]";
    REQUIRE(yaml.find(from) != std::string::npos);
    yaml.replace(yaml.find(from), from.size(), "rod_length: [100.0, 3000.0]");
    const Run r = run("calibrate " + write_temp("nofk.csv", header + "p1,100,3000,100,0,0,785,0.002\n" + good) + " --config " +
                      write_temp("wide.yaml", yaml) + " --out " + out);
    CHECK(r.code == 3);
    CHECK(r.err == "tricept-unc: calibrate: measurement p1 (line 2): the commanded lengths have no forward solution on the nominal machine (not_converged)\n");
    CHECK(!exists(out));
  }
  // A UTF-8 byte order mark, CRLF line ends and comments are accepted.
  const Run sim = run("simulate --config " + kFull + " --truth " + kFull + " --poses 40 --seed 2");
  REQUIRE(sim.code == 0);
  std::string crlf = "\xEF\xBB\xBF# a comment\r\n";
  for (char ch : sim.out) crlf += ch == '\n' ? std::string("\r\n") : std::string(1, ch);
  CHECK(run("calibrate " + write_temp("crlf.csv", crlf) + " --config " + kFull).code == 0);
  // A rank-deficient parameter list: exit 4, the null direction by name, no config written.
  const Run rd = run("calibrate " + write_temp("ok.csv", sim.out) + " --config " + kFull + " --params base.A.z,central_rod.offset --out " + out);
  CHECK(rd.code == 4);
  CHECK_THAT(rd.out, Contains("not determined") && Contains("central_rod.offset"));
  CHECK_THAT(rd.err, Contains("no calibrated config written"));
  CHECK(!exists(out));
  // An output folder that does not exist: exit 2, nothing written.
  const Run nf = run("calibrate " + write_temp("ok.csv", sim.out) + " --config " + kFull + " --out /nonexistent/dir/cal.yaml");
  CHECK(nf.code == 2);
  CHECK_THAT(nf.err, Contains("no such folder"));
}

TEST_CASE("config: the calibration keys are checked", "[config][calibration]") {
  const Run a = run("point 0 0 700 --config " +
                    write_temp("circ.yaml", slurp(std::string(TRICEPT_DATA_DIR) + "/tricept-paper.yaml") + "") + "");
  REQUIRE(a.code == 0);
  std::string full = slurp(kFull);
  const std::size_t at = full.find("  tool: [0.0, 0.0, 100.0]");
  REQUIRE(at != std::string::npos);
  std::string big = full;
  big.insert(at, "  rod_scale: [0.02, 0, 0]\n");
  const Run b = run("point 0 0 785 --config " + write_temp("big.yaml", big));
  CHECK(b.code == 2);
  CHECK_THAT(b.err, Contains("machine.rod_scale: a scale error is dimensionless"));
  std::string paper = slurp(std::string(TRICEPT_DATA_DIR) + "/tricept-paper.yaml");
  const std::size_t m = paper.find("machine:\n");
  REQUIRE(m != std::string::npos);
  paper.insert(m + 9, "  rod_offset: [0.01, 0, 0]\n");
  const Run c = run("point 0 0 700 --config " + write_temp("paper-off.yaml", paper));
  CHECK(c.code == 2);
  CHECK_THAT(c.err, Contains("machine.rod_offset: only with the joints given as base_joints and platform_joints"));
  // A thermal input's temperature range: two temperatures in degC, the lower first.
  for (const auto& [range, why] : std::vector<std::pair<std::string, std::string>>{
           {"[22, 18]", "the lower temperature must be below the upper one"},
           {"[18]", "wrong type: expected a list of 2 numbers"},
           {"[-300, 20]", "in degC: expected temperatures between -273.15 and 1000"}}) {
    const Run t = run("point 0 0 785 --config " + write_temp("range.yaml", replaced(full, kExpansion, kExpansion + "\n    temperature_range: " + range)));
    CHECK(t.code == 2);
    CHECK_THAT(t.err, Contains("inputs[31].temperature_range: " + why));
    CHECK(std::count(t.err.begin(), t.err.end(), '\n') == 1);
  }
}

TEST_CASE("plan plans for the deviations that calibrate --params auto then identifies from its poses", "[cli][calibration][plan]") {
  // Issue 35: plan said "planned for 29 identifiable deviations" (the rank of all candidates
  // together), then calibrate identified 12 (machine frame) or 6 (instrument frame). One
  // criterion now: known better than the prior from the plan's own poses.
  const std::string truth = std::string(TRICEPT_DATA_DIR) + "/tricept-full-deviated.yaml";
  for (const std::string frame : {"machine", "instrument"}) {
    CAPTURE(frame);
    const std::string plan_csv = scratch_path("plan-" + frame + ".csv"), meas = scratch_path("plan-meas-" + frame + ".csv");
    const Run p = run("plan --json --config " + kFull + " --frame " + frame + " --poses 60 --sigma 0.002 -o " + plan_csv);
    REQUIRE(p.code == 0);
    const auto planned = nlohmann::json::parse(p.out)["parameters"];
    REQUIRE(run("simulate --config " + kFull + " --truth " + truth + " --plan " + plan_csv + " --noise 0.002 --seed 5 --out " + meas).code == 0);
    const Run c = run("calibrate " + meas + " --config " + kFull + " --frame " + frame + " --instrument 2,0 --json");
    const auto doc = nlohmann::json::parse(c.out);
    std::vector<std::string> identified;
    for (const auto& x : doc["parameters"]) identified.push_back(x["name"]);
    CHECK(identified == planned.get<std::vector<std::string>>());
    CHECK(identified.size() == (frame == "machine" ? 12u : 6u));
    // The instrument frame's values are relative to how the frame is fixed: the output says so.
    const Run text = run("calibrate " + meas + " --config " + kFull + " --frame " + frame + " --instrument 2,0");
    CHECK((text.out.find("a gauge freedom") != std::string::npos) == (frame == "instrument"));
  }
  CHECK_THAT(run("plan --config " + kFull + " --poses 60 --sigma 0.002").out,
             Contains("planned for 12 deviations: those calibrate --params auto identifies from 60 poses of sigma 0.002 mm"));
  // A plan whose poses would identify nothing is refused, not planned for nothing.
  const Run none = run("plan --poses 7 --candidates 120 --frame instrument");
  CHECK(none.code == 2);
  CHECK(none.out.empty());
  CHECK_THAT(none.err, Contains("plan: 7 poses at --sigma 0.002 mm know no deviation better than the config's prior: more poses, or a smaller sigma"));
}

TEST_CASE("calibrate states the accuracy after a rigid registration over the cube's grid", "[cli][calibration][registration]") {
  // The number calibrate prints is the registered covariance's largest per-point sqrt(lambda_max)
  // over the 3x3x3 grid of the calibrated config's cube, recomputed here from the written config
  // (tests/test_calibration.cpp checks that covariance against true machines).
  using namespace tricept;
  const std::string meas = scratch_path("reg-meas.csv"), cal = scratch_path("reg-cal.yaml");
  std::filesystem::remove(meas);
  std::filesystem::remove(cal);
  REQUIRE(run("simulate -c " + kFull + " --truth " + truth_config() + " --poses 200 --seed 3 --frame instrument "
              "--registration 0.1,0.2,1.2,2800,100,-300 --out " + meas).code == 0);
  const Run c = run("calibrate " + meas + " -c " + kFull + " --frame instrument --json -o " + cal);
  REQUIRE(c.code == 0);
  const auto doc = nlohmann::json::parse(c.out);
  for (const char* when : {"before", "after"}) {
    INFO(when);
    const tricept::app::Config config = tricept::app::load_config_file(std::string(when) == "before" ? kFull : cal);
    const Cube cube = *config.cube;
    std::vector<Eigen::Vector3d> points;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j)
        for (int k = 0; k < 3; ++k) points.push_back(cube.lower() + 0.5 * cube.side * Eigen::Vector3d(i, j, k));
    Eigen::MatrixXd J(81, config.model.size());
    for (int i = 0; i < 27; ++i) {
      const auto ik = inverse_kinematics(config.model.geometry, points[static_cast<std::size_t>(i)]);
      REQUIRE(ik.status == Status::ok);
      J.middleRows(3 * i, 3) = full_sensitivity(config.model.geometry, ik.trig, ik.pose.z, ik.rods).J_Q_theta * config.model.directions();
    }
    const Eigen::MatrixXd C = J * config.model.U_x * J.transpose(), R = registered_covariance(points, C);
    double raw = 0.0, reg = 0.0;
    for (int i = 0; i < 27; ++i) {
      raw = std::max(raw, std::sqrt(Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(C.block<3, 3>(3 * i, 3 * i)).eigenvalues()[2]));
      reg = std::max(reg, std::sqrt(Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(R.block<3, 3>(3 * i, 3 * i)).eigenvalues()[2]));
    }
    const auto& g = doc["uncertainty_over_cube_grid"][when];
    CHECK(std::abs(g["largest_standard_uncertainty_mm"].get<double>() - raw) <= 1e-9 * raw);
    CHECK(std::abs(g["registered_largest_standard_uncertainty_mm"].get<double>() - reg) <= 1e-9 * reg);
    CHECK(reg < raw);
  }
  // In the instrument frame most of the stated uncertainty is a rigid motion the frame cannot see.
  CHECK(doc["uncertainty_over_cube_grid"]["after"]["registered_largest_standard_uncertainty_mm"].get<double>() <
        0.1 * doc["uncertainty_over_cube_grid"]["after"]["largest_standard_uncertainty_mm"].get<double>());
  CHECK_THAT(run("calibrate " + meas + " -c " + kFull + " --frame instrument -o " + cal).out,
             Contains("after a rigid registration over the grid (what an instrument registered to the machine by a best fit sees)"));
}

namespace {

/// The X, Y, Z words of every motion line (G0, G1) of a compensated G-code program [mm].
std::vector<Eigen::Vector3d> motion_points(const std::string& program) {
  std::vector<Eigen::Vector3d> out;
  std::istringstream in(program);
  for (std::string line; std::getline(in, line);) {
    if (line.find(" X") == std::string::npos || line[0] == '(') continue;
    Eigen::Vector3d p;
    for (int a = 0; a < 3; ++a) {
      const std::size_t at = line.find(std::string(" ") + "XYZ"[a]);
      REQUIRE(at != std::string::npos);
      p[a] = std::stod(line.substr(at + 2));
    }
    out.push_back(p);
  }
  return out;
}

}  // namespace

TEST_CASE("compensate: the calibrated machine driven by the nominal IK of the written points reaches the targets",
          "[cli][compensation]") {
  using namespace tricept;
  // A calibration of the deviated machine, then a CSV and a G-code program compensated for it.
  const std::string meas = scratch_path("comp-meas.csv"), cal = scratch_path("comp-cal.yaml");
  std::filesystem::remove(meas);
  std::filesystem::remove(cal);
  REQUIRE(run("simulate -c " + kFull + " --truth " + truth_config() + " --poses 200 --seed 8 --out " + meas).code == 0);
  REQUIRE(run("calibrate " + meas + " -c " + kFull + " -o " + cal).code == 0);
  const tricept::app::Config calibrated = tricept::app::load_config_file(cal), nominal = tricept::app::load_config_file(kFull);
  const tricept::app::Config truth = tricept::app::load_config_file(truth_config());
  const auto reached = [](const Geometry<double>& machine, const Geometry<double>& controller, const Eigen::Vector3d& Qc) {
    const auto ik = inverse_kinematics(controller, Qc);
    REQUIRE(ik.status == Status::ok);
    const auto fk = forward_kinematics_commanded(machine, ik.commanded);
    REQUIRE(fk.status == Status::ok);
    return Eigen::Vector3d(fk.point);
  };

  SECTION("a CSV: the same rows, x, y, z replaced; each lands on its target") {
    std::string csv = "id,X,y,z,feed\n";
    std::vector<Eigen::Vector3d> targets;
    for (int k = 0; k < 12; ++k) {
      targets.emplace_back(2.0 + 6.0 * k - 30.0, 4.0 * k - 20.0, 760.0 + 3.0 * k);
      csv += "p" + std::to_string(k) + "," + std::to_string(targets.back()[0]) + "," + std::to_string(targets.back()[1]) + "," +
             std::to_string(targets.back()[2]) + ",800\n";
    }
    const std::string in = write_temp("comp-points.csv", csv), out = scratch_path("comp-points-out.csv");
    std::filesystem::remove(out);
    const Run r = run("compensate " + in + " --calibration " + cal + " -o " + out + " --json");
    REQUIRE(r.code == 0);
    const auto doc = nlohmann::json::parse(r.out);
    CHECK(doc["controller"] == kFull);  // the nominal the calibration recorded
    CHECK(doc["points"] == 12);
    std::istringstream rows(slurp(out));
    std::string line;
    std::getline(rows, line);
    CHECK(line == "id,X,y,z,feed");
    double worst = 0.0, worst_plain = 0.0, worst_true = 0.0;
    for (int k = 0; k < 12; ++k) {
      REQUIRE(std::getline(rows, line));
      std::vector<std::string> f;
      std::stringstream ss(line);
      for (std::string cell; std::getline(ss, cell, ',');) f.push_back(cell);
      REQUIRE(f.size() == 5);
      CHECK(f[0] == "p" + std::to_string(k));
      CHECK(f[4] == "800");
      const Eigen::Vector3d Qc(std::stod(f[1]), std::stod(f[2]), std::stod(f[3]));
      const Eigen::Vector3d& Q = targets[static_cast<std::size_t>(k)];
      // The written 6 decimals (5e-7 mm a coordinate) bound how close it lands.
      worst = std::max(worst, (reached(calibrated.model.geometry, nominal.model.geometry, Qc) - Q).norm());
      worst_plain = std::max(worst_plain, (reached(calibrated.model.geometry, nominal.model.geometry, Q) - Q).norm());
      worst_true = std::max(worst_true, (reached(truth.model.geometry, nominal.model.geometry, Qc) - Q).norm());
    }
    INFO("landed within " << worst << " mm of the targets (uncompensated " << worst_plain << " mm); the true machine within "
                          << worst_true << " mm, the stated U " << doc["remaining"]["expanded_mm"].get<double>() << " mm");
    CHECK(worst <= 1.5e-6);
    CHECK(worst_plain > 0.02);
    // The true machine (not the calibration) lands within the stated uncertainty's scale.
    CHECK(worst_true <= 1.5 * doc["remaining"]["expanded_mm"].get<double>());
    CHECK(doc["correction_mm"]["largest"].get<double>() > 0.02);
  }

  SECTION("G-code: words, comments, arcs as chords, increments and a work offset") {
    const std::string prog = write_temp("comp-prog.nc", "%\n(demo)\nN10 G21 G90 G17\nN20 G0 X30 Y0 Z0 F3000\nN30 G1 X-30 Y20 Z10 F800 ; cut\n"
                                                        "N40 G2 X-10 Y20 I10 J0\nN50 G91 G1 X5 Z-5\nM30\n%\n");
    const std::string out = scratch_path("comp-prog-out.nc");
    std::filesystem::remove(out);
    const Eigen::Vector3d offset(2, 0, 785);
    const Run r = run("compensate " + prog + " --calibration " + cal + " -o " + out + " --work-offset 2,0,785 --chord 0.001");
    REQUIRE(r.code == 0);
    const std::string text = slurp(out);
    CHECK(text.rfind("%\n(tricept-unc compensate: for the calibrated machine " + cal + ", sha256 ", 0) == 0);
    CHECK_THAT(text, Contains("\nG21 G90 (the compensated coordinates: absolute, mm)\n(demo)\nN10 G17\nN20 G0 X"));
    CHECK_THAT(text, Contains(" F3000\nN30 G1 X"));
    CHECK_THAT(text, Contains(" F800 ; cut\nN40 G1 X"));
    CHECK_THAT(text, Contains("\nM30\n%\n"));
    CHECK(text.find("G2 ") == std::string::npos);
    CHECK(text.find("G91") == std::string::npos);
    const std::vector<Eigen::Vector3d> points = motion_points(text);
    // The arc's chords, as path linearises it with the same chord tolerance.
    const Run p = run("path " + prog + " --work-offset 2,0,785 --chord 0.001 --json -o " + scratch_path("comp-prog-path.csv"));
    REQUIRE(p.code == 0);
    CHECK(static_cast<long>(points.size()) == nlohmann::json::parse(p.out)["points"].get<long>());
    // The targets in the machine frame: the program's first, second and last points.
    const std::vector<std::pair<std::size_t, Eigen::Vector3d>> known = {
        {0, Eigen::Vector3d(30, 0, 0)}, {1, Eigen::Vector3d(-30, 20, 10)}, {points.size() - 1, Eigen::Vector3d(-5, 20, 5)}};
    for (const auto& [k, target] : known) {
      INFO("point " << k);
      CHECK((reached(calibrated.model.geometry, nominal.model.geometry, points[k] + offset) - (target + offset)).norm() <= 1.5e-6);
    }
    // Every chord point lies on the compensated arc's image: the calibrated machine reaches the
    // circle of radius 10 about (-20, 20) at z = 10 (the program's frame).
    for (std::size_t k = 2; k + 1 < points.size(); ++k) {
      const Eigen::Vector3d q = reached(calibrated.model.geometry, nominal.model.geometry, points[k] + offset) - offset;
      CHECK(std::abs(std::hypot(q[0] + 20.0, q[1] - 20.0) - 10.0) <= 1.5e-6);
      CHECK(std::abs(q[2] - 10.0) <= 1.5e-6);
    }
  }

  SECTION("G20: a program in inches comes out in mm, its feeds in mm/min") {
    // The same moves in inches and in mm (x 25.4); a G20 or G21 applies to its whole line, F
    // included, and stays in force on later lines (a feed alone on a line too).
    const std::string inch = write_temp("comp-inch.nc", "G20 G90\nG0 X1 Y0 Z0.5 F120\nG1 X-1 Y1 Z0 F40\nF50\nG2 X-0.5 Y1.5 I0.5 J0\n"
                                                        "G21 G1 X10 F800\nF10 G1 X0 G20\n");
    const std::string mm = write_temp("comp-mm.nc", "G21 G90\nG0 X25.4 Y0 Z12.7 F3048\nG1 X-25.4 Y25.4 Z0 F1016\nF1270\n"
                                                    "G2 X-12.7 Y38.1 I12.7 J0\nG21 G1 X10 F800\nF254 G1 X0 G21\n");
    const std::string out_inch = scratch_path("comp-inch-out.nc"), out_mm = scratch_path("comp-mm-out.nc");
    for (const auto& [in, out] : {std::pair{inch, out_inch}, std::pair{mm, out_mm}}) {
      std::filesystem::remove(out);
      REQUIRE(run("compensate " + in + " --calibration " + cal + " -o " + out + " --work-offset 2,0,785 --chord 0.001").code == 0);
    }
    const std::string text = slurp(out_inch);
    INFO(text);
    CHECK_THAT(text, Contains(" F3048\n") && Contains(" F1016\nF1270\n") && Contains(" F800\n") && Contains(" F254\n"));
    CHECK(text.find("F120") == std::string::npos);
    CHECK(text.find("F40") == std::string::npos);
    // Word for word the mm program's output (the feeds and every coordinate), but for the header
    // line that names the input.
    const auto body = [](const std::string& t) { return t.substr(t.find("\nG21 G90 (the compensated")); };
    CHECK(body(text) == body(slurp(out_mm)));
  }

  SECTION("G10 L2 and L20 and G53: the origin written back in mm (an L20's made explicit), G53 lines in machine coordinates") {
    // The moves of a machine-coordinate program, in work coordinates set by the program itself.
    const std::string machine = write_temp("comp-machine.nc", "G21 G90\nG0 X32 Y0 Z785\nG1 X-28 Y20 Z795\nG0 X0 Y0 Z800\nG1 X5 Y5 Z800\n");
    const std::string work = write_temp("comp-g10.nc", "G21 G90\nG10 L2 P1 X2 Y0 Z785\nG54\nG0 X30 Y0 Z0\nG1 X-30 Y20 Z10\n"
                                                       "G53 G0 X0 Y0 Z800\nG10 L20 P1 X-5 Y0 Z15 (here)\nG1 X0 Y5 Z15\n");
    const std::string out_m = scratch_path("comp-machine-out.nc"), out_w = scratch_path("comp-g10-out.nc");
    for (const auto& [in, out] : {std::pair{machine, out_m}, std::pair{work, out_w}}) {
      std::filesystem::remove(out);
      REQUIRE(run("compensate " + in + " --calibration " + cal + " -o " + out).code == 0);
    }
    const std::string text = slurp(out_w);
    INFO(text);
    CHECK_THAT(text, Contains("\nG10 L2 P1 X2.000000 Y0.000000 Z785.000000\nG54\n"));
    CHECK_THAT(text, Contains("\nG10 L2 P1 X5.000000 Y0.000000 Z785.000000 (here)\n"));  // L20 at (0, 0, 800): the origin (5, 0, 785)
    CHECK(text.find("L20") == std::string::npos);
    std::string moves;  // the program without its G10 lines (their X Y Z are origins, not points)
    {
      std::istringstream in(text);
      for (std::string line; std::getline(in, line);)
        if (line.find("G10 ") == std::string::npos) moves += line + "\n";
    }
    const std::vector<Eigen::Vector3d> w = motion_points(moves), m = motion_points(slurp(out_m));
    REQUIRE(w.size() == 4);
    REQUIRE(m.size() == 4);
    // Work coordinates plus the origin in effect give the machine program's compensated points
    // (the written 6 decimals: 1e-6 mm); the G53 line is written in machine coordinates.
    const Eigen::Vector3d o1(2, 0, 785), o2(5, 0, 785);
    CHECK((w[0] + o1 - m[0]).norm() <= 2e-6);
    CHECK((w[1] + o1 - m[1]).norm() <= 2e-6);
    CHECK((w[2] - m[2]).norm() <= 2e-6);
    CHECK((w[3] + o2 - m[3]).norm() <= 2e-6);
    CHECK_THAT(text, Contains("G53\n") || Contains(" G53"));
  }

  SECTION("bad input: one line, exit code, no file") {
    const std::string prog = write_temp("comp-bad.nc", "G21 G90\nG0 X2 Y0 Z785\n");
    const std::string out = scratch_path("comp-bad-out.nc");
    std::filesystem::remove(out);
    // The paper's machine as the controller of the full model's calibration: another machine.
    const Run other = run("compensate " + prog + " --calibration " + cal + " --controller " + std::string(TRICEPT_DATA_DIR) +
                          "/tricept-paper.yaml -o " + out);
    CHECK(other.code == 2);
    CHECK_THAT(other.err, Contains("is a calibration of another machine than the controller's") && Contains("the tool differs by 100.000 mm"));
    // A word compensate does not handle, and a target beyond the stroke.
    const Run word = run("compensate " + write_temp("comp-g5.nc", "G21 G90\nG0 X2 Y0 Z785\nG5 X3\n") + " --calibration " + cal + " -o " + out);
    CHECK(word.code == 2);
    CHECK_THAT(word.err, Contains("compensate: ") && Contains("comp-g5.nc:3:1: unsupported G-code G5"));
    const Run far = run("compensate " + write_temp("comp-far.nc", "G21 G90\nG0 X2 Y0 Z785\nG1 Z1200\n") + " --calibration " + cal + " -o " + out);
    CHECK(far.code == 3);
    CHECK_THAT(far.err, Contains("comp-far.nc:3: the target (2.0000, 0.0000, 1200.0000) mm cannot be compensated: out of stroke: A0 = "));
    CHECK_THAT(far.err, Contains("(stroke [568, 858] mm)"));
    // A program in work coordinates, read as machine coordinates: its points near the origin.
    const Run work = run("compensate " + write_temp("comp-work.nc", "G21 G90\nG0 X10 Y0 Z5\n") + " --calibration " + cal + " -o " + out);
    CHECK(work.code == 3);
    CHECK_THAT(work.err, Contains("comp-work.nc:2: the target (10.0000, 0.0000, 5.0000) mm cannot be compensated: ") &&
                             Contains("in work coordinates? (G54 with --work-offset X,Y,Z"));
    CHECK_FALSE(exists(out));
    for (const Run* r : {&other, &word, &far, &work}) CHECK(std::count(r->err.begin(), r->err.end(), '\n') == 1);
    // A calibration whose recorded nominal has changed since.
    const std::string copy = write_temp("comp-nominal.yaml", slurp(kFull));
    const std::string cal2 = scratch_path("comp-cal2.yaml");
    std::filesystem::remove(cal2);
    REQUIRE(run("calibrate " + meas + " -c " + copy + " -o " + cal2).code == 0);
    std::ofstream(copy, std::ios::app) << "# edited\n";
    const Run changed = run("compensate " + prog + " --calibration " + cal2 + " -o " + out);
    CHECK(changed.code == 2);
    CHECK_THAT(changed.err, Contains("has changed since the calibration"));
    CHECK_FALSE(exists(out));
  }
}

TEST_CASE("compensate --table: the table interpolated at random points gives the exact correction within its printed error",
          "[cli][compensation][table]") {
  using namespace tricept;
  const std::string meas = scratch_path("table-meas.csv"), cal = scratch_path("table-cal.yaml");
  std::filesystem::remove(meas);
  std::filesystem::remove(cal);
  REQUIRE(run("simulate -c " + kFull + " --truth " + truth_config() + " --poses 150 --seed 9 --out " + meas).code == 0);
  REQUIRE(run("calibrate " + meas + " -c " + kFull + " -o " + cal).code == 0);
  const tricept::app::Config calibrated = tricept::app::load_config_file(cal), nominal = tricept::app::load_config_file(kFull);
  const std::string table = scratch_path("table.csv");
  std::filesystem::remove(table);
  const Run r = run("compensate --calibration " + cal + " --table " + table + " --step 40 --json");
  REQUIRE(r.code == 0);
  const auto doc = nlohmann::json::parse(r.out);
  const int n = doc["nodes_per_side"].get<int>();
  CHECK(n == 5);  // 158.6 mm in cells of at most 40 mm: 4 cells
  const double printed = doc["interpolation_error_mm"].get<double>();
  // The table, read as a controller would.
  std::istringstream in(slurp(table));
  std::vector<Eigen::Vector3d> node, d;
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] == '#' || line[0] == 'x') continue;
    std::vector<double> v;
    std::stringstream ss(line);
    for (std::string cell; std::getline(ss, cell, ',');) v.push_back(std::stod(cell));
    REQUIRE(v.size() == 6);
    node.emplace_back(v[0], v[1], v[2]);
    d.emplace_back(v[3], v[4], v[5]);
  }
  REQUIRE(static_cast<int>(d.size()) == n * n * n);
  const Cube cube = *calibrated.cube;
  const double h = cube.side / (n - 1);
  CHECK((node[1] - node[0] - Eigen::Vector3d(h, 0, 0)).norm() <= 1e-6);          // x fastest
  CHECK((node[static_cast<std::size_t>(n)] - node[0] - Eigen::Vector3d(0, h, 0)).norm() <= 1e-6);  // then y
  const auto at = [&](int i, int j, int k) { return d[static_cast<std::size_t>((k * n + j) * n + i)]; };
  std::mt19937_64 rng(10);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  double worst = 0.0, largest = 0.0;
  for (int t = 0; t < 400; ++t) {
    const Eigen::Vector3d Q = cube.lower() + cube.side * Eigen::Vector3d(u(rng), u(rng), u(rng));
    const CompensationResult exact = compensate_point(nominal.model.geometry, calibrated.model.geometry, Q);
    REQUIRE(exact.status == Status::ok);
    const Eigen::Vector3d s = (Q - cube.lower()) / h;
    int c[3];
    double f[3];
    for (int a = 0; a < 3; ++a) {
      c[a] = std::min(n - 2, static_cast<int>(std::floor(s[a])));
      f[a] = s[a] - c[a];
    }
    Eigen::Vector3d interpolated = Eigen::Vector3d::Zero();
    for (int corner = 0; corner < 8; ++corner) {
      const int di = corner & 1, dj = (corner >> 1) & 1, dk = (corner >> 2) & 1;
      interpolated += (di ? f[0] : 1 - f[0]) * (dj ? f[1] : 1 - f[1]) * (dk ? f[2] : 1 - f[2]) * at(c[0] + di, c[1] + dj, c[2] + dk);
    }
    worst = std::max(worst, (interpolated - (exact.commanded_point - Q)).norm());
    largest = std::max(largest, (exact.commanded_point - Q).norm());
  }
  INFO("printed error " << printed << " mm, at random points " << worst << " mm; corrections up to " << largest << " mm");
  // Trilinear interpolation's error of a smooth field peaks near the cells' centres, which the
  // printed error checks; the table's 9 decimals add at most 1e-9 mm.
  CHECK(worst <= printed + 2e-9);
  CHECK(largest > 100.0 * printed);  // the table does correct something
  // --max-error picks the spacing: the stated error holds.
  const Run m = run("compensate --calibration " + cal + " --table " + table + " --max-error 0.005 --json");
  REQUIRE(m.code == 0);
  CHECK(1e3 * nlohmann::json::parse(m.out)["interpolation_error_mm"].get<double>() <= 0.005);
  // Bad combinations: one line, exit 2.
  CHECK(run("compensate --calibration " + cal + " --table " + table).code == 2);
  CHECK(run("compensate --calibration " + cal + " --table " + table + " --step 10 --max-error 1").code == 2);
}

TEST_CASE("calibrate with one temperature column an element: T_NAME columns, each kappa, the calibrated config's expansions, validate",
          "[cli][calibration][temperature]") {
  // The full config and the deviated truth with three thermal inputs (rods, base, platform) in
  // place of the shop's one; the truth's rods expand 20 % more, its base 15 % less. simulate
  // writes T_rods, T_base, T_platform; calibrate identifies the two kappas; the calibrated config
  // carries each input's expansion; validate on a second campaign with its own columns passes.
  const auto elements = [](const std::string& file, double rods, double base) {
    std::string text = slurp(file);
    const std::string shop = "    expansion: {rods: 11.5e-6, base: 11.5e-6, platform: 23.0e-6, tool: 11.5e-6}   # [1/K]\n";
    const std::size_t at = text.find(shop), begin = text.rfind("  - name: thermal.shop", at);
    REQUIRE((at != std::string::npos && begin != std::string::npos));
    text.replace(begin, at + shop.size() - begin,
                 "  - {name: thermal.rods, tolerance: 1.0, distribution: rectangular, expansion: {rods: " + tricept::app::format("%.17g", rods) +
                     "}, sensor_uncertainty: 0.05}\n"
                     "  - {name: thermal.base, tolerance: 1.0, distribution: rectangular, expansion: {base: " +
                     tricept::app::format("%.17g", base) + "}, sensor_uncertainty: 0.05}\n"
                     "  - {name: thermal.platform, tolerance: 1.0, distribution: rectangular, expansion: {platform: 23.0e-6, tool: 11.5e-6}, "
                     "sensor_uncertainty: 0.05}\n");
    return text;
  };
  const std::string nominal = write_temp("elements.yaml", elements(kFull, 11.5e-6, 11.5e-6));
  const std::string truth = write_temp("elements-truth.yaml", elements(std::string(TRICEPT_DATA_DIR) + "/tricept-full-deviated.yaml",
                                                                       1.2 * 11.5e-6, 0.85 * 11.5e-6));
  const std::string meas = scratch_path("elements-meas.csv"), check = scratch_path("elements-check.csv"), cal = scratch_path("elements-cal.yaml");
  for (const std::string& f : {meas, check, cal}) std::filesystem::remove(f);
  REQUIRE(run("simulate -c " + nominal + " --truth " + truth + " --poses 200 --noise 0.002 --temperature-range 15,25 --seed 5 --out " + meas).code == 0);
  REQUIRE(run("simulate -c " + nominal + " --truth " + truth + " --poses 100 --noise 0.002 --temperature-range 15,25 --seed 6 --out " + check).code == 0);
  const std::string header = slurp(meas).substr(slurp(meas).find("\nid,") + 1, 80);
  CHECK(header.rfind("id,A0,A1,A-1,x,y,z,sigma,T_rods,T_base,T_platform\n", 0) == 0);
  // Each element's temperatures drawn on their own: the columns differ on every row.
  {
    std::istringstream in(slurp(meas));
    int rows = 0, apart = 0;
    for (std::string line; std::getline(in, line);) {
      if (line.empty() || line[0] == '#' || line[0] == 'i') continue;
      std::vector<std::string> f;
      std::stringstream ls(line);
      for (std::string cell; std::getline(ls, cell, ',');) f.push_back(cell);
      REQUIRE(f.size() == 11);
      ++rows;
      apart += f[8] != f[9] && f[9] != f[10] && f[8] != f[10];
    }
    CHECK(rows == 200);
    CHECK(apart == rows);
  }
  const Run c = run("calibrate " + meas + " -c " + nominal + " --params auto,thermal.rods,thermal.base --json --out " + cal);
  INFO(c.err);
  REQUIRE(c.code == 0);
  const auto j = nlohmann::json::parse(c.out);
  REQUIRE(j["thermal"].is_array());
  REQUIRE(j["thermal"].size() == 3);
  const double truth_kappa[2] = {0.2, -0.15};
  for (int k = 0; k < 2; ++k) {
    const auto& t = j["thermal"][static_cast<std::size_t>(k)];
    CHECK(t["input"] == (k == 0 ? "thermal.rods" : "thermal.base"));
    CHECK(t["column"] == (k == 0 ? "T_rods" : "T_base"));
    REQUIRE(t["identified"] == true);
    const double z = (t["scale"].get<double>() - truth_kappa[k]) / t["standard_uncertainty"].get<double>();
    INFO(t["input"] << ": kappa " << t["scale"] << " +- " << t["standard_uncertainty"] << ", z = " << z);
    CHECK(std::abs(z) <= 3.5);
  }
  CHECK(j["thermal"][2]["identified"] == false);
  // The columns in another order than the config's inputs: the same fit.
  {
    std::istringstream in(slurp(meas));
    std::string swapped;
    for (std::string line; std::getline(in, line);) {
      if (!line.empty() && line[0] != '#') {
        std::vector<std::string> f;
        std::stringstream ls(line);
        for (std::string cell; std::getline(ls, cell, ',');) f.push_back(cell);
        std::swap(f[8], f[10]);  // T_platform, T_base, T_rods
        line.clear();
        for (std::size_t k = 0; k < f.size(); ++k) line += (k ? "," : "") + f[k];
      }
      swapped += line + "\n";
    }
    const Run c2 = run("calibrate " + write_temp("elements-swapped.csv", swapped) + " -c " + nominal + " --params auto,thermal.rods,thermal.base --json");
    REQUIRE(c2.code == 0);
    const auto j2 = nlohmann::json::parse(c2.out);
    CHECK(j2["thermal"][0]["scale"] == j["thermal"][0]["scale"]);
    CHECK(j2["thermal"][1]["scale"] == j["thermal"][1]["scale"]);
    CHECK(j2["thermal"][0]["column"] == "T_rods");
  }
  // The calibrated config: each input's expansion, (1 + kappa) times the nominal's.
  const tricept::app::Config calibrated = tricept::app::load_config_file(cal);
  REQUIRE(calibrated.expansions.size() == 3);
  CHECK(calibrated.expansions[0].second.rods == Approx(11.5e-6 * (1.0 + j["thermal"][0]["scale"].get<double>())).epsilon(1e-12));
  CHECK(calibrated.expansions[1].second.base == Approx(11.5e-6 * (1.0 + j["thermal"][1]["scale"].get<double>())).epsilon(1e-12));
  CHECK(calibrated.expansions[2].second.platform == 23.0e-6);
  const Run v = run("validate " + cal + " " + check + " --json");
  INFO(v.err);
  REQUIRE(v.code == 0);
  const auto vj = nlohmann::json::parse(v.out);
  INFO(v.out.substr(0, 600));
  const auto& val = vj["validation"];
  CHECK(std::abs(val["mean_d2"].get<double>() - 3.0) <= 3.0 * val["mean_d2_standard_error"].get<double>());
  CHECK(val["verdict"] == "holds");
  // --temperature NAME=T for each element at run time reads the same inputs.
  CHECK(run("point 2 0 785 -c " + cal + " --temperature rods=22,base=21,platform=20.5").code == 0);

  SECTION("an element whose expansion moves the tool point too little: its kappa reported as not determined") {
    // An invar base (1e-7/K): 10 K move its joints by 0.3 um at most, below the 2 um noise.
    const auto invar = [](std::string t) {
      const std::string from = "expansion: {base: ", to = "expansion: {base: 1e-07}";
      const std::size_t at = t.find(from);
      t.replace(at, t.find('}', at) + 1 - at, to);
      return t;
    };
    const std::string n2 = write_temp("elements-invar.yaml", invar(slurp(nominal))), t2 = write_temp("elements-invar-truth.yaml", invar(slurp(truth)));
    const std::string m2 = scratch_path("elements-invar.csv");
    std::filesystem::remove(m2);
    REQUIRE(run("simulate -c " + n2 + " --truth " + t2 + " --poses 200 --noise 0.002 --temperature-range 15,25 --seed 5 --out " + m2).code == 0);
    const Run r = run("calibrate " + m2 + " -c " + n2 + " --params auto,thermal.rods,thermal.base --json");
    REQUIRE(r.code == 0);
    const auto jj = nlohmann::json::parse(r.out);
    CHECK(jj["thermal"][0]["determined"] == true);
    CHECK(jj["thermal"][1]["determined"] == false);
    CHECK(jj["thermal"][1]["standard_uncertainty"].get<double>() > 1.0);
    const Run text = run("calibrate " + m2 + " -c " + n2 + " --params auto,thermal.rods,thermal.base");
    CHECK(text.out.find("warning: thermal.base's kappa is not determined by these data") != std::string::npos);
    CHECK(text.out.find("warning: thermal.rods's kappa") == std::string::npos);
  }

  SECTION("refusals: one line each") {
    const std::string rows = slurp(meas);
    const auto variant = [&](const std::string& name, const std::string& from, const std::string& to) {
      std::string t = rows;
      const std::size_t at = t.find(from);
      REQUIRE(at != std::string::npos);
      t.replace(at, from.size(), to);
      return write_temp(name, t);
    };
    struct Bad {
      std::string args, expect;
    };
    const Bad bad[] = {
        {variant("el-unknown.csv", ",T_base,", ",T_frame,"), "column T_frame: the config has no thermal input thermal.frame"},
        {variant("el-missing.csv", ",T_rods,T_base,T_platform\n", ",T_rods,T_base,other\n"), "thermal.platform has no temperature column (T_platform)"},
        {variant("el-both.csv", ",T_platform\n", ",T\n"), "give one temperature a line (T) or one an element"},
        {variant("el-twice.csv", ",T_base,", ",T_rods,"), "column 'T_rods' given twice"},
    };
    for (const Bad& b : bad) {
      const Run r = run("calibrate " + b.args + " -c " + nominal);
      INFO(b.args << ": " << r.err);
      CHECK(r.code == 2);
      CHECK(r.err.find(b.expect) != std::string::npos);
      CHECK(std::count(r.err.begin(), r.err.end(), '\n') == 1);
    }
    // One column T against three thermal inputs; a thermal input in --params that no column measures.
    const std::string single = write_temp("el-single.csv", "id,A0,A1,A-1,x,y,z,sigma,T\n1,700,700,700,0,0,700,0.002,20\n");
    const Run one = run("calibrate " + single + " -c " + nominal);
    CHECK(one.code == 2);
    CHECK(one.err.find("one temperature a line (column T) but the config has 3 thermal inputs") != std::string::npos);
    const Run params = run("calibrate " + meas + " -c " + nominal + " --params auto,thermal.shop");
    CHECK(params.code == 2);
    CHECK(params.err.find("'thermal.shop': the config's thermal inputs measured are thermal.rods, thermal.base, thermal.platform") !=
          std::string::npos);
  }
}
