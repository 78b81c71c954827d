// The full geometric error model (issue 5): its sensitivities against the paper's matrices,
// against central differences of the exact forward kinematics of general machines, and against
// the closed form of a uniform thermal scale; the sweep's d/dz and routes; Monte Carlo.
#include <cmath>
#include <random>

#include <catch2/catch.hpp>

#include "support/eigen_matchers.hpp"
#include "support/kabsch.hpp"
#include "support/random_machines.hpp"
#include "tricept/analysis.hpp"
#include "tricept/autodiff/full_sensitivity_at_pose.hpp"

using namespace tricept;

namespace {

using test::random_general_geometry;

/// End point of the machine perturbed by theta when the controller commands `rods`, by the
/// exact forward kinematics (Newton to 1e-12 mm) from `start`.
Eigen::Vector3d perturbed_point(const Geometry<double>& g, const Eigen::Vector3d& rods, const Pose<double>& start,
                                const ParameterVector<double>& theta) {
  const ForwardResult<double> fk =
      forward_kinematics(perturbed_geometry(g, theta), actual_rod_lengths<double>(rods, theta), start);
  REQUIRE((has_pose(fk.status)));
  return fk.point;
}

}  // namespace

TEST_CASE("Full model restricted to the paper's five inputs gives the paper's A and U_y", "[full][paper]") {
  std::mt19937_64 rng(GENERATE(1, 2, 3, 4, 5, 6, 7, 8, 9, 10));
  const CircularDesign d = test::random_design(rng);
  for (int n = 0; n < 20; ++n) {
    const Pose<double> pose = test::random_pose(rng, d);
    const Geometry<double> g = make_geometry(d);
    const Eigen::Vector3d rods = rod_lengths(g, pose);
    const Sensitivity paper = sensitivity_paper(d, pose, rods);
    if (paper.status != Status::ok) continue;
    const FullSensitivity full = full_sensitivity(g, trig_of(pose), pose.z, rods);
    REQUIRE(full.status == Status::ok);
    const ErrorModel m = paper_error_model(d, paper_input_covariance());
    const Eigen::Matrix<double, 3, Eigen::Dynamic> A = input_sensitivity(full, m);
    // Two independent routes in double precision: they agree to rounding of the 3x3 solves.
    CHECK_THAT(A, test::IsNear(paper.J_Q_x, 1e-10));
    const Eigen::Matrix3d U_paper = propagate(paper.J_Q_x, paper_input_covariance());
    CHECK_THAT(propagate(A, m.U_x), test::IsNear(U_paper, 1e-10));
    CHECK(full.condition == Approx(paper.condition).epsilon(1e-9));
  }
}

TEST_CASE("Full sensitivities match central differences of the exact forward kinematics", "[full][fd]") {
  std::mt19937_64 rng(GENERATE(11, 12, 13, 14, 15, 16, 17, 18));
  CircularDesign d;
  const Geometry<double> g = random_general_geometry(rng, d);
  int checked = 0;
  for (int n = 0; n < 10; ++n) {
    const Pose<double> pose = test::random_pose(rng, d);
    const Eigen::Vector3d rods = rod_lengths(g, pose);
    const FullSensitivity s = full_sensitivity(g, trig_of(pose), pose.z, rods);
    if (s.status != Status::ok || s.condition > 100.0) continue;
    ++checked;
    for (int k = 0; k < kParameterCount; ++k) {
      // Steps of 1e-4 mm (1e-7 for a scale, about 1e-4 mm of rod): the truncation error h^2/6 |Q'''|
      // stays below 1e-9 mm per mm, and the FK's 1e-12 mm convergence over 2h adds at most 5e-9:
      // 1e-8 (relative to max(1, |column|)) bounds both.
      const double h = k >= parameter::rod_scale(0) ? 1e-7 : 1e-4;
      ParameterVector<double> plus = ParameterVector<double>::Zero(), minus = plus;
      plus[k] = h;
      minus[k] = -h;
      const Eigen::Vector3d fd = (perturbed_point(g, rods, pose, plus) - perturbed_point(g, rods, pose, minus)) / (2 * h);
      const Eigen::Vector3d ad = s.J_Q_theta.col(k);
      INFO("parameter " << parameter_name(k) << " autodiff " << ad.transpose() << " fd " << fd.transpose());
      CHECK((ad - fd).norm() <= 1e-8 * std::max(1.0, ad.norm()));
    }
  }
  CHECK(checked >= 5);
}

