// The stiffness at a pose (tricept/stiffness/stiffness.hpp, issue 53) against the issue's
// reference values: an independent implementation of the same springs, solving the nonlinear
// equilibrium (the minimum of the potential energy over the platform's six coordinates).
#include <catch2/catch.hpp>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include <ceres/jet.h>
#include <Eigen/Dense>

#include "support/cli_runner.hpp"
#include "app/compensate.hpp"
#include "app/iso230_2.hpp"
#include "app/iso9283.hpp"
#include "app/budget.hpp"
#include "app/maps.hpp"
#include "app/mc.hpp"
#include "app/path.hpp"
#include "app/point.hpp"
#include "app/sweep.hpp"
#include "app/stiffness.hpp"
#include "io/config.hpp"
#include "io/output.hpp"
#include "tricept/acceptance/iso230_2.hpp"
#include "tricept/acceptance/iso9283.hpp"
#include "tricept/compensation/compensate.hpp"
#include "tricept/kinematics/forward.hpp"
#include "tricept/stiffness/loads.hpp"
#include "tricept/stiffness/stiffness.hpp"

using namespace tricept;

namespace {

struct StiffnessReference {
  Eigen::Vector3d tool, Q;
  std::array<double, 3> rods;                  ///< [N/um], printed to 3 decimals
  std::array<double, 3> eigenvalues;           ///< of the translational stiffness [N/um], 3 decimals
  Eigen::Vector3d down, across, mass;          ///< deflection [um]: 1 kN along -z, 1 kN along +x, 150 kg at (0, 0, -200)
};

/// The table: the paper's base and platform (R = 330, r = 140 mm), rods: drive 150 N/um
/// in series with a steel tube of 864 mm^2; central tube: steel, I = 2.7e7 mm^4, J = 5.4e7 mm^4.
const StiffnessReference kReference[] = {
    {{0, 0, 0}, {2, 0, 685}, {94.523, 94.454, 94.454}, {27.641, 27.692, 263.184},
     {0.0851, 0, -3.7999}, {36.1105, 0, -0.0858}, {0.0899, 0, -5.5914}},
    {{0, 0, 0}, {81.3, -79.3, 764.3}, {92.046, 88.508, 91.009}, {19.765, 21.857, 256.269},
     {4.2904, -4.5000, -4.7543}, {46.2773, -1.4926, -4.2912}, {4.8490, -5.0812, -6.7048}},
    {{0, 0, 100}, {2, 0, 785}, {94.517, 94.457, 94.457}, {22.111, 22.148, 263.184},
     {0.0963, 0, -3.7999}, {45.1502, 0, -0.0973}, {0.0862, 0, -5.5914}},
};

Geometry<double> reference_machine(const Eigen::Vector3d& tool) {
  CircularDesign d;
  d.tool = tool;
  d.stroke_min = 0.0;  // the table's points with no stroke in the way
  d.stroke_max = 1e9;
  return make_geometry(d);
}

/// The potential energy of the springs and loads at the platform's pose (P0n + u, exp([theta]) Rn)
/// [N mm], an implementation of the model's words apart from the library's linear algebra: each
/// rod a spring 1/2 k (l - l0)^2 of its unloaded length l0; the central rod's bending and torsion
/// 1/2 k phi^2 of the rotation vector phi of M(d)^T R, M(d) the universal joint's orientation of
/// the chord d = (P0 - c)/|P0 - c| (alpha = asin d_y, beta = atan2(d_x, d_z), O_y(beta) O_x(alpha)
/// as printed under eq. 1); the loads' work subtracted (a force F at the point it moves with).
struct Potential {
  Geometry<double> g;
  StiffnessParameters s;
  Loads loads;
  Eigen::Vector3d P0n;
  Eigen::Matrix3d Rn;

  template <class T>
  T operator()(const Eigen::Matrix<T, 6, 1>& x) const {
    using V3 = Eigen::Matrix<T, 3, 1>;
    using M3 = Eigen::Matrix<T, 3, 3>;
    M3 W;
    W << T(0), -x[5], x[4], x[5], T(0), -x[3], -x[4], x[3], T(0);
    // exp(W) by its series to the 10th power: |theta| < 1e-3 here, the remainder below 1e-33.
    M3 E = M3::Identity(), term = M3::Identity();
    for (int n = 1; n <= 10; ++n) {
      term = (term * W / T(n)).eval();
      E += term;
    }
    const M3 R = E * Rn.cast<T>();
    const V3 P0 = P0n.cast<T>() + x.template head<3>();
    T V(0);
    for (int i = 0; i < 3; ++i) {
      const auto ii = static_cast<std::size_t>(i);
      const double l0 = (P0n + Rn * g.platform_joints[ii] - g.base_joints[ii]).norm();
      const double k = 1.0 / (1.0 / s.drive[ii] + l0 / (s.rod_E[ii] * s.rod_A[ii]));
      const V3 d = P0 + R * g.platform_joints[ii].cast<T>() - g.base_joints[ii].cast<T>();
      const T stretch = sqrt(d.squaredNorm()) - T(l0);
      V += T(0.5 * k) * stretch * stretch;
    }
    const double L0 = (P0n - g.central_joint).norm();
    const V3 chord = (P0 - g.central_joint.cast<T>()) / sqrt((P0 - g.central_joint.cast<T>()).squaredNorm());
    const T alpha = asin(chord[1]), beta = atan2(chord[0], chord[2]);
    M3 Ox, Oy;
    Ox << T(1), T(0), T(0), T(0), cos(alpha), sin(alpha), T(0), -sin(alpha), cos(alpha);
    Oy << cos(beta), T(0), sin(beta), T(0), T(1), T(0), -sin(beta), T(0), cos(beta);
    const M3 S = (Oy * Ox).transpose() * R;
    V3 phi(S(2, 1) - S(1, 2), S(0, 2) - S(2, 0), S(1, 0) - S(0, 1));
    phi *= T(0.5);                              // sin(angle) axis
    phi *= T(1) + phi.squaredNorm() / T(6);     // asin's series: the angle to 1e-15 relative here
    const double kb = 3.0 * s.central_E * s.central_I / L0, kt = s.central_G * s.central_J / L0;
    V += T(0.5 * kb) * (phi[0] * phi[0] + phi[1] * phi[1]) + T(0.5 * kt) * phi[2] * phi[2];
    V -= loads.force.cast<T>().dot(P0 + R * g.tool.cast<T>());
    for (const PointMass& m : loads.masses) V -= (m.mass * loads.gravity).cast<T>().dot(P0 + R * m.at.cast<T>());
    return V;
  }

  Eigen::Matrix<double, 6, 1> gradient(const Eigen::Matrix<double, 6, 1>& x) const {
    using J = ceres::Jet<double, 6>;
    Eigen::Matrix<J, 6, 1> xj;
    for (int i = 0; i < 6; ++i) xj[i] = J(x[i], i);
    return (*this)(xj).v;
  }

  /// The equilibrium: Newton's method on the exact gradient, its Hessian by central differences
  /// of it (exact to the rounding: the gradient is nearly linear over 1e-6).
  Eigen::Matrix<double, 6, 1> equilibrium() const {
    Eigen::Matrix<double, 6, 1> x = Eigen::Matrix<double, 6, 1>::Zero();
    for (int it = 0; it < 20; ++it) {
      Eigen::Matrix<double, 6, 6> H;
      for (int j = 0; j < 6; ++j) {
        const double h = j < 3 ? 1e-6 : 1e-8;
        Eigen::Matrix<double, 6, 1> a = x, b = x;
        a[j] += h, b[j] -= h;
        H.col(j) = (gradient(a) - gradient(b)) / (2 * h);
      }
      const Eigen::Matrix<double, 6, 1> step = -(0.5 * (H + H.transpose())).ldlt().solve(gradient(x));
      x += step;
      if (step.head<3>().norm() < 1e-16 && step.tail<3>().norm() < 1e-19) break;
    }
    return x;
  }

