// tricept-unc path: rows equal to `point` at the same points, G-code geometry (arcs within the
// chord tolerance, incremental and inch modes), densifying, thread-count independence over
// several chunks, and bad input refused in one line.
#include <charconv>
#include <cmath>
#include <random>
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include "io/measurements.hpp"
#include "io/output.hpp"
#include "tricept/batch.hpp"
#include "support/cli_runner.hpp"

using namespace tricept::test;
using Catch::Matchers::Contains;

namespace {

/// The rows of a path CSV (header dropped), split at commas.
std::vector<std::vector<std::string>> rows_of(const std::string& csv) {
  std::vector<std::vector<std::string>> rows;
  std::istringstream in(csv);
  std::string line;
  std::getline(in, line);  // header
  while (std::getline(in, line)) {
    std::vector<std::string> f;
    std::size_t s = 0;
    while (true) {
      const std::size_t c = line.find(',', s);
      f.push_back(line.substr(s, c == std::string::npos ? std::string::npos : c - s));
      if (c == std::string::npos) break;
      s = c + 1;
    }
    rows.push_back(f);
  }
  return rows;
}

double num(const std::string& s) { return std::stod(s); }

}  // namespace

TEST_CASE("path: each row equals point at that point, for the paper's and the full model", "[cli][path]") {
  const std::string config = GENERATE(std::string(""), std::string(" --config " TRICEPT_DATA_DIR "/tricept-full.yaml"));
  const std::string csv = write_temp("path-points.csv", "x,y,z,id\n2,0,785,a\n40,-30,700,b\n-60,70,750,c\n0,500,0,d\n");
  const Run r = run("path " + csv + config);
  REQUIRE(r.code == 0);
  CHECK(r.out.rfind("line,x,y,z,A0,A1,A-1,in_stroke,status,u_x_um,u_y_um,u_z_um,u_max_um,U_um,over,interpolated,id\n", 0) == 0);
  const auto rows = rows_of(r.out);
  REQUIRE(rows.size() == 4);
  for (int k = 0; k < 3; ++k) {
    const auto& f = rows[static_cast<std::size_t>(k)];
    const Run p = run("point --json " + f[1] + " " + f[2] + " " + f[3] + config);
    REQUIRE(p.code == 0);
    const auto j = nlohmann::json::parse(p.out);
    CHECK(f[8] == "ok");
    for (int i = 0; i < 3; ++i) {
      CHECK(std::abs(num(f[4 + i]) - j["rods"][i].get<double>()) <= 5e-5);                            // 4 decimals [mm]
      CHECK(std::abs(num(f[9 + i]) - 1e3 * j["standard_uncertainty"][i].get<double>()) <= 5e-5);     // [um]
    }
    CHECK(std::abs(num(f[12]) - 1e3 * j["largest_standard_uncertainty"].get<double>()) <= 5e-5);
    CHECK(std::abs(num(f[13]) - 2e3 * j["largest_standard_uncertainty"].get<double>()) <= 1e-4);
    CHECK(f[16] == std::string(1, static_cast<char>('a' + k)));  // the extra column passed through
  }
  // A point without a pose is a row with its status, not a failure of the run.
  CHECK(rows[3][8] == "singular");
  CHECK(rows[3][12] == "0.0000");
}

