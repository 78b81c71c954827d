// The YAML config: the paper's machine, the built-in copy, and one test per kind of error.
#include <charconv>
#include <cstring>
#include <fstream>
#include <random>
#include <sstream>
#include <string>

#include <catch2/catch.hpp>

#include "design/spec.hpp"
#include "io/config.hpp"
#include "support/cli_runner.hpp"
#include "io/errors.hpp"
#include "io/measurements.hpp"
#include "io/sha256.hpp"
#include "io/text.hpp"
#include "tricept/analysis.hpp"

using namespace tricept;
using namespace tricept::app;
using Catch::Matchers::Contains;

namespace {

std::string read_file(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::ostringstream s;
  s << f.rdbuf();
  return s.str();
}

const char* const kValid = R"(machine:
  base_radius: 330.0
  platform_radius: 140.0
  rod_length: [568.0, 858.0]
  tool: [0.0, 0.0, 0.0]
inputs:
  rods:            {tolerance: 0.005, distribution: rectangular}
  platform_radius: {tolerance: 0.010, distribution: rectangular}
  base_radius:     {tolerance: 0.010, distribution: rectangular}
workspace:
  cube: {center: [2.0, 0.0, 685.0], side: 158.6}
)";

/// kValid with the first occurrence of `from` replaced by `to`.
std::string with(const std::string& from, const std::string& to) {
  std::string s = kValid;
  const auto pos = s.find(from);
  REQUIRE(pos != std::string::npos);
  s.replace(pos, from.size(), to);
  return s;
}

/// The message of the ConfigError thrown by parsing `text`, or "" if none.
std::string error_of(const std::string& text) {
  try {
    parse_config(text, "test.yaml");
  } catch (const ConfigError& e) {
    const std::string m = e.what();
    CHECK(m.find('\n') == std::string::npos);  // one line
    return m;
  }
  return "";
}

}  // namespace

TEST_CASE("The paper's config is Table 1 and eq. (23)", "[config]") {
  const Config c = load_config_file(TRICEPT_DATA_DIR "/tricept-paper.yaml");
  // One machine: the geometry, in which the paper's parameterisation is recognised exactly.
  const std::optional<CircularDesign> d = closed_form_design(c);
  REQUIRE(d.has_value());
  CHECK(d->base_radius == 330.0);
  CHECK(d->platform_radius == 140.0);
  CHECK(d->stroke_min == 568.0);
  CHECK(d->stroke_max == 858.0);
  CHECK(d->tool.isZero());
  CHECK(has_paper_joint_angles(*d));
  const Geometry<double> g = make_geometry(*d);
  for (int i = 0; i < 3; ++i) {
    CHECK(g.base_joints[i] == c.model.geometry.base_joints[i]);  // to the bit: the closed form's machine is the config's
    CHECK(g.platform_joints[i] == c.model.geometry.platform_joints[i]);
  }
  Eigen::Matrix<double, 5, 5> eq23 = Eigen::Matrix<double, 5, 5>::Zero();  // written out, not paper_input_covariance()
  eq23.diagonal() << 0.005 * 0.005 / 3, 0.005 * 0.005 / 3, 0.005 * 0.005 / 3, 0.01 * 0.01 / 3, 0.01 * 0.01 / 3;
  CHECK((tricept::paper_input_covariance() - eq23).cwiseAbs().maxCoeff() <= 1e-20);
  CHECK((c.U_x - eq23).cwiseAbs().maxCoeff() <= 1e-20);
  REQUIRE(c.cube.has_value());
  CHECK(c.cube->center == Eigen::Vector3d(2, 0, 685));
  CHECK(c.cube->side == 158.6);
}

TEST_CASE("The built-in config is data/tricept-paper.yaml byte for byte", "[config]") {
  CHECK(std::string(paper_config_text()) == read_file(TRICEPT_DATA_DIR "/tricept-paper.yaml"));
  const Config a = paper_config();
  const Config b = load_config_file(TRICEPT_DATA_DIR "/tricept-paper.yaml");
  CHECK(a.U_x == b.U_x);
  CHECK(a.model.geometry.base_joints == b.model.geometry.base_joints);
}