  /// The tool point's displacement at the equilibrium [mm].
  Eigen::Vector3d tool_displacement() const {
    const Eigen::Matrix<double, 6, 1> x = equilibrium();
    const Eigen::Vector3d theta = x.tail<3>();
    const Eigen::Matrix3d R = Eigen::AngleAxisd(theta.norm(), theta.norm() > 0 ? theta.normalized() : Eigen::Vector3d::UnitZ()) * Rn;
    return x.head<3>() + R * g.tool - Rn * g.tool;
  }
};

Potential potential_at(const Geometry<double>& g, const StiffnessParameters& s, const PoseStiffness& p, const Loads& loads) {
  return {g, s, loads, p.P0, p.R};
}

/// A machine as a real one is: every joint off its nominal place by up to 2 mm, the tool off the
/// rod's axis, the springs each their own.
Geometry<double> deviated_machine(std::mt19937_64& rng, StiffnessParameters& s) {
  std::uniform_real_distribution<double> dev(-2, 2), t(-60, 60), spread(0.8, 1.2);
  Geometry<double> g = reference_machine(Eigen::Vector3d(t(rng), t(rng), t(rng) + 80));
  for (int i = 0; i < 3; ++i) {
    const auto ii = static_cast<std::size_t>(i);
    g.base_joints[ii] += Eigen::Vector3d(dev(rng), dev(rng), dev(rng));
    g.platform_joints[ii] += Eigen::Vector3d(dev(rng), dev(rng), dev(rng));
    s.drive[ii] *= spread(rng), s.rod_E[ii] *= spread(rng), s.rod_A[ii] *= spread(rng);
  }
  g.central_joint += Eigen::Vector3d(dev(rng), dev(rng), dev(rng));
  s.central_E *= spread(rng), s.central_G *= spread(rng), s.central_I *= spread(rng), s.central_J *= spread(rng);
  return g;
}

}  // namespace

TEST_CASE("Stiffness at a pose: the rods, the translational stiffness and the deflections of an independent implementation",
          "[stiffness]") {
  // The rods' stiffness and the translational stiffness's eigenvalues are the linear model's own
  // (to the table's 3 printed decimals, 5e-4 N/um). The deflections are the table's nonlinear
  // equilibrium, which the linear solution meets to its order: |d|^2 / r with r = 140 mm the
  // shortest lever of the machine (the platform's radius), 4e-4 um for the 7.8 um of 1 kN down
  // at the cube's corner (measured 3.3e-4), 0.015 um for the 46 um across (measured 7e-4); the
  // table's 4 decimals add 5e-5 um.
  const StiffnessParameters s;
  for (const StiffnessReference& r : kReference) {
    INFO("tool (" << r.tool.transpose() << "), Q (" << r.Q.transpose() << ")");
    const PoseStiffness p = pose_stiffness(reference_machine(r.tool), s, r.Q);
    REQUIRE(p.status == Status::ok);
    for (int i = 0; i < 3; ++i) CHECK(p.rod_stiffness[i] / 1e3 == Approx(r.rods[static_cast<std::size_t>(i)]).margin(5e-4));
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(p.compliance.inverse());
    for (int i = 0; i < 3; ++i) CHECK(es.eigenvalues()[i] / 1e3 == Approx(r.eigenvalues[static_cast<std::size_t>(i)]).margin(5e-4));
    const auto within_order = [&](const Eigen::Vector3d& got_um, const Eigen::Vector3d& want_um) {
      const double order_um = 1e3 * (1e-3 * want_um).squaredNorm() / 140.0 + 5e-5;
      INFO("got (" << got_um.transpose() << ") um, want (" << want_um.transpose() << "), order " << order_um);
      CHECK((got_um - want_um).cwiseAbs().maxCoeff() <= order_um);
    };
    within_order(1e3 * p.compliance * Eigen::Vector3d(0, 0, -1000), r.down);
    within_order(1e3 * p.compliance * Eigen::Vector3d(1000, 0, 0), r.across);
    const Eigen::Matrix<double, 6, 1> w = platform_wrench(p.R * Eigen::Vector3d(0, 0, -200), Eigen::Vector3d(0, 0, -150 * 9.81));
    within_order(1e3 * p.G_tool_xi * p.K_xi.ldlt().solve(w), r.mass);
  }
}

TEST_CASE("Stiffness: symmetric and positive definite, the rigid limit, and the tool's lever", "[stiffness]") {
  std::mt19937_64 rng(53);
  std::uniform_real_distribution<double> x(-80, 80), z(600, 770), t(-50, 50);
  for (int trial = 0; trial < 50; ++trial) {
    const Eigen::Vector3d tool(t(rng), t(rng), t(rng) + 50);
    const Eigen::Vector3d Q(x(rng), x(rng), z(rng));
    INFO("tool (" << tool.transpose() << "), Q (" << Q.transpose() << ")");
    const PoseStiffness p = pose_stiffness(reference_machine(tool), StiffnessParameters{}, Q);
    REQUIRE(p.status == Status::ok);
    CHECK((p.K_xi - p.K_xi.transpose()).norm() <= 1e-12 * p.K_xi.norm());
    CHECK(Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 6, 6>>(p.K_xi).eigenvalues().minCoeff() > 0.0);
    CHECK((p.compliance - p.compliance.transpose()).norm() <= 1e-12 * p.compliance.norm());
    // Stiffer springs by 1e6: the compliance by 1e-6 (every term of K scales alike).
    StiffnessParameters stiff;
    for (int i = 0; i < 3; ++i) stiff.drive[static_cast<std::size_t>(i)] *= 1e6, stiff.rod_E[static_cast<std::size_t>(i)] *= 1e6;
    stiff.central_E *= 1e6, stiff.central_G *= 1e6;
    const PoseStiffness q = pose_stiffness(reference_machine(tool), stiff, Q);
    CHECK((1e6 * q.compliance - p.compliance).norm() <= 1e-9 * p.compliance.norm());
    // A force at the tool point moves it by the platform's translation and rotation about P0: a
    // moment r x F on the platform, so a longer tool is more compliant across it.
    const Eigen::Vector3d r = p.R * tool;
    Eigen::Matrix<double, 6, 1> w;
    w << Eigen::Vector3d(1, 0, 0), r.cross(Eigen::Vector3d(1, 0, 0));
    const Eigen::Matrix<double, 6, 1> xi = p.K_xi.ldlt().solve(w);
    const Eigen::Vector3d dQ = xi.head<3>() + xi.tail<3>().cross(r);
    CHECK((dQ - p.compliance.col(0)).norm() <= 1e-12 * p.compliance.norm());
  }
}

TEST_CASE("Stiffness against the nonlinear equilibrium of an energy implemented apart, on deviated machines", "[stiffness]") {
  // Compliance: a force of 1 N moves the tool point by C F to the equilibrium's nonlinearity,
  // |d| / r relative (3e-7 mm / 140 mm: 2e-9) and the gradient's rounding (1e-8 N of the rods'
  // 1e5 N/mm times 1e-13 mm: 1e-8 relative): 1e-6 is the bound, with room.
  // Loads of 1 kN and 150 kg: the linear deflection meets the equilibrium to |d|^2 / r.
  std::mt19937_64 rng(5300 + GENERATE(range(0, 6)));
  std::uniform_real_distribution<double> x(-70, 70), z(620, 760);
  StiffnessParameters s;
  const Geometry<double> g = deviated_machine(rng, s);
  const Eigen::Vector3d Q(x(rng), x(rng), z(rng));
  INFO("Q (" << Q.transpose() << "), tool (" << g.tool.transpose() << ")");
  const PoseStiffness p = pose_stiffness(g, s, Q);
  REQUIRE(p.status == Status::ok);
  Eigen::Matrix3d C;
  for (int j = 0; j < 3; ++j) {
    Loads unit;
    unit.force = Eigen::Vector3d::Unit(j);
    C.col(j) = potential_at(g, s, p, unit).tool_displacement();
  }
  INFO("C (nonlinear)\n" << C << "\nC (library)\n" << p.compliance);
  CHECK((C - p.compliance).cwiseAbs().maxCoeff() <= 1e-6 * p.compliance.cwiseAbs().maxCoeff());
  Loads loads;
  loads.gravity = Eigen::Vector3d(0, 0, -9.81);
  loads.masses = {{150, {0, 0, -200}}, {20, {30, -10, 50}}};
  loads.force = Eigen::Vector3d(700, -400, -500);
  const Eigen::Vector3d linear = deflection(p, load_wrench(p, g.tool, loads)).tool;
  const Eigen::Vector3d nonlinear = potential_at(g, s, p, loads).tool_displacement();
  INFO("linear (" << 1e3 * linear.transpose() << ") um, nonlinear (" << 1e3 * nonlinear.transpose() << ") um");
  CHECK((linear - nonlinear).norm() <= linear.squaredNorm() / 140.0);
  CHECK((linear - nonlinear).norm() >= 1e-3 * linear.squaredNorm() / 140.0);  // the check above is not void: they differ
}