TEST_CASE("path: G-code arcs within the chord tolerance, G91 and G20 as documented", "[cli][path]") {
  // A full circle of radius 30 about (2, 0) at z = 685 (G2 with I, J), then G91 moves.
  const std::string mm = write_temp("path-arc.nc",
                                    "%\n(a circle)\nN1 G21 G90 G17\nN2 G0 X32 Y0 Z685\nN3 G2 X32 Y0 I-30 J0 F800 ; full circle\n"
                                    "N4 G91 G1 X-10 Z5\nN5 G3 X-20 Y0 R10\nM30\n");
  const Run r = run("path " + mm + " --chord 0.001");
  REQUIRE(r.code == 0);
  const auto rows = rows_of(r.out);
  REQUIRE(rows.size() > 100);
  double worst_sagitta = 0.0;
  std::size_t circle_end = 0;
  for (std::size_t k = 1; k < rows.size() && rows[k][0] == "5"; ++k) {
    circle_end = k;
    const double x = num(rows[k][1]) - 2.0, y = num(rows[k][2]);
    CHECK(std::abs(std::hypot(x, y) - 30.0) <= 1e-4);  // on the circle (4 printed decimals)
    CHECK(rows[k][3] == "685.0000");
    // The chord's midpoint lies within the tolerance of the circle.
    const double px = num(rows[k - 1][1]) - 2.0, py = num(rows[k - 1][2]);
    worst_sagitta = std::max(worst_sagitta, 30.0 - std::hypot(0.5 * (x + px), 0.5 * (y + py)));
  }
  CHECK(worst_sagitta <= 0.001 + 1e-4);
  CHECK(worst_sagitta > 0.0005);  // not needlessly fine either
  REQUIRE(circle_end > 0);
  CHECK(rows[circle_end][1] == "32.0000");
  CHECK(rows[circle_end][2] == "0.0000");
  // G91: 10 mm back in x, 5 up in z, then a half circle of radius 10 to x - 20.
  CHECK(rows[circle_end + 1][1] == "22.0000");
  CHECK(rows[circle_end + 1][3] == "690.0000");
  CHECK(rows.back()[1] == "2.0000");
  CHECK(rows.back()[0] == "7");
  // The same program in inches (G20) gives the same points.
  const std::string inch = write_temp("path-arc-inch.nc", "G20 G90\nG0 X" + std::to_string(32 / 25.4) + " Y0 Z" + std::to_string(685 / 25.4) +
                                                              "\nG1 X" + std::to_string(2 / 25.4) + "\n");
  const auto ri = rows_of(run("path " + inch).out);
  REQUIRE(ri.size() == 2);
  CHECK(std::abs(num(ri[1][1]) - 2.0) <= 1e-4);
  CHECK(std::abs(num(ri[0][3]) - 685.0) <= 1e-4);
}

TEST_CASE("path: a program in G20 (every word in inches) gives the mm program's rows, its arcs' I, J, K and R too", "[cli][path]") {
  // In inches: a clockwise quarter about the origin by I, J; a counter-clockwise quarter by R
  // (the short arc, about (-1, -1)); a half circle in the XZ plane by I, K. Every value is a whole
  // multiple of 1/10 inch, so the mm program below (each times 25.4) is the same geometry exactly.
  const std::string inch = write_temp("path-g20-arcs.nc", "G20 G90 G17\nG0 X1 Y0 Z27\nG2 X0 Y-1 I-1 J0 F30\nG3 X-1 Y0 R1\n"
                                                          "G18 G2 X-1 Z28 I0 K0.5\n");
  const std::string mm = write_temp("path-g21-arcs.nc", "G21 G90 G17\nG0 X25.4 Y0 Z685.8\nG2 X0 Y-25.4 I-25.4 J0 F762\n"
                                                        "G3 X-25.4 Y0 R25.4\nG18 G2 X-25.4 Z711.2 I0 K12.7\n");
  const Run ri = run("path " + inch + " --chord 0.001"), rm = run("path " + mm + " --chord 0.001");
  REQUIRE(ri.code == 0);
  REQUIRE(rm.code == 0);
  const auto a = rows_of(ri.out), b = rows_of(rm.out);
  REQUIRE(a.size() == b.size());
  REQUIRE(a.size() > 100);
  for (std::size_t k = 0; k < a.size(); ++k) {
    INFO("row " << k);
    CHECK(a[k][0] == b[k][0]);
    for (int i = 1; i <= 6; ++i) CHECK(std::abs(num(a[k][i]) - num(b[k][i])) <= 1e-4);  // 4 printed decimals
  }
  // The clockwise quarter (line 3) from (25.4, 0) to (0, -25.4) stays in the quadrant x >= 0,
  // y <= 0 on the circle about the origin (counter-clockwise it would sweep the other three);
  // the R arc (line 4) on the circle about (-25.4, -25.4) in x <= 0, y <= 0; the XZ half circle
  // (line 5) about (x, z) = (-25.4, 698.5), G2 in G18 (from +Z towards +X) on its x >= -25.4 side.
  int quarter = 0, by_r = 0, half = 0;
  for (const auto& f : a) {
    const double x = num(f[1]), y = num(f[2]), z = num(f[3]);
    if (f[0] == "3") {
      ++quarter;
      CHECK(x >= -1e-4);
      CHECK(y <= 1e-4);
      CHECK(std::abs(std::hypot(x, y) - 25.4) <= 2e-4);
      CHECK(z == Approx(685.8).margin(1e-4));
    } else if (f[0] == "4") {
      ++by_r;
      CHECK(x <= 1e-4);
      CHECK(y <= 1e-4);
      CHECK(std::abs(std::hypot(x + 25.4, y + 25.4) - 25.4) <= 2e-4);
    } else if (f[0] == "5") {
      ++half;
      CHECK(x >= -25.4 - 1e-4);
      CHECK(std::abs(std::hypot(x + 25.4, z - 698.5) - 12.7) <= 2e-4);
    }
  }
  CHECK(quarter > 20);
  CHECK(by_r > 20);
  CHECK(half > 20);
}

