// The batch kernels (tricept/batch.hpp) against the scalar path, point by point: the same
// statuses, zeros for every failed point, and values equal to a few ulps, for the dispatched
// kernels (AVX2 + FMA where the CPU has them) and the baseline ones, over random designs and
// points that include every failure.
#include <array>
#include <iomanip>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <numbers>
#include <random>
#include <vector>

#include <Eigen/Dense>
#include <catch2/catch.hpp>

#include "support/random_machines.hpp"
#include "tricept/analysis.hpp"
#include "tricept/batch.hpp"
#include "io/config.hpp"
#include "tricept/uncertainty/input_sampler.hpp"
#include "tricept/model/parameters.hpp"
#include "tricept/support/simd.hpp"
#include "tricept/support/symmetric3.hpp"

using namespace tricept;

namespace {

constexpr double kEps = std::numeric_limits<double>::epsilon();

/// Points for design d: reachable ones from random poses, and among them points far out of
/// reach, on the y axis (beta undetermined), at the origin, NaN, infinite and huge (|Q|^2
/// overflowing: out of reach).
std::vector<Eigen::Vector3d> mixed_points(std::mt19937_64& rng, const CircularDesign& d, int n) {
  std::vector<Eigen::Vector3d> points;
  std::uniform_int_distribution<int> kind(0, 19);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  for (int k = 0; k < n; ++k) {
    switch (kind(rng)) {
      case 0: points.emplace_back(0.0, d.base_radius * u(rng), 0.0); break;         // singular
      case 1: points.emplace_back(1e-3 * u(rng), 1e-3 * u(rng), 1e-3 * u(rng)); break;  // unreachable
      case 2: points.emplace_back(nan, 1.0, 700.0); break;
      case 3: points.emplace_back(1.0, -inf, 700.0); break;
      case 4: points.emplace_back(1e200, 1e200, 1e200); break;
      case 5: points.emplace_back(0.0, 0.0, 0.0); break;
      // Singular: far along the y axis, h^2 just above q_x^2 (v^2 > 0 by a margin no rounding
      // crosses) and below 1e-24 |Q|^2 (beta undetermined).
      case 6: points.emplace_back(std::abs(d.tool[0]) * (1.0 + 1e-6) + 1e-3, u(rng) > 0.0 ? 1e16 : -1e16, 0.0); break;
      // Behind the base: a workspace point mirrored through the base plane (the closed form's
      // pose has |beta| > 90 deg, the platform flipped through the base).
      case 7: {
        Eigen::Vector3d Q = end_point(test::random_pose(rng, d), d.tool);
        Q[2] = -Q[2];
        points.push_back(Q);
        break;
      }
      default: points.push_back(end_point(test::random_pose(rng, d), d.tool)); break;
    }
  }
  return points;
}

struct Soa {
  std::vector<double> x, y, z;
  explicit Soa(const std::vector<Eigen::Vector3d>& p) {
    for (const auto& q : p) {
      x.push_back(q[0]);
      y.push_back(q[1]);
      z.push_back(q[2]);
    }
  }
  PointsSoA view() const { return {x, y, z}; }
};

/// |a - b| within `ulps` units in the last place of `scale`.
bool near(double a, double b, double scale, double ulps) {
  return std::abs(a - b) <= ulps * kEps * scale;
}

/// A design whose strokes bind for some of its points (so that out_of_stroke occurs).
CircularDesign binding_strokes(CircularDesign d) {
  d.stroke_min = 1.5 * d.base_radius;
  d.stroke_max = 2.0 * d.base_radius;
  return d;
}

}  // namespace

TEST_CASE("The closed-form largest eigenvalue: Eigen's solver's, and N side by side the bits of each alone", "[batch][eigenvalue]") {
  // Random symmetric matrices of every kind the kernels meet: positive semi-definite (U_y,
  // M^T M), indefinite, of rank 1 and 0, diagonal, with a double or a triple eigenvalue, over
  // twelve orders of magnitude.
  std::mt19937_64 rng(1812);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::uniform_int_distribution<int> kind(0, 6);
  const auto random_symmetric = [&] {
    Eigen::Matrix3d A;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) A(i, j) = u(rng);
    Eigen::Matrix3d M = A + A.transpose();
    const Eigen::Matrix3d Q = Eigen::HouseholderQR<Eigen::Matrix3d>(A).householderQ();
    switch (kind(rng)) {
      case 0: M = A * A.transpose(); break;                                          // positive semi-definite
      case 1: M = A.col(0) * A.col(0).transpose(); break;                            // rank 1
      case 2: M = Q * Eigen::Vector3d(2.0, 2.0, u(rng)).asDiagonal() * Q.transpose(); break;  // a double largest one
      case 3: M = Q * Eigen::Vector3d(u(rng), 1.0, 1.0).asDiagonal() * Q.transpose(); break;
      case 4: M = Eigen::Matrix3d(Eigen::Vector3d(u(rng), u(rng), u(rng)).asDiagonal()); break;
      case 5: M = 0.7 * Eigen::Matrix3d::Identity(); break;                          // triple
      default: break;                                                                // indefinite
    }
    return Eigen::Matrix3d(M * std::pow(10.0, 12.0 * u(rng)));
  };
  double worst = 0.0;
  for (int trial = 0; trial < 2000; ++trial) {
    const Eigen::Matrix3d M[3] = {random_symmetric(), random_symmetric(), random_symmetric()};
    const std::array<double, 3> together = largest_eigenvalues_symmetric3<double, 3>({&M[0], &M[1], &M[2]});
    for (int k = 0; k < 3; ++k) {
      // Side by side, each the bits of the one-matrix call.
      CHECK(together[k] == largest_eigenvalue_symmetric3(M[k]));
      // Against Eigen's iterative solver, relative to the largest |eigenvalue| (an eigenvalue
      // of a symmetric matrix moves by no more than the perturbation's norm): a few tens of
      // ulps where the two largest are apart (1 % of the scale; 35 ulps seen); near a double
      // largest one the characteristic cubic's q = a^3 - b^2 cancels, its rounding becomes
      // sqrt(eps) in theta, near pi / 3, and 2 rho sin(pi / 3) times that in the root
      // (1.2e-8 seen; 2 sqrt(eps) allowed). Eigen's computeDirect, which this follows, does
      // the same.
      const Eigen::Vector3d ev = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(M[k], Eigen::EigenvaluesOnly).eigenvalues();
      const double scale = std::max(ev.cwiseAbs().maxCoeff(), std::numeric_limits<double>::min());
      const double error = std::abs(together[k] - ev[2]) / scale;
      if (ev[2] - ev[1] > 0.01 * scale) {
        CHECK(error <= 64.0 * kEps);
        worst = std::max(worst, error / kEps);
      } else {
        CHECK(error <= 2.0 * std::sqrt(kEps));
      }
    }
    // In SIMD lanes (this file's instruction set): three at a time equal one at a time, lane by
    // lane, whatever the other lanes hold.
    using B = simd::Batch<xsimd::default_arch>;
    constexpr std::size_t W = B::size;
    Eigen::Matrix<B, 3, 3> L[3];
    for (int k = 0; k < 3; ++k)
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) {
          alignas(64) double lanes[W];
          for (std::size_t l = 0; l < W; ++l) lanes[l] = M[(k + static_cast<int>(l)) % 3](i, j);
          L[k](i, j) = B::load_aligned(lanes);
        }
    const std::array<B, 3> lanes3 = largest_eigenvalues_symmetric3<B, 3>({&L[0], &L[1], &L[2]});
    for (int k = 0; k < 3; ++k) {
      alignas(64) double a[W], b[W];
      lanes3[k].store_aligned(a);
      largest_eigenvalue_symmetric3(L[k]).store_aligned(b);
      for (std::size_t l = 0; l < W; ++l) CHECK(a[l] == b[l]);
    }
  }
  INFO("worst, the two largest apart: " << worst << " ulps of the largest |eigenvalue|");
  CHECK(worst > 0.0);  // the comparison compared something
}