TEST_CASE("Stiffness: the deflection's derivatives by the springs and the loads against central differences", "[stiffness]") {
  // d dQ/dp of tricept/stiffness/loads.hpp against (dQ(p + h) - dQ(p - h)) / 2h of the whole
  // chain (the pose's springs rebuilt): relative step 1e-4, truncation 1e-8 relative.
  std::mt19937_64 rng(5310 + GENERATE(range(0, 3)));
  StiffnessParameters s;
  const Geometry<double> g = deviated_machine(rng, s);
  const Eigen::Vector3d Q(20, -35, 710);
  Loads loads;
  loads.gravity = Eigen::Vector3d(0.3, 0, -9.81);
  loads.masses = {{150, {0, 0, -200}}, {12, {40, 0, 30}}};
  loads.force = Eigen::Vector3d(900, 300, -400);
  loads.moment = Eigen::Vector3d(2e4, -1e4, 5e4);
  const PoseStiffness p = pose_stiffness(g, s, Q);
  REQUIRE(p.status == Status::ok);
  const Deflection d = deflection(p, load_wrench(p, g.tool, loads));
  const auto dQ = [&](const StiffnessParameters& t, const Loads& l) {
    const PoseStiffness q = pose_stiffness(g, t, Q);
    return deflection(q, load_wrench(q, g.tool, l)).tool;
  };
  const Eigen::Matrix<double, 3, kSpringParameterCount> S = deflection_spring_sensitivity(s, p, d);
  const auto values = spring_parameters(s);
  for (int j = 0; j < kSpringParameterCount; ++j) {
    INFO(kSpringParameterNames[static_cast<std::size_t>(j)]);
    const double h = 1e-4 * values[static_cast<std::size_t>(j)];
    StiffnessParameters a = s, b = s;
    double* pa[] = {&a.drive[0], &a.drive[1], &a.drive[2], &a.rod_E[0], &a.rod_E[1], &a.rod_E[2], &a.rod_A[0], &a.rod_A[1],
                    &a.rod_A[2], &a.central_E, &a.central_G, &a.central_I, &a.central_J};
    double* pb[] = {&b.drive[0], &b.drive[1], &b.drive[2], &b.rod_E[0], &b.rod_E[1], &b.rod_E[2], &b.rod_A[0], &b.rod_A[1],
                    &b.rod_A[2], &b.central_E, &b.central_G, &b.central_I, &b.central_J};
    *pa[j] += h, *pb[j] -= h;
    const Eigen::Vector3d fd = (dQ(a, loads) - dQ(b, loads)) / (2 * h);
    CHECK((S.col(j) - fd).norm() <= 1e-6 * fd.norm() + 1e-18);
    CHECK(fd.norm() > 0.0);
  }
  const Eigen::Matrix<double, 3, Eigen::Dynamic> SL = deflection_load_sensitivity(p, loads);
  REQUIRE(SL.cols() == 8);
  for (int j = 0; j < 8; ++j) {
    INFO("load " << j);
    Loads a = loads, b = loads;
    const double h = j < 3 ? 1.0 : j < 6 ? 100.0 : 0.5;
    if (j < 3) a.force[j] += h, b.force[j] -= h;
    else if (j < 6) a.moment[j - 3] += h, b.moment[j - 3] -= h;
    else a.masses[static_cast<std::size_t>(j - 6)].mass += h, b.masses[static_cast<std::size_t>(j - 6)].mass -= h;
    const Eigen::Vector3d fd = (dQ(s, a) - dQ(s, b)) / (2 * h);
    CHECK((SL.col(j) - fd).norm() <= 1e-9 * fd.norm());
  }
  // What the springs carry balances the loads: sum_i J_i^T f_i + J_c^T m = w (f tension
  // positive), and the weight alone compresses every rod (the central rod slides: it carries none).
  Eigen::Matrix<double, 6, 1> carried = p.J_central_xi.transpose() * d.central_moment;
  for (int i = 0; i < 3; ++i) carried += p.J_rod_xi[static_cast<std::size_t>(i)].transpose() * d.rod_force[i];
  const Eigen::Matrix<double, 6, 1> w = load_wrench(p, g.tool, loads);
  CHECK((carried - w).norm() <= 1e-9 * w.norm());
  Loads weight;
  weight.gravity = Eigen::Vector3d(0, 0, -9.81);
  weight.masses = {{150, {0, 0, -200}}};
  const Deflection sag = deflection(p, load_wrench(p, g.tool, weight));
  CHECK(sag.rod_force.maxCoeff() < 0.0);
  // Along the central rod's chord the rods alone carry the force (the guide lets it slide).
  const Eigen::Vector3d chord = (p.P0 - g.central_joint).normalized();
  Eigen::Vector3d along = Eigen::Vector3d::Zero();
  for (int i = 0; i < 3; ++i) along += sag.rod_force[i] * p.rod_direction[i];
  CHECK(along.dot(chord) == Approx(-150 * 9.81 * chord[2]).epsilon(1e-9));
}

TEST_CASE("Stiffness: the translational stiffness is C's inverse, its directions unit and ordered", "[stiffness]") {
  const PoseStiffness p = pose_stiffness(reference_machine(Eigen::Vector3d(0, 0, 100)), StiffnessParameters{}, Eigen::Vector3d(30, 40, 720));
  REQUIRE(p.status == Status::ok);
  const TranslationalStiffness t = translational_stiffness(p.compliance);
  CHECK(t.values[0] <= t.values[1]);
  CHECK(t.values[1] <= t.values[2]);
  const Eigen::Matrix3d K = p.compliance.inverse();
  for (int j = 0; j < 3; ++j) {
    const Eigen::Vector3d v = t.directions.col(j);
    CHECK(v.norm() == Approx(1.0).epsilon(1e-12));
    CHECK((K * v - t.values[j] * v).norm() <= 1e-9 * t.values[2]);
    CHECK(v.cwiseAbs().maxCoeff() == Approx(v.maxCoeff()));  // its largest component positive
  }
}

// ---- The config's sections and the `stiffness` analysis (src/io/stiffness_config.cpp, src/app/stiffness.cpp)

namespace {

/// The paper's machine with the springs and loads (the tolerances as given).
std::string stiffness_config(const std::string& stiffness, const std::string& loads) {
  return std::string(app::paper_config_text()) + "stiffness:\n" + stiffness + (loads.empty() ? "" : "loads:\n" + loads);
}

const std::string kSprings =
    "  rods: {drive: {value: 150.0, tolerance: 7.5, distribution: rectangular}, E: 210000, A: 864.0}\n"
    "  central: {E: 210000, G: 81000, I: {value: 2.7e7, standard_uncertainty: 8.1e5}, J: 5.4e7}\n";
const std::string kLoads =
    "  gravity: [0, 0, -9.81]\n"
    "  masses: [{mass: {value: 150, standard_uncertainty: 5}, at: [0, 0, -200]}]\n"
    "  force: {value: [1000, 0, -300], standard_uncertainty: 50}\n";

}  // namespace

TEST_CASE("Stiffness config: the sections read, their units and inputs, and each refusal in one line", "[stiffness][config]") {
  const app::Config c = app::parse_config(stiffness_config(kSprings, kLoads), "t.yaml");
  REQUIRE(c.stiffness);
  CHECK(c.stiffness->springs.drive[1] == 150e3);  // N/um -> N/mm
  CHECK(c.stiffness->springs.central_I == 2.7e7);
  REQUIRE(c.stiffness->loads);
  CHECK(c.stiffness->loads->masses.size() == 1);
  CHECK(c.stiffness->loads->force == Eigen::Vector3d(1000, 0, -300));
  std::vector<std::string> names;
  for (const auto& x : c.stiffness->inputs) names.push_back(x.name);
  CHECK(names == std::vector<std::string>{"stiffness.rods.A0.drive", "stiffness.rods.A1.drive", "stiffness.rods.A-1.drive",
                                          "stiffness.central.I", "loads.force.x", "loads.force.y", "loads.force.z",
                                          "loads.masses[0].mass"});
  CHECK(c.stiffness->inputs[0].tolerance.standard_uncertainty == Approx(7.5e3 / std::sqrt(3.0)).epsilon(1e-14));
  // The list form: each rod its own.
  const app::Config l = app::parse_config(
      stiffness_config("  rods: [{drive: 150, E: 210000, A: 864}, {drive: 120, E: 210000, A: 864}, {drive: 150, E: 70000, A: 900}]\n"
                       "  central: {E: 210000, G: 81000, I: 2.7e7, J: 5.4e7}\n", ""), "t.yaml");
  CHECK(l.stiffness->springs.drive[1] == 120e3);
  CHECK(l.stiffness->springs.rod_E[2] == 70000);
  CHECK(l.stiffness->springs.rod_A[2] == 900);
  CHECK_FALSE(l.stiffness->loads);
  const auto refused = [](const std::string& text, const std::string& words) {
    INFO(text);
    try {
      app::parse_config(text, "t.yaml");
      FAIL("accepted");
    } catch (const app::ConfigError& e) {
      const std::string what = e.what();
      CHECK(what.find(words) != std::string::npos);
      CHECK(what.find('\n') == std::string::npos);
    }
  };
  const std::string central = "  central: {E: 210000, G: 81000, I: 2.7e7, J: 5.4e7}\n";
  refused(stiffness_config("  rods: {drive: 0, E: 210000, A: 864}\n" + central, ""), "stiffness.rods.drive: must be positive, got 0");
  refused(stiffness_config("  rods: {drive: 150, E: -2, A: 864}\n" + central, ""), "stiffness.rods.E: must be positive");
  refused(stiffness_config("  rods: {drive: 150, E: 210000, A: 864}\n", ""), "stiffness.central: missing key");
  refused(stiffness_config("  rods: {drive: 150, E: 210000, A: 864, L: 3}\n" + central, ""), "stiffness.rods.L: unknown key");
  refused(stiffness_config("  rods: [{drive: 150, E: 210000, A: 864}]\n" + central, ""), "one map for all three rods or a list of three");
  refused(stiffness_config(kSprings, "  gravity: [0, 0, -9.81]\n  masses: [{mass: 150}]\n"), "loads.masses[0].at: missing key");
  refused(stiffness_config(kSprings, "  masses: [{mass: 150, at: [0, 0, 0]}]\n"), "loads.gravity: missing key: masses need gravity");
  refused(stiffness_config(kSprings, "  gravity: [0, 0, -9.81]\n  masses: [{mass: -1, at: [0, 0, 0]}]\n"), "must be positive");
  refused(stiffness_config("  rods: {drive: {value: 150, tolerance: 150, distribution: rectangular}, E: 210000, A: 864}\n" + central, ""),
          "stiffness.rods.drive.tolerance: 150 is not below the value");
  refused(std::string(app::paper_config_text()) + "loads:\n  force: [0, 0, -1000]\n", "loads: a load needs the machine's springs");
}

