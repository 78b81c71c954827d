// tricept-unc as a user runs it: exit codes, stdout/stderr contract, JSON, negative numbers.
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include "cli/commands.hpp"
#include "support/cli_runner.hpp"
#include "support/eigen_matchers.hpp"
#include "io/config.hpp"
#include "io/output.hpp"
#include "tricept/analysis.hpp"
#include "tricept/compensation/compensate.hpp"
#include "tricept/stiffness/loads.hpp"

using Catch::Matchers::Contains;
using tricept::test::IsNear;

using namespace tricept::test;

TEST_CASE("--help and --version", "[cli]") {
  const Run h = run("--help");
  CHECK(h.code == 0);
  CHECK_THAT(h.out, Contains("ik") && Contains("fk") && Contains("point"));
  const Run v = run("--version");
  CHECK(v.code == 0);
  CHECK_THAT(v.out, Contains("tricept-unc 0.1.0"));
  CHECK(run("point --help").code == 0);
}

TEST_CASE("point --json: the documented object, equal to the library's result", "[cli][json]") {
  const Run r = run("point 30 -20 700 --json");
  REQUIRE(r.code == 0);
  CHECK(r.err.empty());
  const auto j = nlohmann::json::parse(r.out);
  for (const char* key : {"pose", "rods", "point", "sensitivity", "covariance", "standard_uncertainty",
                          "expanded_uncertainty", "coverage_factor", "input_covariance", "units"})
    CHECK(j.contains(key));
  CHECK(j["pose"].contains("alpha"));
  const tricept::CircularDesign d;
  const tricept::Sensitivity A = tricept::sensitivity_at_point(d, Eigen::Vector3d(30, -20, 700));
  REQUIRE(A.status == tricept::Status::ok);
  const Eigen::Matrix<double, 5, 5> U_x = tricept::paper_input_covariance();
  // JSON keeps 17 significant digits: the round trip is exact up to the last bit of the sum.
  CHECK_THAT(matrix(j["sensitivity"]), IsNear(A.J_Q_x, 1e-15));
  CHECK_THAT(matrix(j["covariance"]), IsNear(tricept::propagate(A.J_Q_x, U_x), 1e-14));
  CHECK(j["coverage_factor"].get<double>() == 2.0);
  CHECK(j["expanded_uncertainty"][2].get<double>() == Approx(2 * j["standard_uncertainty"][2].get<double>()));
}

TEST_CASE("Negative coordinates, with and without --", "[cli]") {
  const Run a = run("point -16 0 700 --json");
  const Run b = run("point --json -- -16 0 700");
  REQUIRE(a.code == 0);
  REQUIRE(b.code == 0);
  CHECK(a.out == b.out);
  CHECK(nlohmann::json::parse(a.out)["point"][0].get<double>() == -16.0);
}

TEST_CASE("ik and fk round trip through the CLI", "[cli]") {
  const Run ik = run("ik 40 -30 700 --json");
  REQUIRE(ik.code == 0);
  const auto j = nlohmann::json::parse(ik.out);
  CHECK(j["in_stroke"] == nlohmann::json::array({true, true, true}));
  std::ostringstream args;
  args.precision(17);
  args << "fk " << j["rods"][0].get<double>() << ' ' << j["rods"][1].get<double>() << ' ' << j["rods"][2].get<double>()
       << " --json";
  const Run fk = run(args.str());
  REQUIRE(fk.code == 0);
  const auto f = nlohmann::json::parse(fk.out);
  CHECK(std::abs(f["point"][0].get<double>() - 40) < 1e-9);
  CHECK(std::abs(f["point"][1].get<double>() + 30) < 1e-9);
  CHECK(std::abs(f["point"][2].get<double>() - 700) < 1e-9);
  const Run table = run("ik 40 -30 700");
  CHECK(table.code == 0);
  CHECK_THAT(table.out, Contains("alpha") && Contains("deg") && Contains("mm") && Contains("in stroke"));
}

TEST_CASE("mc --cube on the full model: every point's trials kept, the left-out count in the JSON", "[cli][mc]") {
  // Issue 51: it exited 3 for every seed ("the forward kinematics failed in 1 trials" at a
  // corner: the batch Newton's rounding floor, now converged).
  const Run r = run("mc --cube --json -c " + std::string(TRICEPT_DATA_DIR) + "/tricept-full.yaml");
  REQUIRE(r.code == 0);
  const auto j = nlohmann::json::parse(r.out);
  REQUIRE(j["points"].size() == 15);
  for (const auto& p : j["points"]) {
    CHECK(p["failed_trials"]["count"] == 0);
    CHECK(p["failed_trials"]["rule"] == "left out while at most 0.1 % of the trials drawn");
  }
}

TEST_CASE("budget of sqrt(lambda_max): its magnitude is point's, its terms add up to it, at a point and at the cube's worst", "[cli][budget]") {
  // Issue 59: the headline is sqrt(lambda_max(U_y)) but budget split only u(Qx), u(Qy), u(Qz).
  for (const std::string& cfg : {std::string(""), " -c " + std::string(TRICEPT_DATA_DIR) + "/tricept-full.yaml"}) {
    INFO(cfg);
    const char* Q = cfg.empty() ? "2 0 685" : "2 0 785";
    const auto b = nlohmann::json::parse(run(std::string("budget ") + Q + " --json" + cfg).out);
    const auto p = nlohmann::json::parse(run(std::string("point ") + Q + " --json" + cfg).out);
    const auto& l = b["sqrt_lambda_max"];
    CHECK(l["output"] == "sqrt_lambda_max");
    CHECK(l["value"].get<double>() == Approx(p["largest_standard_uncertainty"].get<double>()).epsilon(1e-12));
    double sum = 0.0, shares = 0.0;
    for (const auto& t : l["terms"]) {
      sum += std::pow(t["contribution"].get<double>(), 2);
      shares += t["share"].get<double>();
      CHECK(t["share"].get<double>() >= 0.0);
    }
    CHECK(std::sqrt(sum) == Approx(l["value"].get<double>()).epsilon(1e-12));
    CHECK(shares == Approx(1.0).epsilon(1e-12));
    // The direction is U_y's worst: sqrt(v^T U_y v) is the value.
    const auto& v = l["direction"];
    double q = 0.0;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) q += v[i].get<double>() * p["covariance"][i][j].get<double>() * v[j].get<double>();
    CHECK(std::sqrt(q) == Approx(l["value"].get<double>()).epsilon(1e-9));
    // Over the cube: the budget at the grid's worst point, and point's value there.
    const auto c = nlohmann::json::parse(run("budget --cube --grid 5 --json" + cfg).out);
    const auto& w = c["worst_point"];
    const auto at = w["point"];
    const auto pw = nlohmann::json::parse(run("point " + at[0].dump() + " " + at[1].dump() + " " + at[2].dump() + " --json" + cfg).out);
    CHECK(w["sqrt_lambda_max"]["value"].get<double>() == Approx(pw["largest_standard_uncertainty"].get<double>()).epsilon(1e-12));
  }
  CHECK_THAT(run("budget 2 0 685").out, Contains("sqrt(lambda_max(U_y)) = ") && Contains("the variance v^T U_y v by term"));
}

TEST_CASE("Exit 3: out of stroke, singular, no forward solution", "[cli][errors]") {
  SECTION("ik prints its whole result, then exits 3 for a rod out of stroke") {
    const Run r = run("ik 0 0 100 --json");
    CHECK(r.code == 3);
    const auto j = nlohmann::json::parse(r.out);
    CHECK(j["status"] == "out_of_stroke");
    CHECK(j["in_stroke"] == nlohmann::json::array({false, false, false}));
    CHECK_THAT(r.err, Contains("out of stroke") && Contains("A0 = 214.709"));
  }
  SECTION("point and fk print nothing on stdout") {
    for (const char* args : {"point 0 0 100", "point 0 50 0", "fk 500 500 500", "fk 5000 600 600", "ik 0 50 0"}) {
      INFO(args);
      const Run r = run(args);
      CHECK(r.code == 3);
      CHECK(r.out.empty());
      CHECK_FALSE(r.err.empty());
      CHECK(std::count(r.err.begin(), r.err.end(), '\n') == 1);
    }
  }
  SECTION("fk of lengths without a pose that are out of stroke too says both, the stroke first") {
    const Run r = run("fk 100 100 100");
    CHECK(r.code == 3);
    CHECK_THAT(r.err, Contains("fk: rods (100, 100, 100) mm: rod out of stroke [568, 858] mm: A0 = 100.000000 mm") &&
                          Contains("; and no pose (singular)"));
  }
  SECTION("unreachable with a tool offset") {
    const std::string cfg = write_temp("tool.yaml", R"(machine: {base_radius: 330, platform_radius: 140, rod_length: [568, 858], tool: [50, 0, 0]}
inputs:
  rods: {tolerance: 0.005, distribution: rectangular}
  platform_radius: {tolerance: 0.01, distribution: rectangular}
  base_radius: {tolerance: 0.01, distribution: rectangular}
)");
    const Run r = run("point 10 0 20 --config " + cfg);
    CHECK(r.code == 3);
    CHECK(r.out.empty());
    CHECK_THAT(r.err, Contains("unreachable"));
    std::remove(cfg.c_str());
  }
  SECTION("a point whose |Q|^2 overflows is out of reach, not a singular pose") {
    const Run r = run("point 1e308 1e308 1e308");
    CHECK(r.code == 3);
    CHECK(r.out.empty());
    CHECK_THAT(r.err, Contains("unreachable"));
  }
}

