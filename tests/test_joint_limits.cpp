// The workspace beyond the strokes (issue 59): the physical branch (a platform flipped through the
// base is refused) and the joints' tilt limits, in the kinematics, the workspace and the CLI.
#include <cmath>
#include <filesystem>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include "io/config.hpp"
#include "support/cli_runner.hpp"
#include "support/random_machines.hpp"
#include "tricept/batch.hpp"
#include "tricept/kinematics.hpp"
#include "tricept/workspace/inscribed_cube.hpp"

using namespace tricept;
using namespace tricept::test;
using Catch::Matchers::Contains;
using tricept::app::Config;
using tricept::app::ConfigError;
using tricept::app::parse_config;

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

/// The tilt [rad] between a rod direction u and an axis, as atan2(|u x a|, u . a): another
/// formula than the kinematics' acos of a cosine.
double angle_between(const Eigen::Vector3d& u, const Eigen::Vector3d& a) { return std::atan2(u.cross(a).norm(), u.dot(a)); }

/// R_fixed_platform from Eigen's rotations: O_x(alpha) as printed under eq. (1) is a rotation by
/// -alpha about x, O_y(beta) one by +beta about y (its third column (sin b cos a, sin a, cos a cos b)).
Eigen::Matrix3d rotation_by_eigen(double alpha, double beta) {
  return (Eigen::AngleAxisd(beta, Eigen::Vector3d::UnitY()) * Eigen::AngleAxisd(-alpha, Eigen::Vector3d::UnitX())).toRotationMatrix();
}

/// The largest tilts (base, platform, central) [rad] of the pose, from the joints' positions.
std::array<double, 3> tilts_by_geometry(const Geometry<double>& g, const Pose<double>& p) {
  const Eigen::Matrix3d R = rotation_by_eigen(p.alpha, p.beta);
  std::array<double, 3> t{0.0, 0.0, angle_between(R.col(2), Eigen::Vector3d::UnitZ())};
  for (int i = 0; i < kRodCount; ++i) {
    const Eigen::Vector3d u = g.central_joint + R * (g.platform_joints[i] + p.z * Eigen::Vector3d::UnitZ()) - g.base_joints[i];
    t[0] = std::max(t[0], angle_between(u, Eigen::Vector3d::UnitZ()));
    t[1] = std::max(t[1], angle_between(u, R.col(2)));
  }
  return t;
}

/// data/tricept-paper.yaml with `joint_limits: LIMITS` in its machine section (the text of a config).
std::string paper_config_with_limits(const std::string& limits) {
  std::string text = slurp(TRICEPT_DATA_DIR "/tricept-paper.yaml");
  const std::string anchor = "  rod_length: [568.0, 858.0]";
  const auto at = text.find(anchor);
  REQUIRE(at != std::string::npos);
  text.insert(at, "  joint_limits: " + limits + "\n");
  return text;
}

/// Every command of `commands`, each covering `config`'s cube, exits 3 with `message` in its
/// error (the words of require_cube_in_workspace), before any work.
void check_cube_refused(const std::vector<std::string>& commands, const std::string& config, const std::string& message) {
  for (const std::string& command : commands) {
    const Run r = run(command + " --config " + config);
    INFO(command);
    CHECK(r.code == 3);
    CHECK_THAT(r.err, Contains(message));
  }
}

Geometry<double> paper_with_limits(double base_deg, double platform_deg, double central_deg) {
  Geometry<double> g = make_geometry(CircularDesign{});
  g.joint_limits = JointLimits::of(base_deg * kDeg, platform_deg * kDeg, central_deg * kDeg);
  return g;
}

}  // namespace