TEST_CASE("Config variants that are valid", "[config]") {
  SECTION("a covariance replaces the tolerances") {
    const std::string cov =
        "  covariance: [[1e-5,5e-6,0,0,0],[5e-6,1e-5,0,0,0],[0,0,1e-5,0,0],[0,0,0,3e-5,0],[0,0,0,0,3e-5]]\n";
    const Config c = parse_config(with("workspace:", cov + "workspace:"), "t");
    CHECK(c.covariance_given);
    CHECK(c.U_x(0, 1) == 5e-6);
    CHECK(c.U_x(3, 3) == 3e-5);
  }
  SECTION("a covariance alone, without tolerances") {
    const std::string text = R"(machine: {base_radius: 330, platform_radius: 140, rod_length: [568, 858]}
inputs:
  covariance: [[1e-5,0,0,0,0],[0,1e-5,0,0,0],[0,0,1e-5,0,0],[0,0,0,3e-5,0],[0,0,0,0,3e-5]]
)";
    const Config c = parse_config(text, "t");
    CHECK_FALSE(c.tolerances.has_value());
    CHECK_FALSE(c.cube.has_value());
    CHECK(c.U_x(4, 4) == 3e-5);
  }
  SECTION("other distributions and a standard uncertainty") {
    const Config c = parse_config(with("{tolerance: 0.005, distribution: rectangular}",
                                       "{tolerance: 0.006, distribution: normal, coverage_factor: 3}")
                                      .replace(0, 0, ""),
                                  "t");
    CHECK(c.U_x(0, 0) == Approx(0.002 * 0.002).epsilon(1e-14));
    const Config u = parse_config(with("{tolerance: 0.010, distribution: rectangular}", "{standard_uncertainty: 0.004}"), "t");
    CHECK(u.U_x(3, 3) == Approx(0.004 * 0.004).epsilon(1e-14));
    const Config t = parse_config(with("{tolerance: 0.005, distribution: rectangular}", "{tolerance: 0.006, distribution: triangular}"), "t");
    CHECK(t.U_x(1, 1) == Approx(0.006 * 0.006 / 6).epsilon(1e-14));
  }
  SECTION("a normal tolerance is k standard uncertainties, once, in both forms of inputs") {
    // The paper's form: the default k = 2 and k = 3 against the standard uncertainty stated.
    const Config k2 = parse_config(with("{tolerance: 0.005, distribution: rectangular}", "{tolerance: 0.004, distribution: normal}"), "t");
    const Config k3 = parse_config(with("{tolerance: 0.005, distribution: rectangular}",
                                        "{tolerance: 0.006, distribution: normal, coverage_factor: 3}"), "t");
    const Config su = parse_config(with("{tolerance: 0.005, distribution: rectangular}", "{standard_uncertainty: 0.002}"), "t");
    CHECK(k2.U_x.isApprox(su.U_x, 1e-14));
    CHECK(k3.U_x.isApprox(su.U_x, 1e-14));
    CHECK(su.U_x(0, 0) == Approx(4e-6).epsilon(1e-14));
    // The full model's list: the presetter's tool offsets are 4 um at k = 2 (data/tricept-full.yaml).
    const Config full = load_config_file(TRICEPT_DATA_DIR "/tricept-full.yaml");
    int tools = 0;
    for (int j = 0; j < full.model.size(); ++j)
      if (full.model.inputs[static_cast<std::size_t>(j)].name.rfind("tool.", 0) == 0) {
        ++tools;
        CHECK(full.model.U_x(j, j) == Approx(0.002 * 0.002).epsilon(1e-14));
      }
    CHECK(tools == 3);
  }
  SECTION("joint angles") {
    const Config c = parse_config(with("  tool:", "  joint_angles: [0, 110, -125]\n  tool:"), "t");
    CHECK_FALSE(closed_form_design(c).has_value());  // the general routes take it
    const double t = 110.0 * std::acos(-1.0) / 180.0;
    CHECK(c.model.geometry.base_joints[1].x() == Approx(330.0 * std::cos(t)));
    CHECK(c.model.geometry.base_joints[1].y() == Approx(330.0 * std::sin(t)));
  }
}