TEST_CASE("Exit 2: usage and config errors, one line on stderr, nothing on stdout", "[cli][errors]") {
  for (const char* args : {"", "point", "point 1 2", "point 1 2 3 4", "point 1 2 abc", "point 1 2 nan", "point inf 0 700",
                           "point 1 2 3x", "point 1e999 0 700", "fk 0 700 700", "fk -700 700 700", "bogus 1 2 3",
                           "point 1 2 3 --config /nonexistent.yaml", "point 1 2 3 --coverage-factor -1"}) {
    INFO(args);
    const Run r = run(args);
    CHECK(r.code == 2);
    CHECK(r.out.empty());
    CHECK(std::count(r.err.begin(), r.err.end(), '\n') == 1);
  }
  const std::string cfg = write_temp("bad.yaml", "machine:\n  base_radius: -1\n");
  const Run r = run("point 2 0 685 --config " + cfg);
  CHECK(r.code == 2);
  CHECK_THAT(r.err, Contains(cfg + ":2: machine.base_radius: must be positive"));
  std::remove(cfg.c_str());
}

TEST_CASE("The paper's file given by --config gives the built-in machine's result", "[cli][config]") {
  const Run a = run("point 2 0 685 --json");
  const Run b = run(std::string("point 2 0 685 --json --config ") + TRICEPT_DATA_DIR "/tricept-paper.yaml");
  REQUIRE(a.code == 0);
  REQUIRE(b.code == 0);
  auto ja = nlohmann::json::parse(a.out);
  auto jb = nlohmann::json::parse(b.out);
  ja.erase("config");
  jb.erase("config");
  CHECK(ja == jb);
}

TEST_CASE("sweep: the paper's cube, JSON, thread-independent output, errors", "[cli][sweep]") {
  const Run a = run("sweep --json --threads 1 --grid 24");
  const Run b = run("sweep --json --threads 2 --grid 24");
  REQUIRE(a.code == 0);
  CHECK(a.out == b.out);  // byte-identical for any thread count
  const auto j = nlohmann::json::parse(a.out);
  for (const char* m : {"direct", "base"}) {
    INFO(m);
    REQUIRE(j["methods"].contains(m));
    const Eigen::MatrixXd lo = matrix(j["methods"][m]["min"]), hi = matrix(j["methods"][m]["max"]);
    CHECK(lo.rows() == 3);
    CHECK((lo.array() <= hi.array()).all());
    CHECK_THAT(lo, IsNear(lo.transpose(), 0.0, 0.0));
  }
  CHECK(j["methods"]["direct"]["extrema"].size() == 6);
  CHECK(j["methods"]["base"]["base_matrices"].size() == 15);
  CHECK(j["worst_rod_margin"]["margin"].get<double>() > 0.0);
  // The worst case: sqrt(lambda_max) attained (certify's 6.097871 um, docs/methods.md) and the
  // base method's bound above it; U = k sqrt(lambda_max) with the given k.
  const auto& worst = j["largest_standard_uncertainty"];
  CHECK(std::abs(worst["direct"]["sqrt_lambda_max"].get<double>() - 6.097871e-3) <= 1e-9);
  CHECK(worst["base_bound"]["sqrt_lambda_max"].get<double>() > worst["direct"]["sqrt_lambda_max"].get<double>());
  CHECK(worst["direct"]["expanded"].get<double>() == 2.0 * worst["direct"]["sqrt_lambda_max"].get<double>());
  const Run k3 = run("sweep --grid 8 -k 3");  // the worst case is a corner: any grid converges to it
  REQUIRE(k3.code == 0);
  CHECK_THAT(k3.out, Contains("worst case over the cube: sqrt(lambda_max(U_y)) = 6.0979 um, U = 18.2936 um (k = 3)"));
  CHECK(run("sweep -k 0").code == 2);
  const Run only = run("sweep --json --method direct --grid 8");
  REQUIRE(only.code == 0);
  CHECK_FALSE(nlohmann::json::parse(only.out)["methods"].contains("base"));
  CHECK_FALSE(nlohmann::json::parse(only.out)["largest_standard_uncertainty"].contains("base_bound"));
  CHECK(run("sweep --method nonsense").code == 2);
  CHECK(run("sweep --grid 1").code == 2);

  const std::string inputs = R"(inputs:
  rods: {tolerance: 0.005, distribution: rectangular}
  platform_radius: {tolerance: 0.01, distribution: rectangular}
  base_radius: {tolerance: 0.01, distribution: rectangular}
)";
  const std::string no_cube = write_temp("nocube.yaml", "machine: {base_radius: 330, platform_radius: 140, rod_length: [568, 858]}\n" + inputs);
  const Run n = run("sweep --config " + no_cube);
  CHECK(n.code == 2);
  CHECK_THAT(n.err, Contains("workspace.cube: missing key"));
  const std::string big = write_temp("bigcube.yaml", "machine: {base_radius: 330, platform_radius: 140, rod_length: [568, 858]}\n" + inputs +
                                                         "workspace:\n  cube: {center: [0, 0, 700], side: 400}\n");
  const Run o = run("sweep --config " + big);
  CHECK(o.code == 3);
  CHECK(o.out.empty());
  CHECK_THAT(o.err, Contains("the cube leaves the workspace") && Contains("outside the stroke"));
  std::remove(no_cube.c_str());
  std::remove(big.c_str());
}

TEST_CASE("maps: CSV and PNG files, complete or not at all", "[cli][maps]") {
  namespace fs = std::filesystem;
  const std::string dir = scratch_path("maps");
  fs::remove_all(dir);
  SECTION("CSV only") {
    const Run r = run("maps --no-plots --grid 8 --face-grid 5 --json --out " + dir);
    REQUIRE(r.code == 0);
    const auto j = nlohmann::json::parse(r.out);
    CHECK(j["files"].size() == 193);  // 12 direct + 180 base maps + the faces
    std::ifstream f(dir + "/base_A0-A1_QxQx_min.csv");
    std::string l1, l2, l3, l4;
    std::getline(f, l1);
    std::getline(f, l2);
    std::getline(f, l3);
    std::getline(f, l4);
    CHECK_THAT(l1, Contains("U_x[1,2]") && Contains("minimum of U_y[1,1]"));
    CHECK_THAT(l3, Contains("alpha [deg]") && Contains("value ["));
    CHECK(std::count(l4.begin(), l4.end(), ',') == 3);
    for (const auto& e : fs::directory_iterator(dir)) CHECK(e.path().filename().string()[0] != '.');  // no staging left
  }
  SECTION("with plots, when gnuplot is there") {
    if (std::system("command -v gnuplot >/dev/null 2>&1") != 0) {
      WARN("gnuplot not installed: plot rendering not tested");
      return;
    }
    const Run r = run("maps --grid 6 --face-grid 4 --out " + dir);
    REQUIRE(r.code == 0);
    CHECK(fs::file_size(dir + "/largest_uncertainty_faces.png") > 1000);
    CHECK(fs::file_size(dir + "/direct_QzQz_max.png") > 1000);
    std::ifstream png(dir + "/direct_QzQz_max.png", std::ios::binary);
    char magic[4] = {};
    png.read(magic, 4);
    CHECK(std::string(magic + 1, 3) == "PNG");
  }
  SECTION("without gnuplot: exit 2 before anything is written") {
    const std::string cmd = "env PATH=/nonexistent " + cli_path() + " maps --grid 6 --out " + dir +
                            "/sub >/dev/null 2>&1";
    const int status = std::system(cmd.c_str());
    CHECK(WEXITSTATUS(status) == 2);
    CHECK_FALSE(fs::exists(dir + "/sub"));
  }
  SECTION("an output folder that cannot be made") {
    const Run r = run("maps --no-plots --grid 6 --out /proc/forbidden");
    CHECK(r.code == 2);
    CHECK_THAT(r.err, Contains("cannot create the output folder"));
  }
  fs::remove_all(dir);
}

TEST_CASE("cube --certify: a proved bound on the largest side, and its errors", "[cli][cube][certify]") {
  const Run r = run("cube --certify --json");
  REQUIRE(r.code == 0);
  const auto j = nlohmann::json::parse(r.out);
  const auto& c = j["certified"];
  CHECK(c["converged"] == true);
  CHECK(c["tolerance"].get<double>() == 0.01);
  // The paper's machine: the cube reported is the larger of the search's and the proof's, and
  // the bound lies at most the tolerance above it.
  CHECK(j["cube"]["side"].get<double>() == c["side_attained"].get<double>());
  CHECK(c["side_attained"].get<double>() >= 185.047);
  CHECK(c["side_upper_bound"].get<double>() >= c["side_attained"].get<double>());
  CHECK(c["gap"].get<double>() <= 0.01);
  CHECK(j["margin"].get<double>() >= 0.0);
  const Run both = run("cube --certify --check");
  CHECK(both.code == 2);
  CHECK_THAT(both.err, Contains("excludes"));
  CHECK(run("cube --certify --certify-tol 0").code == 2);
}