TEST_CASE("The platform flipped through the base is refused: behind_base", "[kinematics][joints]") {
  const Geometry<double> g = make_geometry(CircularDesign{});
  // Below the base the closed form's only pose has beta = 180 deg: the platform turned upside
  // down through the base, its joints at (-140, 0, -500) and turned about z. Refused, no results.
  const InverseResult<double> below = inverse_kinematics(g, Eigen::Vector3d(0, 0, -500));
  CHECK(below.status == Status::behind_base);
  CHECK(below.rods.isZero(0.0));
  CHECK(below.pose.z == 0.0);
  // Those rods (A's sqrt(470^2 + 500^2) = 686.2 mm) are a pose of the upright machine too: the
  // forward kinematics finds it on its branch, above the base, and the inverse kinematics of that
  // point gives the same lengths back.
  const Eigen::Vector3d flipped = rod_lengths(g, Pose<double>{0.0, std::numbers::pi, 500.0});
  CHECK(flipped[0] == Approx(std::hypot(470.0, 500.0)).epsilon(1e-14));
  const ForwardResult<double> fk = forward_kinematics(g, flipped);
  REQUIRE(has_pose(fk.status));
  CHECK(fk.point[2] > 500.0);
  CHECK((inverse_kinematics(g, fk.point).rods - flipped).cwiseAbs().maxCoeff() < 1e-9);
  // The base plane is the branch's edge: just above, a (far out of stroke) pose; just below, none.
  CHECK(has_pose(inverse_kinematics(g, Eigen::Vector3d(700, 0, 1e-6)).status));
  CHECK(inverse_kinematics(g, Eigen::Vector3d(700, 0, -1e-6)).status == Status::behind_base);
  CHECK(inverse_kinematics(g, Eigen::Vector3d(700, 0, 0)).status == Status::behind_base);
  // Random machines: every workspace point mirrored through the base plane is refused, the point
  // itself has a pose with |alpha|, |beta| < 90 deg, and the lengths-only path agrees.
  std::mt19937_64 rng(5901);
  for (int trial = 0; trial < 200; ++trial) {
    CircularDesign d;
    const Geometry<double> m = trial % 2 == 0 ? make_geometry(d = random_design(rng, trial % 4 == 0))
                                              : random_general_geometry(rng, d);
    const Eigen::Vector3d Q = end_point(random_pose(rng, d), m.tool) + m.central_joint;
    const InverseResult<double> ik = inverse_kinematics(m, Q);
    REQUIRE(has_pose(ik.status));
    CHECK(std::abs(ik.pose.alpha) < 0.5 * std::numbers::pi);
    CHECK(std::abs(ik.pose.beta) < 0.5 * std::numbers::pi);
    Eigen::Vector3d mirrored = Q;
    mirrored[2] = 2.0 * m.central_joint[2] - Q[2];
    INFO("trial " << trial << ": " << mirrored.transpose());
    const InverseResult<double> behind = inverse_kinematics(m, mirrored);
    CHECK((behind.status == Status::behind_base || behind.status == Status::unreachable));
    CHECK(inverse_kinematics_lengths(m, mirrored).status == behind.status);
    CHECK_FALSE(has_pose(behind.status));
  }
}

TEST_CASE("Joint tilts are the angles between each rod and its joint's axis", "[kinematics][joints]") {
  // The paper's machine at (0, 0, 700): each rod runs from (330, 0, 0) to (140, 0, 700) turned
  // about z, so every base and platform joint tilts atan(190 / 700); the central rod stands upright.
  const Geometry<double> paper = make_geometry(CircularDesign{});
  const InverseResult<double> home = inverse_kinematics(paper, Eigen::Vector3d(0, 0, 700));
  const JointCosines c0 = joint_cosines(paper, home.trig, home.pose.z, home.rods);
  const std::array<double, 3> t0 = largest_tilts(c0);
  CHECK(t0[0] == Approx(std::atan(190.0 / 700.0)).epsilon(1e-14));
  CHECK(t0[1] == Approx(std::atan(190.0 / 700.0)).epsilon(1e-14));
  CHECK(t0[2] == Approx(0.0).margin(1e-7));  // acos near 1: sqrt of the rounding
  // Random poses of random general machines: the tilts by another formula on Eigen's rotations.
  std::mt19937_64 rng(5902);
  double worst = 0.0;
  for (int trial = 0; trial < 500; ++trial) {
    CircularDesign d;
    const Geometry<double> g = random_general_geometry(rng, d);
    const Pose<double> p = random_pose(rng, d);
    const PoseTrig<double> t = trig_of(p);
    const std::array<double, 3> got = largest_tilts(joint_cosines(g, t, p.z, rod_lengths(g, p)));
    const std::array<double, 3> want = tilts_by_geometry(g, p);
    for (int k = 0; k < 3; ++k) worst = std::max(worst, std::abs(got[static_cast<std::size_t>(k)] - want[static_cast<std::size_t>(k)]));
  }
  // acos loses digits near 0 tilt (central joint at small angles): 1e-7 rad is sqrt(eps)-level.
  CHECK(worst < 1e-7);
}