TEST_CASE("The condition verdict without eigenvalues: the value route's verdict, lane by lane", "[batch][condition]") {
  // M = U diag(sigma) V^T with random orthogonal U, V and singular values whose ratio kappa is
  // spread over 1 .. 1e8 and packed around kMaxCondition (within 1e-9 .. 1e-1 relative), the
  // middle one anywhere between, at scales from 1e-80 to 1e60; besides, singular, rank-1, NaN
  // and infinite matrices. Each lane's verdict from `ConditionNeed::verdict` (the Frobenius
  // bound, the value route where it does not decide) must be the value route's
  // !(kappa <= kMaxCondition); and the bound alone must decide every lane whose kappa is below a
  // third of kMaxCondition or above 3.01 times it (where P = ||M||_F^2 ||M^-1||_F^2 in
  // [kappa^2, 9 kappa^2] settles it), at ordinary scales and where det is well above its rounding
  // (twice the bound's floor): a bound that never decided, or one with its factor 9 on the wrong
  // side, fails here.
  using B = simd::Batch<xsimd::default_arch>;
  using Mask = simd::Mask<xsimd::default_arch>;
  constexpr std::size_t W = B::size;
  std::mt19937_64 rng(1813);
  std::uniform_real_distribution<double> u(-1.0, 1.0), unit(0.0, 1.0);
  std::uniform_int_distribution<int> kind(0, 19);
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  const auto orthogonal = [&] {
    Eigen::Matrix3d A;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) A(i, j) = u(rng);
    return Eigen::Matrix3d(Eigen::HouseholderQR<Eigen::Matrix3d>(A).householderQ());
  };
  struct Case {
    Eigen::Matrix3d M;
    double kappa = 0.0;  // the intended ratio of the singular values; 0: not a sized one
    bool ordinary = false;  // scale within 1e-20 .. 1e20, det twice the bound's floor
  };
  const auto random_case = [&] {
    Case c;
    const int k = kind(rng);
    double kappa = std::pow(10.0, 8.0 * unit(rng));
    if (k < 8) kappa = kMaxCondition * (1.0 + (u(rng) > 0.0 ? 1.0 : -1.0) * std::pow(10.0, -9.0 + 8.0 * unit(rng)));
    const double middle = std::pow(kappa, unit(rng)), scale = std::pow(10.0, k % 2 == 0 ? 20.0 * u(rng) : -10.0 + 70.0 * u(rng));
    c.M = orthogonal() * Eigen::Vector3d(scale, scale / middle, scale / kappa).asDiagonal() * orthogonal().transpose();
    c.kappa = kappa;
    // The bound decides only where |det| >= 1e6 eps ||M||_F^3: here det = s^3 / (middle kappa).
    const double norm = scale * std::sqrt(1.0 + 1.0 / (middle * middle) + 1.0 / (kappa * kappa));
    c.ordinary = scale >= 1e-20 && scale <= 1e20 && scale * scale * scale / (middle * kappa) >= 2e6 * kEps * norm * norm * norm;
    if (k == 16) c.M.col(2) = 2.0 * c.M.col(0), c.kappa = 0.0;                          // singular
    if (k == 17) c.M = c.M.col(0) * c.M.row(1), c.kappa = 0.0;                           // rank 1
    if (k == 18) c.M(static_cast<int>(unit(rng) * 3), 1) = unit(rng) > 0.5 ? nan : inf, c.kappa = 0.0;
    if (k == 19) c.M.setZero(), c.kappa = 0.0;
    return c;
  };
  int decided_far = 0, undecided_far = 0, near_threshold = 0, ill = 0, well = 0;
  for (int trial = 0; trial < 6000; ++trial) {
    std::array<Case, W> cases;
    for (auto& c : cases) c = random_case();
    Eigen::Matrix<B, 3, 3> M;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) {
        alignas(64) double lanes[W];
        for (std::size_t l = 0; l < W; ++l) lanes[l] = cases[l].M(i, j);
        M(i, j) = B::load_aligned(lanes);
      }
    const Eigen::Matrix<B, 3, 3> U_y = Eigen::Matrix<B, 3, 3>::Identity();
    const Mask all(true);
    const auto [kappa, l0] = detail::condition_and_largest_lanes<xsimd::default_arch>(M, U_y, detail::ConditionNeed::value, false, all);
    const auto [verdict, l1] = detail::condition_and_largest_lanes<xsimd::default_arch>(M, U_y, detail::ConditionNeed::verdict, false, all);
    const auto [ok, bad] = detail::condition_verdict_lanes<xsimd::default_arch>(M);
    alignas(64) double k_value[W], k_verdict[W];
    kappa.store_aligned(k_value);
    verdict.store_aligned(k_verdict);
    bool ok_l[W], bad_l[W];
    simd::store_mask(ok, ok_l);
    simd::store_mask(bad, bad_l);
    for (std::size_t l = 0; l < W; ++l) {
      INFO("trial " << trial << " lane " << l << ": intended kappa " << cases[l].kappa << ", value route " << k_value[l] << "\n" << std::setprecision(17) << cases[l].M << "\ndet " << cases[l].M.determinant());
      const bool refused = !(k_value[l] <= kMaxCondition);
      CHECK(!(k_verdict[l] <= kMaxCondition) == refused);
      CHECK(!(ok_l[l] && bad_l[l]));
      if (ok_l[l]) CHECK(!refused);  // the bound alone, never against the value route
      if (bad_l[l]) CHECK(refused);
      (refused ? ill : well) += 1;
      const double kap = cases[l].kappa;
      if (kap > 0.0 && std::abs(kap / kMaxCondition - 1.0) < 0.1) ++near_threshold;
      if (kap > 0.0 && cases[l].ordinary && (kap < 0.33 * kMaxCondition || kap > 3.01 * kMaxCondition)) {
        (ok_l[l] || bad_l[l] ? decided_far : undecided_far) += 1;
        CHECK((ok_l[l] || bad_l[l]));
      }
    }
  }
  INFO("far lanes decided by the bound " << decided_far << ", not " << undecided_far << "; near the threshold " << near_threshold
                                         << "; refused " << ill << ", accepted " << well);
  CHECK(decided_far > 1000 * static_cast<int>(W));
  CHECK(near_threshold > 2000 * static_cast<int>(W));
  CHECK(ill > 1500 * static_cast<int>(W));
  CHECK(well > 1500 * static_cast<int>(W));
}