TEST_CASE("cube: the largest cube, and --check of the config's cube", "[cli][cube]") {
  const Run r = run("cube --json");
  REQUIRE(r.code == 0);
  const auto j = nlohmann::json::parse(r.out);
  CHECK(j["inside_workspace"] == true);
  // The largest cube the search finds for the paper's machine (docs/methods.md): its side to the
  // printed 3 decimals, touching the stroke (margin 0 within the side tolerance of 1e-6 mm).
  CHECK(j["cube"]["side"].get<double>() == Approx(185.047).margin(5e-4));
  CHECK(j["margin"].get<double>() >= 0.0);
  CHECK(j["margin"].get<double>() <= 1e-5);
  CHECK(j["rods"].size() == 3);
  const Run c = run("cube --check --json");
  REQUIRE(c.code == 0);
  CHECK(nlohmann::json::parse(c.out)["margin"].get<double>() == Approx(17.620592).margin(1e-5));
  const std::string big = write_temp("cube-big.yaml", R"(machine: {base_radius: 330, platform_radius: 140, rod_length: [568, 858]}
inputs:
  rods: {tolerance: 0.005, distribution: rectangular}
  platform_radius: {tolerance: 0.01, distribution: rectangular}
  base_radius: {tolerance: 0.01, distribution: rectangular}
workspace:
  cube: {center: [0, 0, 700], side: 400}
)");
  const Run o = run("cube --check --config " + big);
  CHECK(o.code == 3);
  CHECK_THAT(o.out, Contains("OUTSIDE the workspace"));
  CHECK_THAT(o.err, Contains("leaves the workspace"));
  std::remove(big.c_str());
}

TEST_CASE("mc, budget and the coverage ellipsoid through the CLI", "[cli][mc]") {
  SECTION("mc at a point: JSON, and byte-identical for any thread count") {
    const Run a = run("mc 2 0 685 --trials 20000 --threads 1 --json");
    const Run b = run("mc 2 0 685 --trials 20000 --threads 2 --json");
    REQUIRE(a.code == 0);
    CHECK(a.out == b.out);
    const auto j = nlohmann::json::parse(a.out);
    CHECK(j["trials"] == 20000);
    for (const char* key : {"mean", "covariance", "coverage_interval", "validation", "gum_covariance"}) CHECK(j.contains(key));
    CHECK(j["validation"].size() == 3);
    CHECK(j["validation"][0].contains("passed"));
    CHECK(matrix(j["covariance"]).rows() == 3);
    CHECK(run("mc 2 0 685 --trials 20000 --seed 5 --json").out != a.out);
  }
  SECTION("mc --cube: the 15 points, each with the GUM result of `point` and an MC result near it") {
    const Run r = run("mc --cube --trials 4000 --json");
    REQUIRE(r.code == 0);
    const auto points = nlohmann::json::parse(r.out)["points"];
    REQUIRE(points.size() == 15);
    CHECK(points[0]["name"] == "corner ---");
    CHECK(points[14]["name"] == "centre");
    for (const auto& p : points) {
      INFO(p["name"]);
      CHECK(p["trials"] == 4000);
      const Eigen::Vector3d Q(p["point"][0].get<double>(), p["point"][1].get<double>(), p["point"][2].get<double>());
      CHECK(((Q - Eigen::Vector3d(2, 0, 685)).cwiseAbs().array() <= 79.3 + 1e-9).all());  // on the cube
      // The GUM covariance is exactly what `point` gives there.
      const Run g = run(tricept::app::format("point --json -- %.17g %.17g %.17g", Q[0], Q[1], Q[2]));
      REQUIRE(g.code == 0);
      const Eigen::MatrixXd U_gum = matrix(p["gum_covariance"]);
      CHECK((U_gum - matrix(nlohmann::json::parse(g.out)["covariance"])).cwiseAbs().maxCoeff() <= 1e-15 * U_gum.norm());
      // Monte Carlo's standard deviations agree with the GUM's within 5 standard errors: the
      // standard error of a standard deviation from n trials is about u / sqrt(2 (n - 1)) for
      // near-normal output (1.1 % at n = 4000).
      for (int k = 0; k < 3; ++k) {
        const double u_mc = p["standard_uncertainty"][static_cast<std::size_t>(k)].get<double>();
        const double u_gum = std::sqrt(U_gum(k, k));
        CHECK(std::abs(u_mc - u_gum) <= 5.0 * u_gum / std::sqrt(2.0 * 3999.0));
      }
    }
  }
  SECTION("mc errors") {
    CHECK(run("mc 0 0 100 --trials 1000").code == 3);
    CHECK(run("mc --cube 1 2 3").code == 2);
    CHECK(run("mc 1 2").code == 2);
    CHECK(run("mc 2 0 685 --trials 1").code == 2);
  }
  SECTION("budget at a point sums to the variance; over the cube") {
    const Run r = run("budget 2 0 685 --json");
    REQUIRE(r.code == 0);
    const auto j = nlohmann::json::parse(r.out);
    for (const auto& c : j["budget"]) {
      double sum = c["covariance_share"].get<double>();
      double last = 1e300;
      for (const auto& i : c["inputs"]) {
        sum += i["share"].get<double>();
        CHECK(i["contribution"].get<double>() <= last);  // sorted
        last = i["contribution"].get<double>();
      }
      CHECK(sum == Approx(1.0).epsilon(1e-12));
    }
    const Run cube = run("budget --cube --grid 5 --json");
    REQUIRE(cube.code == 0);
    double dominant = 0.0;
    const auto jc = nlohmann::json::parse(cube.out);
    for (const auto& i : jc["budget"][0]["inputs"]) dominant += i["dominant_fraction"].get<double>();
    CHECK(dominant == Approx(1.0));
  }
  SECTION("point: the coverage ellipsoid and a coverage probability") {
    const Run r = run("point 2 0 685 -p 0.95 --json");
    REQUIRE(r.code == 0);
    const auto j = nlohmann::json::parse(r.out);
    CHECK(j["coverage_factor"].get<double>() == Approx(1.959963984540054));
    CHECK(j["coverage_ellipsoid"]["axes"].size() == 3);
    CHECK(j["largest_standard_uncertainty"].get<double>() >= j["standard_uncertainty"][1].get<double>());
    CHECK(run("point 2 0 685 -p 0.95 -k 2").code == 2);
  }
}

namespace {

/// Starts tricept-unc with `args` in the background, sends `signal` after `delay_s`, and returns
/// the exit code and the seconds from the signal to the exit (whole run less the delay).
std::pair<int, double> run_and_signal(const std::string& args, const char* signal, double delay_s) {
  const std::string base = scratch_path("signal");
  const std::string script = "( " + cli_path() + " " + args + " >/dev/null 2>/dev/null & pid=$!; sleep " +
                             std::to_string(delay_s) + "; kill -" + signal + " $pid; wait $pid; echo $? >" + base + ".rc )";
  const auto t0 = std::chrono::steady_clock::now();
  std::system(("bash -c '" + script + "'").c_str());
  const double total = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::ifstream f(base + ".rc");
  int rc = -1;
  f >> rc;
  std::remove((base + ".rc").c_str());
  return {rc, total - delay_s};
}

}  // namespace

TEST_CASE("SIGINT and SIGTERM stop long commands promptly, leaving no partial output", "[cli][interrupt]") {
  namespace fs = std::filesystem;
  SECTION("sweep, SIGINT: exit 130") {
    const auto [rc, seconds] = run_and_signal("sweep --grid 400", "INT", 1.0);
    CHECK(rc == 130);
    CHECK(seconds < 2.0);
  }
  SECTION("certify of the full model, SIGINT: exit 130") {
    // A calibrated machine (33 inputs, a dense posterior) to a tolerance of 1e-9 on one thread:
    // about 3 s here (data/tricept-full.yaml itself certifies in 0.4 s at any tolerance).
    const std::string data = std::string(TRICEPT_DATA_DIR) + "/";
    const std::string meas = scratch_path("signal-meas.csv"), calibrated = scratch_path("signal-calibrated.yaml");
    REQUIRE(run("simulate --config " + data + "tricept-full.yaml --truth " + data +
                "tricept-full-deviated.yaml --poses 200 --noise 0.002 --seed 3 --out " + meas)
                .code == 0);
    REQUIRE(run("calibrate " + meas + " --config " + data + "tricept-full.yaml --out " + calibrated).code == 0);
    const auto [rc, seconds] = run_and_signal("certify --tol 1e-9 --threads 1 --config " + calibrated, "INT", 1.0);
    CHECK(rc == 130);
    CHECK(seconds < 2.0);
    std::remove(meas.c_str());
    std::remove(calibrated.c_str());
  }
  SECTION("cube --certify, SIGTERM: exit 143") {
    const auto [rc, seconds] = run_and_signal("cube --certify --certify-tol 1e-5", "TERM", 1.0);
    CHECK(rc == 143);
    CHECK(seconds < 2.0);
  }
  SECTION("mc, SIGTERM: exit 143") {
    const auto [rc, seconds] = run_and_signal("mc --cube --trials 5000000", "TERM", 1.0);
    CHECK(rc == 143);
    CHECK(seconds < 2.0);
  }
  SECTION("path, SIGTERM: no output file, no temporary") {
    const std::string dir = scratch_path("long-int");
    fs::remove_all(dir);
    fs::create_directories(dir);
    std::ofstream(dir + "/segment.csv") << "x,y,z\n0,0,700\n50,0,700\n";
    const std::vector<std::pair<std::string, const char*>> runs{
        {"path --densify 0.000001 " + dir + "/segment.csv -o " + dir + "/rows.csv", "TERM"}};  // 50 million points
    for (const auto& [args, signal] : runs) {
      INFO(args);
      const auto [rc, seconds] = run_and_signal(args, signal, 1.0);
      CHECK(rc == (std::string(signal) == "INT" ? 130 : 143));
      CHECK(seconds < 2.0);
      CHECK(names_in(dir) == std::vector<std::string>{"segment.csv"});
    }
    fs::remove_all(dir);
  }
  SECTION("maps: earlier files stay intact, no staging folder, no new file") {
    const std::string dir = scratch_path("maps-int");
    fs::remove_all(dir);
    fs::create_directories(dir);
    std::ofstream(dir + "/direct_QxQx_min.csv") << "an earlier result\n";
    const auto [rc, seconds] = run_and_signal("maps --no-plots --grid 400 --out " + dir, "INT", 1.0);
    CHECK(rc == 130);
    CHECK(seconds < 2.0);
    CHECK(names_in(dir) == std::vector<std::string>{"direct_QxQx_min.csv"});
    std::ifstream f(dir + "/direct_QxQx_min.csv");
    std::string line;
    std::getline(f, line);
    CHECK(line == "an earlier result");
    fs::remove_all(dir);
  }
}