TEST_CASE("A joint beyond its limit: status joint_limit naming the joint and its tilt and limit", "[kinematics][joints]") {
  const Geometry<double> g = paper_with_limits(30.0, 30.0, 20.0);
  const Eigen::Vector3d Q(300, 0, 650);
  const InverseResult<double> ik = inverse_kinematics(g, Q);
  REQUIRE(ik.status == Status::joint_limit);
  CHECK(ik.joint.joint == Joint::central);
  CHECK(ik.joint.rod == -1);
  // The central rod points at Q (no tool): its tilt is Q's angle from z.
  CHECK(ik.joint.tilt == Approx(std::atan2(300.0, 650.0)).epsilon(1e-12));
  CHECK(ik.joint.limit == Approx(20.0 * kDeg).epsilon(1e-15));
  CHECK(ik.rods.allFinite());
  // The same point without limits: ok, the same pose and rods to the bit.
  const InverseResult<double> open = inverse_kinematics(make_geometry(CircularDesign{}), Q);
  CHECK(open.status == Status::ok);
  CHECK(open.joint.joint == Joint::none);
  CHECK(open.rods == ik.rods);
  CHECK(open.pose.beta == ik.pose.beta);
  // The base joint beyond 30 deg is second (its cosine's excess is smaller): with the central
  // joint open, it is the one named, rod A (the rod on the side away from Q leans most).
  const InverseResult<double> base = inverse_kinematics(paper_with_limits(30.0, 30.0, 180.0), Q);
  REQUIRE(base.status == Status::joint_limit);
  CHECK(base.joint.joint == Joint::base);
  const std::array<double, 3> want = tilts_by_geometry(g, ik.pose);
  CHECK(base.joint.tilt == Approx(want[0]).epsilon(1e-12));
  // Exactly at the limit is within it; a hair beyond is not.
  const double tilt = std::atan2(300.0, 650.0);
  CHECK(inverse_kinematics(paper_with_limits(90, 90, (tilt + 1e-9) / kDeg), Q).status == Status::ok);
  CHECK(inverse_kinematics(paper_with_limits(90, 90, (tilt - 1e-9) / kDeg), Q).status == Status::joint_limit);
  // A limit of 180 deg is open.
  CHECK_FALSE(JointLimits::of(std::numbers::pi, std::numbers::pi, 4.0).any());
  // The stroke comes first: a point out of stroke and beyond a joint limit says out_of_stroke,
  // and names the joint as well.
  const InverseResult<double> far = inverse_kinematics(g, Eigen::Vector3d(500, 0, 500));
  CHECK(far.status == Status::out_of_stroke);
  CHECK(far.joint.joint != Joint::none);
  // The forward kinematics of the lengths: the same verdict and joint.
  const ForwardResult<double> fk = forward_kinematics(g, ik.rods);
  CHECK(fk.status == Status::joint_limit);
  CHECK(fk.joint.joint == Joint::central);
  CHECK(fk.joint.tilt == Approx(ik.joint.tilt).epsilon(1e-9));
}

