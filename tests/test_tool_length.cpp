// The tool in force at run time (issue 54): G43 Hn with LinuxCNC's tool table lengthens the tool
// vector along its axis, the rule of the LinuxCNC module, in `path` and `compensate`. Against
// independent references: the tip reached by the plain machine's pose with the lever rotated;
// configs whose tool was lengthened by hand; the compensated program through the controller's IK
// into the calibrated machine's FK, both with the longer tool written out by hand.
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <catch2/catch.hpp>

#include "support/cli_runner.hpp"
#include "app/analyses.hpp"
#include "app/compensate.hpp"
#include "io/config.hpp"
#include "io/errors.hpp"
#include "io/output.hpp"
#include "io/tool_table.hpp"
#include "tricept/compensation/compensate.hpp"
#include "tricept/kinematics/forward.hpp"
#include "tricept/kinematics/inverse.hpp"

using namespace tricept;
using app::format;
using test::Run;
using test::run;
using test::write_temp;

namespace {

/// The deviated machine's config text with its tool vector replaced by `tool`.
std::string deviated_with_tool(const Eigen::Vector3d& tool) {
  std::ifstream in(std::string(TRICEPT_DATA_DIR) + "/tricept-full-deviated.yaml");
  std::stringstream ss;
  ss << in.rdbuf();
  std::string text = ss.str();
  const std::string was = "  tool: [0.003, -0.002, 100.004]\n";
  const std::size_t at = text.find(was);
  REQUIRE(at != std::string::npos);
  text.replace(at, was.size(), format("  tool: [%.17g, %.17g, %.17g]\n", tool[0], tool[1], tool[2]));
  return text;
}

/// A CSV's rows without their first column (path's `line`): what two programs on other lines share.
std::vector<std::string> rows_without_line(const std::string& csv) {
  std::vector<std::string> rows;
  std::istringstream in(csv);
  std::string line;
  std::getline(in, line);  // header
  while (std::getline(in, line)) rows.push_back(line.substr(line.find(',')));
  return rows;
}

}  // namespace

TEST_CASE("Tool length: the lengthened tool's tip is the plain machine's pose with the lever rotated, at every tilt of the cube",
          "[tool]") {
  const app::Config c = app::load_config_file(std::string(TRICEPT_DATA_DIR) + "/tricept-full-deviated.yaml");
  const Geometry<double>& g = c.model.geometry;
  const Eigen::Vector3d axis = tool_axis(g);
  CHECK((axis - g.tool / g.tool.norm()).norm() == 0.0);
  CHECK(tool_axis(Geometry<double>{}) == Eigen::Vector3d::UnitZ());
  const double L = GENERATE(-30.0, 40.0, 150.0);
  const Geometry<double> longer = with_tool_length(g, L, axis);
  CHECK((longer.tool - g.tool - L * axis).norm() <= 1e-12);
  const Cube cube = *c.cube;
  double worst = 0.0, tilt = 0.0, plain_miss = 0.0;
  for (int i = 0; i < 27; ++i) {
    const Eigen::Vector3d corner(i % 3 - 1.0, (i / 3) % 3 - 1.0, i / 9 - 1.0);
    const Eigen::Vector3d tip = cube.center + Eigen::Vector3d(0, 0, L) + 0.5 * cube.side * corner;
    const InverseResult<double> ik = inverse_kinematics(longer, tip);
    REQUIRE(has_pose(ik.status));
    // Independent: the plain machine at these joints, its rotation applied to the lever L axis.
    const ForwardResult<double> plain = forward_kinematics_commanded(g, ik.commanded);
    REQUIRE(plain.status == Status::ok);
    const Eigen::Matrix3d R = rotation_fixed_platform(trig_of(plain.pose));
    worst = std::max(worst, (plain.point + R * (L * axis) - tip).norm());
    tilt = std::max(tilt, std::acos(std::min(1.0, (R * axis)[2])));
    // LinuxCNC's plain rule: the config's tool point L below the tip along z.
    const Eigen::Vector3d nose = tip - Eigen::Vector3d(0, 0, L);
    const InverseResult<double> z_only = inverse_kinematics(g, nose);
    const Eigen::Matrix3d Rz = rotation_fixed_platform(trig_of(z_only.pose));
    plain_miss = std::max(plain_miss, (nose + Rz * (L * axis) - tip).norm());
  }
  INFO("L " << L << " mm: tip within " << worst << " mm at tilts to " << tilt * 180 / M_PI << " deg; the plain Z offset misses by "
            << plain_miss << " mm");
  CHECK(worst <= 1e-9);
  CHECK(tilt > 5.0 * M_PI / 180.0);
  // About |L| 2 sin(tilt / 2) at the largest tilt (13 % of L at 7.5 deg): millimetres for these tools.
  CHECK(plain_miss > 0.05 * std::abs(L));
}