TEST_CASE("SIGINT stops calibrate and report promptly, leaving no output file", "[cli][interrupt][calibration]") {
  // 10^5 measurements of the full model (about 7 s uninterrupted). The measurement loops and
  // every residual evaluation poll the flag, so the stop waits at most for a QR factorisation of
  // the 3 10^5 x 31 Jacobian (0.5-0.9 s measured). First stage only in .ci/run: under ASan those
  // factorisations take 10 to 20 times as long, and report's analyses between their polls
  // (2.9 s after the signal once, against the 2 s asked).
  namespace fs = std::filesystem;
  const std::string dir = scratch_path("calibrate-int");
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string data = TRICEPT_DATA_DIR;
  const std::string full = " -c " + data + "/tricept-full.yaml";
  REQUIRE(run("simulate --truth " + data + "/tricept-full-deviated.yaml" + full + " --poses 100000 --noise 0.002 -o " + dir + "/meas.csv").code == 0);
  for (const double delay : {1.0, 3.0}) {
    INFO("signal after " << delay << " s");
    const auto [rc, seconds] = run_and_signal("calibrate " + dir + "/meas.csv" + full + " -o " + dir + "/cal.yaml", "INT", delay);
    CHECK(rc == 130);
    CHECK(seconds < 2.0);
    CHECK(names_in(dir) == std::vector<std::string>{"meas.csv"});
  }
  {
    const auto [rc, seconds] = run_and_signal("report --mc-trials 10000000 -o " + dir + "/report.html", "INT", 1.0);
    CHECK(rc == 130);
    CHECK(seconds < 2.0);
    CHECK(names_in(dir) == std::vector<std::string>{"meas.csv"});
  }
  fs::remove_all(dir);
}

namespace {

/// Runs a bash script with tricept-unc as $T: the exit code, stdout and stderr.
Run run_bash(const std::string& script) {
  static int counter = 0;
  const std::string base = scratch_path("bash") + std::to_string(counter++);
  std::ofstream(base + ".sh") << "T=" << cli_path() << "\n" << script << "\n";
  const int status = std::system(("bash " + base + ".sh >" + base + ".out 2>" + base + ".err </dev/null").c_str());
  Run r;
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = slurp(base + ".out");
  r.err = slurp(base + ".err");
  for (const char* ext : {".sh", ".out", ".err"}) std::remove((base + ext).c_str());
  return r;
}

std::size_t lines_of(const std::string& s) { return static_cast<std::size_t>(std::count(s.begin(), s.end(), '\n')); }

}  // namespace

TEST_CASE("A full disk, a failing device, a closed pipe: one line, the documented code, no partial file", "[cli][faults]") {
  namespace fs = std::filesystem;
  const std::string dir = scratch_path("faults");
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string data = TRICEPT_DATA_DIR;
  const std::string full = " -c " + data + "/tricept-full.yaml";
  const std::string meas = dir + "/meas.csv", path_csv = dir + "/path.csv";
  REQUIRE(run("simulate --truth " + data + "/tricept-full-deviated.yaml" + full + " --poses 40 --noise 0.002 -o " + meas).code == 0);
  {
    std::ofstream f(path_csv);
    f << "x,y,z\n";
    for (int i = 0; i < 4000; ++i) f << "10.000,0.000,700.000\n";  // 21 bytes a line
  }
  const std::vector<std::string> inputs{"meas.csv", "path.csv"};

  SECTION("/dev/full as the output of every command that writes a file: exit 5, the device untouched") {
    // (--force: 40 poses of the deviated machine fail the chi-square test, and the write is what is tested.)
    for (const std::string& cmd : {"calibrate " + meas + full + " -o /dev/full --force", "path " + path_csv + " -o /dev/full",
                                   "simulate --truth " + data + "/tricept-full-deviated.yaml" + full + " --poses 5 -o /dev/full",
                                   "plan --poses 12" + full + " -o /dev/full", std::string("report --mc-trials 1000 -o /dev/full")}) {
      INFO(cmd);
      const Run r = run(cmd);
      CHECK(r.code == 5);
      CHECK_THAT(r.err, Contains("output error: ") && Contains("cannot write '/dev/full': No space left on device"));
      CHECK(lines_of(r.err) == 1);
      CHECK(fs::is_character_file("/dev/full"));  // written in place, not replaced by a renamed file
    }
  }
  SECTION("stdout on a full device: exit 5, one line") {
    const Run r = run_bash("$T sweep > /dev/full");
    CHECK(r.code == 5);
    CHECK(r.err == "tricept-unc: output error: cannot write to standard output: No space left on device\n");
  }
  SECTION("a file size limit (EFBIG, the full disk's error for one file): exit 5, no file and no temporary left") {
    for (const std::string& cmd : {"path " + path_csv + " -o " + dir + "/out.csv", "calibrate " + meas + full + " -o " + dir + "/cal.yaml --force",
                                   "plan --poses 40" + full + " -o " + dir + "/plan.csv",
                                   "maps --no-plots --grid 10 --face-grid 6 --out " + dir + "/maps"}) {
      INFO(cmd);
      // ulimit -f counts 1024-byte blocks; SIGXFSZ ignored, so write() fails with EFBIG.
      const Run r = run_bash("trap '' XFSZ; ulimit -f 2; exec $T " + cmd);
      CHECK(r.code == 5);
      CHECK_THAT(r.err, Contains("output error: cannot write") && Contains("File too large"));
      CHECK(lines_of(r.err) == 1);
      std::vector<std::string> left = names_in(dir);
      if (fs::exists(dir + "/maps")) {
        CHECK(names_in(dir + "/maps").empty());  // no map and no staging folder
        left.erase(std::find(left.begin(), left.end(), "maps"));
      }
      CHECK(left == inputs);
    }
    // design: its checkpoint keeps whole lines (a partly written one is cut off again), and no
    // front file is written.
    const std::string spec = dir + "-spec.yaml";
    std::ofstream(spec) << "base: paper\nparameters:\n  machine.base_radius: [280, 400]\n  machine.platform_radius: [100, 180]\n"
                           "constraints:\n  cube: {center: [2, 0, 685], side: 158.6}\nobjectives: [sqrt_lambda_max, tolerance_cost]\n"
                           "search: {screening: 32, population: 8, generations: 2, seed: 1}\n";
    const Run r = run_bash("trap '' XFSZ; ulimit -f 4; exec $T design " + spec + " --out " + dir + "/design");
    std::remove(spec.c_str());
    CHECK(r.code == 5);
    CHECK_THAT(r.err, Contains("output error: design: " + dir + "/design/designs.csv: write failed: File too large"));
    CHECK(lines_of(r.err) == 1);
    CHECK(names_in(dir + "/design") == std::vector<std::string>{"designs.csv"});
    const std::string checkpoint = slurp(dir + "/design/designs.csv");
    CHECK(checkpoint.size() <= 4096);
    CHECK(lines_of(checkpoint) > 2);
    CHECK(checkpoint.back() == '\n');
  }
  SECTION("stdout's reader exits (| head): exit 141 and nothing on stderr, with SIGPIPE default or ignored") {
    for (const std::string trap : {"", "trap '' PIPE; "}) {
      INFO("'" << trap << "'");
      const Run r = run_bash(trap + "$T path " + path_csv + " 2>" + dir + "/err | head -n 2 >/dev/null; echo ${PIPESTATUS[0]}");
      CHECK(r.out == "141\n");
      CHECK(slurp(dir + "/err").empty());
    }
  }
  SECTION("an input pipe that closes mid-line: the cut line is named, exit 2, no output file") {
    const Run r = run_bash("head -c 1000 " + path_csv + " | $T path - -o " + dir + "/cut.csv");
    CHECK(r.code == 2);
    CHECK(r.err == "tricept-unc: usage error: path: <stdin>:49: expected 3 fields as in the header, got 2\n");
    CHECK(names_in(dir) == inputs);
  }
  SECTION("a folder or a link as the output file") {
    const Run r = run("path " + path_csv + " -o " + dir);
    CHECK(r.code == 2);
    CHECK_THAT(r.err, Contains("cannot write '" + dir + "': it is a folder"));
    fs::create_symlink(dir + "/target.csv", dir + "/link.csv");
    REQUIRE(run("path " + path_csv + " -o " + dir + "/link.csv").code == 0);
    CHECK(fs::is_symlink(dir + "/link.csv"));  // the link stays, its file is written
    CHECK(lines_of(slurp(dir + "/target.csv")) == 4001);
  }
  fs::remove_all(dir);
}

TEST_CASE("maps output is byte-identical for any thread count", "[cli][determinism]") {
  namespace fs = std::filesystem;
  const std::string a = scratch_path("det-a");
  const std::string b = scratch_path("det-b");
  REQUIRE(run("maps --no-plots --grid 10 --face-grid 6 --threads 1 --out " + a).code == 0);
  REQUIRE(run("maps --no-plots --grid 10 --face-grid 6 --threads 2 --out " + b).code == 0);
  int n = 0;
  for (const auto& e : fs::directory_iterator(a)) {
    ++n;
    CHECK(slurp(e.path().string()) == slurp(b + "/" + e.path().filename().string()));
  }
  CHECK(n == 193);
  fs::remove_all(a);
  fs::remove_all(b);
}