TEST_CASE("path --work-offset: the program's G54 origin in the machine frame, added to every point", "[cli][path]") {
  // The same moves in work coordinates (G54, origin at (2, 0, 685) in the machine frame) and in
  // machine coordinates: the same rows, uncertainties included, but for the line numbers.
  const std::string work = write_temp("path-g54.nc", "G21 G90 G54\nG0 X30 Y0 Z0\nG1 X-30 Y20 Z10\nG91 G1 X5 Z-5\n");
  const std::string machine = write_temp("path-machine.nc", "G21 G90\nG0 X32 Y0 Z685\nG1 X-28 Y20 Z695\nG91 G1 X5 Z-5\n");
  const Run w = run("path " + work + " --work-offset 2,0,685");
  const Run m = run("path " + machine);
  REQUIRE(w.code == 0);
  REQUIRE(m.code == 0);
  CHECK(w.out == m.out);
  const auto rows = rows_of(w.out);
  REQUIRE(rows.size() == 3);
  CHECK(rows[0][1] == "32.0000");
  CHECK(rows[0][3] == "685.0000");
  CHECK(rows[2][1] == "-23.0000");  // G91: the increment is not offset again
  // A CSV path is offset too; a bad offset is one line.
  const Run c = run("path " + write_temp("path-offset.csv", "x,y,z\n30,0,0\n") + " --work-offset 2,0,685");
  REQUIRE(c.code == 0);
  CHECK(rows_of(c.out)[0][1] == "32.0000");
  const Run bad = run("path " + work + " --work-offset 2,0");
  CHECK(bad.code == 2);
  CHECK_THAT(bad.err, Contains("path: --work-offset: expected X,Y,Z [mm], got '2,0'"));
  const Run json = run("path " + work + " --work-offset 2,0,685 --json -o " + scratch_path("path-g54-rows.csv"));
  REQUIRE(json.code == 0);
  CHECK(nlohmann::json::parse(json.out)["work_offset"] == "2,0,685");
}