TEST_CASE("The platform frame's offset along the central rod has no effect (item e)", "[full]") {
  std::mt19937_64 rng(GENERATE(21, 22, 23));
  CircularDesign d;
  const Geometry<double> g = random_general_geometry(rng, d);
  const Pose<double> pose = test::random_pose(rng, d);
  const FullSensitivity s = full_sensitivity(g, trig_of(pose), pose.z, rod_lengths(g, pose));
  REQUIRE(s.status == Status::ok);
  // z absorbs it exactly: only rounding of terms of size |J| ~ 1 remains.
  CHECK(s.J_Q_theta.col(parameter::platform_offset).norm() <= 1e-12);
}

TEST_CASE("A uniform thermal scale moves Q radially about P by alpha Q", "[full][thermal]") {
  std::mt19937_64 rng(GENERATE(31, 32, 33, 34));
  CircularDesign d;
  Geometry<double> g = random_general_geometry(rng, d);
  g.central_joint.setZero();  // the scale is about the fixed frame's origin, the central joint
  const bool with_tool = GENERATE(false, true);
  if (!with_tool) g.tool.setZero();
  const double alpha = 11.5e-6;
  const ParameterVector<double> dir = thermal_direction(g, {alpha, alpha, alpha, alpha});
  for (int n = 0; n < 10; ++n) {
    const Pose<double> pose = test::random_pose(rng, d);
    const Eigen::Vector3d rods = rod_lengths(g, pose);
    const FullSensitivity s = full_sensitivity(g, trig_of(pose), pose.z, rods);
    if (s.status != Status::ok) continue;
    // Every length scaled by (1 + alpha dT): the machine is similar, the pose's angles are the
    // same and Q scales by the same factor, dQ/d(dT) = alpha Q (q scaled too, or q = 0).
    const Eigen::Vector3d Q = end_point(pose, g.tool);
    CHECK_THAT(Eigen::Vector3d(s.J_Q_theta * dir), test::IsNear(Eigen::Vector3d(alpha * Q), 1e-12));  // rounding of the 3x3 solve
  }
}

TEST_CASE("The sweep's d/dz of the full model matches central differences in z", "[full][sweep]") {
  std::mt19937_64 rng(GENERATE(41, 42, 43));
  CircularDesign d;
  const Geometry<double> g = random_general_geometry(rng, d);
  using J = ceres::Jet<double, 1>;
  for (int n = 0; n < 5; ++n) {
    const Pose<double> pose = test::random_pose(rng, d);
    const PoseTrig<double> t = trig_of(pose);
    const auto J_at = [&](double z) {
      Eigen::Matrix<double, 3, kParameterCount> out;
      REQUIRE(full_sensitivity_at_pose(g, t, z, rod_lengths(g, t, z), out) == Status::ok);
      return out;
    };
    const Geometry<J> gj = geometry_cast<J>(g);
    const J z(pose.z, 0);
    Eigen::Matrix<J, 3, kParameterCount> Jz;
    REQUIRE(full_sensitivity_at_pose<J>(g, t, z, rod_lengths(gj, PoseTrig<J>{J(t.sin_alpha), J(t.cos_alpha), J(t.sin_beta), J(t.cos_beta)}, z), Jz) ==
            Status::ok);
    const double h = 1e-3;  // [mm]: the h^2 error ~ |J| h^2 / z^3 ~ 1e-15, rounding eps / h ~ 2e-13 (relative)
    const Eigen::Matrix<double, 3, kParameterCount> fd = (J_at(pose.z + h) - J_at(pose.z - h)) / (2 * h);
    Eigen::Matrix<double, 3, kParameterCount> value, slope;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < kParameterCount; ++c) {
        value(r, c) = Jz(r, c).a;
        slope(r, c) = Jz(r, c).v[0];
      }
    CHECK_THAT(value, test::IsNear(J_at(pose.z), 1e-13));
    CHECK_THAT(slope, test::IsNear(fd, 1e-9));
  }
}

TEST_CASE("Sweep: the autodiff route reproduces the closed form on the paper's model", "[full][sweep]") {
  const CircularDesign d;
  const Cube cube{Eigen::Vector3d(2, 0, 685), 158.6};
  const SweepModel closed = paper_sweep_model(d, paper_input_covariance());
  const SweepModel general = general_sweep_model(closed.model, false);
  REQUIRE(closed.closed_form);
  REQUIRE_FALSE(general.closed_form);
  SweepOptions o;
  o.grid = 12;
  const SweepResult a = sweep_cube(closed, cube, o);
  const SweepResult b = sweep_cube(general, cube, o);
  REQUIRE(a.status == Status::ok);
  REQUIRE(b.status == Status::ok);
  // The routes differ by rounding (1e-10 relative); the searches converge to 1e-9 mm, so the
  // extreme values agree to far better than 1e-7 of their range.
  for (int e = 0; e < 6; ++e) {
    const double range = a.max[kDirectOffset + e].value - a.min[kDirectOffset + e].value;
    CHECK(std::abs(a.min[kDirectOffset + e].value - b.min[kDirectOffset + e].value) <= 1e-7 * range);
    CHECK(std::abs(a.max[kDirectOffset + e].value - b.max[kDirectOffset + e].value) <= 1e-7 * range);
  }
  for (int i = 0; i < 3; ++i) {
    CHECK(std::abs(a.min[kRodOffset + i].value - b.min[general.rod_offset() + i].value) <= 1e-6);
    CHECK(std::abs(a.max[kRodOffset + i].value - b.max[general.rod_offset() + i].value) <= 1e-6);
  }
}

