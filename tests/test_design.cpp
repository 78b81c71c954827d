// Design exploration (issue 16): the design metrics against the sweep, the certified bounds and a
// dense sample; the largest cube with a margin; the design spec's parsing, errors and configs; the
// screening designs and the Pareto front.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <unistd.h>
#include <random>
#include <set>

#include <catch2/catch.hpp>

#include "design/eval.hpp"
#include "design/search.hpp"
#include "design/spec.hpp"
#include "support/random_machines.hpp"
#include "tricept/analysis.hpp"
#include "tricept/batch.hpp"
#include "tricept/model/paper.hpp"

using namespace tricept;
using Catch::Matchers::Contains;

namespace {

DesignModel paper_model(const CircularDesign& d) {
  DesignModel m;
  m.model = paper_error_model(d, paper_input_covariance());
  m.closed_form = has_paper_joint_angles(d);
  m.design = d;
  return m;
}

/// Max of sqrt(lambda_max) and of u(Q_z) over an n^3 grid of the cube, by the batch kernels.
std::pair<double, double> dense_maxima(const DesignModel& m, const Cube& cube, int n) {
  std::vector<double> x, y, z;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int k = 0; k < n; ++k) {
        const Eigen::Vector3d Q = cube.lower() + cube.side * Eigen::Vector3d(i, j, k) / (n - 1.0);
        x.push_back(Q[0]);
        y.push_back(Q[1]);
        z.push_back(Q[2]);
      }
  UncertaintyBatch b;
  b.resize(x.size(), m.model.size());
  UncertaintyBatchView v;
  v.status = b.status;
  for (int r = 0; r < 3; ++r) v.rods[r] = b.rods[r];
  v.in_stroke = b.in_stroke;
  for (int e = 0; e < 6; ++e) v.covariance[e] = b.covariance[e];
  for (int r = 0; r < 3; ++r) v.u[r] = b.u[r];
  v.largest = b.largest;
  v.condition = b.condition;
  v.sensitivity = b.sensitivity;
  const PointsSoA P{x, y, z};
  if (m.closed_form)
    paper_uncertainty_batch(m.design, m.model.U_x, P, v);
  else
    model_uncertainty_batch(m.model, P, v);
  double a = 0.0, c = 0.0;
  for (std::size_t k = 0; k < x.size(); ++k) {
    REQUIRE((has_pose(b.status[k])));
    a = std::max(a, b.largest[k]);
    c = std::max(c, b.u[2][k]);
  }
  return {a, c};
}

std::string spec_error(const std::string& text) {
  try {
    (void)app::parse_design_spec(text, "spec.yaml", "");
  } catch (const app::ConfigError& e) {
    return e.what();
  }
  return "(no error)";
}

const char* const kSpec =
    "base: paper\n"
    "parameters:\n"
    "  machine.base_radius: [300, 360]\n"
    "  inputs.rods.tolerance: [0.002, 0.01]\n"
    "constraints:\n"
    "  cube: {center: [2, 0, 685], side: 158.6}\n"
    "objectives: [sqrt_lambda_max, tolerance_cost]\n"
    "search: {screening: 16, population: 8, generations: 2}\n";

}  // namespace

TEST_CASE("Design metrics of the paper's machine: u(Qz) is the sweep's, sqrt(lambda_max) within the certified bounds",
          "[design][metrics]") {
  const CircularDesign d;
  const Cube cube{Eigen::Vector3d(2, 0, 685), 158.6};
  DesignMetricOptions o;
  o.cube = cube;
  const DesignMetrics m = design_metrics(paper_model(d), o);
  REQUIRE(m.status == Status::ok);
  CHECK(m.judged_accuracy);
  // The largest cube as `largest_inscribed_cube` finds it, the judged cube the given one.
  const InscribedCube c = largest_inscribed_cube(make_geometry(d));
  CHECK(m.largest.side == c.cube.side);
  CHECK(m.judged.side == cube.side);
  CHECK(m.margin > 0.0);
  CHECK(m.stroke == 290.0);
  // The sweep (rays of fixed alpha, beta, root polishing) finds the same max of U_zz: both stop
  // their searches below 1e-9 and 1e-7 mm, where the slope of u(Qz) (< 1e-7 per mm) changes it
  // by less than 1e-14 mm.
  SweepOptions so;
  so.grid = 24;  // its refinement polishes the extremes; the default 48 rays a side find the same
  const SweepResult s = sweep_cube(d, paper_input_covariance(), cube, so);
  REQUIRE(s.status == Status::ok);
  CHECK(m.u_z == Approx(std::sqrt(s.max[kDirectOffset + 5].value)).epsilon(1e-12));
  // Certified bounds: bound >= our attained max >= theirs.
  CertifyOptions co;
  co.tolerance = 1e-2;
  const CertifyResult cr = certify_cube(d, paper_input_covariance(), cube, co);
  REQUIRE(cr.status == Status::ok);
  CHECK(m.largest_sd <= cr.largest_uncertainty.bound);
  CHECK(m.largest_sd >= cr.largest_uncertainty.attained * (1.0 - 1e-12));
}