TEST_CASE("path: G10 L2 and L20 set G54's origin in the program, G53 moves in machine coordinates", "[cli][path]") {
  // Issue 51: LinuxCNC sets a work offset with G10 L2, which path refused; one program now serves
  // both. The same moves as the machine-coordinate program of the test above.
  const std::string machine = write_temp("path-machine2.nc", "G21 G90\nG0 X32 Y0 Z685\nG1 X-28 Y20 Z695\nG0 X0 Y0 Z700\nG1 X5 Y5 Z700\n");
  const Run m = run("path " + machine);
  REQUIRE(m.code == 0);
  // G10 L2 P1: the origin (2, 0, 685); a G53 line in machine coordinates; G10 L20: the origin so
  // that the current position (0, 0, 700) has work coordinates (-5, 0, 15), i.e. (5, 0, 685).
  const std::string work = write_temp("path-g10.nc", "G21 G90\nG10 L2 P1 X2 Y0 Z685\nG54\nG0 X30 Y0 Z0\nG1 X-30 Y20 Z10\n"
                                                     "G53 G0 X0 Y0 Z700\nG10 L20 P1 X-5 Y0 Z15\nG1 X0 Y5 Z15\n");
  const Run w = run("path " + work);
  REQUIRE(w.code == 0);
  const auto a = rows_of(w.out), b = rows_of(m.out);
  REQUIRE(a.size() == b.size());
  for (std::size_t i = 0; i < a.size(); ++i)
    for (std::size_t k = 1; k < a[i].size(); ++k) CHECK(a[i][k] == b[i][k]);  // line numbers aside
  // In inches, G10's coordinates follow G20 too.
  const Run inch = run("path " + write_temp("path-g10-in.nc", "G20 G90\nG10 L2 P1 X" + std::to_string(2 / 25.4) + " Y0 Z" +
                                                               std::to_string(685 / 25.4) + "\nG0 X" + std::to_string(30 / 25.4) + " Y0 Z0\n"));
  REQUIRE(inch.code == 0);
  CHECK(rows_of(inch.out)[0][1] == "32.0000");
  // What it refuses, one line each.
  for (const auto& [text, message] : std::vector<std::pair<std::string, std::string>>{
           {"G21 G90\nG10 L1 P1 X0\n", "G10: only L2 and L20 (G54's origin) are supported"},
           {"G21 G90\nG10 L2 P2 X0\n", "G10: only P1 (G54) or P0 (the current system, G54) is supported"},
           {"G21 G90\nG10 L20 P1 X0\n", "G10 L20 before any move: the current position is unknown"},
           {"G21 G90\nG0 X0 Y0 Z700\nG10 L2 P1 G1 X5\n", "G10 with a motion word or G53 on the same line"},
           {"G21 G90\nG0 X0 Y0 Z700\nG53 G2 X5 Y0 I1 J0\n", "G53 with an arc (G2, G3): only G0 and G1"},
           {"G21 G90\nG0 X0 Y0 Z700\nG91 G53 G1 X5\n", "G53 in incremental mode (G91)"},
           {"G21 G90\nG0 X0 Y0 Z700\nG1 X5 L2\n", "word L without G10"}}) {
    INFO(text);
    const Run r = run("path " + write_temp("path-g10-bad.nc", text));
    CHECK(r.code == 2);
    CHECK_THAT(r.err, Contains(message));
    CHECK(std::count(r.err.begin(), r.err.end(), '\n') == 1);
  }
}

TEST_CASE("path: --densify, and the same bytes for any thread count over several chunks", "[cli][path]") {
  const Run d = run("path " + write_temp("path-seg.csv", "x,y,z\n-40,0,685\n40,30,700\n") + " --densify 0.7");
  REQUIRE(d.code == 0);
  const auto rows = rows_of(d.out);
  const double length = std::sqrt(80.0 * 80.0 + 30.0 * 30.0 + 15.0 * 15.0);
  CHECK(rows.size() == 1 + static_cast<std::size_t>(std::ceil(length / 0.7)));
  for (std::size_t k = 1; k < rows.size(); ++k) {
    const double dx = num(rows[k][1]) - num(rows[k - 1][1]), dy = num(rows[k][2]) - num(rows[k - 1][2]),
                 dz = num(rows[k][3]) - num(rows[k - 1][3]);
    CHECK(std::sqrt(dx * dx + dy * dy + dz * dz) <= 0.7 + 1e-3);
    CHECK(rows[k][15] == (k + 1 == rows.size() ? "0" : "1"));
  }
  // 200 000 points: seven chunks of the stream (32768 points each).
  std::string big = "x,y,z\n";
  for (int k = 0; k < 200000; ++k) big += std::to_string(-70 + (k % 1400) * 0.1) + "," + std::to_string(-60 + (k / 1400) * 0.8) + ",700\n";
  const std::string file = write_temp("path-big.csv", big);
  const std::string a = write_temp("path-big-1.out", ""), b = write_temp("path-big-2.out", "");
  const Run r1 = run("path " + file + " --threads 1 --tolerance 10.6 --json -o " + a);
  const Run r2 = run("path " + file + " --threads 2 --tolerance 10.6 --json -o " + b);
  REQUIRE(r1.code == 0);
  REQUIRE(r2.code == 0);
  CHECK(slurp(a) == slurp(b));
  CHECK(r1.out == r2.out);
  const auto j = nlohmann::json::parse(r1.out);
  CHECK(j["points"] == 200000);
  CHECK(j["over_tolerance"].get<long>() > 0);
  CHECK(j["over_tolerance"].get<long>() < 200000);
  CHECK(j["worst"]["U_um"].get<double>() > 10.6);
  CHECK(j["worst_stretch"]["points"].get<long>() > 0);
  std::remove(a.c_str());
  std::remove(b.c_str());
  std::remove(file.c_str());
}