TEST_CASE("The largest cube under a central-joint limit keeps every point within it", "[workspace][joints]") {
  Geometry<double> g = paper_with_limits(180.0, 180.0, 10.0);
  const InscribedCube open = largest_inscribed_cube(make_geometry(CircularDesign{}));
  const InscribedCube r = largest_inscribed_cube(g);
  REQUIRE(r.status == Status::ok);
  CHECK(r.cube.side < open.cube.side - 10.0);  // 156.7 against 185.0 mm
  // The rod-range search's largest central tilt: attained at its point, and no point of a dense
  // grid over the cube tilts more (nor beyond the limit, to the side tolerance's 1e-6 mm).
  const double limit = 10.0 * kDeg;
  CHECK(r.rods.max_tilt[2] <= limit + 1e-9);
  CHECK(r.rods.max_tilt[2] >= limit - 1e-6);  // the cube grew until the joint bound it
  const InverseResult<double> at = inverse_kinematics(g, r.rods.argmax_tilt[2]);
  CHECK(tilts_by_geometry(g, at.pose)[2] == Approx(r.rods.max_tilt[2]).epsilon(1e-9));
  const int n = 21;
  double grid_max = 0.0;
  int outside = 0;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int k = 0; k < n; ++k) {
        const Eigen::Vector3d Q = r.cube.lower() + r.cube.side * Eigen::Vector3d(i, j, k) / (n - 1);
        const InverseResult<double> ik = inverse_kinematics(g, Q);
        REQUIRE(has_pose(ik.status));
        const double t = tilts_by_geometry(g, ik.pose)[2];
        grid_max = std::max(grid_max, t);
        outside += t > limit + 1e-9 ? 1 : 0;
      }
  CHECK(outside == 0);
  CHECK(grid_max <= r.rods.max_tilt[2] + 1e-12);
  // A cube 0.1 % larger at the same centre leaves the workspace (joint or stroke).
  const RodRanges bigger = rod_ranges_over_cube(g, Cube{r.cube.center, 1.001 * r.cube.side});
  REQUIRE(bigger.status == Status::ok);
  CHECK((joint_margin(g, bigger) < 0.0 || stroke_margin(g, bigger) < 0.0));
  // Open joints: the rod ranges report no tilts and an infinite joint margin.
  CHECK(std::isinf(joint_margin(make_geometry(CircularDesign{}), open.rods)));
}