TEST_CASE("Every config error names the file, the key and the reason", "[config][errors]") {
  SECTION("missing key") {
    const std::string m = error_of(with("  base_radius: 330.0\n", ""));
    CHECK_THAT(m, Contains("test.yaml:") && Contains("machine.base_radius") && Contains("missing key"));
  }
  SECTION("duplicate keys, at any level: both lines") {
    // A typo that repeats a key must not give a machine silently (yaml-cpp reads the first).
    CHECK_THAT(error_of(with("  base_radius: 330.0\n", "  base_radius: 330.0\n  base_radius: 300.0\n")),
               Contains("test.yaml:3: machine.base_radius: duplicate key (first on line 2)"));
    CHECK_THAT(error_of(with("{tolerance: 0.005, distribution: rectangular}", "{tolerance: 0.005, tolerance: 0.004}")),
               Contains("duplicate key (first on line") && Contains("inputs.rods.tolerance"));
    CHECK_THAT(error_of(std::string(kValid) + "machine: {base_radius: 1}\n"), Contains(": machine: duplicate key (first on line 1)"));
  }
  SECTION("duplicate keys inside a list, and through an alias to a scalar key") {
    CHECK_THAT(error_of(std::string(kValid) + "extra: [{a: 1}, {b: 1, b: 2}]\n"),
               Contains("test.yaml:12: extra[1].b: duplicate key (first on line 12)"));
    CHECK_THAT(error_of(with("  tool: [0.0, 0.0, 0.0]\n", "  tool: [0.0, 0.0, 0.0]\n  &k base_radius: 1\n  *k : 2\n")),
               Contains("machine.base_radius: duplicate key (first on line 2)"));
  }
  SECTION("aliases: one used as the config means it, a nest of them that would expand is refused at once") {
    // An anchored tolerance used twice reads as if written twice.
    const Config a = parse_config(with("  rods:            {tolerance: 0.005, distribution: rectangular}\n"
                                       "  platform_radius: {tolerance: 0.010, distribution: rectangular}\n"
                                       "  base_radius:     {tolerance: 0.010, distribution: rectangular}\n",
                                       "  rods:            {tolerance: 0.005, distribution: rectangular}\n"
                                       "  platform_radius: &t {tolerance: 0.010, distribution: rectangular}\n"
                                       "  base_radius:     *t\n"),
                                  "a.yaml");
    CHECK(a.U_x == parse_config(kValid, "v.yaml").U_x);
    // 7 levels of 10 aliases each: 10^7 nodes expanded from 400 bytes. The old check walked them
    // all (14 s, deaf to SIGTERM); the event pass stops at 100000 nodes, at the line it reached.
    std::string bomb = std::string(kValid) + "l0: &a0 [1, 2, 3, 4, 5, 6, 7, 8, 9, 10]\n";
    for (int i = 1; i <= 7; ++i) {
      bomb += "l" + std::to_string(i) + ": &a" + std::to_string(i) + " [";
      for (int k = 0; k < 10; ++k) bomb += (k ? ", *a" : "*a") + std::to_string(i - 1);
      bomb += "]\n";
    }
    CHECK_THAT(error_of(bomb), Contains("test.yaml:16: the YAML's aliases expand it to more than 100000 nodes"));
    // Each alias counts at its anchor's full size: 98 aliases of a 1001-node list (99,222 nodes
    // in all) are read (to the next error), 100 are refused.
    const auto aliases_of_a_list = [](int n) {
      std::string t = std::string(kValid) + "big: &b [";
      for (int k = 0; k < 1000; ++k) t += (k ? ", " : "") + std::to_string(k);
      t += "]\nmany: [";
      for (int k = 0; k < n; ++k) t += (k ? ", *b" : "*b");
      return t + "]\n";
    };
    CHECK_THAT(error_of(aliases_of_a_list(98)), Contains("test.yaml:12: big: unknown key"));
    CHECK_THAT(error_of(aliases_of_a_list(100)), Contains("test.yaml:13: the YAML's aliases expand it to more than 100000 nodes"));
  }
  SECTION("a key that is a list or a map (found by fuzzing the design spec): a one-line error") {
    CHECK_THAT(error_of(with("  base_radius: 330.0\n", "  base_radius: 330.0\n  [1, 2]: 3\n")),
               Contains("test.yaml:3: machine: a key must be a plain name"));
  }
  SECTION("missing section") {
    CHECK_THAT(error_of("machine: {base_radius: 330, platform_radius: 140, rod_length: [568, 858]}\n"),
               Contains("inputs") && Contains("missing key"));
  }
  SECTION("wrong type") {
    CHECK_THAT(error_of(with("base_radius: 330.0", "base_radius: big")),
               Contains("test.yaml:2:") && Contains("machine.base_radius") && Contains("expected a number"));
    CHECK_THAT(error_of(with("base_radius: 330.0", "base_radius: [330]")), Contains("expected a number"));
    CHECK_THAT(error_of(with("base_radius: 330.0", "base_radius: \"330\"")), Contains("quoted string"));
    CHECK_THAT(error_of(with("tool: [0.0, 0.0, 0.0]", "tool: [0.0, 0.0]")),
               Contains("machine.tool") && Contains("list of 3 numbers"));
    CHECK_THAT(error_of(with("rods:            {tolerance: 0.005, distribution: rectangular}", "rods: 0.005")),
               Contains("inputs.rods") && Contains("expected a map"));
  }
  SECTION("non-finite number") {
    CHECK_THAT(error_of(with("platform_radius: 140.0", "platform_radius: .nan")),
               Contains("machine.platform_radius") && Contains("not a finite number"));
    CHECK_THAT(error_of(with("side: 158.6", "side: .inf")), Contains("workspace.cube.side") && Contains("not a finite"));
    CHECK_THAT(error_of(with("side: 158.6", "side: 1e999")), Contains("not a finite"));
  }
  SECTION("non-positive radius") {
    CHECK_THAT(error_of(with("base_radius: 330.0", "base_radius: -330")),
               Contains("machine.base_radius") && Contains("must be positive"));
    CHECK_THAT(error_of(with("platform_radius: 140.0", "platform_radius: 0")), Contains("must be positive"));
  }
  SECTION("stroke min >= max") {
    CHECK_THAT(error_of(with("[568.0, 858.0]", "[858.0, 568.0]")),
               Contains("machine.rod_length") && Contains("less than maximum"));
    CHECK_THAT(error_of(with("[568.0, 858.0]", "[700, 700]")), Contains("less than maximum"));
    CHECK_THAT(error_of(with("[568.0, 858.0]", "[-5, 700]")), Contains("must be positive"));
  }
  SECTION("unknown distribution") {
    CHECK_THAT(error_of(with("distribution: rectangular", "distribution: poisson")),
               Contains("inputs.rods.distribution") && Contains("unknown distribution \"poisson\""));
  }
  SECTION("tolerance errors") {
    CHECK_THAT(error_of(with("tolerance: 0.005", "tolerance: -0.005")), Contains("must not be negative"));
    CHECK_THAT(error_of(with("{tolerance: 0.005, distribution: rectangular}", "{tolerance: 0.005}")),
               Contains("inputs.rods.distribution") && Contains("missing key"));
    CHECK_THAT(error_of(with("distribution: rectangular}", "distribution: rectangular, coverage_factor: 2}")),
               Contains("only the normal distribution"));
    CHECK_THAT(error_of(with("{tolerance: 0.005, distribution: rectangular}",
                             "{tolerance: 0.005, distribution: rectangular, standard_uncertainty: 0.002}")),
               Contains("exactly one of"));
  }
  SECTION("covariance of the wrong size") {
    CHECK_THAT(error_of(with("workspace:", "  covariance: [[1,0],[0,1]]\nworkspace:")),
               Contains("inputs.covariance") && Contains("5x5"));
    CHECK_THAT(error_of(with("workspace:", "  covariance: [[1,0,0,0,0],[0,1,0,0,0],[0,0,1,0,0],[0,0,0,1,0],[0,0,0,1]]\nworkspace:")),
               Contains("inputs.covariance[4]") && Contains("row of 5"));
  }
  SECTION("covariance not symmetric or not PSD") {
    CHECK_THAT(error_of(with("workspace:", "  covariance: [[1,0.5,0,0,0],[0,1,0,0,0],[0,0,1,0,0],[0,0,0,1,0],[0,0,0,0,1]]\nworkspace:")),
               Contains("inputs.covariance") && Contains("not symmetric"));
    CHECK_THAT(error_of(with("workspace:", "  covariance: [[1,2,0,0,0],[2,1,0,0,0],[0,0,1,0,0],[0,0,0,1,0],[0,0,0,0,1]]\nworkspace:")),
               Contains("inputs.covariance") && Contains("not positive semi-definite"));
  }
  SECTION("unknown key (a likely typo)") {
    CHECK_THAT(error_of(with("base_radius:", "base_radus:")),
               Contains("test.yaml:2:") && Contains("machine.base_radus") && Contains("unknown key"));
    CHECK_THAT(error_of(with("workspace:", "extras: 1\nworkspace:")), Contains("extras") && Contains("unknown key"));
  }
  SECTION("YAML syntax") {
    // In plain words, at the line of the fault (issue 59: yaml-cpp's "end of map not found", a
    // tab's "illegal block entry", a line late for an unclosed bracket).
    CHECK_THAT(error_of("machine: [1, 2\n"), Contains("test.yaml:1: a '[' opened here is not closed: add the ']'"));
    CHECK_THAT(error_of("machine:\n  base_radius: 330\n  rod_length: [568, 858\ninputs: x\n"),
               Contains("test.yaml:3: a '[' opened here is not closed"));
    CHECK_THAT(error_of("machine: {base_radius: 330,\n  platform_radius: 140\ninputs: 1\n"),
               Contains("test.yaml:1: a '{' opened here is not closed"));
    CHECK_THAT(error_of("machine:\n  base_radius: 330\n\tplatform_radius: 140\n"),
               Contains("test.yaml:3: a tab in the indentation: YAML indents with spaces only"));
    CHECK_THAT(error_of("machine:\n  base_radius: 330\n platform_radius: 140\n"),
               Contains("test.yaml:3: indented 1 space, neither as the key above (2) nor as a key it belongs to"));
    CHECK_THAT(error_of("machine:\n  base_radius: 330\n   platform_radius: 140\n"),
               Contains("test.yaml:3: indented under a key that already has a value on line 2"));
    CHECK_THAT(error_of("machine:\n  - a\n  b: 1\n"), Contains("test.yaml:3: a list item and a key at the same indentation"));
    // The spec's reader words the same fault alike.
    const std::string spec = tricept::test::write_temp("bad-spec.yaml", "base: paper\nparameters:\n  machine.base_radius: [280, 400\n");
    try {
      load_design_spec(spec);
      FAIL("no error");
    } catch (const ConfigError& e) {
      CHECK_THAT(std::string(e.what()), Contains("bad-spec.yaml:3: a '[' opened here is not closed: add the ']'"));
    }
    CHECK_THAT(error_of("just a string\n"), Contains("must be a YAML map"));
  }
  SECTION("limits: magnitude, nesting, size, not a regular file") {
    CHECK_THAT(error_of(with("base_radius: 330.0", "base_radius: 1e12")), Contains("out of range"));
    CHECK_THAT(error_of("machine: " + std::string(100, '[') + std::string(100, ']') + "\n"), Contains("nesting deeper than 64"));
    CHECK_THAT(error_of(std::string(kValid) + "#" + std::string(kMaxConfigBytes, 'x') + "\n"), Contains("larger than"));
    for (const char* path : {"/dev/zero", "/tmp"}) {
      try {
        load_config_file(path);
        FAIL("no error for " << path);
      } catch (const ConfigError& e) {
        CHECK_THAT(std::string(e.what()), Contains("must be a regular file"));
      }
    }
  }
  SECTION("unreadable file") {
    try {
      load_config_file("/nonexistent/dir/cfg.yaml");
      FAIL("no error");
    } catch (const ConfigError& e) {
      CHECK_THAT(std::string(e.what()), Contains("/nonexistent/dir/cfg.yaml") && Contains("cannot open"));
    }
  }
}