TEST_CASE("path: bad input is one line with where and why, exit 2, no output file", "[cli][path][errors]") {
  struct Case {
    const char* name;
    const char* text;
    const char* message;
  };
  const Case cases[] = {
      {"bad-number.csv", "x,y,z\n1,2,3\n1,abc,3\n", "bad-number.csv:3:3: 'abc' is not a number (column y)"},
      {"no-column.csv", "x,y,q\n1,2,3\n", "the header has no column 'z'"},
      {"fields.csv", "x,y,z\n1,2\n", ":2: expected 3 fields as in the header, got 2"},
      {"empty.csv", "", "no points"},
      {"word.nc", "G0 X0 Y0 Z700\nG1 X1 Q5\n", "word.nc:2:7: unsupported word Q5"},
      {"gword.nc", "G0 X0 Y0 Z700\nG4 P1\n", "unsupported G-code G4"},
      {"arc.nc", "G0 X0 Y0 Z700\nG2 X100 Y0 R10\n", "arc radius R 10.000000 mm does not fit its end points"},
      {"start.nc", "G1 X5\n", "the first move must give X, Y and Z"},
      {"comment.nc", "G0 X0 Y0 Z700 (open\n", "comment not closed"},
      // A work offset is not ignored (the program would be read as machine coordinates).
      {"g54.nc", "G54 G90\nG0 X0 Y0 Z700\n", "g54.nc:1:1: G54 selects a work offset: give its origin in the machine frame with --work-offset X,Y,Z"},
      {"g55.nc", "G90 G55\nG0 X0 Y0 Z700\n", "g55.nc:1:5: G55: only the work offset G54 is supported"},
      {"g92.nc", "G90\nG0 X0 Y0 Z700\nG92 X0\n", "G92: only the work offset G54 is supported (its origin from --work-offset X,Y,Z or G10 L2 P1); G92's coordinate shift is not"},
  };
  {
    // A line over 1 MiB is refused, not read whole (a file without line ends).
    const Run r = run("path " + write_temp("long.csv", "x,y,z\n" + std::string(1100000, '1') + "\n"));
    CHECK(r.code == 2);
    CHECK_THAT(r.err, Contains("long.csv:2: line longer than 1048576 bytes"));
  }
  for (const Case& c : cases) {
    INFO(c.name);
    const std::string out = scratch_path("path-never.csv");
    std::remove(out.c_str());
    const Run r = run("path " + write_temp(c.name, c.text) + " -o " + out);
    CHECK(r.code == 2);
    CHECK_THAT(r.err, Contains(c.message));
    CHECK(std::count(r.err.begin(), r.err.end(), '\n') == 1);
    CHECK(r.out.empty());
    CHECK(!std::ifstream(out).good());
  }
  // 10^308 inches: a coordinate beyond the range of doubles in mm (G-code has no exponents).
  const Run big = run("path " + write_temp("overflow.nc", "G20 G90\nG0 X1" + std::string(308, '0') + " Y0 Z700\n"));
  CHECK(big.code == 2);
  CHECK_THAT(big.err, Contains("overflow.nc:2: a coordinate beyond the range of doubles"));
  // CRLF line ends and a UTF-8 byte-order mark are accepted.
  const Run crlf = run("path " + write_temp("crlf.csv", "\xEF\xBB\xBFx,y,z\r\n2,0,685\r\n"));
  CHECK(crlf.code == 0);
  CHECK(rows_of(crlf.out).size() == 1);
  CHECK(run("path /nonexistent/p.csv").code == 2);
  CHECK(run("path " + write_temp("p.txt", "x,y,z\n")).code == 2);  // format not told by the name
}