TEST_CASE("path --tool-table: G43's points are a config's with the tool lengthened by hand, G49 the plain config's", "[tool][path]") {
  const std::string tools = write_temp("tools.tbl", "; the shop's tools\nT1 P1 Z-40.000000 D10 ;end mill\n\nT2 P2 Z-80 D6\n");
  const std::string deviated = std::string(TRICEPT_DATA_DIR) + "/tricept-full-deviated.yaml";
  const Eigen::Vector3d q(0.003, -0.002, 100.004);
  const std::string by_hand = write_temp("tool-by-hand.yaml", deviated_with_tool(q + 40.0 * q / q.norm()));
  const std::string by_hand_80 = write_temp("tool-by-hand-80.yaml", deviated_with_tool(q + 80.0 * q / q.norm()));
  // Tips of tool 1 in the cube moved 40 mm along z (one by G53: machine coordinates, less the
  // offset), then tool 2 by M6 alone (G43 without H), then G49.
  const std::string program = write_temp("tool.ngc",
                                         "G21 G90 G61\nG0 X0.009 Y-0.006 Z785\nT1 M6\nG43 H1\nG1 X60 Y40 Z845 F1500\nG1 X-60 Y-50 Z800\n"
                                         "G53 G1 X20 Y-30 Z780\nG91 G1 Z5\nG90\nT2 M6\nG43\nG1 X30 Y30 Z860\nG49\nG0 X10 Y10 Z790\nM2\n");
  const std::string rows_file = test::scratch_path("tool-rows.csv");
  const Run r = run("path " + program + " -c " + deviated + " --tool-table " + tools + " --json --out " + rows_file);
  INFO(r.err);
  REQUIRE(r.code == 0);
  const nlohmann::json j = nlohmann::json::parse(r.out);
  REQUIRE(j["tool_table"]["tools"].size() == 2);
  CHECK(j["tool_table"]["tools"][0]["length_mm"] == 40.0);
  CHECK(j["tool_table"]["tools"][0]["points"] == 4);
  CHECK(j["tool_table"]["tools"][1]["length_mm"] == 80.0);
  CHECK(j["tool_table"]["tools"][1]["points"] == 1);
  const std::vector<std::string> rows = rows_without_line(test::slurp(rows_file));
  REQUIRE(rows.size() == 7);
  // The same tips on the configs written out by hand, no G43: the same rows to every digit.
  const std::string tips40 = write_temp("tips40.csv", "x,y,z\n60,40,845\n-60,-50,800\n20,-30,820\n20,-30,825\n");
  const std::string tips80 = write_temp("tips80.csv", "x,y,z\n30,30,860\n");
  const std::string plain = write_temp("plain.csv", "x,y,z\n0.009,-0.006,785\n10,10,790\n");
  const std::vector<std::string> r40 = rows_without_line(run("path " + tips40 + " -c " + by_hand).out);
  const std::vector<std::string> r80 = rows_without_line(run("path " + tips80 + " -c " + by_hand_80).out);
  const std::vector<std::string> r0 = rows_without_line(run("path " + plain + " -c " + deviated).out);
  REQUIRE(r40.size() == 4);
  REQUIRE(r80.size() == 1);
  REQUIRE(r0.size() == 2);
  CHECK(rows[0] == r0[0]);
  for (int k = 0; k < 4; ++k) CHECK(rows[static_cast<std::size_t>(1 + k)] == r40[static_cast<std::size_t>(k)]);
  CHECK(rows[5] == r80[0]);
  CHECK(rows[6] == r0[1]);
  // The rows differ from the plain machine's at the same tips (the joints: tens of mm).
  CHECK(rows_without_line(run("path " + tips40 + " -c " + deviated).out)[0] != r40[0]);

  SECTION("--densify starts the first move after G43 at the tool point where the machine stands") {
    const std::string p = write_temp("tool-densify.ngc", "G21 G90\nG0 X0.009 Y-0.006 Z785\nT1 M6 G43 H1\nG1 Z845 F1000\nM2\n");
    const Run d = run("path " + p + " -c " + deviated + " --tool-table " + tools + " --densify 5");
    REQUIRE(d.code == 0);
    std::istringstream in(d.out);
    std::string line;
    std::getline(in, line);
    std::vector<double> z;
    while (std::getline(in, line)) {
      double x, y, zz;
      long ln;
      REQUIRE(std::sscanf(line.c_str(), "%ld,%lf,%lf,%lf", &ln, &x, &y, &zz) == 4);
      z.push_back(zz);
    }
    // 785 (no tool), then from 825 (the 40 mm tool's tip at rest) to 845 in 5 mm steps.
    REQUIRE(z.size() == 5);
    CHECK(z[0] == 785.0);
    CHECK(z[1] == 830.0);
    CHECK(z[4] == 845.0);
  }
}