TEST_CASE("The full error model through point, sweep, mc and budget", "[cli][full]") {
  const std::string cfg = std::string(" --config ") + TRICEPT_DATA_DIR "/tricept-full.yaml";
  const Run p = run("point 2 0 785 --json" + cfg);
  REQUIRE(p.code == 0);
  const auto jp = nlohmann::json::parse(p.out);
  REQUIRE(jp["inputs"].size() == 32);
  CHECK(jp["sensitivity_units"][31] == "mm/K");
  CHECK(jp["sensitivity_units"][28] == "mm/1");
  const Eigen::MatrixXd A = matrix(jp["sensitivity"]), U_x = matrix(jp["input_covariance"]);
  CHECK_THAT(matrix(jp["covariance"]), IsNear(A * U_x * A.transpose(), 1e-13));
  // Item e has no effect; the lead errors are correlated in U_x (coefficient 0.5).
  CHECK(std::abs(A(0, 21)) + std::abs(A(2, 21)) < 1e-12);
  CHECK(U_x(28, 29) == Approx(0.5 * 1e-10).epsilon(1e-12));

  const Run s = run("sweep --json --grid 16" + cfg);
  REQUIRE(s.code == 0);
  const auto js = nlohmann::json::parse(s.out);
  CHECK(js["route"] == "autodiff of the full model");
  CHECK_FALSE(js["methods"].contains("base"));
  // The point's U_y lies within the sweep's range over the cube (the point is inside it).
  const Eigen::MatrixXd lo = matrix(js["methods"]["direct"]["min"]), hi = matrix(js["methods"]["direct"]["max"]);
  const Eigen::MatrixXd U = matrix(jp["covariance"]);
  for (int k = 0; k < 3; ++k)
    for (int l = 0; l < 3; ++l) {
      CHECK(U(k, l) >= lo(k, l) - 1e-18);
      CHECK(U(k, l) <= hi(k, l) + 1e-18);
    }
  const Run b = run("budget 2 0 785 --json" + cfg);
  REQUIRE(b.code == 0);
  const auto jb = nlohmann::json::parse(b.out);
  REQUIRE(jb["budget"][0]["inputs"].size() == 32);
  double share = jb["budget"][0]["covariance_share"].get<double>();
  for (const auto& row : jb["budget"][0]["inputs"]) share += row["share"].get<double>();
  CHECK(share == Approx(1.0).epsilon(1e-12));
  const Run m = run("mc 2 0 785 --json --trials 20000" + cfg);
  REQUIRE(m.code == 0);
  CHECK_THAT(nlohmann::json::parse(m.out).dump(), Contains("correlated inputs joint normal"));
}

TEST_CASE("certify: certified enclosures as JSON, and its errors", "[cli][certify]") {
  const Run r = run("certify --json --tol 0.05");
  REQUIRE(r.code == 0);
  const auto j = nlohmann::json::parse(r.out);
  const Eigen::MatrixXd lower = matrix(j["lower"]), upper = matrix(j["upper"]), lo = matrix(j["min"]), hi = matrix(j["max"]);
  REQUIRE(lower.rows() == 3);
  REQUIRE(lower.cols() == 3);
  CHECK((lower.array() <= lo.array()).all());
  CHECK((lo.array() <= hi.array()).all());
  CHECK((hi.array() <= upper.array()).all());
  CHECK(j["premises"]["rods_in_stroke"] == true);
  CHECK(j["largest_standard_uncertainty"]["bound"].get<double>() >= j["largest_standard_uncertainty"]["attained"].get<double>());
  // A cube the rods cannot cover: exit 3, naming a rod whose certified range leaves the stroke
  // (the library's stroke margin over the certified ranges).
  const std::string wide = write_temp("certify-wide.yaml", R"(machine: {base_radius: 330, platform_radius: 140, rod_length: [568, 858]}
inputs:
  rods: {tolerance: 0.005, distribution: rectangular}
  platform_radius: {tolerance: 0.01, distribution: rectangular}
  base_radius: {tolerance: 0.01, distribution: rectangular}
workspace:
  cube: {center: [0, 0, 700], side: 240}
)");
  // Refused before any box is certified, in the words of every command that covers the cube (the
  // library's in_stroke flag over the certified ranges is tested in test_certify.cpp).
  const Run w = run("certify --tol 0.1 --config " + wide);
  CHECK(w.code == 3);
  CHECK_THAT(w.err, Contains("certify: cube centre (0, 0, 700) mm, side 240 mm: the cube leaves the workspace: rod A1 reaches "
                             "920.477139 mm at Q = (120.000, -120.000, 820.000) mm, outside the stroke [568, 858] mm"));
  // The sweep's direct extrema lie within the certified enclosure.
  const auto s = nlohmann::json::parse(run("sweep --json --method direct --grid 16").out);
  CHECK((lower.array() <= matrix(s["methods"]["direct"]["min"]).array()).all());
  CHECK((matrix(s["methods"]["direct"]["max"]).array() <= upper.array()).all());
  // A full model takes the implicit function theorem's route: a small cube of data/tricept-full.yaml, coarse.
  std::string text = slurp(TRICEPT_DATA_DIR "/tricept-full.yaml");
  text.replace(text.find("side: 158.6"), 11, "side: 4.0");
  const Run full = run("certify --json --tol 0.2 --config " + write_temp("full-small.yaml", text));
  REQUIRE(full.code == 0);
  const auto jf = nlohmann::json::parse(full.out);
  CHECK(jf["route"] == "implicit function theorem of the full model");
  const Run p = run("point --json 2 0 785 --config " + write_temp("full-small.yaml", text));
  const Eigen::MatrixXd U = matrix(nlohmann::json::parse(p.out)["covariance"]);
  CHECK((matrix(jf["lower"]).array() <= U.array()).all());
  CHECK((U.array() <= matrix(jf["upper"]).array()).all());
  // The enforced bound is printed as it is (CLI11's own message printed 1e-9 as 0.000000).
  const Run zero = run("certify --tol 0");
  CHECK(zero.code == 2);
  CHECK_THAT(zero.err, Contains("--tol: Value 0 not in range [1e-09, 0.5]"));
  CHECK(run("certify --tol abc").code == 2);
}

TEST_CASE("Options and arguments take the one number rule: hex, inf, padding and a fraction for a count refused", "[cli][numbers]") {
  const auto refused = [](const std::string& args, const std::string& message) {
    const Run r = run(args);
    CAPTURE(args, r.err);
    CHECK(r.code == 2);
    CHECK(r.out.empty());
    CHECK_THAT(r.err, Contains(message));
  };
  refused("sweep --grid 0x10", "--grid: '0x10' is not a number");  // CLI11 alone read 16
  refused("sweep --grid 1e1", "--grid: '1e1' is not a whole number");
  refused("sweep --grid ' 10'", "--grid: ' 10' is not a number");
  refused("point 0 0 700 -k 0x2", "--coverage-factor: '0x2' is not a number");
  refused("point 0 0 700 -k nan", "--coverage-factor: 'nan' is not a finite number");
  // A coverage factor is a small number (issue 51: -k 1e9 was taken).
  refused("point 0 0 700 -k 1e9", "--coverage-factor: Value 1e9 not in range [0.1, 10]");
  refused("sweep -k 11", "--coverage-factor: Value 11 not in range [0.1, 10]");
  refused("certify --tol 1e-400", "--tol: '1e-400' is out of the range of a double");
  refused("point 0 0 0x2BC", "point: Z '0x2BC' is not a number");
  refused("point 0 0 inf", "point: Z 'inf' is not a finite number");
  // A leading + is a number everywhere.
  const Run plus = run("point --json +2 0 +685 -k +2");
  CHECK(plus.code == 0);
  CHECK(plus.out == run("point --json 2 0 685 -k 2").out);
}

TEST_CASE("docs/methods.md's headline numbers are what the commands print", "[cli][docs]") {
  // Each number as docs/methods.md prints it (the same digits, by the same format): a change of
  // the method that moves one fails here, and the page is updated with it.
  const auto e6 = [](double v) { return tricept::app::format("%.6e", v); };
  const auto f6 = [](double v) { return tricept::app::format("%.6f", v); };
  const Run r = run("certify --json");
  REQUIRE(r.code == 0);
  const auto d = nlohmann::json::parse(r.out);
  const char* const table[6][5] = {
      {"Qx,Qx", "2.049015e-05", "2.050147e-05", "3.479635e-05", "3.480572e-05"},
      {"Qx,Qy", "-2.712832e-06", "-2.707548e-06", "2.707548e-06", "2.712832e-06"},
      {"Qx,Qz", "-1.360437e-06", "-1.358602e-06", "1.269982e-06", "1.271666e-06"},
      {"Qy,Qy", "2.013979e-05", "2.015134e-05", "3.493278e-05", "3.494311e-05"},
      {"Qy,Qz", "-1.546614e-06", "-1.543783e-06", "1.543783e-06", "1.546614e-06"},
      {"Qz,Qz", "6.822640e-06", "6.825046e-06", "9.610770e-06", "9.613379e-06"}};
  const int ij[6][2] = {{0, 0}, {0, 1}, {0, 2}, {1, 1}, {1, 2}, {2, 2}};
  for (int e = 0; e < 6; ++e) {
    CAPTURE(table[e][0]);
    const int i = ij[e][0], j = ij[e][1];
    CHECK(e6(d["lower"][i][j].get<double>()) == table[e][1]);
    CHECK(e6(d["min"][i][j].get<double>()) == table[e][2]);
    CHECK(e6(d["max"][i][j].get<double>()) == table[e][3]);
    CHECK(e6(d["upper"][i][j].get<double>()) == table[e][4]);
  }
  const auto& l = d["largest_standard_uncertainty"];
  CHECK(f6(1e3 * l["bound"].get<double>()) == "6.099045");     // um, certified
  CHECK(f6(1e3 * l["attained"].get<double>()) == "6.097871");  // um, at (81.3, -79.3, 764.3)
  CHECK(l["at"] == nlohmann::json::array({81.3, -79.3, 764.3}));
  const auto& rods = d["premises"]["rods"];
  CHECK(tricept::app::format("%.3f", rods[1]["min"]["bound"].get<double>()) == "587.841");
  CHECK(tricept::app::format("%.3f", rods[1]["max"]["bound"].get<double>()) == "840.628");
  // The largest standard uncertainty on the cube's faces (maps): 4.54-6.10 um.
  const Run m = run("maps --no-plots --json --out " + scratch_dir() + "/headline-maps");
  REQUIRE(m.code == 0);
  const auto maps = nlohmann::json::parse(m.out);
  const auto& faces = maps["largest_standard_uncertainty_on_faces"];
  CHECK(tricept::app::format("%.2f", 1e3 * faces["min"].get<double>()) == "4.54");
  CHECK(tricept::app::format("%.2f", 1e3 * faces["max"].get<double>()) == "6.10");
  CHECK(faces["max_at"] == nlohmann::json::array({81.3, 79.3, 764.3}));
}