TEST_CASE("The singularity verdict from squares: the Hadamard ratio's verdict, lane by lane", "[batch][condition]") {
  // Rows r0, r1 at random and r2 = t n + c r0 with n the unit normal of r0, r1: det = t |r0 x r1|,
  // so t sets the Hadamard ratio; ratios spread over 1e-16 .. 1 and packed around the threshold
  // 1e-12 (within 1e-12 .. 1e-2 relative), levers 0.5 .. 1000, scales 1e-100 .. 1e100; besides,
  // zero rows, NaN and infinite entries. The verdict must be !(hadamard_ratio_lanes > 1e-12) in
  // every lane; and where the ratio is more than 1e-4 from the threshold at ordinary scales the
  // squares alone must have decided (the lane-wise forms below).
  using B = simd::Batch<xsimd::default_arch>;
  using Mask = simd::Mask<xsimd::default_arch>;
  constexpr std::size_t W = B::size;
  constexpr double threshold = 1e-12;
  std::mt19937_64 rng(1814);
  std::uniform_real_distribution<double> u(-1.0, 1.0), unit(0.0, 1.0);
  std::uniform_int_distribution<int> kind(0, 15);
  int near = 0, singular = 0, regular = 0, far_checked = 0;
  for (int trial = 0; trial < 6000; ++trial) {
    std::array<Eigen::Matrix3d, W> mats;
    std::array<double, W> levers{}, rhos{};
    std::array<bool, W> ordinary{};
    for (std::size_t l = 0; l < W; ++l) {
      const int k = kind(rng);
      Eigen::Vector3d r0(u(rng), u(rng), u(rng)), r1(u(rng), u(rng), u(rng));
      const Eigen::Vector3d n = r0.cross(r1).normalized();
      double rho = std::pow(10.0, -16.0 * unit(rng));
      if (k < 7) rho = threshold * (1.0 + (u(rng) > 0.0 ? 1.0 : -1.0) * std::pow(10.0, -12.0 + 10.0 * unit(rng)));
      const double c = 0.5 + unit(rng);
      levers[l] = std::pow(10.0, -0.3 + 3.3 * unit(rng));
      // The ratio is nearly linear in t (|r2| ~ c |r0| for small t): three secant steps.
      double t = rho;
      Eigen::Matrix3d J;
      J.row(0) = r0;
      J.row(1) = r1;
      for (int it = 0; it < 3; ++it) {
        J.row(2) = t * n + c * r0;
        const double now = jacobian_hadamard_ratio(J, levers[l]);
        if (now > 0.0) t *= rho / now;
      }
      J.row(2) = t * n + c * r0;
      const double scale = std::pow(10.0, k % 2 == 0 ? 10.0 * u(rng) : 100.0 * u(rng));
      J *= scale;
      ordinary[l] = std::abs(std::log10(scale)) < 30.0 && k < 13;
      if (k == 13) J.row(1).setZero();
      if (k == 14) J(1, 2) = std::numeric_limits<double>::quiet_NaN();
      if (k == 15) J(0, 0) = std::numeric_limits<double>::infinity();
      mats[l] = J;
      rhos[l] = rho;
    }
    Eigen::Matrix<B, 3, 3> J;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) {
        alignas(64) double lanes[W];
        for (std::size_t l = 0; l < W; ++l) lanes[l] = mats[l](i, j);
        J(i, j) = B::load_aligned(lanes);
      }
    const B lever = B::load_unaligned(levers.data());
    alignas(64) double ratio[W];
    detail::hadamard_ratio_lanes<xsimd::default_arch>(J, lever).store_aligned(ratio);
    bool verdict[W];
    simd::store_mask(detail::hadamard_singular_lanes<xsimd::default_arch>(J, lever, threshold, Mask(true)), verdict);
    // Thresholds that are not positive: the ratio's own verdict (never singular, but for NaN).
    for (const double t : {0.0, -1e-12}) {
      bool v[W];
      simd::store_mask(detail::hadamard_singular_lanes<xsimd::default_arch>(J, lever, t, Mask(true)), v);
      for (std::size_t l = 0; l < W; ++l) CHECK(v[l] == !(ratio[l] > t));
    }
    for (std::size_t l = 0; l < W; ++l) {
      INFO("trial " << trial << " lane " << l << ": ratio " << ratio[l] << ", lever " << levers[l]);
      const bool expected = !(ratio[l] > threshold);
      CHECK(verdict[l] == expected);
      (expected ? singular : regular) += 1;
      if (std::abs(ratio[l] / threshold - 1.0) < 1e-2) ++near;
    }
    // Every lane far from the threshold at ordinary scales: the squares decide, the ratio is
    // not needed (one such lane alone in a batch of copies of it).
    for (std::size_t l = 0; l < W; ++l) {
      if (!ordinary[l] || !(std::abs(ratio[l] / threshold - 1.0) > 1e-4)) continue;
      Eigen::Matrix<B, 3, 3> one;
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) one(i, j) = B(mats[l](i, j));
      const B lv(levers[l]);
      const B s = xsimd::select(lv > B(1.0), lv, B(1.0));
      Eigen::Matrix<B, 3, 3> scaled = one;
      for (int r = 0; r < 3; ++r) scaled(r, 2) *= s;
      const B rows2 = scaled.row(0).squaredNorm() * scaled.row(1).squaredNorm() * scaled.row(2).squaredNorm();
      const B det2 = scaled.determinant() * scaled.determinant();
      const bool decided = xsimd::all(det2 > B(threshold * threshold * (1.0 + 1e-6)) * rows2 ||
                                      det2 < B(threshold * threshold * (1.0 - 1e-6)) * rows2);
      CHECK(decided);
      ++far_checked;
    }
  }
  INFO("near the threshold " << near << ", singular " << singular << ", regular " << regular << ", far lanes " << far_checked);
  CHECK(near > 1000 * static_cast<int>(W));
  CHECK(singular > 1000 * static_cast<int>(W));
  CHECK(regular > 1000 * static_cast<int>(W));
  CHECK(far_checked > 1000 * static_cast<int>(W));
}

TEST_CASE("Batch inverse kinematics equals the scalar path, every status included", "[batch][kinematics]") {
  std::mt19937_64 rng(1301);
  // Every kernel this build and CPU run (the dispatched one among them).
  const detail::BatchIsa isa = GENERATE(detail::BatchIsa::baseline, detail::BatchIsa::avx2, detail::BatchIsa::avx512);
  if (!detail::batch_isa_available(isa)) return;
  int counts[16] = {};
  double worst = 0.0;
  for (int trial = 0; trial < 40; ++trial) {
    CircularDesign d = test::random_design(rng, trial % 2 == 0);
    if (trial % 3 == 0) d = binding_strokes(d);
    Geometry<double> g = make_geometry(d);
    if (trial % 5 == 0) {  // a rod calibration and a displaced central joint
      g.rod_offset = Eigen::Vector3d(0.1, -0.2, 0.05);
      g.rod_scale = Eigen::Vector3d(1e-4, -2e-4, 5e-5);
      g.central_joint = Eigen::Vector3d(0.3, -0.1, 0.2);
    }
    if (trial % 4 == 1) {  // joint limits about the workspace's typical tilts: many points beyond one
      std::uniform_real_distribution<double> deg(8.0, 30.0);
      const double r = std::numbers::pi / 180.0;
      g.joint_limits = JointLimits::of(deg(rng) * r, deg(rng) * r, deg(rng) * r);
    }
    const std::vector<Eigen::Vector3d> points = mixed_points(rng, d, 103);  // not a multiple of 2 or 4
    const Soa soa(points);
    InverseBatch out;
    out.resize(points.size());
    REQUIRE(detail::inverse_kinematics_batch_with(isa, g, soa.view(), out.view()) == Status::ok);
    for (std::size_t k = 0; k < points.size(); ++k) {
      const InverseResult<double> s = inverse_kinematics(g, points[k]);
      INFO("trial " << trial << " point " << k << ": " << points[k].transpose());
      REQUIRE(out.status[k] == s.status);
      ++counts[static_cast<int>(s.status)];
      const double scale = d.base_radius * 4.0;
      CHECK(near(out.z[k], s.pose.z, scale, 8));
      CHECK(near(out.alpha[k], s.pose.alpha, 1.0, 8));
      CHECK(near(out.beta[k], s.pose.beta, 1.0, 8));
      for (int i = 0; i < kRodCount; ++i) {
        CHECK(near(out.rods[i][k], s.rods[i], scale, 8));
        CHECK(near(out.commanded[i][k], s.commanded[i], scale, 8));
        worst = std::max(worst, std::abs(out.rods[i][k] - s.rods[i]) / (kEps * scale));
        CHECK(((out.in_stroke[k] >> i) & 1) == (s.in_stroke[i] ? 1 : 0));
      }
      if (!has_pose(s.status)) {
        CHECK(out.z[k] == 0.0);
        CHECK(out.rods[0][k] == 0.0);
        CHECK(out.in_stroke[k] == 0);
      }
    }
  }
  // Every status the inverse kinematics has occurred.
  for (Status s : {Status::ok, Status::out_of_stroke, Status::unreachable, Status::singular, Status::invalid_input,
                   Status::behind_base, Status::joint_limit})
    CHECK(counts[static_cast<int>(s)] > 10);
  INFO("largest rod difference " << worst << " ulps of 4 R");
  CHECK(worst <= 8.0);
}