namespace {

/// The deflection at Q of `c`'s springs and loads (kSprings, kLoads) with their tolerances drawn
/// apart from the library's sampler (the drives rectangular, I and the loads normal), N times:
/// its mean and sample covariance [mm, mm^2].
std::pair<Eigen::Vector3d, Eigen::Matrix3d> reference_deflection_draws(const app::Config& c, const Eigen::Vector3d& Q, int N,
                                                                        std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal;
  std::uniform_real_distribution<double> uniform(-1, 1);
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  Eigen::Matrix3d M2 = Eigen::Matrix3d::Zero();
  for (int n = 0; n < N; ++n) {
    StiffnessParameters s = c.stiffness->springs;
    Loads l = *c.stiffness->loads;
    for (int i = 0; i < 3; ++i) s.drive[static_cast<std::size_t>(i)] = 150e3 + 7.5e3 * uniform(rng);
    s.central_I = 2.7e7 + 8.1e5 * normal(rng);
    for (int i = 0; i < 3; ++i) l.force[i] += 50 * normal(rng);
    l.masses[0].mass = 150 + 5 * normal(rng);
    const PoseStiffness p = pose_stiffness(c.model.geometry, s, Q);
    const Eigen::Vector3d d = deflection(p, load_wrench(p, c.model.geometry.tool, l)).tool;
    const Eigen::Vector3d delta = d - mean;
    mean += delta / (n + 1);
    M2 += delta * (d - mean).transpose();
  }
  return {mean, M2 / (N - 1)};
}

}  // namespace

TEST_CASE("Stiffness analysis: the deflection's GUM uncertainty against a Monte Carlo of the springs and loads", "[stiffness]") {
  // Each uncertain input drawn from its distribution (the drives rectangular, I and the loads
  // normal), the deflection recomputed by the library: its standard deviations against the
  // GUM's. 40000 draws: a standard deviation's relative standard error 1/sqrt(2N) = 0.35%; the
  // deflection's nonlinearity in 1/k adds (u/k)^2 (0.1%); 2% is 5 of those.
  const app::Config c = app::parse_config(stiffness_config(kSprings, kLoads), "t.yaml");
  const Eigen::Vector3d Q(40, -30, 720);
  const app::StiffnessAtPoint a = app::stiffness_at(c, Q);
  REQUIRE(a.loaded);
  const auto [mean, cov] = reference_deflection_draws(c, Q, 40000, 531);
  for (int i = 0; i < 3; ++i) {
    INFO("axis " << i << ": MC " << std::sqrt(cov(i, i)) << " mm, GUM " << a.deflection_standard_uncertainty[i]);
    CHECK(std::sqrt(cov(i, i)) == Approx(a.deflection_standard_uncertainty[i]).epsilon(0.02));
  }
  CHECK((mean - a.deflection).norm() <= 0.02 * a.deflection_standard_uncertainty.norm());
  double shares = 0.0;
  for (const auto& x : a.inputs) shares += x.share;
  CHECK(shares == Approx(1.0).epsilon(1e-12));
}

TEST_CASE("Stiffness analysis over the cube: converged extrema no grid beats, the same for any thread count", "[stiffness]") {
  const app::Config c = app::parse_config(stiffness_config(kSprings, kLoads), "t.yaml");
  app::StiffnessOptions o;
  o.cube = true;
  o.grid = 5;  // a coarse start: the polish has to find the extremum
  o.threads = 2;
  const app::StiffnessSummary s = app::compute(c, o);
  REQUIRE(s.weakest);
  REQUIRE(s.largest_deflection);
  CHECK(s.weakest->converged);
  CHECK(s.weakest->value <= s.weakest->grid_value);
  o.threads = 1;
  const app::StiffnessSummary one = app::compute(c, o);
  CHECK(one.weakest->at.point == s.weakest->at.point);
  CHECK(one.largest_deflection->value == s.largest_deflection->value);
  // No point of a 21^3 grid of the cube is weaker, none deflects more (the extremum found to
  // the search's 1e-4 mm, which moves the stiffness by parts in 1e7).
  const Cube& cube = *c.cube;
  double weakest = 1e300, largest = 0.0;
  for (int i = 0; i <= 20; ++i)
    for (int j = 0; j <= 20; ++j)
      for (int k = 0; k <= 20; ++k) {
        const Eigen::Vector3d Q = cube.lower() + cube.side * Eigen::Vector3d(i, j, k) / 20.0;
        const PoseStiffness p = pose_stiffness(c.model.geometry, c.stiffness->springs, Q);
        REQUIRE(p.status == Status::ok);
        weakest = std::min(weakest, translational_stiffness(p.compliance).min());
        largest = std::max(largest, deflection(p, load_wrench(p, c.model.geometry.tool, *c.stiffness->loads)).tool.norm());
      }
  CHECK(s.weakest->value <= weakest * (1 + 1e-7));
  CHECK(s.largest_deflection->value >= largest * (1 - 1e-7));
  CHECK(s.weakest->at.translational.min() == Approx(s.weakest->value).epsilon(1e-14));
  CHECK(s.largest_deflection->at.deflection.norm() == Approx(s.largest_deflection->value).epsilon(1e-14));
}

TEST_CASE("Stiffness in point: springs alone change nothing, loads add the deflection beside U_y and its uncertainty to it", "[stiffness]") {
  const app::Config rigid = app::parse_config(app::paper_config_text(), "t.yaml");
  const app::Config springs = app::parse_config(stiffness_config(kSprings, ""), "t.yaml");
  const app::Config loaded = app::parse_config(stiffness_config(kSprings, kLoads), "t.yaml");
  app::PointOptions o;
  o.point = Eigen::Vector3d(40, -30, 720);
  const app::PointSummary r = app::compute(rigid, o);
  CHECK(app::to_json(r).dump() == app::to_json(app::compute(springs, o)).dump());
  const app::PointSummary l = app::compute(loaded, o);
  REQUIRE(l.under_load);
  auto doc = app::to_json(l);
  REQUIRE(doc.contains("under_load"));
  doc.erase("under_load");
  CHECK(doc.dump() == app::to_json(r).dump());  // U_y itself is the geometric one
  const app::StiffnessAtPoint a = app::stiffness_at(loaded, o.point);
  CHECK(l.under_load->deflection == a.deflection);
  CHECK((l.under_load->covariance - (r.covariance + a.deflection_covariance)).norm() <= 1e-15 * l.under_load->covariance.norm());
  for (int i = 0; i < 3; ++i)
    CHECK(l.under_load->standard_uncertainty[i] ==
          Approx(std::sqrt(r.covariance(i, i) + a.deflection_covariance(i, i))).epsilon(1e-14));
  CHECK(l.under_load->largest_standard_uncertainty > r.ellipsoid.largest_standard_uncertainty);
}