TEST_CASE("Monte Carlo of the full model with correlations and a thermal term matches the GUM", "[full][mc]") {
  std::mt19937_64 rng(51);
  CircularDesign d;
  ErrorModel m;
  m.geometry = random_general_geometry(rng, d);
  m.geometry.stroke_min = 1.0;
  m.geometry.stroke_max = 1e5;
  std::vector<double> sigma;  // every input normal (the default draw: sqrt(U_x(j, j)))
  for (int k = 0; k < kParameterCount; ++k) {
    Input x;
    x.name = parameter_name(k);
    x.direction[k] = 1.0;
    m.inputs.push_back(x);
    sigma.push_back(k >= parameter::rod_scale(0) ? 1e-5 : 0.005);
  }
  Input t;
  t.name = "thermal.shop";
  t.unit = "K";
  t.direction = thermal_direction(m.geometry, {11.5e-6, 11.5e-6, 23e-6, 11.5e-6});
  m.inputs.push_back(t);
  sigma.push_back(1.0);
  const int n = m.size();
  m.U_x = Eigen::MatrixXd::Zero(n, n);
  for (int j = 0; j < n; ++j) m.U_x(j, j) = sigma[static_cast<std::size_t>(j)] * sigma[static_cast<std::size_t>(j)];
  for (int a = 0; a < 3; ++a)  // correlated lead errors
    for (int b = 0; b < 3; ++b)
      if (a != b) m.U_x(parameter::rod_scale(a), parameter::rod_scale(b)) = 0.5 * 1e-10;
  const Pose<double> pose = test::random_pose(rng, d);
  const Eigen::Vector3d Q = end_point(pose, m.geometry.tool) + m.geometry.central_joint;
  const FullSensitivity s = full_sensitivity_at_point(m.geometry, Q);
  REQUIRE(s.status == Status::ok);
  const Eigen::Matrix3d U = propagate(input_sensitivity(s, m), m.U_x);
  MonteCarloOptions o;
  o.trials = 200'000;
  o.seed = 7;
  const MonteCarloResult mc = monte_carlo_point(m, Q, o);
  REQUIRE(mc.status == Status::ok);
  INFO("MC\n" << mc.covariance << "\nGUM\n" << U);
  // Normal inputs and a model linear to ~1e-5 over these errors: the sampling error sets the
  // tolerance, 5 standard errors of a variance (sqrt(2/N)) and of a correlation (1/sqrt(N)).
  const double N = static_cast<double>(mc.trials);
  for (int k = 0; k < 3; ++k) {
    CHECK(std::abs(mc.covariance(k, k) / U(k, k) - 1.0) <= 5.0 * std::sqrt(2.0 / N));
    for (int l = k + 1; l < 3; ++l) {
      const double r_mc = mc.covariance(k, l) / std::sqrt(mc.covariance(k, k) * mc.covariance(l, l));
      const double r_gum = U(k, l) / std::sqrt(U(k, k) * U(l, l));
      CHECK(std::abs(r_mc - r_gum) <= 5.0 / std::sqrt(N));
    }
  }
}