TEST_CASE("Batch paper-model uncertainty equals IK, sensitivity_paper and propagate point by point", "[batch][uncertainty]") {
  std::mt19937_64 rng(1302);
  // Every kernel this build and CPU run (the dispatched one among them).
  const detail::BatchIsa isa = GENERATE(detail::BatchIsa::baseline, detail::BatchIsa::avx2, detail::BatchIsa::avx512);
  if (!detail::batch_isa_available(isa)) return;
  const bool check_condition = GENERATE(true, false);
  int counts[16] = {};
  double worst_u = 0.0, worst_A = 0.0;
  for (int trial = 0; trial < 30; ++trial) {
    CircularDesign d = test::random_design(rng, true);
    if (trial % 3 == 0) d = binding_strokes(d);
    const bool paper_machine = trial % 5 == 4;
    if (paper_machine) d = CircularDesign{};
    Eigen::Matrix<double, 5, 5> U_x = paper_input_covariance();
    if (trial % 2 == 1) {  // correlated inputs
      U_x(0, 1) = U_x(1, 0) = 0.5 * std::sqrt(U_x(0, 0) * U_x(1, 1));
      U_x(3, 4) = U_x(4, 3) = -0.3 * std::sqrt(U_x(3, 3) * U_x(4, 4));
    }
    // (On the paper's machine without them: its "unreachable" points near the origin are reachable there.)
    std::vector<Eigen::Vector3d> points = mixed_points(rng, d, paper_machine ? 0 : 101);
    // Towards the base plane the condition number grows (like 233 mm / z on the paper's machine).
    for (int k = 0; k < 12; ++k) {
      Pose<double> p = test::random_pose(rng, d);
      p.z = d.base_radius * std::pow(10.0, -1.0 - 0.1 * k);
      points.push_back(end_point(p, d.tool));
    }
    // On the paper's own machine nearer still (kappa about 850 mm / z there): across
    // kMaxCondition, ill_conditioned with the check.
    if (paper_machine)
      for (int k = 0; k < 12; ++k) points.push_back(end_point(Pose<double>{0.1, -0.2, std::pow(10.0, -1.0 - 0.5 * k)}, d.tool));
    const Soa soa(points);
    UncertaintyBatch out;
    out.resize(points.size(), kPaperInputCount);
    UncertaintyBatchOptions options;
    options.check_condition = check_condition;
    const Geometry<double> g = make_geometry(d);
    REQUIRE(detail::paper_uncertainty_batch_with(isa, d, U_x, soa.view(), out.view(), options) == Status::ok);
    {
      // Without the condition numbers written, the kernel decides by the Frobenius bound: the
      // same statuses and the same bits of every result.
      UncertaintyBatch verdict;
      verdict.resize(points.size(), kPaperInputCount);
      UncertaintyBatchView v = verdict.view();
      v.condition = {};
      REQUIRE(detail::paper_uncertainty_batch_with(isa, d, U_x, soa.view(), v, options) == Status::ok);
      CHECK(verdict.status == out.status);
      CHECK(verdict.largest == out.largest);
      for (int e = 0; e < 6; ++e) CHECK(verdict.covariance[e] == out.covariance[e]);
      CHECK(verdict.sensitivity == out.sensitivity);
    }
    for (std::size_t k = 0; k < points.size(); ++k) {
      INFO("trial " << trial << " point " << k << ": " << points[k].transpose());
      const InverseResult<double> ik = inverse_kinematics(g, points[k]);
      Status expected = ik.status;
      Sensitivity s;
      if (has_pose(ik.status)) {
        s = sensitivity_paper(d, ik.pose, ik.rods);
        if (!check_condition && s.status == Status::ill_conditioned) {  // the matrix without the verdict
          s.J_Q_x = paper_sensitivity_matrix(d, trig_of(ik.pose), ik.pose.z, ik.rods);
          s.status = Status::ok;
        }
        if (s.status != Status::ok) expected = s.status;
      }
      REQUIRE(out.status[k] == expected);
      ++counts[static_cast<int>(expected)];
      if (!has_pose(expected)) {
        CHECK(out.u[2][k] == 0.0);
        CHECK(out.largest[k] == 0.0);
        CHECK(out.covariance[0][k] == 0.0);
        CHECK(out.sensitivity[k * 15] == 0.0);
        continue;
      }
      const Eigen::Matrix3d U_y = propagate(s.J_Q_x, U_x);
      const Eigen::Vector3d u = standard_uncertainties(U_y);
      const double largest = largest_standard_uncertainty(U_y);
      const double scale = largest;
      // Both paths round differently (FMA, the pose's sines taken directly or through its
      // angles): the difference is a few ulps of the result times the amplification of a
      // rounding: the condition number of dQ/d(rods) (eq. 20 inverts W_3x3) and the inverse
      // kinematics' cancellation in z = w - q_z (relative error w / z of one in w).
      const double w = ik.pose.z + d.tool[2];
      const double kappa = std::max(1.0, condition_number(s.J_Q_x.leftCols<3>().eval())) *
                           std::max(1.0, std::abs(w / ik.pose.z));
      if (kappa > kMaxCondition) {  // refused by the scalar path: no digits to compare
        CHECK(std::isfinite(out.largest[k]));
        continue;
      }
      for (int i = 0; i < 3; ++i) {
        CHECK(near(out.u[i][k], u[i], scale, 8 * kappa));
        worst_u = std::max(worst_u, std::abs(out.u[i][k] - u[i]) / (kEps * scale * kappa));
      }
      CHECK(near(out.largest[k], largest, scale, 8 * kappa));
      for (int e = 0; e < 6; ++e)
        CHECK(near(out.covariance[e][k], U_y(kUyElements[e].first, kUyElements[e].second), scale * scale, 16 * kappa));
      const double a_scale = s.J_Q_x.cwiseAbs().maxCoeff();
      for (int row = 0; row < 3; ++row)
        for (int col = 0; col < 5; ++col) {
          const double a = out.sensitivity[k * 15 + static_cast<std::size_t>(row * 5 + col)];
          CHECK(near(a, s.J_Q_x(row, col), a_scale, 8 * kappa));
          worst_A = std::max(worst_A, std::abs(a - s.J_Q_x(row, col)) / (kEps * a_scale * kappa));
        }
      // kappa to 1e-10 relative, or 16 kappa ulps where kappa is beyond 3e4 (the paper's machine
      // near the base plane: kappa comes from A, whose rounding the inverse in it amplifies by
      // kappa; 8 kappa ulps seen up to kappa = 8.5e5).
      if (check_condition)
        CHECK(std::abs(out.condition[k] - s.condition) <= std::max(1e-10, 16.0 * kEps * s.condition) * s.condition);
    }
  }
  for (Status s : {Status::ok, Status::out_of_stroke, Status::unreachable, Status::singular, Status::invalid_input})
    CHECK(counts[static_cast<int>(s)] > 10);
  INFO("ill-conditioned points: " << counts[static_cast<int>(Status::ill_conditioned)]);
  CHECK((counts[static_cast<int>(Status::ill_conditioned)] > 20) == check_condition);

  INFO("ill-conditioned points: " << counts[static_cast<int>(Status::ill_conditioned)]);
  CHECK((counts[static_cast<int>(Status::ill_conditioned)] > 20) == check_condition);

  INFO("largest differences: u " << worst_u << " kappa ulps of sqrt(lambda_max), A " << worst_A << " kappa ulps of max|A|");
  CHECK(worst_u <= 8.0);
  CHECK(worst_A <= 8.0);

}