TEST_CASE("Stiffness in mc: each trial deflected under its drawn springs and loads, against a Monte Carlo of the deflection apart", "[stiffness][mc]") {
  // The same seed draws the same geometric errors with and without the loads (the springs and
  // loads are drawn after them from each trial's stream), so the loaded run's mean minus the
  // rigid run's is the mean deflection, and its covariance minus the rigid one the deflection's
  // covariance plus twice a sample cross-covariance of independent draws. The reference: the
  // deflection alone, drawn here with another generator on the nominal machine.
  const app::Config rigid = app::parse_config(app::paper_config_text(), "t.yaml");
  const app::Config springs = app::parse_config(stiffness_config(kSprings, ""), "t.yaml");
  const app::Config loaded = app::parse_config(stiffness_config(kSprings, kLoads), "t.yaml");
  const Eigen::Vector3d Q(40, -30, 720);
  app::McOptions o;
  o.point = Q;
  o.trials = 100000;
  o.seed = 77;
  o.threads = 2;
  const app::McSummary r = app::compute(rigid, o);
  CHECK(app::to_json(app::compute(springs, o)).dump() == app::to_json(r).dump());  // springs alone: the rigid run
  const app::McSummary l = app::compute(loaded, o);
  REQUIRE(l.points.size() == 1);
  const app::McPoint& pl = l.points[0];
  const app::McPoint& pr = r.points[0];
  REQUIRE(pl.under_load);
  CHECK(pl.under_load->inputs == 8);  // the three drives, I, the force's x, y, z, the mass
  const app::StiffnessAtPoint a = app::stiffness_at(loaded, Q);
  CHECK(pl.mc.estimate == Q + a.deflection);
  CHECK(pl.U_y == pr.U_y + a.deflection_covariance);
  CHECK(pl.under_load->geometric_covariance == pr.U_y);
  CHECK(pl.mc.trials == pr.mc.trials);

  const int N_ref = 200000;
  const auto [mean, U_d] = reference_deflection_draws(loaded, Q, N_ref, 907);
  const double N = static_cast<double>(pl.mc.trials);
  const Eigen::Vector3d mean_shift = pl.mc.mean - pr.mc.mean;
  const Eigen::Matrix3d cov_shift = pl.mc.covariance - pr.mc.covariance;
  for (int i = 0; i < 3; ++i) {
    // Standard errors: of the two means, u_d / sqrt(N); of the covariances' difference, the
    // cross term 2 sqrt(U_y U_d / N) and each variance's sqrt(2 / N) U_d. Five of them.
    const double se_mean = std::sqrt(U_d(i, i) / N + U_d(i, i) / N_ref);
    const double se_cov = 2.0 * std::sqrt(pr.mc.covariance(i, i) * U_d(i, i) / N) + U_d(i, i) * (std::sqrt(2.0 / N) + std::sqrt(2.0 / N_ref));
    INFO("axis " << i << ": mean shift " << mean_shift[i] << " mm against " << mean[i] << ", variance shift " << cov_shift(i, i)
                 << " mm^2 against " << U_d(i, i) << " (GUM " << a.deflection_covariance(i, i) << ")");
    CHECK(std::abs(mean_shift[i] - mean[i]) <= 5.0 * se_mean);
    CHECK(std::abs(cov_shift(i, i) - U_d(i, i)) <= 5.0 * se_cov);
  }
  // The deflection is tens of um: the shift is no geometric artefact.
  CHECK(mean.norm() > 0.03);
}

namespace {

/// The rows of a path CSV, split at commas (the header first).
std::vector<std::vector<std::string>> csv_rows(const std::string& csv) {
  std::vector<std::vector<std::string>> rows;
  std::istringstream in(csv);
  std::string line;
  while (std::getline(in, line)) {
    std::vector<std::string> f;
    std::stringstream ls(line);
    std::string cell;
    while (std::getline(ls, cell, ',')) f.push_back(cell);
    if (!line.empty() && line.back() == ',') f.emplace_back();
    rows.push_back(f);
  }
  return rows;
}

std::string run_path(const app::Config& c, const std::string& file, bool by_line, app::PathSummary* summary = nullptr) {
  app::PathOptions o;
  o.input = file;
  o.by_line = by_line;
  o.tolerance_um = 11.5;
  o.threads = 2;
  std::string out;
  const app::PathSummary s = app::compute(c, o, [&](const std::string& t) { out += t; });
  if (summary) *summary = s;
  return out;
}

}  // namespace

TEST_CASE("Stiffness in path: each point's deflection and U_y + U_d as stiffness and point give them, the rigid columns unchanged", "[stiffness][path]") {
  const app::Config springs = app::parse_config(stiffness_config(kSprings, ""), "t.yaml");
  const app::Config loaded = app::parse_config(stiffness_config(kSprings, kLoads), "t.yaml");
  // Points over the cube, a line of three, and one out of stroke (a result, still deflected).
  std::mt19937_64 rng(4242);
  std::uniform_real_distribution<double> u(-79.3, 79.3);
  std::string gcode = "G21 G90 G94 F1000\n";
  for (int i = 0; i < 40; ++i) gcode += format("G1 X%.4f Y%.4f Z%.4f\n", 2 + u(rng), u(rng), 685 + u(rng));
  gcode += "G1 X0 Y0 Z1100\n";
  const std::string file = test::scratch_path("tricept-stiffness-path.ngc");
  std::ofstream(file) << gcode;
  app::PathSummary summary;
  const auto rigid = csv_rows(run_path(springs, file, false));
  const auto rows = csv_rows(run_path(loaded, file, false, &summary));
  REQUIRE(rows.size() == rigid.size());
  REQUIRE(rows.size() == 42);
  CHECK(rows[0].size() == 22);
  CHECK(rows[0][16] == "d_x_um");
  CHECK(rows[0][21] == "U_load_um");
  REQUIRE(summary.under_load);
  double largest = 0.0, worst = 0.0;
  long over = 0;
  for (std::size_t r = 1; r < rows.size(); ++r) {
    INFO("row " << r);
    REQUIRE(rows[r].size() == 22);
    CHECK(std::vector<std::string>(rows[r].begin(), rows[r].begin() + 16) == rigid[r]);  // the rigid machine's columns
    const Eigen::Vector3d Q(std::stod(rows[r][1]), std::stod(rows[r][2]), std::stod(rows[r][3]));
    const bool in_stroke = rows[r][8] == "ok";
    CHECK(in_stroke == (r < rows.size() - 1));
    // point and stiffness refuse a point out of stroke; the library's deflection has it.
    const DeflectionUnderLoad d = deflection_under_load(app::uncertain_load(*loaded.stiffness), loaded.model.geometry, Q);
    REQUIRE(has_pose(d.status));
    for (int i = 0; i < 3; ++i) CHECK(std::abs(std::stod(rows[r][16 + i]) - 1e3 * d.deflection[i]) <= 5e-5);  // 4 decimals [um]
    CHECK(std::abs(std::stod(rows[r][19]) - 1e3 * d.deflection.norm()) <= 5e-5);
    if (in_stroke) {
      const app::StiffnessAtPoint a = app::stiffness_at(loaded, Q);
      CHECK((a.deflection - d.deflection).norm() == 0.0);
      CHECK((a.deflection_covariance - d.covariance).norm() <= 1e-15 * a.deflection_covariance.norm());
      app::PointOptions po;
      po.point = Q;
      const app::PointSummary p = app::compute(loaded, po);
      REQUIRE(p.under_load);
      CHECK(std::abs(std::stod(rows[r][20]) - 1e3 * p.under_load->largest_standard_uncertainty) <= 5e-5);
      CHECK(std::abs(std::stod(rows[r][21]) - 2e3 * p.under_load->largest_standard_uncertainty) <= 1e-4);
    }
    largest = std::max(largest, std::stod(rows[r][19]));
    worst = std::max(worst, std::stod(rows[r][20]));
    over += std::stod(rows[r][21]) > 11.5;
  }
  CHECK(std::abs(1e3 * summary.under_load->largest_deflection - largest) <= 5e-5);
  CHECK(summary.under_load->largest_deflection_line == 42);  // the last point (line 42): the longest rod, the softest
  CHECK(std::abs(1e3 * summary.under_load->worst - worst) <= 5e-5);
  CHECK(summary.under_load->over == over);
  CHECK(over > summary.counts.over);  // the deflection's uncertainty counts
  CHECK(summary.under_load->no_stiffness == 0);
  // --by-line: each line's largest |d| and U under load, its single point's.
  const auto lines = csv_rows(run_path(loaded, file, true));
  REQUIRE(lines.size() == rows.size());
  CHECK(lines[0].back() == "U_load_um");
  for (std::size_t r = 1; r < rows.size(); ++r) {
    CHECK(lines[r][11] == rows[r][19]);
    CHECK(lines[r][12] == rows[r][21]);
  }
  // A rigid config's path: no such columns, no under_load.
  app::PathSummary rigid_summary;
  const auto plain = csv_rows(run_path(springs, file, false, &rigid_summary));
  CHECK(plain[0].size() == 16);
  CHECK_FALSE(rigid_summary.under_load);
  std::remove(file.c_str());
}