TEST_CASE("budget --cube gives docs/methods.md's balance: A_0 carries 56-67 % of u^2(Qx) and dominates all of it", "[cli][budget][docs]") {
  const Run r = run("budget --cube --json");
  REQUIRE(r.code == 0);
  const auto d = nlohmann::json::parse(r.out);
  const auto& qx = d["budget"][0];
  REQUIRE(qx["coordinate"] == "Qx");
  // Each input's share range over the 11^3 grid, to 6 digits: a sensitivity column or a
  // variance that moved (a sign, a dropped term of the kinematics) moves these.
  const char* const want[5][3] = {{"A0", "0.563975", "0.673914"},
                                  {"A1", "0.126900", "0.183672"},
                                  {"A-1", "0.126900", "0.183672"},
                                  {"r", "0.000000", "0.000022"},
                                  {"R", "0.000028", "0.092024"}};
  double dominant = 0.0;
  for (int i = 0; i < 5; ++i) {
    const auto& in = qx["inputs"][i];
    CAPTURE(want[i][0]);
    CHECK(in["input"] == want[i][0]);
    CHECK(tricept::app::format("%.6f", in["share_min"].get<double>()) == want[i][1]);
    CHECK(tricept::app::format("%.6f", in["share_max"].get<double>()) == want[i][2]);
    dominant += in["dominant_fraction"].get<double>();
  }
  CHECK(qx["inputs"][0]["dominant_fraction"] == 1.0);
  CHECK(dominant == 1.0);
  CHECK(tricept::app::format("%.0f-%.0f", 100 * qx["inputs"][0]["share_min"].get<double>(),
                             100 * qx["inputs"][0]["share_max"].get<double>()) == "56-67");
  // Qy: A1 and A-1 split the cube between them (mirror images; the grid's middle plane to A1).
  const auto& qy = d["budget"][1]["inputs"];
  CHECK(qy[1]["dominant_fraction"].get<double>() + qy[2]["dominant_fraction"].get<double>() == Approx(1.0).epsilon(1e-15));
  CHECK(qy[1]["share_min"] == qy[2]["share_min"]);
}

TEST_CASE("sweep and certify --spec-um: a verdict on U = k sqrt(lambda_max) over the cube", "[cli][spec]") {
  // The paper's cube: sqrt(lambda_max) at most 6.0990 um, 6.0979 um attained (certify), so
  // U = 12.1957 um (k = 2) attained, 12.1981 um certified at --tol 1e-3.
  const auto sj = nlohmann::json::parse(run("sweep --json --spec-um 13").out);
  CHECK(sj["spec"]["passed"] == true);
  const double U = sj["spec"]["U_um"].get<double>();
  CHECK(U == Approx(12.1957).margin(1e-4));
  CHECK(run("sweep --spec-um 13").code == 0);
  // Just below U: FAIL, exit 3, and the verdict follows k.
  const Run below = run(tricept::app::format("sweep --spec-um %.6f", U - 1e-3));
  CHECK(below.code == 3);
  CHECK_THAT(below.out, Contains("FAIL"));
  CHECK_THAT(below.err, Contains("exceeds the specification"));
  CHECK(run(tricept::app::format("sweep -k 1 --spec-um %.6f", U - 1e-3)).code == 0);  // U = 6.10 um at k = 1
  const auto cj = nlohmann::json::parse(run("certify --json --spec-um 13").out);
  CHECK(cj["spec"]["verdict"] == "pass");
  const double bound = cj["expanded_uncertainty_um"]["bound"].get<double>();
  const double attained = cj["expanded_uncertainty_um"]["attained"].get<double>();
  CHECK(bound == Approx(2e3 * cj["largest_standard_uncertainty"]["bound"].get<double>()).epsilon(1e-15));
  CHECK(attained == Approx(U).margin(1e-6));  // the sweep's worst point is the certified attained one
  CHECK(attained <= bound);
  // Between the attained value and the bound: undecided at a coarse tolerance (exit 3); above
  // the attained value's reach: fail, proved.
  const auto coarse = nlohmann::json::parse(run("certify --json --tol 0.1").out);
  const double wide = coarse["expanded_uncertainty_um"]["bound"].get<double>();
  REQUIRE(wide > attained + 0.1);
  const Run undecided = run(tricept::app::format("certify --tol 0.1 --spec-um %.6f", 0.5 * (attained + wide)));
  CHECK(undecided.code == 3);
  CHECK_THAT(undecided.out, Contains("UNDECIDED"));
  const Run fail = run(tricept::app::format("certify --spec-um %.6f", attained - 1e-3));
  CHECK(fail.code == 3);
  CHECK_THAT(fail.out, Contains("FAIL, proved"));
  CHECK(run(tricept::app::format("certify --spec-um %.6f", bound + 1e-3)).code == 0);
  // The base method's line says what it encloses.
  CHECK_THAT(run("sweep").out, Contains("an enclosure of that method's eq. 24, not a bound on the machine"));
}

TEST_CASE("budget --tighten: the budget and worst case of the config with those tolerances and the config unchanged", "[cli][budget][tighten]") {
  const auto field = [](const nlohmann::json& j, const char* key) { return j[key]; };
  std::string paper = slurp(TRICEPT_DATA_DIR "/tricept-paper.yaml");
  std::string edited = paper;
  const auto replace = [](std::string& text, const std::string& from, const std::string& to) {
    const auto at = text.find(from);
    REQUIRE(at != std::string::npos);
    text.replace(at, from.size(), to);
  };
  replace(edited, "rods:            {tolerance: 0.005", "rods:            {tolerance: 0.004");
  replace(edited, "base_radius:     {tolerance: 0.010", "base_radius:     {tolerance: 0.005");
  const std::string edited_path = write_temp("tightened.yaml", edited);
  // At a point: the budget is the edited config's, number for number; before and after are the
  // two configs' sqrt(lambda_max) (`point`).
  const auto what = nlohmann::json::parse(run("budget 2 0 685 --json --tighten rods=0.004,base_radius=0.005").out);
  const auto ref = nlohmann::json::parse(run("budget 2 0 685 --json -c " + edited_path).out);
  CHECK(field(what, "budget") == field(ref, "budget"));
  CHECK(what["sqrt_lambda_max"] == ref["sqrt_lambda_max"]);
  const double before = nlohmann::json::parse(run("point 2 0 685 --json").out)["largest_standard_uncertainty"].get<double>();
  const double after =
      nlohmann::json::parse(run("point 2 0 685 --json -c " + edited_path).out)["largest_standard_uncertainty"].get<double>();
  CHECK(what["what_if"]["sqrt_lambda_max"]["before"].get<double>() == Approx(before).epsilon(1e-13));
  CHECK(what["what_if"]["sqrt_lambda_max"]["after"].get<double>() == Approx(after).epsilon(1e-13));
  CHECK(what["what_if"]["changes"].size() == 4);  // the three rods and R
  // Over the cube: the sweep's worst case of each config.
  const auto cube = nlohmann::json::parse(run("budget --cube --grid 3 --json --tighten rods=0.004,base_radius=0.005").out);
  const double sweep_after = nlohmann::json::parse(run("sweep --json --spec-um 1000 -c " + edited_path).out)["spec"]["U_um"].get<double>();
  const double sweep_before = nlohmann::json::parse(run("sweep --json --spec-um 1000").out)["spec"]["U_um"].get<double>();
  CHECK(2e3 * cube["what_if"]["sqrt_lambda_max"]["after"].get<double>() == Approx(sweep_after).epsilon(1e-13));
  CHECK(2e3 * cube["what_if"]["sqrt_lambda_max"]["before"].get<double>() == Approx(sweep_before).epsilon(1e-13));
  CHECK(field(cube, "budget") == field(nlohmann::json::parse(run("budget --cube --grid 3 --json -c " + edited_path).out), "budget"));
  // A correlated input of the full model: its correlations kept, as an edited tolerance keeps them.
  std::string full = slurp(TRICEPT_DATA_DIR "/tricept-full.yaml");
  const std::string full_path = write_temp("full-copy.yaml", full);
  std::string full_edited = full;
  const std::string from = "{name: rod.A.scale,";
  const auto at = full_edited.find(from);
  REQUIRE(at != std::string::npos);
  // Given as a standard uncertainty (1e-5): the value is its new standard uncertainty.
  const std::string key = "standard_uncertainty: ";
  const auto tol = full_edited.find(key, at);
  const auto end = full_edited.find('}', tol);
  const std::string old_tol = full_edited.substr(tol + key.size(), end - tol - key.size());
  full_edited.replace(tol + key.size(), end - tol - key.size(), "3.0e-5");
  const auto a = nlohmann::json::parse(run("budget 2 0 785 --json --tighten rod.A.scale=3.0e-5 -c " + full_path).out);
  const auto b = nlohmann::json::parse(run("budget 2 0 785 --json -c " + write_temp("full-edited.yaml", full_edited)).out);
  INFO("rod.A.scale's tolerance was " << old_tol);
  const auto& ba = a["budget"];
  const auto& bb = b["budget"];
  REQUIRE(ba.size() == 3);
  for (std::size_t k = 0; k < 3; ++k)
    CHECK(ba[k]["standard_uncertainty"].get<double>() == Approx(bb[k]["standard_uncertainty"].get<double>()).epsilon(1e-13));
  // The change moved something: rod.A.scale's weight is visible at 3e-5.
  CHECK(ba[0]["standard_uncertainty"].get<double>() !=
        nlohmann::json::parse(run("budget 2 0 785 --json -c " + full_path).out)["budget"][0]["standard_uncertainty"].get<double>());
  CHECK(a["sqrt_lambda_max"]["value"].get<double>() == Approx(b["sqrt_lambda_max"]["value"].get<double>()).epsilon(1e-13));
  // Errors: one line, exit 2; the config is never changed.
  const Run unknown = run("budget 2 0 685 --tighten wrist=0.1");
  CHECK(unknown.code == 2);
  CHECK_THAT(unknown.err, Contains("--tighten: wrist is not an input of") && Contains("rods, platform_radius, base_radius, A0"));
  CHECK(run("budget 2 0 685 --tighten rods=-1").code == 2);
  CHECK(run("budget 2 0 685 --tighten rods").code == 2);
  CHECK(run("budget 2 0 685 --tighten rods=0.004,rods=0.003").code == 2);
}