TEST_CASE("The full sensitivity with its derivatives written out equals the Jet route", "[batch][full]") {
  // Calibrated general machines (every joint moved, the tool, the rods' offsets and scales: the
  // scale column is 2 L_i c_i, with c_i != L_i here), random poses: J_Q_theta and J_f_pose of
  // full_sensitivity_explicit<double> against the Jets of full_sensitivity_at_pose, whose
  // columns tests/test_full_model.cpp checks against finite differences of the exact forward
  // kinematics. The two differ in the order of operations only: 1e-12 of the largest |dQ/dtheta|
  // (measured: below 1e-14) is far below any dropped term or sign (relative 1e-3 for a scale
  // column computed with L_i instead of c_i, order 1 for the rest). The same for the form with
  // the rotation's identities (the certification's: R^T R = I drops terms that are exactly
  // zero), which a wrong identity (a dropped v_2 in d/dz, a transposed R in h_i) would miss by
  // order 1.
  std::mt19937_64 rng(2718);
  double worst_J = 0.0, worst_f = 0.0, worst_J_identities = 0.0, worst_f_identities = 0.0, worst_times = 0.0;
  for (int trial = 0; trial < 300; ++trial) {
    CircularDesign d;
    const Geometry<double> g = test::random_calibrated_geometry(rng, d);
    const Pose<double> pose = test::random_pose(rng, d);
    const PoseTrig<double> trig = trig_of(pose);
    const Eigen::Vector3d rods = rod_lengths(g, trig, pose.z);
    const Eigen::Vector3d commanded = commanded_of_joint_lengths(g, rods);
    Eigen::Matrix<double, 3, kParameterCount> J_jet, J;
    Eigen::Matrix3d J_f_jet, J_f;
    REQUIRE(full_sensitivity_at_pose(g, trig, pose.z, rods, J_jet, 1e-12, &J_f_jet) == Status::ok);
    full_sensitivity_explicit(g, trig, pose.z, rods, commanded, J, J_f);
    worst_J = std::max(worst_J, (J - J_jet).cwiseAbs().maxCoeff() / J_jet.cwiseAbs().maxCoeff());
    worst_f = std::max(worst_f, (J_f - J_f_jet).cwiseAbs().maxCoeff() / J_f_jet.cwiseAbs().maxCoeff());
    full_sensitivity_explicit<true>(g, trig, pose.z, rods, commanded, J, J_f);
    worst_J_identities = std::max(worst_J_identities, (J - J_jet).cwiseAbs().maxCoeff() / J_jet.cwiseAbs().maxCoeff());
    worst_f_identities = std::max(worst_f_identities, (J_f - J_f_jet).cwiseAbs().maxCoeff() / J_f_jet.cwiseAbs().maxCoeff());
    // J_Q_theta f without J_Q_theta (the certification's product), for a random f on 1 to 31
    // random parameters: a parameter kind mapped to the wrong rod, sign or pose column is off by
    // order 1 of |J| |f|.
    ExplicitSensitivityParts<double> parts;
    explicit_sensitivity_parts<true>(g, trig, pose.z, rods, commanded, parts);
    std::vector<std::pair<int, double>> f;
    ParameterVector<double> dense = ParameterVector<double>::Zero();
    std::uniform_real_distribution<double> x(-1.0, 1.0);
    const int count = 1 + static_cast<int>(rng() % kParameterCount);
    for (int n = 0; n < count; ++n) {
      const int p = static_cast<int>(rng() % kParameterCount);
      const double v = x(rng) * (p >= parameter::rod_scale(0) ? 1e-3 : 1.0);
      f.emplace_back(p, v);
      dense[p] += v;
    }
    const Eigen::Vector3d Jf = explicit_sensitivity_times(parts, f);
    const double scale = (J_jet.cwiseAbs() * dense.cwiseAbs()).maxCoeff();
    worst_times = std::max(worst_times, (Jf - J_jet * dense).cwiseAbs().maxCoeff() / scale);
  }
  INFO("J_Q_theta f by explicit_sensitivity_times: " << worst_times << " of max (|J| |f|)");
  CHECK(worst_times <= 1e-12);
  INFO("largest differences relative to the largest entry: J_Q_theta " << worst_J << ", J_f_pose " << worst_f
                                                                        << "; with the identities " << worst_J_identities << ", "
                                                                        << worst_f_identities);
  CHECK(worst_J <= 1e-12);
  CHECK(worst_f <= 1e-14);
  CHECK(worst_J_identities <= 1e-12);
  CHECK(worst_f_identities <= 1e-14);
}

namespace {

/// A model as a calibration leaves it, on a calibrated general machine: the 31 deviations each
/// an input, a thermal input (every length of the machine), the base radius (three joints
/// together); `correlated`: U_x a random covariance of rank 30 over the 33 inputs (a dense
/// posterior, semi-definite: three zero eigenvalues), else diagonal.
ErrorModel calibrated_model(std::mt19937_64& rng, CircularDesign& d, bool correlated) {
  ErrorModel m;
  m.geometry = test::random_calibrated_geometry(rng, d);
  Eigen::VectorXd scale(kParameterCount + 2);
  for (int k = 0; k < kParameterCount; ++k) {
    Input x;
    x.name = parameter_name(k);
    x.direction[k] = 1.0;
    m.inputs.push_back(x);
    scale[k] = k >= parameter::rod_scale(0) ? 1e-5 : 0.01;
  }
  Input t;
  t.name = "thermal.shop";
  t.unit = "K";
  t.direction = thermal_direction(m.geometry, {11.5e-6, 11.5e-6, 23e-6, 11.5e-6});
  m.inputs.push_back(t);
  scale[kParameterCount] = 0.6;
  Input radius;
  radius.name = "base.radius";
  radius.direction = *input_direction(m.geometry, "base.radius");
  m.inputs.push_back(radius);
  scale[kParameterCount + 1] = 0.005;
  const int n = m.size();
  std::normal_distribution<double> normal;
  if (correlated) {
    Eigen::MatrixXd X(n, 30);
    for (int r = 0; r < n; ++r)
      for (int c = 0; c < 30; ++c) X(r, c) = normal(rng);
    m.U_x = scale.asDiagonal() * (X * X.transpose() / 30.0) * scale.asDiagonal();
    m.U_x = (0.5 * (m.U_x + m.U_x.transpose())).eval();
  } else {
    m.U_x = Eigen::MatrixXd::Zero(n, n);
    std::uniform_real_distribution<double> u(0.2, 1.0);
    for (int k = 0; k < n; ++k) m.U_x(k, k) = std::pow(u(rng) * scale[k], 2);
  }
  return m;
}

}  // namespace

