// The stiffness at a pose (tricept/stiffness/stiffness.hpp, issue 53) against the issue's
// reference values: an independent implementation of the same springs, solving the nonlinear
// equilibrium (the minimum of the potential energy over the platform's six coordinates).
#include <catch2/catch.hpp>

#include <random>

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