TEST_CASE("Sag compensation: a program run through the controller's IK into the loaded, deviated machine lands on its targets", "[stiffness][compensation]") {
  // The controller holds the nominal geometry; the machine is deviated (every joint off by up to
  // 2 mm, its own springs) and loaded (1 kN at the tool, 150 kg). Each target's commanded point
  // is the sag's aim (sag_compensated_target) compensated geometrically (compensate_point). The
  // landing is simulated apart: the controller's IK of it, the machine's FK of those lengths,
  // then the machine deflected there by the nonlinear equilibrium of the energy above (not the
  // library's linear solution). Landed within the linearisation's order |d|^2 / r (1.8e-5 mm for
  // 50 um over r = 140 mm; measured 1.0-1.5e-6 mm) plus the compensation's 1e-9 mm. Without the
  // sag the machine misses by the deflection, to the same order.
  std::mt19937_64 rng(5320);
  StiffnessParameters s;
  const Geometry<double> machine = deviated_machine(rng, s);
  Geometry<double> controller = reference_machine(machine.tool);
  controller.stroke_min = machine.stroke_min, controller.stroke_max = machine.stroke_max;
  Loads loads;
  loads.gravity = Eigen::Vector3d(0, 0, -9.81);
  loads.masses = {{150, {0, 0, -200}}};
  loads.force = Eigen::Vector3d(1000, -300, -200);
  const auto landed = [&](const Eigen::Vector3d& commanded_point) {
    const InverseResult<double> ik = inverse_kinematics(controller, commanded_point);
    const ForwardResult<double> fk = forward_kinematics_commanded(machine, ik.commanded);
    REQUIRE(fk.status == Status::ok);
    const PoseStiffness p = pose_stiffness(machine, s, fk.point);
    REQUIRE(p.status == Status::ok);
    return Eigen::Vector3d(fk.point + potential_at(machine, s, p, loads).tool_displacement());
  };
  std::uniform_real_distribution<double> x(-70, 70), z(630, 750);
  for (int trial = 0; trial < 5; ++trial) {
    const Eigen::Vector3d Q(x(rng), x(rng), z(rng));
    INFO("Q (" << Q.transpose() << ")");
    const SagAim aim = sag_compensated_target(machine, s, loads, Q);
    REQUIRE(aim.status == Status::ok);
    CHECK(aim.iterations <= 5);
    const CompensationResult c = compensate_point(controller, machine, aim.aim);
    REQUIRE(c.status == Status::ok);
    CHECK((landed(c.commanded_point) - Q).norm() <= aim.deflection.squaredNorm() / 140.0 + 1e-9);
    const CompensationResult geometric = compensate_point(controller, machine, Q);
    REQUIRE(geometric.status == Status::ok);
    const Eigen::Vector3d missed = landed(geometric.commanded_point) - Q;
    CHECK((missed - aim.deflection).norm() <= aim.deflection.squaredNorm() / 140.0 + 1e-9);
    CHECK(aim.deflection.norm() > 0.01);  // the loads matter here: tens of um
  }
}

TEST_CASE("Stiffness in sweep: the largest deflection beside U_y, stiffness --cube's, the rest the rigid machine's", "[stiffness]") {
  const app::Config rigid = app::parse_config(app::paper_config_text(), "t.yaml");
  const app::Config loaded = app::parse_config(stiffness_config(kSprings, kLoads), "t.yaml");
  app::SweepAnalysisOptions o;
  o.grid = 8;
  o.samples = 8;
  auto doc = app::to_json(app::compute(loaded, o));
  REQUIRE(doc.contains("under_load"));
  app::StiffnessOptions so;
  so.cube = true;
  const app::StiffnessSummary k = app::compute(loaded, so);
  CHECK(doc["under_load"]["largest_deflection"]["value"].get<double>() == k.largest_deflection->value);
  CHECK(doc["under_load"]["largest_deflection"]["at"][1].get<double>() == k.largest_deflection->at.point[1]);
  CHECK_FALSE(doc["under_load"]["compensated"].get<bool>());
  doc.erase("under_load");
  CHECK(doc.dump() == app::to_json(app::compute(rigid, o)).dump());
}

TEST_CASE("Stiffness in budget: the springs' and loads' shares of U_y + U_d, point's numbers, the rest the rigid machine's", "[stiffness]") {
  const app::Config rigid = app::parse_config(app::paper_config_text(), "t.yaml");
  const app::Config loaded = app::parse_config(stiffness_config(kSprings, kLoads), "t.yaml");
  app::BudgetOptions o;
  o.point = Eigen::Vector3d(40, -30, 720);
  const app::BudgetSummary b = app::compute(loaded, o);
  REQUIRE(b.under_load);
  app::PointOptions po;
  po.point = *o.point;
  const app::PointSummary p = app::compute(loaded, po);
  for (int k = 0; k < 3; ++k) {
    CHECK(b.under_load->variance[k] == Approx(p.under_load->covariance(k, k)).epsilon(1e-14));
    double total = b.under_load->geometric_share[k];
    for (const Eigen::Vector3d& share : b.under_load->shares) total += share[k];
    CHECK(total == Approx(1.0).epsilon(1e-12));  // independent inputs: the shares add up
  }
  CHECK(b.under_load->inputs.size() == 8);
  auto doc = app::to_json(b);
  REQUIRE(doc.contains("under_load"));
  doc.erase("under_load");
  CHECK(doc.dump() == app::to_json(app::compute(rigid, o)).dump());
}

// ---- Acceptance under load (iso9283, iso230-2) --------------------------------------------

TEST_CASE("Stiffness in ISO 9283: each machine deflected under its drawn springs and loads, AP's linear value E|N(d, C + U_d)| its Monte Carlo",
          "[stiffness][iso9283]") {
  // Without per-move inputs every cycle of a machine is the same point and the springs and loads
  // are drawn after the geometric inputs: a machine's AP under load is its rigid AP plus its own
  // deflection. So the machines' mean AP moves by the mean deflection (the nominal one, to its
  // variation's second order) and each component's variance by the deflection's (plus twice a
  // sample cross-covariance of independent draws); and the mean |AP| is E|N(d, C + U_d)|, which a
  // dropped mean (E|N(0, C)|, 2 um less under gravity) or a dropped deflection misses. The
  // linear value assumes normal errors (on rectangular inputs the Monte Carlo's mean |AP| is 1-2 %
  // above it, docs/acceptance.md), so here every input is normal.
  std::string text = stiffness_config(kSprings, kLoads);
  for (std::size_t at; (at = text.find("distribution: rectangular")) != std::string::npos;)
    text.replace(at, std::string("distribution: rectangular").size(), "distribution: normal, coverage_factor: 2");
  const app::Config loaded = app::parse_config(text, "t.yaml");
  const auto P = iso9283_poses(Cube{Eigen::Vector3d(2, 0, 685), 158.6}, 1);
  const ErrorModel none{loaded.model.geometry, {}, Eigen::MatrixXd(0, 0)};
  Iso9283PredictionOptions o;
  o.machines = 20000;
  o.cycles = 2;
  o.threads = 2;
  o.seed = 9283;
  const Iso9283Prediction r = iso9283_predict(loaded.model, loaded.distributions, none, {}, P, o);
  REQUIRE(r.status == Status::ok);
  for (const app::LoadSelection which : {app::LoadSelection::gravity, app::LoadSelection::all}) {
    const UncertainLoad load = app::uncertain_load(*loaded.stiffness, which);
    o.load = &load;
    const Iso9283Prediction l = iso9283_predict(loaded.model, loaded.distributions, none, {}, P, o);
    REQUIRE(l.status == Status::ok);
    CHECK(l.failed == 0);
    const double M = o.machines;
    for (std::size_t k = 0; k < kIsoPoses; ++k) {
      const DeflectionUnderLoad d = deflection_under_load(load, loaded.model.geometry, P[k]);
      REQUIRE(d.status == Status::ok);
      CHECK(l.deflection[k] == d.deflection);
      const IsoSpread& ap = l.AP_P[k];
      const double se_ap = (ap.high - ap.low) / 3.92 / std::sqrt(M);
      INFO((which == app::LoadSelection::all ? "all" : "gravity") << ", pose " << k + 1 << ": d (" << 1e3 * d.deflection.transpose()
                                                                 << ") um; mean |AP| " << ap.mean << " (se " << se_ap << "), linear "
                                                                 << l.AP_P_linear[k] << ", rigid " << r.AP_P_linear[k]);
      // The linearisation's own share: 2e-3 of the value, as for RP (the geometric FK's
      // curvature over the machines' spread).
      CHECK(std::abs(ap.mean - l.AP_P_linear[k]) <= 4.0 * se_ap + 2e-3 * ap.mean);
      CHECK(std::abs(l.AP_P_linear[k] - r.AP_P_linear[k]) >= 10.0 * (4.0 * se_ap + 2e-3 * ap.mean));  // the load is seen
      for (int i = 0; i < 3; ++i) {
        const double U = d.covariance(i, i), C = r.AP_sd[k][i] * r.AP_sd[k][i];
        // The mean deflection of the drawn machines against the nominal one: its standard error,
        // and 1e-3 of it for the compliance's curvature in the springs (E[1/k] = (1 + u_rel^2) / k,
        // u_rel = 2.9 % for the drives).
        const double shift = l.AP_mean[k][i] - r.AP_mean[k][i];
        CHECK(std::abs(shift - d.deflection[i]) <= 5.0 * std::sqrt(U / M) + 1e-3 * std::abs(d.deflection[i]) + 1e-9);
        const double var_shift = l.AP_sd[k][i] * l.AP_sd[k][i] - C;
        CHECK(std::abs(var_shift - U) <= 5.0 * (2.0 * std::sqrt(C * U / M) + U * std::sqrt(2.0 / M)) + 1e-12);
      }
    }
  }
  // The deflections themselves against the independent nonlinear references at P1 (2, 0,
  // 685), to the linearisation's order |d|^2 / r (r = 140 mm) plus the table's 5e-5 um: gravity
  // alone is the 150 kg column; all loads add the 1 kN across and 0.3 of the 1 kN down.
  const Eigen::Vector3d mass(0.0899, 0, -5.5914), across(36.1105, 0, -0.0858), down(0.0851, 0, -3.7999);
  const auto order = [](const Eigen::Vector3d& um) { return 1e3 * (1e-3 * um).squaredNorm() / 140.0 + 5e-5; };
  const UncertainLoad gravity = app::uncertain_load(*loaded.stiffness, app::LoadSelection::gravity);
  const UncertainLoad all = app::uncertain_load(*loaded.stiffness, app::LoadSelection::all);
  CHECK((1e3 * deflection_under_load(gravity, loaded.model.geometry, P[0]).deflection - mass).cwiseAbs().maxCoeff() <= order(mass));
  CHECK((1e3 * deflection_under_load(all, loaded.model.geometry, P[0]).deflection - (mass + across + 0.3 * down)).cwiseAbs().maxCoeff() <=
        order(mass) + order(across) + 0.3 * order(down));
}