TEST_CASE("Batch full-model uncertainty equals the scalar route point by point", "[batch][full]") {
  // The SIMD kernel (written-out derivatives, U_x's factor) against the scalar route
  // (full_sensitivity's Jets, ModelPropagation) on calibrated general machines with thermal and
  // correlated inputs, points with every status, dispatched and baseline kernels. Statuses equal;
  // a failed point all zeros; U_y to 1e-12 of sqrt(U_ii U_jj) (a correlation coefficient to
  // 1e-12), A to 1e-12 of its largest entry, kappa to 1e-12 relative (measured: a few 1e-15).
  const bool correlated = GENERATE(false, true);
  // Every kernel this build and CPU run (the dispatched one among them).
  const detail::BatchIsa isa = GENERATE(detail::BatchIsa::baseline, detail::BatchIsa::avx2, detail::BatchIsa::avx512);
  if (!detail::batch_isa_available(isa)) return;
  INFO((correlated ? "dense semi-definite U_x" : "independent inputs") << ", kernel " << static_cast<int>(isa));
  std::mt19937_64 rng(correlated ? 1303 : 1304);
  double worst_U = 0.0, worst_A = 0.0, worst_kappa = 0.0;
  int good = 0;
  std::array<int, 16> counts{};
  for (int trial = 0; trial < 8; ++trial) {
    CircularDesign d;
    const ErrorModel m = calibrated_model(rng, d, correlated);
    REQUIRE(detail::PropagationFactorStorage(m).ok);  // the kernel, not the scalar fallback
    // Half the machines with strokes that bind (out_of_stroke points).
    ErrorModel model = m;
    if (trial % 2 == 1) {
      model.geometry.stroke_min = 1.5 * d.base_radius;
      model.geometry.stroke_max = 2.0 * d.base_radius;
    }
    std::vector<Eigen::Vector3d> points = mixed_points(rng, d, 61);
    // mixed_points' singular points are the circular design's: this machine's tool and central
    // joint moved (h^2 just above q_x^2, far along y: beta undetermined).
    const Eigen::Vector3d& c = model.geometry.central_joint;
    const double h = std::abs(model.geometry.tool[0]) * (1.0 + 1e-6) + 1e-3;
    for (double y : {1e16, -1e16, 3e16}) points.push_back(c + Eigen::Vector3d(h, y, 0.0));
    const Soa soa(points);
    UncertaintyBatch out, ref;
    out.resize(points.size(), model.size());
    ref.resize(points.size(), model.size());
    REQUIRE(detail::model_uncertainty_batch_with(isa, model, soa.view(), out.view()) == Status::ok);
    REQUIRE(detail::model_uncertainty_scalar(model, soa.view(), ref.view()) == Status::ok);
    {
      // Without the condition numbers written (the Frobenius bound's verdicts): the same
      // statuses and bits.
      UncertaintyBatch verdict;
      verdict.resize(points.size(), model.size());
      UncertaintyBatchView v = verdict.view();
      v.condition = {};
      REQUIRE(detail::model_uncertainty_batch_with(isa, model, soa.view(), v) == Status::ok);
      CHECK(verdict.status == out.status);
      CHECK(verdict.largest == out.largest);
      for (int e = 0; e < 6; ++e) CHECK(verdict.covariance[e] == out.covariance[e]);
      CHECK(verdict.sensitivity == out.sensitivity);
    }
    const std::size_t cols = 3 * static_cast<std::size_t>(model.size());
    for (std::size_t k = 0; k < points.size(); ++k) {
      INFO("trial " << trial << " point " << k << ": " << points[k].transpose());
      REQUIRE(out.status[k] == ref.status[k]);
      ++counts[static_cast<int>(ref.status[k])];
      CHECK(out.in_stroke[k] == ref.in_stroke[k]);
      for (int i = 0; i < kRodCount; ++i) CHECK(near(out.rods[i][k], ref.rods[i][k], std::abs(ref.rods[i][k]), 8));
      const bool ok = has_pose(ref.status[k]);
      if (!ok) {
        for (int e = 0; e < 6; ++e) CHECK(out.covariance[e][k] == 0.0);
        CHECK(out.largest[k] == 0.0);
        CHECK(out.condition[k] == 0.0);
        for (std::size_t c = 0; c < cols; ++c) CHECK(out.sensitivity[k * cols + c] == 0.0);
        continue;
      }
      ++good;
      for (int e = 0; e < 6; ++e) {
        const auto [i, j] = kUyElements[e];
        const double s = ref.u[i][k] * ref.u[j][k];
        const double diff = std::abs(out.covariance[e][k] - ref.covariance[e][k]) / s;
        CHECK(diff <= 1e-12);
        worst_U = std::max(worst_U, diff);
      }
      for (int i = 0; i < 3; ++i) CHECK(std::abs(out.u[i][k] - ref.u[i][k]) <= 1e-12 * ref.u[i][k]);
      CHECK(std::abs(out.largest[k] - ref.largest[k]) <= 1e-12 * ref.largest[k]);
      const double kappa = std::abs(out.condition[k] - ref.condition[k]) / ref.condition[k];
      CHECK(kappa <= 1e-12);
      worst_kappa = std::max(worst_kappa, kappa);
      double a_scale = 0.0, a_diff = 0.0;
      for (std::size_t c = 0; c < cols; ++c) {
        a_scale = std::max(a_scale, std::abs(ref.sensitivity[k * cols + c]));
        a_diff = std::max(a_diff, std::abs(out.sensitivity[k * cols + c] - ref.sensitivity[k * cols + c]));
      }
      CHECK(a_diff <= 1e-12 * a_scale);
      worst_A = std::max(worst_A, a_diff / a_scale);
    }
  }
  INFO("largest differences: U_y " << worst_U << " of sqrt(U_ii U_jj), A " << worst_A << " of max |A|, kappa " << worst_kappa);
  CHECK(good > 250);
  for (Status s : {Status::ok, Status::out_of_stroke, Status::unreachable, Status::singular, Status::invalid_input}) {
    INFO("status " << to_string(s));
    CHECK(counts[static_cast<int>(s)] > 5);
  }
}

TEST_CASE("A view's subview: the kernels over pieces of a batch give the whole batch's bits", "[batch][full]") {
  // path cuts a chunk into pieces, one a thread, each computed into subview(a, m) of one batch:
  // the pieces' results must be the whole's, column by column, the sensitivity's 3 x n a point
  // in place (an offset in points, not in doubles, would shift it), and a column left empty stays
  // empty (the kernels skip it).
  std::mt19937_64 rng(2412);
  CircularDesign d;
  const ErrorModel model = calibrated_model(rng, d, true);
  const std::vector<Eigen::Vector3d> points = mixed_points(rng, d, 37);
  const Soa soa(points);
  const std::size_t n = points.size(), inputs = static_cast<std::size_t>(model.size());
  UncertaintyBatch whole, pieces;
  whole.resize(n, model.size());
  pieces.resize(n, model.size());
  REQUIRE(model_uncertainty_batch(model, soa.view(), whole.view()) == Status::ok);
  UncertaintyBatchView all = pieces.view();
  const std::size_t cuts[] = {0, 5, 6, 20, n};
  for (std::size_t c = 0; c + 1 < std::size(cuts); ++c) {
    const std::size_t a = cuts[c], m = cuts[c + 1] - cuts[c];
    const PointsSoA P{soa.view().x.subspan(a, m), soa.view().y.subspan(a, m), soa.view().z.subspan(a, m)};
    const UncertaintyBatchView v = all.subview(a, m);
    REQUIRE(v.status.size() == m);
    REQUIRE(v.sensitivity.size() == 3 * inputs * m);
    REQUIRE(v.sensitivity.data() == pieces.sensitivity.data() + 3 * inputs * a);
    REQUIRE(model_uncertainty_batch(model, P, v) == Status::ok);
  }
  CHECK(pieces.status == whole.status);
  CHECK(pieces.in_stroke == whole.in_stroke);
  for (int i = 0; i < kRodCount; ++i) CHECK(pieces.rods[i] == whole.rods[i]);
  for (int e = 0; e < 6; ++e) CHECK(pieces.covariance[e] == whole.covariance[e]);
  for (int i = 0; i < 3; ++i) CHECK(pieces.u[i] == whole.u[i]);
  CHECK(pieces.largest == whole.largest);
  CHECK(pieces.condition == whole.condition);
  CHECK(pieces.sensitivity == whole.sensitivity);
  // An empty column stays empty in a subview.
  UncertaintyBatchView some = whole.view();
  some.covariance = {};
  some.sensitivity = {};
  const UncertaintyBatchView sub = some.subview(3, 4);
  CHECK(sub.covariance[0].empty());
  CHECK(sub.sensitivity.empty());
  CHECK(sub.largest.data() == whole.largest.data() + 3);
  CHECK(sub.largest.size() == 4);
}

TEST_CASE("Batch entry points refuse inconsistent arrays and other joint angles", "[batch][errors]") {
  const CircularDesign d;
  std::vector<double> x(5, 0.0), y(5, 0.0), z(4, 700.0);
  InverseBatch ik;
  ik.resize(5);
  CHECK(inverse_kinematics_batch(make_geometry(d), PointsSoA{x, y, z}, ik.view()) == Status::invalid_input);
  z.push_back(700.0);
  ik.resize(4);
  CHECK(inverse_kinematics_batch(make_geometry(d), PointsSoA{x, y, z}, ik.view()) == Status::invalid_input);
  ik.resize(5);
  CHECK(inverse_kinematics_batch(make_geometry(d), PointsSoA{x, y, z}, ik.view()) == Status::ok);
  // Only the status array is required: nothing else written.
  std::vector<Status> status(5);
  InverseBatchView only;
  only.status = status;
  CHECK(inverse_kinematics_batch(make_geometry(d), PointsSoA{x, y, z}, only) == Status::ok);
  CHECK(status[0] == Status::ok);
  UncertaintyBatch u;
  u.resize(5, 5);
  CircularDesign other = d;
  other.joint_angles[2] = -2.0;
  CHECK(paper_uncertainty_batch(other, paper_input_covariance(), PointsSoA{x, y, z}, u.view()) == Status::invalid_input);
  CHECK(paper_uncertainty_batch(d, paper_input_covariance(), PointsSoA{x, y, z}, u.view()) == Status::ok);
  CHECK(std::string(batch_architecture()).size() > 0);
}