TEST_CASE("Per-rod tolerances in the paper's form: a list of three tolerances for the rods", "[config][tighten]") {
  std::string paper = slurp(TRICEPT_DATA_DIR "/tricept-paper.yaml");
  const std::string from = "rods:            {tolerance: 0.005";
  std::string same = paper, per_rod = paper;
  same.replace(same.find(from), from.size(), "rods:            {tolerance: [0.005, 0.005, 0.005]");
  per_rod.replace(per_rod.find(from), from.size(), "rods:            {tolerance: [0.004, 0.005, 0.006]");
  // Three equal tolerances are the one tolerance, to the bit.
  auto a = nlohmann::json::parse(run("point 2 0 685 --json").out);
  auto b = nlohmann::json::parse(run("point 2 0 685 --json -c " + write_temp("same.yaml", same)).out);
  a.erase("config");
  b.erase("config");
  CHECK(a == b);
  // Each rod its own: U_x's diagonal a^2/3 per rod (rectangular).
  const auto c = nlohmann::json::parse(run("point 2 0 685 --json -c " + write_temp("per-rod.yaml", per_rod)).out);
  const double want[3] = {0.004, 0.005, 0.006};
  for (int i = 0; i < 3; ++i)
    CHECK(c["input_covariance"][i][i].get<double>() == Approx(want[i] * want[i] / 3.0).epsilon(1e-15));
  // And --tighten names a rod on its own.
  const auto t = nlohmann::json::parse(run("budget 2 0 685 --json --tighten A0=0.004,A-1=0.006").out);
  const auto r = nlohmann::json::parse(run("budget 2 0 685 --json -c " + write_temp("per-rod-2.yaml", per_rod)).out);
  CHECK(t["budget"] == r["budget"]);
  // A list only for the rods, of three.
  std::string bad = paper;
  bad.replace(bad.find(from), from.size(), "rods:            {tolerance: [0.004, 0.005]");
  const Run e = run("point 2 0 685 -c " + write_temp("bad-rods.yaml", bad));
  CHECK(e.code == 2);
  CHECK_THAT(e.err, Contains("inputs.rods") && Contains("expected 3 values"));
}

TEST_CASE("mc's table: one unit (um) with intervals from y and why the GUM is not validated", "[cli][mc]") {
  const Run text = run("mc 2 0 685 --trials 20000");
  REQUIRE(text.code == 0);
  CHECK_THAT(text.out, Contains("all in um; intervals from y"));
  const auto j = nlohmann::json::parse(run("mc 2 0 685 --trials 20000 --json").out);
  // The Qx row: its MC interval's ends are the JSON's (mm) less y, in um, to the printed digits.
  std::istringstream lines(text.out);
  std::string line;
  while (std::getline(lines, line) && line.rfind("Qx ", 0) != 0) {
  }
  REQUIRE(line.rfind("Qx ", 0) == 0);
  const auto open = line.find('[');
  const double lo = std::stod(line.substr(open + 1));
  const double hi = std::stod(line.substr(line.find(',', open) + 1));
  const auto& v = j["validation"][0];
  CHECK(lo == Approx(1e3 * (v["mc_interval"][0].get<double>() - 2.0)).margin(6e-5));
  CHECK(hi == Approx(1e3 * (v["mc_interval"][1].get<double>() - 2.0)).margin(6e-5));
  // Rectangular inputs: the output is flatter than normal, the GUM interval holds the MC one.
  CHECK(v["passed"] == false);
  CHECK(v["gum_interval"][0].get<double>() <= v["mc_interval"][0].get<double>());
  CHECK_THAT(line, Contains("no: the GUM interval is the wider, conservative here"));
}

TEST_CASE("maps --slice: interior slices of the cube by the faces' computation on an inner plane", "[cli][maps][slice]") {
  const std::string out = scratch_path("maps-slice");
  const Run r = run("maps --no-plots --grid 6 --face-grid 9 --json --slice z=764.3,x=0 --out " + out);
  REQUIRE(r.code == 0);
  const auto j = nlohmann::json::parse(r.out);
  REQUIRE(j["slices"].size() == 2);
  // The slice at the cube's top is its face z+: the same points and values, to the bit.
  const auto rows = [](const std::string& path, bool face) {
    std::map<std::string, std::string> m;  // "x,y,z" -> value
    std::istringstream lines(slurp(path));
    std::string line;
    while (std::getline(lines, line)) {
      if (line.empty() || line[0] == '#' || !std::isdigit(static_cast<unsigned char>(line.back()))) continue;
      std::vector<std::string> f;
      std::stringstream ss(line);
      for (std::string c; std::getline(ss, c, ',');) f.push_back(c);
      if (face && f[0] != "z+") continue;
      if (f.size() < 6 || !std::isdigit(static_cast<unsigned char>(f.back()[0]))) continue;
      const std::size_t at = face ? 3 : 2;
      m[f[at] + "," + f[at + 1] + "," + f[at + 2]] = f.back();
    }
    return m;
  };
  const auto top = rows(out + "/largest_uncertainty_slice_z764.3.csv", false);
  const auto face = rows(out + "/largest_uncertainty_faces.csv", true);
  CHECK(top.size() == 81);
  CHECK(top == face);
  // An inner point: the value of `point` there.
  const auto x0 = rows(out + "/largest_uncertainty_slice_x0.csv", false);
  REQUIRE(x0.count("0,0,685") == 1);
  const double at = nlohmann::json::parse(run("point 0 0 685 --json").out)["largest_standard_uncertainty"].get<double>();
  CHECK(std::stod(x0.at("0,0,685")) == Approx(1e3 * at).epsilon(1e-12));
  CHECK(j["slices"][1]["max"].get<double>() <= j["largest_standard_uncertainty_on_faces"]["max"].get<double>());
  // The faces' CSV states its own grid (it said the rays' 40x40 for 41x41 points a face).
  CHECK_THAT(slurp(out + "/largest_uncertainty_faces.csv"), Contains("9x9 points on each face"));
  // Errors: outside the cube, not AXIS=VALUE.
  const Run outside = run("maps --no-plots --slice z=900 --out " + scratch_path("maps-slice-bad"));
  CHECK(outside.code == 2);
  CHECK_THAT(outside.err, Contains("--slice z=900: outside the cube, whose z runs from 605.7 to 764.3 mm"));
  CHECK(run("maps --no-plots --slice w=1 --out " + scratch_path("maps-slice-bad")).code == 2);
}

// The option tables of docs/options.md come from the options' declarations (app/option_fields.hpp),
// as the command line and the Python attributes do: the file in the repository is what they make.
TEST_CASE("docs/options.md is what the field lists make") {
  const std::string doc = tricept::cli::options_markdown();
  const std::string path = std::string(TRICEPT_DATA_DIR) + "/../docs/options.md";
  {
    std::ofstream out("options.md");  // the generated file, to copy over docs/options.md
    out << doc;
  }
  INFO("regenerate: cp " << std::filesystem::absolute("options.md").string() << " docs/options.md");
  std::ifstream in(path);
  REQUIRE(in);
  std::stringstream file;
  file << in.rdbuf();
  CHECK(file.str() == doc);
  // Each command a section, each field a row: a field list that lost one shows here too.
  std::size_t sections = 0, rows = 0;
  std::istringstream lines(doc);
  for (std::string line; std::getline(lines, line);) {
    if (line.rfind("## `", 0) == 0) ++sections;
    if (line.rfind("| `", 0) == 0) ++rows;
  }
  CHECK(sections == 27);  // 21 commands and history's 6
  CHECK(rows >= 160);
  // A flag of every kind is in its command's table, with its default and its values.
  CHECK_THAT(doc, Contains("| `--grid` | `grid` | 48 | [2, 400] | rays per side of the (alpha, beta) grid |"));
  CHECK_THAT(doc, Contains("| `--frame` | `frame` | machine | machine, instrument |"));
  CHECK_THAT(doc, Contains("| `--tracker-range` | `tracker.range` |  | A,B [um, um/m] |"));
  CHECK_THAT(doc, Contains("| `--work-offset` | `work_offset` |  | X,Y,Z [mm] |"));
}