TEST_CASE("Stiffness in ISO 230-2: the approaches' points deflected, E, M and A the deflection's along the line", "[stiffness][iso230]") {
  // A machine without geometric errors under springs and loads without tolerances: every
  // machine and every approach the same, each target's deviation e . d(P_i), so the figures are
  // those of these deviations (iso230_2_figures, hand-checked apart), R = B = 0.
  const app::Config loaded = app::parse_config(stiffness_config(kSprings, kLoads), "t.yaml");
  const ErrorModel none{loaded.model.geometry, {}, Eigen::MatrixXd(0, 0)};
  std::vector<Eigen::Vector3d> points;
  for (int i = 0; i < 6; ++i) points.push_back(Eigen::Vector3d(2 - 75 + 30 * i, 20, 700));
  for (const Eigen::Vector3d& e : {Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(0, 0, 1)}) {
    UncertainLoad load = app::uncertain_load(*loaded.stiffness, app::LoadSelection::all);
    load.inputs.clear();
    Iso230PredictionOptions o;
    o.machines = 3;
    o.cycles = 3;
    o.load = &load;
    const Iso230Prediction p = iso230_2_predict(none, {}, none, {}, points, e, o);
    REQUIRE(p.status == Status::ok);
    Iso230Deviations dev;
    dev.targets = static_cast<int>(points.size());
    dev.cycles = o.cycles;
    for (const Eigen::Vector3d& P : points) {
      const DeflectionUnderLoad d = deflection_under_load(load, loaded.model.geometry, P);
      REQUIRE(d.status == Status::ok);
      for (int j = 0; j < o.cycles; ++j) {
        dev.up.push_back(e.dot(d.deflection));
        dev.down.push_back(e.dot(d.deflection));
      }
    }
    const Iso230Figures f = iso230_2_figures(dev);
    REQUIRE(f.status == Status::ok);
    INFO("e (" << e.transpose() << "): E " << 1e3 * f.E << " um, M " << 1e3 * f.M << " um; predicted " << 1e3 * p.E.mean << ", " << 1e3 * p.M.mean);
    // The FK's residual at the nominal IK's lengths: 1e-12 mm.
    CHECK(std::abs(p.E.mean - f.E) <= 1e-11);
    CHECK(std::abs(p.M.mean - f.M) <= 1e-11);
    CHECK(std::abs(p.A.mean - f.A) <= 1e-11);
    CHECK(p.E.high == p.E.low);  // every machine the same
    CHECK(p.R.high == 0.0);
    CHECK(f.E > 1e-3);  // um of deflection change along the line
  }
}

TEST_CASE("Stiffness in iso9283 and iso230-2: gravity by default, --loads all and none, the rigid document without loads", "[stiffness][iso9283][iso230]") {
  const app::Config rigid = app::parse_config(app::paper_config_text(), "t.yaml");
  const app::Config loaded = app::parse_config(stiffness_config(kSprings, kLoads), "t.yaml");
  app::Iso9283Options o;
  o.machines = 200;
  o.cycles = 5;
  o.threads = 2;
  const auto rigid_doc = app::to_json(app::compute(rigid, o)).dump();
  CHECK(app::to_json(app::compute(app::parse_config(stiffness_config(kSprings, ""), "t.yaml"), o)).dump() == rigid_doc);  // springs alone
  const app::Iso9283Summary g = app::compute(loaded, o);  // the default: gravity
  CHECK(g.loads == "gravity");
  const UncertainLoad gravity = app::uncertain_load(*loaded.stiffness, app::LoadSelection::gravity);
  for (std::size_t k = 0; k < kIsoPoses; ++k)
    CHECK(g.prediction.deflection[k] == deflection_under_load(gravity, loaded.model.geometry, g.poses[k]).deflection);
  auto doc = app::to_json(g);
  REQUIRE(doc.contains("under_load"));
  CHECK(doc["under_load"]["deflection"][0][2].get<double>() == g.prediction.deflection[0][2]);
  CHECK(doc.dump() != rigid_doc);
  o.loads = "all";
  const app::Iso9283Summary a = app::compute(loaded, o);
  CHECK(a.loads == "all");
  CHECK(a.prediction.deflection[0][0] > 0.03);  // the 1 kN across
  CHECK(std::abs(g.prediction.deflection[0][0]) < 1e-3);
  o.loads = "none";
  CHECK(app::to_json(app::compute(loaded, o)).dump() == rigid_doc);
  o.loads = "sideways";
  CHECK_THROWS_WITH(app::compute(loaded, o), Catch::Contains("--loads") && Catch::Contains("sideways"));

  app::Iso230Options i;
  i.machines = 100;
  i.threads = 2;
  const auto rigid_230 = app::to_json(app::compute(rigid, i)).dump();
  auto doc_230 = app::to_json(app::compute(loaded, i));
  REQUIRE(doc_230.contains("under_load"));
  CHECK(doc_230["under_load"]["loads"] == "gravity");
  CHECK(doc_230.dump() != rigid_230);
  i.loads = "none";
  CHECK(app::to_json(app::compute(loaded, i)).dump() == rigid_230);
}