TEST_CASE("sensitivity_paper without the condition number: the same matrix, no verdict", "[batch][uncertainty]") {
  std::mt19937_64 rng(1304);
  for (int trial = 0; trial < 50; ++trial) {
    const CircularDesign d = test::random_design(rng, true);
    const Pose<double> pose = test::random_pose(rng, d);
    const Eigen::Vector3d rods = rod_lengths(make_geometry(d), pose);
    const Sensitivity a = sensitivity_paper(d, pose, rods);
    const Sensitivity b = sensitivity_paper(d, pose, rods, 1e-12, false);
    REQUIRE(a.status == Status::ok);
    CHECK(b.status == Status::ok);
    CHECK(b.J_Q_x == a.J_Q_x);
    CHECK(b.condition == 0.0);
    CHECK(a.condition > 1.0);
  }
}

TEST_CASE("Batch forward kinematics equals the scalar path machine by machine", "[batch][kinematics][forward]") {
  const detail::BatchIsa isa = GENERATE(detail::BatchIsa::baseline, detail::BatchIsa::avx2, detail::BatchIsa::avx512);
  if (!detail::batch_isa_available(isa)) return;
  std::mt19937_64 rng(1305);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int counts[16] = {};
  for (int trial = 0; trial < 20; ++trial) {
    const CircularDesign d = test::random_design(rng, trial % 2 == 0);
    const Geometry<double> nominal = make_geometry(d);
    const Pose<double> start = test::random_pose(rng, d);
    std::vector<Geometry<double>> machines;
    std::vector<Eigen::Vector3d> lengths;
    for (int k = 0; k < 67; ++k) {
      Geometry<double> g = nominal;  // a perturbed machine: every joint moved by up to 1 mm
      for (int i = 0; i < kRodCount; ++i)
        for (int c = 0; c < 3; ++c) {
          g.base_joints[i][c] += u(rng);
          g.platform_joints[i][c] += u(rng);
        }
      if (k % 9 == 3) g.stroke_max = 1.2 * d.base_radius;  // out of stroke for some
      Eigen::Vector3d L = rod_lengths(nominal, test::random_pose(rng, d));
      if (k % 11 == 5) L[1] = std::numeric_limits<double>::quiet_NaN();      // invalid
      if (k % 13 == 7) L *= 1e-3;                                              // no pose reaches them
      if (k % 17 == 2) g.base_joints[0][0] = std::numeric_limits<double>::infinity();
      machines.push_back(g);
      lengths.push_back(L);
    }
    std::vector<Status> status(lengths.size());
    std::array<std::vector<double>, 3> point;
    for (auto& p : point) p.resize(lengths.size());
    std::vector<double> z(lengths.size());
    const ForwardBatchView view{status, {point[0], point[1], point[2]}, {}, {}, z};
    REQUIRE(detail::forward_kinematics_batch_with(isa, machines, lengths, start, view) == Status::ok);
    for (std::size_t k = 0; k < lengths.size(); ++k) {
      INFO("trial " << trial << " machine " << k << ", kernel " << static_cast<int>(isa));
      const ForwardResult<double> s = forward_kinematics(machines[k], lengths[k], start);
      REQUIRE(status[k] == s.status);
      ++counts[static_cast<int>(s.status)];
      // Both runs stop when a Newton step moves the point by at most 1e-12 mm; their iterates
      // differ by rounding (FMA) only, so the points agree far below that.
      for (int c = 0; c < 3; ++c) CHECK(std::abs(point[c][k] - s.point[c]) <= 1e-10);
      CHECK(std::abs(z[k] - s.pose.z) <= 1e-10);
      if (!has_pose(s.status)) CHECK(point[0][k] == 0.0);
    }
  }
  for (Status s : {Status::ok, Status::out_of_stroke, Status::invalid_input, Status::not_converged})
    CHECK(counts[static_cast<int>(s)] > 5);
  // One geometry for every length triple.
  const Geometry<double> g = make_geometry(CircularDesign{});
  const std::vector<Eigen::Vector3d> L(5, Eigen::Vector3d(709.9362, 711.3291, 711.3291));
  std::vector<Status> st(5);
  ForwardBatchView only;
  only.status = st;
  CHECK(forward_kinematics_batch(std::span<const Geometry<double>>(&g, 1), L, Pose<double>{0, 0, 685}, only) == Status::ok);
  CHECK(st[4] == Status::ok);
  std::vector<Geometry<double>> two(2, g);
  CHECK(forward_kinematics_batch(two, L, Pose<double>{0, 0, 685}, only) == Status::invalid_input);
}

namespace {
/// The same bits (not only equal values: signed zeros too) in two arrays.
template <class T>
bool same_bits(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0;
}
}  // namespace

TEST_CASE("The AVX-512 kernels give the AVX2 kernels' bits", "[batch][isa]") {
  // Both fuse the same multiply-adds in the same order, lane by lane, so each result is the same
  // double: an 8-lane kernel that handled a tail or a mask otherwise, or lost a fusion (xsimd 8.1
  // does not fuse for AVX-512F by itself: tricept/support/simd.hpp), would differ by an ulp here.
  using detail::BatchIsa;
  if (!detail::batch_isa_available(BatchIsa::avx512) || !detail::batch_isa_available(BatchIsa::avx2)) {
    WARN("this build or CPU lacks AVX-512F or AVX2: nothing to compare");
    return;
  }
  std::mt19937_64 rng(1306);
  for (int trial = 0; trial < 12; ++trial) {
    INFO("trial " << trial);
    CircularDesign d = trial % 4 == 0 ? CircularDesign{} : test::random_design(rng, true);
    if (trial % 3 == 1) d = binding_strokes(d);
    const std::vector<Eigen::Vector3d> points = mixed_points(rng, d, 203);  // 8 k + 3 points
    const Soa soa(points);
    InverseBatch ik[2];
    for (int w = 0; w < 2; ++w) {
      ik[w].resize(points.size());
      REQUIRE(detail::inverse_kinematics_batch_with(w == 0 ? BatchIsa::avx2 : BatchIsa::avx512, make_geometry(d), soa.view(),
                                                    ik[w].view()) == Status::ok);
    }
    CHECK(ik[0].status == ik[1].status);
    CHECK(ik[0].in_stroke == ik[1].in_stroke);
    CHECK(same_bits(ik[0].alpha, ik[1].alpha));
    CHECK(same_bits(ik[0].beta, ik[1].beta));
    CHECK(same_bits(ik[0].z, ik[1].z));
    for (int i = 0; i < kRodCount; ++i) CHECK(same_bits(ik[0].rods[i], ik[1].rods[i]));
    for (const bool check_condition : {true, false}) {
      UncertaintyBatchOptions options;
      options.check_condition = check_condition;
      UncertaintyBatch u[2];
      for (int w = 0; w < 2; ++w) {
        u[w].resize(points.size(), kPaperInputCount);
        REQUIRE(detail::paper_uncertainty_batch_with(w == 0 ? BatchIsa::avx2 : BatchIsa::avx512, d, paper_input_covariance(),
                                                     soa.view(), u[w].view(), options) == Status::ok);
      }
      CHECK(u[0].status == u[1].status);
      CHECK(same_bits(u[0].largest, u[1].largest));
      CHECK(same_bits(u[0].condition, u[1].condition));
      CHECK(same_bits(u[0].sensitivity, u[1].sensitivity));
      for (int e = 0; e < 6; ++e) CHECK(same_bits(u[0].covariance[e], u[1].covariance[e]));
      for (int i = 0; i < 3; ++i) CHECK(same_bits(u[0].u[i], u[1].u[i]));
    }
    // A calibrated full model with correlated inputs, every result written.
    CircularDesign paper;
    const ErrorModel model = calibrated_model(rng, paper, trial % 2 == 1);
    UncertaintyBatch f[2];
    for (int w = 0; w < 2; ++w) {
      f[w].resize(points.size(), model.size());
      REQUIRE(detail::model_uncertainty_batch_with(w == 0 ? BatchIsa::avx2 : BatchIsa::avx512, model, soa.view(), f[w].view()) ==
              Status::ok);
    }
    CHECK(f[0].status == f[1].status);
    CHECK(same_bits(f[0].largest, f[1].largest));
    CHECK(same_bits(f[0].condition, f[1].condition));
    CHECK(same_bits(f[0].sensitivity, f[1].sensitivity));
    for (int e = 0; e < 6; ++e) CHECK(same_bits(f[0].covariance[e], f[1].covariance[e]));
    // The forward kinematics of perturbed machines (the Monte Carlo's loop).
    std::vector<Geometry<double>> machines;
    std::vector<Eigen::Vector3d> lengths;
    std::uniform_real_distribution<double> shift(-1.0, 1.0);
    const Geometry<double> nominal = make_geometry(d);
    for (int k = 0; k < 203; ++k) {
      Geometry<double> g = nominal;
      for (int i = 0; i < kRodCount; ++i)
        for (int c = 0; c < 3; ++c) g.base_joints[i][c] += shift(rng), g.platform_joints[i][c] += shift(rng);
      machines.push_back(g);
      lengths.push_back(rod_lengths(nominal, test::random_pose(rng, d)));
    }
    const Pose<double> start = test::random_pose(rng, d);
    std::vector<Status> status[2];
    std::vector<double> point[2][3], alpha[2], beta[2], z[2];
    for (int w = 0; w < 2; ++w) {
      status[w].resize(lengths.size());
      for (auto& c : point[w]) c.resize(lengths.size());
      alpha[w].resize(lengths.size()), beta[w].resize(lengths.size()), z[w].resize(lengths.size());
      const ForwardBatchView view{status[w], {point[w][0], point[w][1], point[w][2]}, alpha[w], beta[w], z[w]};
      REQUIRE(detail::forward_kinematics_batch_with(w == 0 ? BatchIsa::avx2 : BatchIsa::avx512, machines, lengths, start, view) ==
              Status::ok);
    }
    CHECK(status[0] == status[1]);
    for (int c = 0; c < 3; ++c) CHECK(same_bits(point[0][c], point[1][c]));
    CHECK(same_bits(alpha[0], alpha[1]));
    CHECK(same_bits(beta[0], beta[1]));
    CHECK(same_bits(z[0], z[1]));
  }
}