TEST_CASE("stiffness: the document of the issue's machine, the cube's extrema, and each refusal's exit code", "[cli][stiffness]") {
  const std::string config = std::string(TRICEPT_DATA_DIR) + "/tricept-stiffness.yaml";
  const Run r = run("stiffness 2 0 685 --json --config " + config);
  REQUIRE(r.code == 0);
  CHECK(r.err.empty());
  const auto j = nlohmann::json::parse(r.out);
  // The issue's reference at the cube's centre: 27.641, 27.692, 263.184 N/um; 94.523, 94.454 N/um.
  CHECK(j["translational_stiffness"]["min"]["value"].get<double>() == Approx(27.641).margin(5e-4));
  CHECK(j["translational_stiffness"]["mid"]["value"].get<double>() == Approx(27.692).margin(5e-4));
  CHECK(j["translational_stiffness"]["max"]["value"].get<double>() == Approx(263.184).margin(5e-4));
  CHECK(j["rod_stiffness"][0].get<double>() == Approx(94.523).margin(5e-4));
  // 1 kN along +x and 150 kg at (0, 0, -200): the reference's (36.1105, 0, -0.0858) + (0.0899,
  // 0, -5.5914) um, to the linearisation's order (7e-4 um, docs/stiffness.md).
  CHECK(j["deflection"][0].get<double>() * 1e3 == Approx(36.1105 + 0.0899).margin(1e-3));
  CHECK(j["deflection"][2].get<double>() * 1e3 == Approx(-0.0858 - 5.5914).margin(1e-3));
  CHECK(j["inputs"].size() == 7);  // 3 drives, the force's 3 components, the mass
  CHECK(j["stiffness_tool"].size() == 6);
  const Run text = run("stiffness 2 0 685 --config " + config);
  REQUIRE(text.code == 0);
  CHECK_THAT(text.out, Contains("min      27.641"));
  const Run cube = run("stiffness --cube --json --config " + config);
  REQUIRE(cube.code == 0);
  const auto c = nlohmann::json::parse(cube.out);
  // The weakest point: a corner of the cube at the largest z, the reference's 19.765 N/um.
  CHECK(c["min_translational_stiffness"]["value"].get<double>() == Approx(19.765).margin(5e-4));
  CHECK(c["min_translational_stiffness"]["converged"].get<bool>());
  CHECK(c["largest_deflection"]["value"].get<double>() > j["deflection_norm"].get<double>());
  // Refusals: no stiffness section (2), neither or both of a point and --cube (2), a point out
  // of stroke (3), a bad section (2): one line each, nothing on stdout.
  for (const auto& [args, code] : std::vector<std::pair<std::string, int>>{
           {"stiffness 2 0 685", 2}, {"stiffness --config " + config, 2}, {"stiffness 2 0 685 --cube --config " + config, 2},
           {"stiffness 0 0 2000 --config " + config, 3}, {"stiffness --cube --grid 1 --config " + config, 2}}) {
    const Run bad = run(args);
    INFO(args << ": " << bad.err);
    CHECK(bad.code == code);
    CHECK(bad.out.empty());
    CHECK(std::count(bad.err.begin(), bad.err.end(), '\n') == 1);
  }
  const std::string broken = write_temp("stiffness_broken.yaml", slurp(config) + "  moment: [1, 2]\n");
  const Run bad = run("stiffness 2 0 685 --config " + broken);
  CHECK(bad.code == 2);
  CHECK_THAT(bad.err, Contains("loads.moment: wrong type: expected a list of 3 numbers"));
}

TEST_CASE("compensate --deflection: the sag corrected too, the points the library's, refused without loads", "[cli][stiffness][compensation]") {
  const std::string nominal = std::string(TRICEPT_DATA_DIR) + "/tricept-stiffness.yaml";
  std::string truth = slurp(nominal);
  truth.replace(truth.find("base_radius: 330.0 "), 19, "base_radius: 330.02");  // a machine 20 um off its base radius
  const std::string machine = write_temp("sag_machine.yaml", truth);
  const std::string program = write_temp("sag_program.csv", "x,y,z\n2,0,685\n40,-30,720\n-60,50,650\n");
  const std::string out = scratch_path("sag_out.csv");
  const Run r = run("compensate " + program + " --calibration " + machine + " --controller " + nominal + " --out " + out +
                    " --deflection --json");
  REQUIRE(r.code == 0);
  const auto j = nlohmann::json::parse(r.out);
  REQUIRE(j.contains("deflection"));
  CHECK(j["deflection"]["compensated"].get<bool>());
  const tricept::app::Config ctl = tricept::app::load_config_file(nominal), cal = tricept::app::load_config_file(machine);
  std::istringstream rows(slurp(out));
  std::string line;
  std::getline(rows, line);  // x,y,z
  const Eigen::Vector3d targets[3] = {{2, 0, 685}, {40, -30, 720}, {-60, 50, 650}};
  double largest = 0.0;
  for (const Eigen::Vector3d& Q : targets) {
    REQUIRE(std::getline(rows, line));
    Eigen::Vector3d got;
    REQUIRE(std::sscanf(line.c_str(), "%lf,%lf,%lf", &got[0], &got[1], &got[2]) == 3);
    const tricept::SagAim aim = tricept::sag_compensated_target(cal.model.geometry, ctl.stiffness->springs, *ctl.stiffness->loads, Q);
    const tricept::CompensationResult c = tricept::compensate_point(ctl.model.geometry, cal.model.geometry, aim.aim);
    CHECK((got - c.commanded_point).cwiseAbs().maxCoeff() <= 5e-7);  // printed to 1e-6 mm
    largest = std::max(largest, aim.deflection.norm());
  }
  CHECK(j["deflection"]["largest_mm"].get<double>() == Approx(largest).epsilon(1e-12));
  // Without --deflection the same program is corrected for the geometry alone: the sag's 36-43 um less.
  const Run plain = run("compensate " + program + " --calibration " + machine + " --controller " + nominal + " --out " + out + " --json");
  REQUIRE(plain.code == 0);
  CHECK_FALSE(nlohmann::json::parse(plain.out).contains("deflection"));
  const Run refused = run("compensate " + program + " --calibration " + machine + " --controller " + std::string(TRICEPT_DATA_DIR) +
                          "/tricept-paper.yaml --out " + scratch_path("sag_none.csv") + " --deflection");
  CHECK(refused.code == 2);
  CHECK_THAT(refused.err, Contains("--deflection needs the springs and the loads"));
  CHECK_FALSE(std::filesystem::exists(scratch_path("sag_none.csv")));
}

TEST_CASE("A calibrated config keeps the nominal's springs and loads: stiffness and the sag's compensation on the calibrated machine", "[cli][stiffness][calibration]") {
  const std::string nominal = std::string(TRICEPT_DATA_DIR) + "/tricept-stiffness.yaml";
  std::string truth = slurp(nominal);
  truth.replace(truth.find("base_radius: 330.0 "), 19, "base_radius: 330.02");
  const std::string truth_path = write_temp("keep_truth.yaml", truth);
  const std::string meas = scratch_path("keep_meas.csv"), cal = scratch_path("keep_cal.yaml");
  REQUIRE(run("simulate --config " + nominal + " --truth " + truth_path + " --poses 40 --seed 3 --out " + meas).code == 0);
  REQUIRE(run("calibrate " + meas + " --config " + nominal + " --out " + cal).code == 0);
  const tricept::app::Config n = tricept::app::load_config_file(nominal), c = tricept::app::load_config_file(cal);
  REQUIRE(c.stiffness);
  REQUIRE(c.stiffness->loads);
  CHECK(c.stiffness->springs.drive == n.stiffness->springs.drive);
  CHECK(c.stiffness->springs.central_J == n.stiffness->springs.central_J);
  CHECK(c.stiffness->loads->force == n.stiffness->loads->force);
  CHECK(c.stiffness->loads->masses[0].at == n.stiffness->loads->masses[0].at);
  REQUIRE(c.stiffness->inputs.size() == n.stiffness->inputs.size());
  for (std::size_t i = 0; i < c.stiffness->inputs.size(); ++i) {
    CHECK(c.stiffness->inputs[i].name == n.stiffness->inputs[i].name);
    CHECK(c.stiffness->inputs[i].tolerance.standard_uncertainty == n.stiffness->inputs[i].tolerance.standard_uncertainty);
  }
  // The calibrated machine's stiffness: its own geometry, the nominal's springs.
  const Run s = run("stiffness 2 0 685 --json --config " + cal);
  REQUIRE(s.code == 0);
  const auto j = nlohmann::json::parse(s.out);
  CHECK(j["translational_stiffness"]["min"]["value"].get<double>() == Approx(27.641).margin(0.01));
  // compensate --deflection with the recorded nominal as the controller's config.
  const std::string program = write_temp("keep_program.csv", "x,y,z\n2,0,685\n");
  const Run comp = run("compensate " + program + " --calibration " + cal + " --out " + scratch_path("keep_out.csv") + " --deflection --json");
  REQUIRE(comp.code == 0);
  CHECK(nlohmann::json::parse(comp.out)["deflection"]["largest_mm"].get<double>() > 0.03);
}