namespace {

const char* const kFull = R"(machine:
  base_joints: [[330, 0, 0], [-165, 285.788383248865, 0], [-165, -285.788383248865, 0]]
  platform_joints: [[140, 0, 0], [-70, 121.243556529821, 0], [-70, -121.243556529821, 0]]
  rod_length: [568.0, 858.0]
inputs:
  - {name: rod.A.offset, tolerance: 0.005, distribution: rectangular}
  - {name: rod.B.offset, tolerance: 0.005, distribution: rectangular}
  - {name: rod.C.offset, tolerance: 0.005, distribution: rectangular}
  - {name: base.A.radial, standard_uncertainty: 0.003}
  - {name: tool.x, standard_uncertainty: 0.002}
  - {name: tool.y, standard_uncertainty: 0.002}
  - name: thermal.shop
    tolerance: 1.0
    distribution: rectangular
    expansion: {rods: 11.5e-6, base: 11.5e-6}
correlations:
  - {inputs: [rod.A.offset, rod.B.offset], coefficient: 0.5}
  - inputs: [tool.x, tool.y]
    covariance: [[4.0e-6, 1.0e-6], [1.0e-6, 4.0e-6]]
)";

std::string full_with(const std::string& from, const std::string& to) {
  std::string s = kFull;
  const auto pos = s.find(from);
  REQUIRE(pos != std::string::npos);
  s.replace(pos, from.size(), to);
  return s;
}

}  // namespace