TEST_CASE("The batch kernels' instruction set: what the CPU has, and TRICEPT_BATCH_ISA's names", "[batch][isa]") {
  using detail::BatchIsa;
  CHECK(detail::batch_isa_available(BatchIsa::baseline));
  CHECK(detail::batch_isa_available(detail::batch_isa()));
#if defined(__x86_64__)
  // A wide kernel runs where the library has it and the CPU too.
  const bool cpu_avx2 = __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
  CHECK(detail::batch_isa_available(BatchIsa::avx2) == (TRICEPT_TEST_AVX2 && cpu_avx2));
  CHECK(detail::batch_isa_available(BatchIsa::avx512) == (TRICEPT_TEST_AVX512 && cpu_avx2 && __builtin_cpu_supports("avx512f")));
  // Without TRICEPT_BATCH_ISA (ctest sets none) the widest runs.
  if (std::getenv("TRICEPT_BATCH_ISA") == nullptr)
    CHECK(detail::batch_isa() == (detail::batch_isa_available(BatchIsa::avx512) ? BatchIsa::avx512
                                  : detail::batch_isa_available(BatchIsa::avx2) ? BatchIsa::avx2
                                                                                : BatchIsa::baseline));
#endif
  BatchIsa isa = BatchIsa::avx512;
  CHECK(detail::parse_batch_isa("baseline", isa));
  CHECK(isa == BatchIsa::baseline);
  CHECK(detail::parse_batch_isa("avx2", isa));
  CHECK(isa == BatchIsa::avx2);
  CHECK(detail::parse_batch_isa("sse2", isa));
  CHECK(isa == BatchIsa::baseline);
  CHECK(detail::parse_batch_isa("avx512", isa));
  CHECK(isa == BatchIsa::avx512);
  for (BatchIsa named : {BatchIsa::baseline, BatchIsa::avx2, BatchIsa::avx512}) {
    CHECK(detail::parse_batch_isa(detail::batch_isa_name(named), isa));
    CHECK(isa == named);
  }
  for (const char* bad : {"", "AVX2", "avx", "avx512f", "avx2 ", static_cast<const char*>(nullptr)}) CHECK_FALSE(detail::parse_batch_isa(bad, isa));
  CHECK(isa == BatchIsa::avx512);
  // A kernel this build or CPU cannot run is refused, nothing written.
  if (!detail::batch_isa_available(BatchIsa::avx512)) {
    InverseBatch out;
    out.resize(1);
    out.status[0] = Status::cancelled;
    const std::vector<double> x{0.0}, y{0.0}, z{700.0};
    CHECK(detail::inverse_kinematics_batch_with(BatchIsa::avx512, make_geometry(CircularDesign{}), PointsSoA{x, y, z}, out.view()) ==
          Status::invalid_input);
    CHECK(out.status[0] == Status::cancelled);
  }
}

TEST_CASE("Forward kinematics at the rounding floor: the full model's machines at a cube corner converge, batch and scalar alike",
          "[mc][kinematics][forward]") {
  // Issue 51: `mc --cube -c data/tricept-full.yaml` stopped on one trial of 10^5 at the corner
  // (-77.3, -79.3, 864.3): the batch kernel's Newton steps (FMA rounding) stalled above the
  // 7.6e-13 mm tolerance where the scalar path's did not, until max_iterations. Trials 43756 and
  // 195155 of seed 1 were two of them; the first 50,000 of the trials mc draws there, every kernel.
  const app::Config c = app::load_config_file(std::string(TRICEPT_DATA_DIR) + "/tricept-full.yaml");
  const Eigen::Vector3d Q(-77.3, -79.3, 864.3);
  const InverseResult<double> ik = inverse_kinematics(c.model.geometry, Q);
  REQUIRE(ik.status == Status::ok);
  const detail::InputSampler sampler(c.model, c.distributions);
  const auto D = c.model.directions();
  const std::size_t n = 50000;
  std::vector<Geometry<double>> machines(n);
  std::vector<Eigen::Vector3d> lengths(n);
  for (std::size_t t = 0; t < n; ++t) {
    TrialRng rng(1, t);
    machines[t] = perturbed_geometry(c.model.geometry, ParameterVector<double>(D * sampler.draw_inputs(rng)));
    lengths[t] = joint_lengths_of_commanded(machines[t], ik.commanded);
  }
  for (const detail::BatchIsa isa : {detail::BatchIsa::baseline, detail::BatchIsa::avx2, detail::BatchIsa::avx512}) {
    if (!detail::batch_isa_available(isa)) continue;
    INFO("kernel " << static_cast<int>(isa));
    std::vector<Status> status(n);
    std::array<std::vector<double>, 3> point;
    for (auto& p : point) p.resize(n);
    const ForwardBatchView view{status, {point[0], point[1], point[2]}, {}, {}, {}};
    REQUIRE(detail::forward_kinematics_batch_with(isa, machines, lengths, ik.pose, view) == Status::ok);
    long failed = 0, differ = 0;
    for (std::size_t t = 0; t < n; ++t) {
      failed += status[t] == Status::ok ? 0 : 1;
      if (t % 50 == 0 || t == 43756) {  // the scalar path on a sample (and the trial that failed)
        const ForwardResult<double> s = forward_kinematics(machines[t], lengths[t], ik.pose);
        differ += s.status != status[t] || (s.point - Eigen::Vector3d(point[0][t], point[1][t], point[2][t])).norm() > 1e-10 ? 1 : 0;
      }
    }
    CHECK(failed == 0);
    CHECK(differ == 0);
  }
}