TEST_CASE("path's fixed4 gives std::to_chars' bytes (fixed, 4 decimals), ties and signed zeros too", "[path][format]") {
  const auto same = [](double x) {
    char a[400], b[400];
    const std::string fast(a, tricept::app::fixed4(a, x));
    const std::string ref(b, std::to_chars(b, b + sizeof b, x, std::chars_format::fixed, 4).ptr);
    return fast == ref;
  };
  // The two the issue found: the product 6850000.4999999999 rounds up to ...0.5 (to_chars:
  // 685.0000); a negative that rounds to zero keeps its sign (-0.0000).
  for (double x : {685.00004999999999, -0.00004, -0.0, 0.0, 0.03125, -0.03125, 1.00005, 0.00005, 2.5e-5, 9e11, 8.99999e11,
                   -9.5e11, 1e300, -1e-300, 5e-324, 123456.78905, 0.99995, 9.99995})
  {
    CAPTURE(x);
    CHECK(same(x));
  }
  // Random values over every scale of a path's numbers, and near-ties: k + 0.5 units of the last
  // place, a few ulp either side.
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> mantissa(-1.0, 1.0);
  std::uniform_int_distribution<int> exponent(-8, 12);
  long differ = 0;
  for (int i = 0; i < 300000; ++i) {
    const double x = mantissa(rng) * std::pow(10.0, exponent(rng));
    differ += same(x) ? 0 : 1;
    const double tie = (std::floor(x * 1e4) + 0.5) / 1e4;
    double t = tie;
    for (int k = 0; k < 3; ++k) t = std::nextafter(t, -INFINITY);
    for (int k = 0; k < 7; ++k, t = std::nextafter(t, INFINITY)) differ += same(t) ? 0 : 1;
  }
  CHECK(differ == 0);
}

TEST_CASE("path --skip-rapids: G0 points left out but a rapid's end where a cut starts, the same rows otherwise",
          "[cli][path][rapids]") {
  // Lines 2, 4, 5, 7 are rapids: 2 and 5 end where a feed move starts (kept, their densified
  // points not), 4 is followed by another rapid and 7 by nothing (left out).
  const std::string prog = write_temp("path-rapids.nc", "G21 G90\nG0 X32 Y0 Z685\nG1 X-28 Y20 Z695\nG0 X60 Y60 Z700\n"
                                                       "G0 X0 Y0 Z690\nG1 X10\nG0 X20 Z700\n");
  const Run all = run("path " + prog + " --densify 5");
  const Run skip = run("path " + prog + " --densify 5 --skip-rapids");
  REQUIRE(all.code == 0);
  REQUIRE(skip.code == 0);
  std::istringstream in(all.out);
  std::string line, expected;
  long dropped = 0;
  while (std::getline(in, line)) {
    const std::string first = line.substr(0, line.find(','));
    const bool interpolated = line.back() == '1';
    if (first == "4" || first == "7" || ((first == "2" || first == "5") && interpolated)) {
      ++dropped;
      continue;
    }
    expected += line + "\n";
  }
  CHECK(dropped > 20);  // 96.8 mm and 85 mm of rapids at 5 mm, and the last one
  CHECK(skip.out == expected);
  CHECK_THAT(skip.err, Contains("path: " + std::to_string(dropped) + " points of rapid moves (G0) not judged (--skip-rapids)"));
  const Run json = run("path " + prog + " --densify 5 --skip-rapids --json -o " + scratch_path("path-rapids.csv"));
  REQUIRE(json.code == 0);
  CHECK(nlohmann::json::parse(json.out)["skipped_rapid_points"] == dropped);
  // A CSV has no rapids: the flag is refused there.
  const Run csv = run("path " + write_temp("path-rapids.csv", "x,y,z\n2,0,685\n") + " --skip-rapids");
  CHECK(csv.code == 2);
  CHECK_THAT(csv.err, Contains("--skip-rapids: a CSV path has no rapid moves"));
}