TEST_CASE("Design metrics on random machines: at least a dense grid's maxima, u(Qz) as the sweep's", "[design][metrics]") {
  const bool paper_angles = GENERATE(true, false);
  const int seed = GENERATE(1, 2);
  std::mt19937_64 rng(static_cast<std::uint64_t>(100 * seed + paper_angles));
  const CircularDesign d = test::random_design(rng, paper_angles);
  const Pose<double> pose = test::random_pose(rng, d);
  const Geometry<double> g = make_geometry(d);
  const Eigen::Vector3d centre = end_point(pose, g.tool) + g.central_joint;
  const Cube cube{centre, 0.25 * d.base_radius};
  DesignModel m = paper_model(d);
  if (!paper_angles) m.closed_form = false;
  DesignMetricOptions o;
  o.cube = cube;
  o.largest_cube = false;
  const DesignMetrics r = design_metrics(m, o);
  INFO("R " << d.base_radius << " r " << d.platform_radius << " paper angles " << paper_angles);
  REQUIRE(r.status == Status::ok);
  const auto [dense_l, dense_u] = dense_maxima(m, cube, 17);
  CHECK(r.largest_sd >= dense_l * (1.0 - 1e-12));
  CHECK(r.u_z >= dense_u * (1.0 - 1e-12));
  const SweepModel sm = paper_angles ? paper_sweep_model(d, paper_input_covariance()) : general_sweep_model(m.model, false);
  const SweepResult s = sweep_cube(sm, cube);
  REQUIRE(s.status == Status::ok);
  CHECK(r.u_z == Approx(std::sqrt(s.max[kDirectOffset + 5].value)).epsilon(1e-9));
}

TEST_CASE("Design metrics: a margin shrinks the largest cube, a cube out of stroke or too small is not judged", "[design][metrics]") {
  const CircularDesign d;
  DesignMetricOptions o;
  const DesignMetrics plain = design_metrics(paper_model(d), o);
  o.inscribed.min_margin_mm = 5.0;
  const DesignMetrics kept = design_metrics(paper_model(d), o);
  REQUIRE(plain.status == Status::ok);
  REQUIRE(kept.status == Status::ok);
  CHECK(kept.margin >= 5.0);
  CHECK(kept.margin < 5.0 + 1e-3);
  CHECK(kept.largest.side < plain.largest.side - 1.0);
  CHECK(plain.judged.side == plain.largest.side);
  // A required cube that leaves the stroke.
  DesignMetricOptions far;
  far.cube = Cube{Eigen::Vector3d(2, 0, 685), 400.0};
  const DesignMetrics out = design_metrics(paper_model(d), far);
  CHECK(out.status == Status::out_of_stroke);
  CHECK(out.margin < 0.0);
  CHECK_FALSE(out.judged_accuracy);
  // A largest cube below the side asked for: the accuracy is not judged.
  DesignMetricOptions big;
  big.abandon_below_side_mm = 1000.0;
  const DesignMetrics small = design_metrics(paper_model(d), big);
  CHECK(small.status == Status::out_of_stroke);
  CHECK_FALSE(small.judged_accuracy);
  CHECK(small.largest.side == plain.largest.side);
}