TEST_CASE("path and compensate --tool-table: each refusal in one line", "[tool][path][compensation]") {
  const std::string deviated = std::string(TRICEPT_DATA_DIR) + "/tricept-full-deviated.yaml";
  const std::string program = write_temp("tool-refusals.ngc", "G21 G90\nG0 X0 Y0 Z785\nT1 M6\nG43 H1\nG1 Z840 F1000\n");
  const std::string good = write_temp("tools-good.tbl", "T1 P1 Z-40\n");
  struct Bad {
    std::string table, expect;
  };
  const Bad tables[] = {{"P1 Z-40\n", "tool line without its T word"},
                        {"T1 P1 Z-4x0\n", "word Z: '-4x0' is"},
                        {"T1 P1 Z-40 K3\n", "unknown word 'K'"},
                        {"T1 P1 X2 Z-40\n", "an offset on X: only Z"},
                        {"T1 T2 Z-40\n", "a second T word"},
                        {"T1.5 Z-40\n", "T1.5: a tool number is a whole number"},
                        {"T1 Z-40\nT1 Z-50\n", "tool 1 given twice"},
                        {"T1 Z-4000\n", "at most 1000 mm"}};
  for (const Bad& b : tables) {
    const std::string t = write_temp("tools-bad.tbl", b.table);
    const Run r = run("path " + program + " -c " + deviated + " --tool-table " + t);
    INFO(b.table << " -> " << r.err);
    CHECK(r.code == 2);
    CHECK(r.err.find(b.expect) != std::string::npos);
    CHECK(r.err.find("tools-bad.tbl:") != std::string::npos);
    CHECK(std::count(r.err.begin(), r.err.end(), '\n') == 1);
  }
  struct BadProgram {
    std::string text, expect;
  };
  const BadProgram programs[] = {{"G21 G90\nG0 X0 Y0 Z785\nG43 H7\n", "G43 H7: tool 7 is not in the tool table"},
                                 {"G21 G90\nG0 X0 Y0 Z785\nT3 M6\nG43\n", "G43 (the loaded tool T3): tool 3 is not in the tool table"},
                                 {"G21 G90\nG0 X0 Y0 Z785\nH1\n", "H1 without G43"},
                                 {"G21 G90\nG0 X0 Y0 Z785\nG43 H1 G49\n", "G43 and G49 on one line"},
                                 {"G21 G90\nG0 X0 Y0 Z785\nG43.1 Z-40\n", "unsupported G-code G43.1"}};
  for (const BadProgram& b : programs) {
    const Run r = run("path " + write_temp("tool-bad.ngc", b.text) + " -c " + deviated + " --tool-table " + good);
    INFO(b.text << " -> " << r.err);
    CHECK(r.code == 2);
    CHECK(r.err.find("tool-bad.ngc:") != std::string::npos);
    CHECK(r.err.find(b.expect) != std::string::npos);
    CHECK(std::count(r.err.begin(), r.err.end(), '\n') == 1);
  }
  const Run no_table = run("path " + program + " -c " + deviated);
  CHECK(no_table.code == 2);
  CHECK(no_table.err.find("tool-refusals.ngc:4: G43: the tool's length comes from LinuxCNC's tool table: give it with --tool-table") !=
        std::string::npos);
  const Run csv = run("path " + write_temp("tool.csv", "x,y,z\n0,0,785\n") + " -c " + deviated + " --tool-table " + good);
  CHECK(csv.code == 2);
  CHECK(csv.err.find("--tool-table: a CSV path has no G43") != std::string::npos);
  const Run table = run("compensate --calibration " + deviated + " --table " + test::scratch_path("t.csv") + " --tool-table " + good);
  CHECK(table.code == 2);
  CHECK(table.err.find("--tool-table is for a program's G43") != std::string::npos);
}