TEST_CASE("The full error model's config: inputs, units, correlations, blocks", "[config][full]") {
  const Config c = parse_config(kFull, "full.yaml");
  CHECK_FALSE(c.paper_form);
  CHECK_FALSE(closed_form_design(c).has_value());
  REQUIRE(c.model.size() == 7);
  CHECK(c.model.inputs[6].unit == "K");
  CHECK(c.model.inputs[3].unit == "mm");
  const double u_rod = 0.005 / std::sqrt(3.0);
  CHECK(c.model.U_x(0, 0) == Approx(u_rod * u_rod).epsilon(1e-15));
  CHECK(c.model.U_x(0, 1) == Approx(0.5 * u_rod * u_rod).epsilon(1e-15));
  CHECK(c.model.U_x(1, 2) == 0.0);
  CHECK(c.model.U_x(4, 5) == 1e-6);
  CHECK(c.model.U_x(6, 6) == Approx(1.0 / 3.0).epsilon(1e-15));
  // The thermal direction: alpha b_i on the base, alpha on each rod's scale, nothing else.
  CHECK(c.model.inputs[6].direction[parameter::base_joint(0, 0)] == Approx(11.5e-6 * 330.0));
  CHECK(c.model.inputs[6].direction[parameter::rod_scale(2)] == 11.5e-6);
  CHECK(c.model.inputs[6].direction[parameter::platform_joint(0, 0)] == 0.0);
  // The data/ example loads, with every item a-g and a thermal term.
  const Config f = load_config_file(TRICEPT_DATA_DIR "/tricept-full.yaml");
  CHECK(f.model.size() == 32);
  REQUIRE(f.cube);
}