TEST_CASE("Design spec: the base point, configs of designs, the tolerance cost", "[design][spec]") {
  const app::DesignSpec spec = app::parse_design_spec(kSpec, "spec.yaml", "");
  REQUIRE(spec.parameters.size() == 2);
  REQUIRE(spec.base_point);
  CHECK(*spec.base_point == std::vector<double>{330.0, 0.005});
  // The base point's config is the base config.
  const app::Config base = app::design_config(spec, *spec.base_point, "b");
  CHECK(app::closed_form_design(base)->base_radius == 330.0);
  CHECK(base.model.U_x == spec.base.model.U_x);
  CHECK(app::tolerance_cost(spec, base) == Approx(5.0).epsilon(1e-15));
  // A design's values land where their paths say, exactly; nothing else moves.
  const app::Config c = app::design_config(spec, {312.34567890123456, 0.0025}, "c");
  CHECK(app::closed_form_design(c)->base_radius == 312.34567890123456);
  CHECK(app::closed_form_design(c)->platform_radius == 140.0);
  CHECK(c.U_x(0, 0) == Approx(0.0025 * 0.0025 / 3.0).epsilon(1e-15));
  CHECK(c.U_x(4, 4) == base.U_x(4, 4));
  // Halving the rods' tolerance doubles their three terms of the cost: 3 * 2 + 2.
  CHECK(app::tolerance_cost(spec, c) == Approx(8.0).epsilon(1e-12));
  // The full model: a list input by its dotted name, the tool's z, the stroke.
  const std::string full = std::string("base: ") + TRICEPT_DATA_DIR + "/tricept-full.yaml\n"
                           "parameters:\n"
                           "  inputs.base.A.radial.tolerance: [0.005, 0.02]\n"
                           "  machine.tool.z: [50, 150]\n"
                           "  machine.rod_length.min: [540, 600]\n"
                           "  machine.stroke: [250, 320]\n"
                           "objectives: [side, u_z]\n"
                           "search: {screening: 8, population: 8}\n";
  const app::DesignSpec fs = app::parse_design_spec(full, "full.yaml", "");
  REQUIRE(fs.base_point);
  CHECK(*fs.base_point == std::vector<double>{0.010, 100.0, 568.0, 290.0});
  const app::Config f = app::design_config(fs, {0.02, 120.0, 550.0, 300.0}, "f");
  CHECK(f.model.geometry.tool[2] == 120.0);
  CHECK(f.model.geometry.stroke_min == 550.0);
  CHECK(f.model.geometry.stroke_max == 850.0);
  CHECK(std::sqrt(f.model.U_x(0, 0)) == Approx(0.02 / std::sqrt(3.0)).epsilon(1e-14));
  CHECK(f.model.U_x(1, 1) == fs.base.model.U_x(1, 1));
}