TEST_CASE("path --by-line: one row a program line, its points' counts and worst U as the per-point rows give them",
          "[cli][path][by-line]") {
  const std::string prog = write_temp("path-by-line.nc", "G21 G90\nG0 X32 Y0 Z685\nG1 X-28 Y20 Z695\n(no move)\nG2 X-8 Y20 I10 J0\n"
                                                         "G1 X70 Y-70 Z800\nG1 X0 Y0 Z685\n");
  const std::string opts = " --densify 3 --tolerance 11.5";
  const Run points = run("path " + prog + opts);
  const Run lines = run("path " + prog + opts + " --by-line");
  REQUIRE(points.code == 0);
  REQUIRE(lines.code == 0);
  CHECK(lines.out.rfind("line,points,with_result,out_of_stroke,no_pose,over,u_max_um,U_um,x,y,z\n", 0) == 0);
  // The reference: fold the per-point rows by their line.
  struct Fold {
    long points = 0, with_result = 0, out_of_stroke = 0, no_pose = 0, over = 0;
    double worst = -1;
    std::vector<std::string> at;
  };
  std::vector<std::pair<std::string, Fold>> ref;
  for (const auto& f : rows_of(points.out)) {
    if (ref.empty() || ref.back().first != f[0]) ref.push_back({f[0], Fold{}});
    Fold& g = ref.back().second;
    ++g.points;
    const bool has = f[8] == "ok" || f[8] == "out_of_stroke";
    g.with_result += has;
    g.out_of_stroke += f[8] == "out_of_stroke";
    g.no_pose += !has;
    g.over += f[14] == "1";
    if (has && num(f[12]) > g.worst) {
      g.worst = num(f[12]);
      g.at = {f[12], f[13], f[1], f[2], f[3]};
    }
  }
  const auto rows = rows_of(lines.out);
  REQUIRE(rows.size() == ref.size());
  REQUIRE(rows.size() == 5);  // lines 2, 3, 5, 6, 7
  long over = 0;
  for (std::size_t k = 0; k < rows.size(); ++k) {
    const auto& [name, g] = ref[k];
    const auto& r = rows[k];
    INFO("line " << name);
    CHECK(r[0] == name);
    CHECK(r[1] == std::to_string(g.points));
    CHECK(r[2] == std::to_string(g.with_result));
    CHECK(r[3] == std::to_string(g.out_of_stroke));
    CHECK(r[4] == std::to_string(g.no_pose));
    CHECK(r[5] == std::to_string(g.over));
    CHECK(std::vector<std::string>(r.begin() + 6, r.end()) == g.at);  // the worst point's printed digits
    over += g.over;
  }
  CHECK(over > 0);   // the tolerance splits the points: some lines are over, not all
  CHECK(over < 300);
  // A line without a pose: empty uncertainty fields.
  const Run none = run("path " + write_temp("path-by-line.csv", "x,y,z\n0,500,0\n2,0,685\n") + " --by-line");
  REQUIRE(none.code == 0);
  const auto nr = rows_of(none.out);
  REQUIRE(nr.size() == 2);
  CHECK(nr[0] == std::vector<std::string>{"2", "1", "0", "0", "1", "0", "", "", "", "", ""});
  CHECK(nr[1][2] == "1");
}

TEST_CASE("path warns when moves longer than 10 mm are judged at their end points only", "[cli][path][long-moves]") {
  // Steps: 61.0 mm (line 3), 5 mm (line 4), 11 mm rapid (line 5), 9.99 mm (line 6).
  const std::string prog = write_temp("path-long.nc", "G21 G90\nG0 X32 Y0 Z685\nG1 X-28 Y10 Z690\nG1 X-23\nG0 X-12\nG1 X-2.01\n");
  const Run r = run("path " + prog);
  REQUIRE(r.code == 0);
  CHECK_THAT(r.err, Contains("path: warning: 2 moves longer than 10 mm are judged at their end points only (the longest 61.033 mm, "
                             "line 3, 1 of them rapid (G0; --skip-rapids leaves rapids out)): give --densify MM"));
  const Run j = run("path " + prog + " --json -o " + scratch_path("path-long.csv"));
  REQUIRE(j.code == 0);
  const auto doc = nlohmann::json::parse(j.out);
  CHECK(doc["long_moves"]["count"] == 2);
  CHECK(doc["long_moves"]["rapid"] == 1);
  CHECK(std::abs(doc["long_moves"]["longest_mm"].get<double>() - std::sqrt(60.0 * 60.0 + 10.0 * 10.0 + 5.0 * 5.0)) <= 1e-9);
  // Skipping the rapid leaves the cut after it judged from its start: one long move left.
  CHECK_THAT(run("path " + prog + " --skip-rapids").err, Contains("path: warning: 1 move longer than 10 mm is judged at its end points only"));
  // Densified, or short moves only: no warning.
  CHECK_THAT(run("path " + prog + " --densify 20").err, !Contains("warning"));
  CHECK_THAT(run("path " + write_temp("path-short.csv", "x,y,z\n2,0,685\n9,0,685\n")).err, !Contains("warning"));
}