TEST_CASE("Every error of the full model's config is one clear line", "[config][full][errors]") {
  CHECK_THAT(error_of(full_with("name: base.A.radial", "name: base.D.radial")),
             Contains("test.yaml:9: inputs[3].name: unknown input \"base.D.radial\""));
  CHECK_THAT(error_of(full_with("name: tool.y", "name: tool.x")),
             Contains("test.yaml:11: inputs[5].name: duplicate input \"tool.x\" (first given on line 10)"));
  CHECK_THAT(error_of(full_with("[[4.0e-6, 1.0e-6], [1.0e-6, 4.0e-6]]", "[[4.0e-6, 1.0e-6]]")),
             Contains("correlations[1].covariance: wrong size: expected a 2x2 matrix"));
  CHECK_THAT(error_of(full_with("[[4.0e-6, 1.0e-6], [1.0e-6, 4.0e-6]]", "[[4.0e-6, 5.0e-6], [5.0e-6, 4.0e-6]]")),
             Contains("correlations[1].covariance: not positive semi-definite"));
  CHECK_THAT(error_of(full_with("[[4.0e-6, 1.0e-6], [1.0e-6, 4.0e-6]]", "[[4.0e-6, 1.0e-6], [2.0e-6, 4.0e-6]]")),
             Contains("correlations[1].covariance: not symmetric"));
  CHECK_THAT(error_of(full_with("coefficient: 0.5", "coefficient: 1.5")),
             Contains("correlations[0].coefficient: a correlation coefficient must be within [-1, 1]"));
  CHECK_THAT(error_of(full_with("inputs: [tool.x, tool.y]", "inputs: [tool.x, rod.A.offset]")),
             Contains("correlations[1].inputs[1]: \"rod.A.offset\" is already in correlations[0]"));
  CHECK_THAT(error_of(full_with("inputs: [tool.x, tool.y]", "inputs: [tool.x, tool.z]")),
             Contains("correlations[1].inputs[1]: no input named \"tool.z\" in inputs"));
  CHECK_THAT(error_of(full_with("expansion: {rods: 11.5e-6, base: 11.5e-6}", "expansion: {rods: 11.5, base: 11.5e-6}")),
             Contains("inputs[6].expansion.rods: an expansion coefficient is in 1/K"));
  CHECK_THAT(error_of(full_with("expansion: {rods: 11.5e-6, base: 11.5e-6}", "expansion: {steel: 11.5e-6}")),
             Contains("inputs[6].expansion.steel: unknown key"));
  CHECK_THAT(error_of(full_with("{name: tool.x, standard_uncertainty: 0.002}", "{name: tool.x, tolerance: 0.002}")),
             Contains("inputs[4].distribution: missing key"));
  CHECK_THAT(error_of(full_with("{name: tool.x, standard_uncertainty: 0.002}", "{name: tool.x, sigma: 0.002}")),
             Contains("inputs[4].sigma: unknown key"));
  CHECK_THAT(error_of(full_with("  rod_length: [568.0, 858.0]\n", "  rod_length: [568.0, 858.0]\n  base_radius: 330\n")),
             Contains("machine.base_radius: give either base_joints and platform_joints, or the radii"));
  CHECK_THAT(error_of(full_with("[[140, 0, 0], [-70, 121.243556529821, 0], [-70, -121.243556529821, 0]]", "[[140, 0, 0]]")),
             Contains("machine.platform_joints: wrong size: expected 3 joints"));
  CHECK_THAT(error_of(full_with("name: thermal.shop", "name: thermal.")), Contains("a thermal input needs a name"));
}

TEST_CASE("A radial input of a joint on the z axis is refused", "[config][full][errors]") {
  std::string s = kFull;
  s.replace(s.find("[[330, 0, 0]"), 12, "[[0, 0, 10]");
  CHECK_THAT(error_of(s), Contains("inputs[3].name: \"base.A.radial\" needs a joint off the z axis"));
}