TEST_CASE("Stiffness in maps: the faces' smallest stiffness and deflection at the faces' points, stiffness's at each, none below the cube's",
          "[stiffness][maps]") {
  const app::Config rigid = app::parse_config(app::paper_config_text(), "t.yaml");
  const app::Config loaded = app::parse_config(stiffness_config(kSprings, kLoads), "t.yaml");
  const std::string dir = test::scratch_path("tricept-stiffness-maps");
  std::filesystem::remove_all(dir);
  app::MapsOptions o;
  o.out = dir;
  o.no_plots = true;
  o.face_grid = 9;
  o.grid = 8;
  o.samples = 8;
  o.threads = 2;
  app::MapsSummary s = app::compute(loaded, o);
  REQUIRE(s.maps.stiffness);
  REQUIRE(s.stiffness);
  const app::StiffnessFaces& f = *s.maps.stiffness;
  CHECK(f.loaded);
  // Every point the uncertainty map's, each value what `stiffness` gives there.
  long valid = 0;
  for (int face = 0; face < 6; ++face)
    for (std::size_t k = 0; k < f.point[face].size(); ++k) {
      REQUIRE(f.point[face][k] == s.maps.faces.point[face][k]);
      CHECK(f.valid[face][k] == s.maps.faces.valid[face][k]);
      if (!f.valid[face][k]) continue;
      ++valid;
      const app::StiffnessAtPoint a = app::stiffness_at(loaded, f.point[face][k], false);
      CHECK(f.min_stiffness[face][k] == a.translational.min());
      CHECK(f.deflection[face][k] == a.deflection);
    }
  CHECK(valid == 6 * 81);
  // The cube's converged extrema bound the faces' (the faces are in the cube); the faces reach
  // the cube's weakest point, which lies on a face (a grid of 9 x 9 comes within 1 %).
  app::StiffnessOptions so;
  so.cube = true;
  const app::StiffnessSummary c = app::compute(loaded, so);
  CHECK(s.stiffness->k_lo >= 1e-3 * c.weakest->value * (1 - 1e-12));
  CHECK(s.stiffness->k_lo <= 1.01e-3 * c.weakest->value);
  CHECK(s.stiffness->d_hi <= 1e3 * c.largest_deflection->value * (1 + 1e-12));
  CHECK(s.stiffness->d_hi >= 0.99e3 * c.largest_deflection->value);
  // The file: a row a valid point, the values to 17 digits.
  app::write_maps(s);
  std::ifstream in(dir + "/stiffness_faces.csv");
  std::string line;
  std::vector<std::string> rows;
  while (std::getline(in, line))
    if (!line.empty() && line[0] != '#') rows.push_back(line);
  REQUIRE(rows.size() == static_cast<std::size_t>(valid + 1));
  CHECK(rows[0] == "face,u [mm],v [mm],x [mm],y [mm],z [mm],k_min [N/um],d_x [um],d_y [um],d_z [um],|d| [um]");
  const std::vector<std::vector<std::string>> cells = csv_rows(rows[1] + "\n");
  REQUIRE(cells[0].size() == 11);
  CHECK(cells[0][0] == "x-");
  CHECK(std::stod(cells[0][6]) == 1e-3 * f.min_stiffness[0][0]);
  CHECK(std::stod(cells[0][10]) == (1e3 * f.deflection[0][0]).norm());
  auto doc = app::to_json(s);
  REQUIRE(doc.contains("stiffness_on_faces"));
  CHECK(doc["stiffness_on_faces"]["min_translational_stiffness"]["min"].get<double>() == s.stiffness->k_lo);
  // The rest is the rigid machine's: the same document and files but these.
  std::filesystem::remove_all(dir);
  app::MapsSummary r = app::compute(rigid, o);
  CHECK_FALSE(r.maps.stiffness);
  app::write_maps(r);
  CHECK_FALSE(std::filesystem::exists(dir + "/stiffness_faces.csv"));
  auto rigid_doc = app::to_json(r);
  CHECK_FALSE(rigid_doc.contains("stiffness_on_faces"));
  std::vector<std::string> files = doc["files"].get<std::vector<std::string>>();
  files.erase(std::remove_if(files.begin(), files.end(), [](const std::string& x) { return x.find("stiffness_faces") != std::string::npos; }),
              files.end());
  CHECK(files == rigid_doc["files"].get<std::vector<std::string>>());
  doc.erase("stiffness_on_faces");
  doc.erase("files");
  rigid_doc.erase("files");
  CHECK(doc.dump() == rigid_doc.dump());
  std::filesystem::remove_all(dir);
}

TEST_CASE("Stiffness in sweep: the worst U_y + U_d over the cube, point's there, no grid point above it, the verdict judged on it",
          "[stiffness]") {
  const app::Config loaded = app::parse_config(stiffness_config(kSprings, kLoads), "t.yaml");
  app::SweepAnalysisOptions o;
  o.grid = 8;
  o.samples = 8;
  o.threads = 2;
  const app::SweepSummary s = app::compute(loaded, o);
  REQUIRE(s.worst_under_load);
  const StiffnessExtremum& w = *s.worst_under_load;
  CHECK(w.converged);
  // The value is point's under_load covariance's at that point (the full model's route against
  // point's sensitivity: to rounding).
  app::PointOptions po;
  po.point = w.at.point;
  const app::PointSummary p = app::compute(loaded, po);
  REQUIRE(p.under_load);
  const double at_point = std::sqrt(Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(p.under_load->covariance).eigenvalues().maxCoeff());
  CHECK(w.value == Approx(at_point).epsilon(1e-10));
  // U_d adds: above the rigid worst case; and no point of an 11^3 grid exceeds it.
  CHECK(w.value > std::sqrt(s.worst_case().value));
  const Cube& cube = *loaded.cube;
  double grid_max = 0.0;
  for (int i = 0; i <= 10; ++i)
    for (int j = 0; j <= 10; ++j)
      for (int k = 0; k <= 10; ++k) {
        po.point = cube.lower() + (cube.upper() - cube.lower()).cwiseProduct(Eigen::Vector3d(i, j, k) / 10.0);
        const app::PointSummary q = app::compute(loaded, po);
        grid_max = std::max(grid_max, std::sqrt(Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(q.under_load->covariance).eigenvalues().maxCoeff()));
      }
  INFO("worst under load " << 1e3 * w.value << " um, 11^3 grid's " << 1e3 * grid_max << " um, rigid " << 1e3 * std::sqrt(s.worst_case().value));
  CHECK(grid_max <= w.value * (1 + 1e-9));
  CHECK(grid_max >= 0.98 * w.value);
  // The verdict: a specification between the rigid U and U under load fails only under load.
  o.spec_um = 0.5 * (s.expanded_um() + s.expanded_under_load_um());
  const app::SweepSummary v = app::compute(loaded, o);
  CHECK_FALSE(v.passed());
  const auto doc = app::to_json(v);
  CHECK_FALSE(doc["spec"]["passed"].get<bool>());
  CHECK_FALSE(doc["under_load"]["worst"]["passed"].get<bool>());
  CHECK(doc["under_load"]["worst"]["U_um"].get<double>() == s.expanded_under_load_um());
  const app::Config rigid = app::parse_config(app::paper_config_text(), "t.yaml");
  CHECK(app::compute(rigid, o).passed());
}

TEST_CASE("Stiffness in budget --cube: each input's share of U_y + U_d over the grid, point's budget at every grid point",
          "[stiffness]") {
  // The grid's ranges and counts against budget at each of its 27 points (whose under_load
  // shares add up to 1 and whose variances are point's, the test above): geometric input i's
  // share of U_y + U_d is its share of U_y times U_y's part of the whole.
  const app::Config rigid = app::parse_config(app::paper_config_text(), "t.yaml");
  const app::Config loaded = app::parse_config(stiffness_config(kSprings, kLoads), "t.yaml");
  app::BudgetOptions o;
  o.cube = true;
  o.grid = 3;
  const app::BudgetSummary b = app::compute(loaded, o);
  REQUIRE(b.cube_under_load);
  const app::CubeBudgetUnderLoad& c = *b.cube_under_load;
  const int m = loaded.model.size();
  REQUIRE(c.inputs.size() == static_cast<std::size_t>(m) + 8);
  const Cube& cube = *loaded.cube;
  std::array<std::vector<double>, 3> lo, hi;
  std::array<std::vector<long>, 3> dominant;
  for (int k = 0; k < 3; ++k) {
    lo[k].assign(c.inputs.size(), 1e300);
    hi[k].assign(c.inputs.size(), -1e300);
    dominant[k].assign(c.inputs.size(), 0);
  }
  double worst = 0.0;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      for (int l = 0; l < 3; ++l) {
        app::BudgetOptions po;
        po.point = cube.lower() + cube.side * Eigen::Vector3d(i, j, l) / 2.0;
        const app::BudgetSummary p = app::compute(loaded, po);
        REQUIRE(p.under_load);
        for (int k = 0; k < 3; ++k) {
          std::vector<double> share;
          for (int x = 0; x < m; ++x) share.push_back(p.at_point->budget.share(k, x) * p.under_load->geometric_share[k]);
          for (const Eigen::Vector3d& s : p.under_load->shares) share.push_back(s[k]);
          double total = 0.0;
          for (double s : share) total += s;
          CHECK(total == Approx(1.0).epsilon(1e-12));  // independent inputs
          std::size_t best = 0;
          for (std::size_t x = 0; x < share.size(); ++x) {
            lo[k][x] = std::min(lo[k][x], share[x]);
            hi[k][x] = std::max(hi[k][x], share[x]);
            if (share[x] > share[best]) best = x;
          }
          ++dominant[k][best];
        }
        app::PointOptions pp;
        pp.point = *po.point;
        const Eigen::Matrix3d U = app::compute(loaded, pp).under_load->covariance;
        worst = std::max(worst, std::sqrt(Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(U).eigenvalues().maxCoeff()));
      }
  for (int k = 0; k < 3; ++k)
    for (std::size_t x = 0; x < c.inputs.size(); ++x) {
      INFO("coordinate " << k << ", " << c.inputs[x]);
      CHECK(c.lo[k][x] == Approx(lo[k][x]).epsilon(1e-12).margin(1e-15));
      CHECK(c.hi[k][x] == Approx(hi[k][x]).epsilon(1e-12).margin(1e-15));
      CHECK(c.dominant[k][x] == dominant[k][x]);
    }
  CHECK(c.worst == Approx(worst).epsilon(1e-12));
  CHECK(c.inputs[static_cast<std::size_t>(m)] == "stiffness.rods.A0.drive");
  // The force's share of u^2(Qx) is seen (50 N of 1 kN across), and the rest of the document is
  // the rigid machine's.
  auto doc = app::to_json(b);
  REQUIRE(doc.contains("under_load"));
  doc.erase("under_load");
  CHECK(doc.dump() == app::to_json(app::compute(rigid, o)).dump());
}