TEST_CASE("One line reader under the CSV readers: byte-order mark, CRLF, a cut last line, NUL and long lines alike",
          "[csv][path]") {
  using tricept::app::parse_csv;
  const auto t = parse_csv(std::string("\xEF\xBB\xBFid,x,y\r\n# a comment\r\np1, 1.5 ,2\r\np2,3,4"), "bom.csv");
  REQUIRE(t.size() == 2);
  CHECK(t.header[0] == "id");
  CHECK(t.number(0, 1) == 1.5);
  CHECK(t.number(1, 2) == 4.0);  // the last line without its end
  CHECK(t.lines[1] == 4);
  const auto error_of = [](const std::string& text) {
    try {
      parse_csv(text, "bad.csv");
    } catch (const std::exception& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  CHECK_THAT(error_of(std::string("id,x\np1,\0\n", 11)), Contains("bad.csv:2: a NUL byte (not a text file)"));
  CHECK_THAT(error_of("id,x\np1," + std::string(70000, '7') + "\n"), Contains("bad.csv:2: line longer than 65536 bytes"));
  CHECK_THAT(error_of(""), Contains("bad.csv: empty: no header row"));
  // path reads its CSV and G-code through the same reader: the same rules and messages.
  const std::string nul = write_temp("nul.csv", std::string("x,y,z\n2,0,\0\n", 12));
  const Run r = run("path " + nul);
  CHECK(r.code == 2);
  CHECK_THAT(r.err, Contains("path: " + nul + ":2: a NUL byte (not a text file)"));
  const Run crlf = run("path " + write_temp("crlf.nc", "\xEF\xBB\xBFG21 G90\r\nG0 X2 Y0 Z685\r\nG1 X3"));
  REQUIRE(crlf.code == 0);
  CHECK(rows_of(crlf.out).size() == 2);
}

TEST_CASE("path under TRICEPT_BATCH_ISA: the kernel it names, the same rows, exit 2 for a misspelt value", "[cli][path][isa]") {
  using tricept::detail::BatchIsa;
  std::string csv = "x,y,z\n";
  for (int k = 0; k < 37; ++k) csv += std::to_string(-60 + 3.1 * k) + "," + std::to_string(40 - 2.3 * k) + "," + std::to_string(640 + 2.9 * k) + "\n";
  const std::string in = write_temp("isa.csv", csv);
  std::string rows[3];
  const struct {
    const char* value;
    BatchIsa isa;
  } cases[] = {{"baseline", BatchIsa::baseline}, {"avx2", BatchIsa::avx2}, {"avx512", BatchIsa::avx512}};
  for (int c = 0; c < 3; ++c) {
    INFO(cases[c].value);
    REQUIRE(setenv("TRICEPT_BATCH_ISA", cases[c].value, 1) == 0);
    const std::string out = scratch_path(std::string("isa-") + cases[c].value + ".csv");
    const Run r = run("path " + in + " -o " + out);
    CHECK(r.code == 0);
    // The widest kernel at most the one named (the baseline's name is SSE2 on x86-64).
    const char* name = tricept::detail::batch_isa_available(BatchIsa::avx512) && c == 2 ? "avx512f"
                       : tricept::detail::batch_isa_available(BatchIsa::avx2) && c >= 1 ? "fma3+avx2"
                                                                                        : "sse2";
    CHECK_THAT(r.err, Contains(std::string("path: 37 points (the paper's closed form (eq. 20), ") + name + "): 37 with a result"));
    rows[c] = slurp(out);
    CHECK(!rows[c].empty());
    std::remove(out.c_str());
  }
  // AVX2 and AVX-512 give the same bits (tests/test_batch.cpp, "[isa]"), so the same rows.
  CHECK(rows[1] == rows[2]);
  REQUIRE(setenv("TRICEPT_BATCH_ISA", "avx1024", 1) == 0);
  const Run bad = run("path " + in + " -o " + scratch_path("isa-bad.csv"));
  unsetenv("TRICEPT_BATCH_ISA");
  CHECK(bad.code == 2);
  CHECK(bad.out.empty());
  CHECK(std::count(bad.err.begin(), bad.err.end(), '\n') == 1);
  CHECK_THAT(bad.err, Contains("TRICEPT_BATCH_ISA=avx1024: not one of baseline, sse2, avx2, avx512"));
  std::remove(in.c_str());
}