TEST_CASE("paper_design_of recognises the paper's joint layout in a geometry, and nothing else", "[config]") {
  const CircularDesign paper{};
  const std::optional<CircularDesign> same = paper_design_of(make_geometry(paper));
  REQUIRE(same.has_value());
  CHECK(same->base_radius == paper.base_radius);
  CHECK(same->platform_radius == paper.platform_radius);
  CHECK(same->joint_angles == paper.joint_angles);
  CircularDesign other = paper;
  other.base_radius = 400.0;
  other.platform_radius = 90.0;
  other.tool = Eigen::Vector3d(1.0, -2.0, 30.0);
  other.stroke_min = 500.0;
  const std::optional<CircularDesign> o = paper_design_of(make_geometry(other));
  REQUIRE(o.has_value());
  CHECK(o->base_radius == 400.0);
  CHECK(o->platform_radius == 90.0);
  CHECK(o->tool == other.tool);
  CHECK(o->stroke_min == 500.0);
  // Each departure from the paper's layout sends the machine to the general routes.
  Geometry<double> g = make_geometry(paper);
  g.base_joints[1].y() += 1e-6;  // one joint moved by a micrometre
  CHECK_FALSE(paper_design_of(g).has_value());
  g = make_geometry(paper);
  g.platform_joints[2].z() = 1e-6;
  CHECK_FALSE(paper_design_of(g).has_value());
  g = make_geometry(paper);
  g.central_joint.x() = 1e-3;
  CHECK_FALSE(paper_design_of(g).has_value());
  g = make_geometry(paper);
  g.rod_offset[0] = 0.01;
  CHECK_FALSE(paper_design_of(g).has_value());
  g = make_geometry(paper);
  g.rod_scale[2] = 1e-5;
  CHECK_FALSE(paper_design_of(g).has_value());
  CircularDesign turned = paper;
  turned.joint_angles[1] = 110.0 * std::acos(-1.0) / 180.0;
  CHECK_FALSE(paper_design_of(make_geometry(turned)).has_value());
  CircularDesign rotated = paper;  // all three turned by 10 deg: the same machine in another frame, not the paper's layout
  for (double& t : rotated.joint_angles) t += 10.0 * std::acos(-1.0) / 180.0;
  CHECK_FALSE(paper_design_of(make_geometry(rotated)).has_value());
}

TEST_CASE("One number rule (io/text.hpp read_number), each case once, every reader applies it", "[config][numbers]") {
  struct Case {
    const char* text;
    NumberStatus status;
    double value;
  };
  const auto c = GENERATE(values<Case>({
      {"330", NumberStatus::ok, 330.0},           {"+330.0", NumberStatus::ok, 330.0},  // a leading +
      {"-330.25", NumberStatus::ok, -330.25},     {"5.", NumberStatus::ok, 5.0},
      {".5", NumberStatus::ok, 0.5},              {"-.5", NumberStatus::ok, -0.5},
      {"1e3", NumberStatus::ok, 1000.0},          {"1E-3", NumberStatus::ok, 0.001},  // exponents
      {"+1e+3", NumberStatus::ok, 1000.0},        {"4.9e-324", NumberStatus::ok, 4.9e-324},  // a subnormal reads
      {"0.1", NumberStatus::ok, 0.1},             {"-0", NumberStatus::ok, -0.0},
      {"", NumberStatus::empty, 0},               {" 1", NumberStatus::not_a_number, 0},  // no padding
      {"1 ", NumberStatus::not_a_number, 0},      {"0x10", NumberStatus::not_a_number, 0},  // no hex
      {"0x1p3", NumberStatus::not_a_number, 0},   {"1_000", NumberStatus::not_a_number, 0},
      {"1,5", NumberStatus::not_a_number, 0},     {"1e", NumberStatus::not_a_number, 0},
      {"1e+", NumberStatus::not_a_number, 0},     {"+-1", NumberStatus::not_a_number, 0},
      {"++1", NumberStatus::not_a_number, 0},     {"--1", NumberStatus::not_a_number, 0},
      {"+", NumberStatus::not_a_number, 0},       {"-", NumberStatus::not_a_number, 0},
      {".", NumberStatus::not_a_number, 0},       {"e5", NumberStatus::not_a_number, 0},
      {"1.2.3", NumberStatus::not_a_number, 0},   {"330mm", NumberStatus::not_a_number, 0},
      {"inf", NumberStatus::not_finite, 0},       {"-inf", NumberStatus::not_finite, 0},
      {"+Infinity", NumberStatus::not_finite, 0}, {"nan", NumberStatus::not_finite, 0},
      {"-NaN", NumberStatus::not_finite, 0},      {"nan(0x1)", NumberStatus::not_finite, 0},
      {"1e999", NumberStatus::out_of_range, 0},   {"-1e999", NumberStatus::out_of_range, 0},
      {"1e-400", NumberStatus::out_of_range, 0},  // would read as 0
  }));
  CAPTURE(c.text);
  double v = 12345.0;
  CHECK(read_number(c.text, v) == c.status);
  if (c.status == NumberStatus::ok) {
    CHECK(v == c.value);
    CHECK(std::signbit(v) == std::signbit(c.value));
  } else {
    CHECK(v == 12345.0);  // untouched
  }
}