TEST_CASE("A design's base config is read by the config's number rule (+330.0 was 'not a number')", "[design][spec][numbers]") {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / ("tricept-spec-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  std::string base(app::paper_config_text());
  const std::size_t at = base.find("base_radius: 330");
  REQUIRE(at != std::string::npos);
  base.replace(at, 16, "base_radius: +330");
  std::ofstream(dir / "base.yaml") << base;
  std::string spec = kSpec;
  spec.replace(spec.find("base: paper"), 11, "base: base.yaml");
  const app::DesignSpec s = app::parse_design_spec(spec, "spec.yaml", dir.string());
  REQUIRE(s.base_point);
  CHECK(*s.base_point == std::vector<double>{330.0, 0.005});
  std::filesystem::remove_all(dir);
}

TEST_CASE("Design spec errors name the file, the line, the key and the reason", "[design][spec][errors]") {
  const std::string s = kSpec;
  const auto with = [&](const std::string& from, const std::string& to) {
    std::string t = s;
    const std::size_t at = t.find(from);
    REQUIRE(at != std::string::npos);
    return t.replace(at, from.size(), to);
  };
  CHECK_THAT(spec_error(s + "colour: blue\n"), Contains("spec.yaml:9: colour: unknown key"));
  // A key given twice (yaml-cpp would read the first): both lines, at any depth.
  CHECK_THAT(spec_error(with("  inputs.rods.tolerance: [0.002, 0.01]\n", "  machine.base_radius: [310, 350]\n")),
             Contains("spec.yaml:4: parameters.machine.base_radius: duplicate key (first on line 3)"));
  // A nest of aliases is refused in the one pass that finds duplicates (the config's rule).
  std::string bomb = s + "l0: &a0 [1, 2, 3, 4, 5, 6, 7, 8, 9, 10]\n";
  for (int i = 1; i <= 7; ++i) {
    bomb += "l" + std::to_string(i) + ": &a" + std::to_string(i) + " [";
    for (int k = 0; k < 10; ++k) bomb += (k ? ", *a" : "*a") + std::to_string(i - 1);
    bomb += "]\n";
  }
  CHECK_THAT(spec_error(bomb), Contains("spec.yaml:13: the YAML's aliases expand it to more than 100000 nodes"));
  CHECK_THAT(spec_error(s + "x: " + std::string(70, '[') + std::string(70, ']') + "\n"), Contains("YAML nesting deeper than 64 levels"));
  CHECK_THAT(spec_error(with("[300, 360]", "[360, 300]")), Contains("spec.yaml:3: parameters.machine.base_radius: empty range"));
  CHECK_THAT(spec_error(with("[300, 360]", "[300, 300]")), Contains("empty range"));
  CHECK_THAT(spec_error(with("machine.base_radius", "machine.base_radios")),
             Contains("spec.yaml:3: parameters.machine.base_radios: 'machine.base_radios' is not in the base config"));
  CHECK_THAT(spec_error(with("machine.base_radius", "machine.rod_length")), Contains("not a number in the base config"));
  // Numbers are read as the config reads them (one reader: yaml_checks.hpp).
  CHECK_THAT(spec_error(with("[300, 360]", "[300, x]")),
             Contains("spec.yaml:3: parameters.machine.base_radius[1]: wrong type: expected a number, got \"x\""));
  CHECK_THAT(spec_error(with("[300, 360]", "[300, \"360\"]")), Contains("spec.yaml:3: parameters.machine.base_radius[1]: wrong type: expected a number, got the quoted string \"360\""));
  CHECK_THAT(spec_error(with("[300, 360]", "[300, .inf]")), Contains("base_radius[1]: not a finite number: .inf"));
  CHECK_THAT(spec_error(with("[300, 360]", "[300, 2e9]")), Contains("base_radius[1]: out of range: |value| must be at most 1e9"));
  CHECK_THAT(spec_error(with("population: 8", "population: 8.5")),
             Contains("search.population: must be a whole number in [8, 10000], got 8.5"));
  // A seed is bounded by its own range, not by 1e9.
  CHECK(app::parse_design_spec(with("population: 8", "population: 8, seed: 4294967295"), "spec.yaml", "").seed == 4294967295u);
  CHECK_THAT(spec_error(with("population: 8", "population: 8, seed: 4294967296")), Contains("search.seed: must be a whole number"));
  CHECK_THAT(spec_error(with("sqrt_lambda_max, ", "")), Contains("spec.yaml:7: objectives: expected a list of 2 or 3"));
  CHECK_THAT(spec_error(with("sqrt_lambda_max", "speed")), Contains("unknown objective 'speed'"));
  CHECK_THAT(spec_error(with("tolerance_cost]", "sqrt_lambda_max]")), Contains("'sqrt_lambda_max' given twice"));
  CHECK_THAT(spec_error(with("population: 8", "population: 10")), Contains("search.population: must be a multiple of 4"));
  CHECK_THAT(spec_error(with("screening: 16", "screening: 4")), Contains("cannot fill a population of 8"));
  CHECK_THAT(spec_error(with("side: 158.6", "side: -1")), Contains("spec.yaml:6: constraints.cube.side: must be positive, got -1"));
  CHECK_THAT(spec_error(with("cube:", "cubes:")), Contains("constraints.cubes: unknown key"));
  // Found by fuzz_design_spec (both were exit 1, "invalid node", from yaml-cpp): a cube without a
  // centre, and a path through a list of maps without names (the full model's correlations).
  CHECK_THAT(spec_error(with("{center: [2, 0, 685], side: 158.6}", "{side: 85.16}")),
             Contains("spec.yaml:6: constraints.cube.center: missing key"));
  CHECK_THAT(spec_error(with("base: paper\nparameters:\n  machine.base_radius",
                             "base: " TRICEPT_DATA_DIR "/tricept-full.yaml\nparameters:\n  correlations.screws.coefficient")),
             Contains("spec.yaml:3: parameters.correlations.screws.coefficient: 'correlations.screws': no such element"));
  CHECK_THAT(spec_error(with("base: paper", "base: nowhere.yaml")), Contains("spec.yaml:1: base: cannot read 'nowhere.yaml'"));
  CHECK_THAT(spec_error("base: paper\n"), Contains("parameters: missing or empty"));
  // Found by fuzz_design_spec: a key that is a list (yaml-cpp threw from as<string>), and a base
  // that is not a regular file (it was read without end).
  CHECK_THAT(spec_error(s + "[1, 2]: 3\n"), Contains("spec.yaml:9: (top level): a key must be a plain name"));
  CHECK_THAT(spec_error(with("  machine.base_radius: [300, 360]\n", "  [1, 2]: [300, 360]\n")),
             Contains("spec.yaml:3: parameters: a key must be a plain name"));
  CHECK_THAT(spec_error(with("base: paper", "base: /dev/zero")), Contains("spec.yaml:1: base: cannot read '/dev/zero': not a regular file"));
  CHECK_THAT(spec_error("[1, 2]\n"), Contains("(top level)"));
  CHECK_THAT(spec_error(with("search: {", "search: {sampling: random, ")), Contains("search.sampling: expected sobol or lhs"));
}

TEST_CASE("Screening designs: inside the ranges, reproducible, a Latin hypercube's strata", "[design][search]") {
  app::DesignSpec spec = app::parse_design_spec(kSpec, "spec.yaml", "");
  const std::string sampling = GENERATE(std::string("sobol"), std::string("lhs"));
  spec.sampling = sampling;
  const auto a = app::screening_designs(spec, 64, 7), b = app::screening_designs(spec, 64, 7), c = app::screening_designs(spec, 64, 8);
  CHECK(a == b);
  CHECK(a != c);
  std::set<std::vector<double>> distinct(a.begin(), a.end());
  CHECK(distinct.size() == a.size());
  for (std::size_t j = 0; j < spec.parameters.size(); ++j) {
    const double lo = spec.parameters[j].lower, hi = spec.parameters[j].upper;
    std::vector<int> strata(64, 0);
    for (const auto& x : a) {
      REQUIRE(x[j] >= lo);
      REQUIRE(x[j] <= hi);
      const int s = std::min(63, static_cast<int>(64.0 * (x[j] - lo) / (hi - lo)));
      ++strata[static_cast<std::size_t>(s)];
    }
    // Both fill every 1/64 stratum of every parameter once: the Latin hypercube by
    // construction, the shifted Sobol sequence (64 = 2^6 points, a (0, m, s)-net's projection).
    for (int n : strata) CHECK(n == 1);
  }
}

TEST_CASE("Pareto front: the non-dominated rows, duplicates once", "[design][search]") {
  const std::vector<std::vector<double>> f = {{1, 5}, {2, 3}, {3, 3}, {2, 3}, {4, 1}, {5, 5}, {0.5, 6}, {4, 1.5}};
  CHECK(app::pareto_front(f) == std::vector<std::size_t>{0, 1, 4, 6});
  CHECK(app::pareto_front({}).empty());
  // Random points: no front row is dominated, every other row is.
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<std::vector<double>> r(300, std::vector<double>(3));
  for (auto& row : r)
    for (double& v : row) v = u(rng);
  const auto front = app::pareto_front(r);
  const std::set<std::size_t> in(front.begin(), front.end());
  const auto dominated = [&](std::size_t i) {
    for (std::size_t j = 0; j < r.size(); ++j)
      if (r[j][0] <= r[i][0] && r[j][1] <= r[i][1] && r[j][2] <= r[i][2] && r[j] != r[i]) return true;
    return false;
  };
  for (std::size_t i = 0; i < r.size(); ++i) CHECK(dominated(i) == (in.count(i) == 0));
}