TEST_CASE("Covariance after a rigid registration matches Monte Carlo of the exact kinematics registered by Kabsch",
          "[full][registration][mc]") {
  // Every deviation an input (the synthetic machine deviates everywhere, not only where a
  // calibration looks), normal; 27 points of a cube. Reference: draw the deviations, move each
  // point by the exact forward kinematics at the nominal IK's rods, fit the best rigid motion by
  // Kabsch's SVD (not the first-order projection), keep the residuals.
  const CircularDesign d;
  ErrorModel m;
  m.geometry = make_geometry(d);
  m.geometry.stroke_min = 1.0;
  m.geometry.stroke_max = 1e5;
  std::vector<double> sigma;
  for (int k = 0; k < kParameterCount; ++k) {
    Input x;
    x.name = parameter_name(k);
    x.direction[k] = 1.0;
    m.inputs.push_back(x);
    sigma.push_back(k >= parameter::rod_scale(0) ? 2e-5 : 0.01);
  }
  const int n = m.size();
  m.U_x = Eigen::MatrixXd::Zero(n, n);
  for (int j = 0; j < n; ++j) m.U_x(j, j) = sigma[static_cast<std::size_t>(j)] * sigma[static_cast<std::size_t>(j)];
  const Cube cube{Eigen::Vector3d(2, 0, 685), 120.0};
  std::vector<Eigen::Vector3d> points;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < 3; ++k) points.push_back(cube.lower() + 0.5 * cube.side * Eigen::Vector3d(i, j, k));
  const int N = static_cast<int>(points.size());
  Eigen::MatrixXd J(3 * N, n);
  std::vector<Eigen::Vector3d> rods;
  for (int i = 0; i < N; ++i) {
    const FullSensitivity s = full_sensitivity_at_point(m.geometry, points[static_cast<std::size_t>(i)]);
    REQUIRE(s.status == Status::ok);
    J.middleRows(3 * i, 3) = input_sensitivity(s, m);
    rods.push_back(inverse_kinematics(m.geometry, points[static_cast<std::size_t>(i)]).rods);
  }
  const Eigen::MatrixXd C = J * m.U_x * J.transpose();
  const Eigen::MatrixXd Creg = registered_covariance(points, C);
  // The projector's properties: a rigid motion of the points leaves no error.
  const Eigen::MatrixXd G = rigid_motion_basis(points);
  CHECK((registered_covariance(points, G * G.transpose())).cwiseAbs().maxCoeff() <= 1e-9 * (G * G.transpose()).cwiseAbs().maxCoeff());

  std::mt19937_64 rng(2026);
  std::normal_distribution<double> normal;
  const int draws = 20000;
  Eigen::MatrixXd S = Eigen::MatrixXd::Zero(3 * N, 3 * N), S_raw = Eigen::MatrixXd::Zero(3 * N, 3 * N);
  const Eigen::Matrix<double, kParameterCount, Eigen::Dynamic> D = m.directions();
  for (int t = 0; t < draws; ++t) {
    Eigen::VectorXd x(n);
    for (int j = 0; j < n; ++j) x[j] = sigma[static_cast<std::size_t>(j)] * normal(rng);
    const Geometry<double> truth = perturbed_geometry(m.geometry, ParameterVector<double>(D * x));
    Eigen::VectorXd e(3 * N);
    std::vector<Eigen::Vector3d> reached;
    for (int i = 0; i < N; ++i) {
      const ForwardResult<double> fk = forward_kinematics_commanded(truth, rods[static_cast<std::size_t>(i)]);
      REQUIRE(fk.status == Status::ok);
      e.segment<3>(3 * i) = fk.point - points[static_cast<std::size_t>(i)];
      reached.push_back(fk.point);
    }
    const Eigen::VectorXd r = test::kabsch_residuals(points, reached);
    S += r * r.transpose();
    S_raw += e * e.transpose();
  }
  S /= draws;
  S_raw /= draws;
  // Per point: the largest eigenvalue and the trace of its 3x3 block, registered and not. A
  // variance from 20000 normal draws has a relative standard error of sqrt(2 / 20000) = 1 %:
  // 5 % is 5 standard errors (a dropped term or a sign in the rotation columns is off by far more).
  double reduction = 0.0;
  for (int i = 0; i < N; ++i) {
    const Eigen::Matrix3d p = Creg.block<3, 3>(3 * i, 3 * i), s = S.block<3, 3>(3 * i, 3 * i);
    const Eigen::Matrix3d p0 = C.block<3, 3>(3 * i, 3 * i), s0 = S_raw.block<3, 3>(3 * i, 3 * i);
    const auto top = [](const Eigen::Matrix3d& M) { return Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(M).eigenvalues()[2]; };
    INFO("point " << i << " registered: predicted " << top(p) << " MC " << top(s) << "; raw: predicted " << top(p0) << " MC " << top(s0));
    CHECK(std::abs(top(p) / top(s) - 1.0) <= 0.05);
    CHECK(std::abs(p.trace() / s.trace() - 1.0) <= 0.05);
    CHECK(std::abs(top(p0) / top(s0) - 1.0) <= 0.05);
    reduction = std::max(reduction, p.trace() / p0.trace());
  }
  // The cross-covariance between points too (the corners' x errors, say).
  CHECK(std::abs(Creg(0, 3 * (N - 1)) - S(0, 3 * (N - 1))) <= 0.05 * std::sqrt(Creg(0, 0) * Creg(3 * (N - 1), 3 * (N - 1))));
  // Registration takes out most of it here (the base's and the tool's offsets move the whole
  // workspace): every point keeps less than the unregistered variance.
  CHECK(reduction < 1.0);
}