TEST_CASE("read_number's plain decimals are std::from_chars' bits", "[config][numbers]") {
  // Its fast path (at most 15 digits, no exponent: m / 10^k) against from_chars on random
  // decimals of every length and point position, with a sign or leading zeros, and on the
  // boundary of 15 and 16 digits, where it hands over; bit for bit, the sign of zero included.
  std::mt19937_64 rng(2024);
  std::uniform_int_distribution<int> length(1, 18), digit(0, 9), coin(0, 3);
  long compared = 0, differ = 0;
  for (int i = 0; i < 200000; ++i) {
    const int n = length(rng);
    std::string text = coin(rng) == 0 ? "-" : "";
    if (coin(rng) == 0) text += "00";
    std::string digits;
    for (int k = 0; k < n; ++k) digits += static_cast<char>('0' + digit(rng));
    const int point = std::uniform_int_distribution<int>(0, n)(rng);  // n: no point, or at the end
    text += digits.substr(0, static_cast<std::size_t>(point));
    if (point < n || coin(rng) == 0) text += '.';
    text += digits.substr(static_cast<std::size_t>(point));
    double fast = 0.0, ref = 0.0;
    REQUIRE(read_number(text, fast) == NumberStatus::ok);
    const char* begin = text.data();
    REQUIRE(std::from_chars(begin, begin + text.size(), ref).ec == std::errc());
    ++compared;
    if (std::memcmp(&fast, &ref, sizeof fast) != 0) {
      ++differ;
      UNSCOPED_INFO(text << ": " << fast << " against " << ref);
    }
  }
  CHECK(compared == 200000);
  CHECK(differ == 0);
}

TEST_CASE("The readers share the number rule: a leading + everywhere, hex nowhere", "[config][numbers]") {
  // YAML: the config.
  CHECK(closed_form_design(parse_config(with("base_radius: 330.0", "base_radius: +330.0"), "t"))->base_radius == 330.0);
  CHECK_THAT(error_of(with("base_radius: 330.0", "base_radius: 0x14A")), Contains("wrong type: expected a number, got \"0x14A\""));
  CHECK_THAT(error_of(with("base_radius: 330.0", "base_radius: 1e999")), Contains("not a finite number: 1e999"));
  // CSV: the measurements.
  const CsvTable t = parse_csv("A0,x,id\n+700.5,0x10,007\n-1e3,inf,p2\n", "m.csv");
  CHECK(t.number(0, 0) == 700.5);
  CHECK(t.number(1, 0) == -1000.0);
  CHECK(t.text(0, 2) == "007");  // an id keeps its text
  const auto csv_error = [&](std::size_t r, int col) {
    try {
      (void)t.number(r, col);
    } catch (const UsageError& e) {
      return std::string(e.what());
    }
    return std::string("(no error)");
  };
  CHECK(csv_error(0, 1) == "m.csv:2: column x: not a number: \"0x10\"");
  CHECK(csv_error(1, 1) == "m.csv:3: column x: not a finite number: \"inf\"");
  const CsvTable big = parse_csv("x\n2e9\n\n", "b.csv");
  try {
    (void)big.number(0, 0);
    FAIL("2e9 read");
  } catch (const UsageError& e) {
    CHECK(std::string(e.what()) == "b.csv:2: column x: out of range: |value| must be at most 1e9, got 2e9");
  }
}

TEST_CASE("SHA-256 (config and checkpoint hashes) against the standard's test vectors", "[config][sha256]") {
  // FIPS 180-2 appendix B and the NIST examples: empty, one block, two blocks, a million 'a'
  // (many blocks), and lengths around the padding boundary (55, 56, 64 bytes) against sha256sum.
  CHECK(sha256_hex("") == "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  CHECK(sha256_hex("abc") == "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  CHECK(sha256_hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq") ==
        "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
  CHECK(sha256_hex(std::string(1000000, 'a')) == "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
  CHECK(sha256_hex(std::string(55, 'x')) == "d5e285683cd4efc02d021a5c62014694958901005d6f71e89e0989fac77e4072");
  CHECK(sha256_hex(std::string(56, 'x')) == "04c26261370ee7541549d16dee320c723e3fd14671e66a099afe0a377c16888e");
  CHECK(sha256_hex(std::string(64, 'x')) == "7ce100971f64e7001e8fe5a51973ecdfe1ced42befe7ee8d5fd6219506b5393c");
}