TEST_CASE("machine.joint_limits in the config: degrees and checked", "[config][joints]") {
  const auto with_limits = paper_config_with_limits;
  const Config c = parse_config(with_limits("{base: 35, central: 12.5}"), "t.yaml");
  const JointLimits& l = c.model.geometry.joint_limits;
  CHECK(l.max_tilt[0] == Approx(35.0 * kDeg).epsilon(1e-15));
  CHECK(std::isinf(l.max_tilt[1]));
  CHECK(l.max_tilt[2] == Approx(12.5 * kDeg).epsilon(1e-15));
  CHECK(l.any());
  CHECK_FALSE(parse_config(slurp(TRICEPT_DATA_DIR "/tricept-paper.yaml"), "t.yaml").model.geometry.joint_limits.any());
  const auto error = [&](const std::string& limits) {
    try {
      parse_config(with_limits(limits), "t.yaml");
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  CHECK_THAT(error("{base: 0}"), Contains("machine.joint_limits.base") && Contains("in degrees, above 0 and at most 180"));
  CHECK_THAT(error("{central: 190}"), Contains("machine.joint_limits.central"));
  CHECK_THAT(error("{wrist: 20}"), Contains("wrist"));
  CHECK_THAT(error("{}"), Contains("give at least one of base, platform, central"));
  CHECK_THAT(error("{base: ten}"), Contains("machine.joint_limits.base"));
}

TEST_CASE("CLI: a flipped point and a joint beyond its limit exit 3 naming why", "[cli][joints]") {
  const Run flipped = run("ik 0 0 -500");
  CHECK(flipped.code == 3);
  CHECK_THAT(flipped.err, Contains("ik: point (0, 0, -500) mm: unreachable: the only pose that reaches it has the platform "
                                   "flipped through the base"));
  CHECK(run("budget 0 0 -500").code == 3);
  CHECK(run("point 0 0 -500").code == 3);
  const std::string config = write_temp("joint-limits.yaml", paper_config_with_limits("{base: 30, platform: 30, central: 10}"));
  const Run ik = run("ik 300 0 650 --config " + config);
  CHECK(ik.code == 3);
  CHECK_THAT(ik.err, Contains("the central joint tilts 24.775 deg, beyond its limit of 10.000 deg (machine.joint_limits.central)"));
  CHECK_THAT(ik.out, Contains("largest joint tilts: base"));
  const auto j = nlohmann::json::parse(run("ik --json 0 0 700 --config " + config).out);
  CHECK(j["status"] == "ok");
  CHECK(j["joint_tilts_deg"]["base"].get<double>() == Approx(std::atan(190.0 / 700.0) / kDeg).epsilon(1e-12));
  CHECK(j["joint_limits_deg"]["central"].get<double>() == Approx(10.0).epsilon(1e-15));
  CHECK(run("point 300 0 650 --config " + config).code == 3);
  // The config's cube (side 158.6 mm) tilts the central joint 10.62 deg at a lower corner.
  const Run check = run("cube --check --config " + config);
  CHECK(check.code == 3);
  CHECK_THAT(check.err, Contains("the central joint tilts up to 10.6"));
  const Run largest = run("cube --json --config " + config);
  REQUIRE(largest.code == 0);
  const auto cj = nlohmann::json::parse(largest.out);
  CHECK(cj["joint_margin_deg"].get<double>() >= -1e-9);
  CHECK(cj["cube"]["side"].get<double>() < 158.6);
  // Every command that covers the cube refuses it the same way, before any work.
  check_cube_refused({"sweep", "budget --cube", "mc --cube --trials 1000", "certify", "maps --no-plots --out " + scratch_path("maps-joint"),
                      "report --out " + scratch_path("joint.html")},
                     config,
                     ": cube centre (2, 0, 685) mm, side 158.6 mm: the cube leaves the workspace: the central joint tilts 10.620 deg "
                     "at Q = (81.300, -79.300, 605.700) mm, beyond its limit of 10 deg");
  CHECK_FALSE(std::filesystem::exists(scratch_path("joint.html")));
  CHECK((!std::filesystem::exists(scratch_path("maps-joint")) || std::filesystem::is_empty(scratch_path("maps-joint"))));
}

TEST_CASE("CLI: a cube the strokes cannot cover is refused by every command that covers it", "[cli][workspace]") {
  std::string text = slurp(TRICEPT_DATA_DIR "/tricept-paper.yaml");
  const std::string from = "side: 158.6";
  text.replace(text.find(from), from.size(), "side: 1000");
  const std::string config = write_temp("cube-1000.yaml", text);
  check_cube_refused({"sweep", "budget --cube", "mc --cube --trials 1000", "certify", "maps --no-plots --out " + scratch_path("maps-1000"),
                      "report --out " + scratch_path("r1000.html"), "iso9283 --cube config"},
                     config,
                     ": cube centre (2, 0, 685) mm, side 1000 mm: the cube leaves the workspace: rod A1 reaches 1551.116749 mm at "
                     "Q = (502.000, -500.000, 1185.000) mm, outside the stroke [568, 858] mm");
  CHECK_FALSE(std::filesystem::exists(scratch_path("r1000.html")));
  // Below the base: the flipped corner is named.
  std::string low = slurp(TRICEPT_DATA_DIR "/tricept-paper.yaml");
  const std::string cube = "cube: {center: [2.0, 0.0, 685.0], side: 158.6}";
  low.replace(low.find(cube), cube.size(), "cube: {center: [0, 0, 300], side: 1000}");
  const Run r = run("sweep --config " + write_temp("cube-low.yaml", low));
  CHECK(r.code == 3);
  CHECK_THAT(r.err, Contains("at Q = (-500.000, -500.000, -200.000) mm, unreachable: the only pose that reaches it has the "
                             "platform flipped through the base"));
}

TEST_CASE("Joints mounted askew: the config's own axes", "[kinematics][joints]") {
  // Axes along z given explicitly: the same verdicts and tilts as the default, to the bit.
  Geometry<double> z_axes = paper_with_limits(25.0, 25.0, 12.0);
  z_axes.joint_limits.custom_axes = true;
  const Geometry<double> plain = paper_with_limits(25.0, 25.0, 12.0);
  std::mt19937_64 rng(5903);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int k = 0; k < 300; ++k) {
    const Eigen::Vector3d Q(200 * u(rng), 200 * u(rng), 700 + 150 * u(rng));
    const InverseResult<double> a = inverse_kinematics(z_axes, Q), b = inverse_kinematics(plain, Q);
    REQUIRE(a.status == b.status);
    CHECK(a.joint.joint == b.joint.joint);
    CHECK(a.joint.tilt == b.joint.tilt);
  }
  // Rod A's base joint mounted along the rod's direction at (0, 0, 700): no tilt there, where
  // the upright axis sees atan(190/700) = 15.2 deg.
  Geometry<double> g = paper_with_limits(1.0, 180.0, 180.0);
  const Eigen::Vector3d rod_a = Eigen::Vector3d(140.0 - 330.0, 0.0, 700.0).normalized();
  const Eigen::Vector3d Q(0, 0, 700);
  CHECK(inverse_kinematics(g, Q).status == Status::joint_limit);
  g.joint_limits.custom_axes = true;
  g.joint_limits.base_axis = {rod_a, rod_a, rod_a};  // B and C see it askew: 120 deg around
  const InverseResult<double> ik = inverse_kinematics(g, Q);
  REQUIRE(ik.status == Status::joint_limit);
  CHECK(ik.joint.rod != 0);  // rod A is within, B or C beyond
  const JointCosines c = joint_cosines(g, ik.trig, ik.pose.z, ik.rods);
  CHECK(c.base[0] == Approx(1.0).epsilon(1e-14));
  // The central joint's axis tilted 10 deg about y: the upright central rod tilts 10 deg from it.
  Geometry<double> h = paper_with_limits(180.0, 180.0, 9.0);
  h.joint_limits.custom_axes = true;
  h.joint_limits.central_axis = Eigen::Vector3d(std::sin(10 * kDeg), 0.0, std::cos(10 * kDeg));
  const InverseResult<double> tilted = inverse_kinematics(h, Q);
  REQUIRE(tilted.status == Status::joint_limit);
  CHECK(tilted.joint.joint == Joint::central);
  CHECK(tilted.joint.tilt == Approx(10 * kDeg).epsilon(1e-12));
  // The batch kernels on random askew axes: the scalar path's statuses.
  Geometry<double> r = paper_with_limits(20.0, 20.0, 10.0);
  r.joint_limits.custom_axes = true;
  for (auto* axes : {&r.joint_limits.base_axis, &r.joint_limits.platform_axis})
    for (Eigen::Vector3d& a : *axes) a = Eigen::Vector3d(0.2 * u(rng), 0.2 * u(rng), 1.0).normalized();
  r.joint_limits.central_axis = Eigen::Vector3d(0.1 * u(rng), 0.1 * u(rng), 1.0).normalized();
  std::vector<double> x, y, zz;
  for (int k = 0; k < 203; ++k) {
    x.push_back(200 * u(rng));
    y.push_back(200 * u(rng));
    zz.push_back(700 + 150 * u(rng));
  }
  InverseBatch out;
  out.resize(x.size());
  REQUIRE(inverse_kinematics_batch(r, PointsSoA{x, y, zz}, out.view()) == Status::ok);
  int limited = 0;
  for (std::size_t k = 0; k < x.size(); ++k) {
    const Status s = inverse_kinematics(r, Eigen::Vector3d(x[k], y[k], zz[k])).status;
    CHECK(out.status[k] == s);
    limited += s == Status::joint_limit ? 1 : 0;
  }
  CHECK(limited > 20);
  // In the config: axes normalised, a zero axis refused.
  const auto with_limits = paper_config_with_limits;
  const Config cfg = parse_config(with_limits("{central: 10, axes: {central: [0, 0, 2]}}"), "t.yaml");
  CHECK(cfg.model.geometry.joint_limits.custom_axes);
  CHECK(cfg.model.geometry.joint_limits.central_axis.isApprox(Eigen::Vector3d::UnitZ(), 1e-15));
  CHECK_THROWS_WITH(parse_config(with_limits("{central: 10, axes: {central: [0, 0, 0]}}"), "t.yaml"),
                    Contains("machine.joint_limits.axes.central") && Contains("must not be zero"));
  CHECK_THROWS_WITH(parse_config(with_limits("{base: 10, axes: {base: [[0, 0, 1]]}}"), "t.yaml"),
                    Contains("expected 3 axes"));
}

TEST_CASE("The closed form's batch kernels judge the joint limits the design carries", "[batch][joints]") {
  // The paper's closed form builds its geometry from the design: the limits travel with it
  // (path and Python's uncertainty on a config with limits said 0 beyond a limit before).
  CircularDesign d;
  d.joint_limits = JointLimits::of(30 * kDeg, 30 * kDeg, 12 * kDeg);
  const Geometry<double> g = make_geometry(d);
  CHECK(g.joint_limits.any());
  REQUIRE(paper_design_of(g).has_value());
  CHECK(paper_design_of(g)->joint_limits.cos_max_tilt == d.joint_limits.cos_max_tilt);
  std::mt19937_64 rng(5904);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<double> x, y, z;
  for (int k = 0; k < 301; ++k) {
    x.push_back(250 * u(rng));
    y.push_back(250 * u(rng));
    z.push_back(k % 50 == 0 ? -600.0 : 700 + 120 * u(rng));
  }
  UncertaintyBatch out;
  out.resize(x.size(), kPaperInputCount);
  const Eigen::Matrix<double, 5, 5> U_x = Eigen::Matrix<double, 5, 5>::Identity() * 1e-5;
  REQUIRE(paper_uncertainty_batch(d, U_x, PointsSoA{x, y, z}, out.view()) == Status::ok);
  int limited = 0, behind = 0;
  for (std::size_t k = 0; k < x.size(); ++k) {
    const Status s = inverse_kinematics(g, Eigen::Vector3d(x[k], y[k], z[k])).status;
    INFO(k);
    if (s == Status::ok || s == Status::out_of_stroke || s == Status::joint_limit || s == Status::behind_base) CHECK(out.status[k] == s);
    limited += s == Status::joint_limit;
    behind += s == Status::behind_base;
  }
  CHECK(limited > 30);
  CHECK(behind == 7);
}

TEST_CASE("path counts the points beyond a joint limit and behind the base", "[cli][joints][path]") {
  const std::string config = write_temp("path-joints.yaml", paper_config_with_limits("{central: 20}"));
  const std::string program = write_temp("path-joints.nc", "G21 G90\nG1 X0 Y0 Z700 F1000\nG1 X300 Y0 Z650\nG1 X0 Y0 Z-500\n");
  const auto j = nlohmann::json::parse(run("path " + program + " --json -c " + config + " --out " + scratch_path("path-joints.csv")).out);
  CHECK(j["points"] == 3);
  CHECK(j["joint_limit"] == 1);  // (300, 0, 650): the central rod at 24.8 deg
  CHECK(j["behind_base"] == 1);
  CHECK(j["with_result"] == 2);
  // Without limits: no joint_limit key, the flipped point still counted.
  const auto open = nlohmann::json::parse(run("path " + program + " --json --out " + scratch_path("path-open.csv")).out);
  CHECK_FALSE(open.contains("joint_limit"));
  CHECK(open["behind_base"] == 1);
}