TEST_CASE("compensate --tool-table: the program keeps G43, and lands on its tips through the machines with the longer tool",
          "[tool][compensation]") {
  // The controller: the paper's joints with a 100 mm tool; the calibration: the same with rod
  // offsets and a tilted 100 mm tool. The tool table's T1 is 40 mm longer. The compensated
  // program's points, through the controller's IK with its tool lengthened by hand, into the
  // calibrated machine's FK with its tool lengthened by hand, land on the programmed tips.
  const std::string joints =
      "machine:\n"
      "  base_joints: [[330, 0, 0], [-165, 285.788383248865, 0], [-165, -285.788383248865, 0]]\n"
      "  platform_joints: [[140, 0, 0], [-70, 121.243556529821, 0], [-70, -121.243556529821, 0]]\n"
      "  rod_length: [568, 858]\n";
  const std::string inputs = "inputs:\n  - {name: base.radius, tolerance: 0.01, distribution: rectangular}\n";
  const Eigen::Vector3d q_ctl(0, 0, 100), q_cal(0.02, -0.015, 100.01);
  const auto config = [&](const Eigen::Vector3d& q, bool offsets) {
    return joints + format("  tool: [%.17g, %.17g, %.17g]\n", q[0], q[1], q[2]) + (offsets ? "  rod_offset: [0.01, -0.005, 0.003]\n" : "") +
           inputs;
  };
  const std::string ctl = write_temp("tool-ctl.yaml", config(q_ctl, false)), cal = write_temp("tool-cal.yaml", config(q_cal, true));
  const Geometry<double> ctl_longer =
      app::parse_config(config(q_ctl + 40.0 * q_ctl.normalized(), false), "ctl-longer").model.geometry;
  const Geometry<double> cal_longer = app::parse_config(config(q_cal + 40.0 * q_cal.normalized(), true), "cal-longer").model.geometry;
  const std::string tools = write_temp("tools-comp.tbl", "T1 P1 Z-40 ;40 mm longer\n");
  const std::vector<Eigen::Vector3d> tips = {{30, 20, 780}, {-40, 35, 800}, {25, -45, 760}, {0, 0, 790}};
  std::string prog = "G21 G90 G61\nG0 X0 Y0 Z700\nT1 M6\nG43 H1\n";
  for (const Eigen::Vector3d& t : tips) prog += format("G1 X%g Y%g Z%g F1000\n", t[0], t[1], t[2]);
  prog += "G49\nM2\n";
  const std::string program = write_temp("tool-comp.ngc", prog), out = test::scratch_path("tool-comp-out.ngc");
  const Run r = run("compensate " + program + " --calibration " + cal + " --controller " + ctl + " --tool-table " + tools + " -o " + out);
  INFO(r.err);
  REQUIRE(r.code == 0);
  const std::string text = test::slurp(out);
  CHECK(text.find("G43 H1") != std::string::npos);
  CHECK(text.find("G49") != std::string::npos);
  // The compensated points of the G1 lines, in order.
  std::istringstream in(text);
  std::string line;
  std::vector<Eigen::Vector3d> commanded;
  while (std::getline(in, line)) {
    if (line.rfind("G1 ", 0) != 0 && line.find(" G1 ") == std::string::npos) continue;
    Eigen::Vector3d Qc;
    const std::size_t x = line.find('X'), y = line.find('Y'), z = line.find('Z');
    REQUIRE((x != std::string::npos && y != std::string::npos && z != std::string::npos));
    Qc << std::stod(line.substr(x + 1)), std::stod(line.substr(y + 1)), std::stod(line.substr(z + 1));
    commanded.push_back(Qc);
  }
  REQUIRE(commanded.size() == tips.size());
  double worst = 0.0, plain_rule = 0.0;
  for (std::size_t k = 0; k < tips.size(); ++k) {
    const InverseResult<double> ik = inverse_kinematics(ctl_longer, commanded[k]);
    REQUIRE(ik.status == Status::ok);
    const ForwardResult<double> fk = forward_kinematics_commanded(cal_longer, ik.commanded);
    REQUIRE(fk.status == Status::ok);
    worst = std::max(worst, (fk.point - tips[k]).norm());
    // Compensated for the config's own tool instead (the table ignored), the same machines miss.
    const CompensationResult plain = compensate_point(app::parse_config(config(q_ctl, false), "c").model.geometry,
                                                      app::parse_config(config(q_cal, true), "k").model.geometry, tips[k]);
    const ForwardResult<double> off =
        forward_kinematics_commanded(cal_longer, inverse_kinematics(ctl_longer, plain.commanded_point).commanded);
    plain_rule = std::max(plain_rule, (off.point - tips[k]).norm());
  }
  INFO("with the tool table: lands within " << worst << " mm; compensated for the config's tool: " << plain_rule << " mm");
  CHECK(worst <= 1.5e-6);       // the written decimals
  CHECK(plain_rule > 5e-3);     // 9.9 um: the calibrated tool tilts 0.025 mm over 100 mm, levered by 40 mm more
}
