#pragma once
/// \file
/// Enclosures over a box of end points Q of everything the certification bounds: the premises of
/// the inverse kinematics, the rod lengths, det W_3x3 and det F, and U_y = A U_x A^T for the
/// paper's model (eq. 20) or for a full error model (the autodiff IFT over `IntervalJet2`). One templated evaluation serves three scalars: double (values at a
/// point), `Interval` (a point with its rounding enclosed) and `ceres::Jet<Interval, 3>` (the
/// natural interval extension and the gradient enclosure over the box), which together give the
/// mean-value form f(B) in f(m) + sum_k f_k'(B) (B_k - m_k), whose overestimate shrinks
/// quadratically with the box.
///
/// The enclosed function is the one the double code computes with its constants (2/3, sqrt 3 and
/// the joints' cos/sin of 120 deg rounded to doubles): a relative difference of about 1e-16 from
/// the exact formulas, far below any gap the certification reaches.

#include <algorithm>
#include <cmath>
#include <array>
#include <limits>
#include <tuple>
#include <type_traits>
#include <vector>

#include <Eigen/Core>
#include <Eigen/LU>

#include "tricept/autodiff/full_sensitivity_at_pose.hpp"
#include "tricept/autodiff/jet.hpp"
#include "tricept/autodiff/seed.hpp"
#include "tricept/certify/interval.hpp"
#include "tricept/certify/interval_jet2.hpp"
#include "tricept/uncertainty/propagation.hpp"
#include "tricept/uncertainty/propagation_factor.hpp"
#include "tricept/kinematics/inverse.hpp"
#include "tricept/kinematics/rods.hpp"
#include "tricept/model/error_model.hpp"
#include "tricept/model/geometry.hpp"
#include "tricept/uncertainty/full_sensitivity_explicit.hpp"
#include "tricept/uncertainty/sensitivity_paper.hpp"

namespace tricept {

// Mixed double / Jet<T, N> arithmetic for T an interval or an interval Jet (the second-order
// enclosures nest them), which the templated formulas use for their constants (Ceres defines it
// for Jet<double, N> only). Found by ADL through Interval.
template <class T, int N>
inline constexpr bool kIntervalJet = !std::is_same_v<T, double>;
// A double scales every part (not a product with a constant Jet, whose zero parts would be
// multiplied too: a third of the work at the second order).
template <class T, int N, std::enable_if_t<kIntervalJet<T, N>, int> = 0>
TRICEPT_INTERVAL_INLINE ceres::Jet<T, N> operator*(const ceres::Jet<T, N>& f, double s) {
  ceres::Jet<T, N> h;
  h.a = f.a * s;
  for (int k = 0; k < N; ++k) h.v[k] = f.v[k] * s;
  return h;
}
template <class T, int N, std::enable_if_t<kIntervalJet<T, N>, int> = 0>
TRICEPT_INTERVAL_INLINE ceres::Jet<T, N> operator*(double s, const ceres::Jet<T, N>& f) { return f * s; }
template <class T, int N, std::enable_if_t<kIntervalJet<T, N>, int> = 0>
TRICEPT_INTERVAL_INLINE ceres::Jet<T, N> operator/(const ceres::Jet<T, N>& f, double s) {
  ceres::Jet<T, N> h;
  h.a = f.a / s;
  for (int k = 0; k < N; ++k) h.v[k] = f.v[k] / s;
  return h;
}
template <class T, int N, std::enable_if_t<kIntervalJet<T, N>, int> = 0>
ceres::Jet<T, N> operator/(double s, const ceres::Jet<T, N>& f) { return constant<T>(s) / f; }
template <class T, int N, std::enable_if_t<kIntervalJet<T, N>, int> = 0>
ceres::Jet<T, N> operator+(double s, const ceres::Jet<T, N>& f) { return constant<T>(s) + f; }
template <class T, int N, std::enable_if_t<kIntervalJet<T, N>, int> = 0>
ceres::Jet<T, N> operator+(const ceres::Jet<T, N>& f, double s) { return f + constant<T>(s); }
template <class T, int N, std::enable_if_t<kIntervalJet<T, N>, int> = 0>
ceres::Jet<T, N> operator-(double s, const ceres::Jet<T, N>& f) { return constant<T>(s) - f; }
template <class T, int N, std::enable_if_t<kIntervalJet<T, N>, int> = 0>
ceres::Jet<T, N> operator-(const ceres::Jet<T, N>& f, double s) { return f - constant<T>(s); }

/// The scalars of the enclosures: first derivatives over intervals, and second derivatives.
using IntervalJet = ceres::Jet<Interval, 3>;

// The first-order interval Jet's arithmetic, written out and forced inline: it is the innermost
// scalar of the nested Jets, and Ceres' templates through Eigen's vector expressions were called
// out of line (three quarters of a certification's time). Non-templates, found by ADL through
// Interval, so they take precedence over Ceres' templates.
#define TRICEPT_JET_ARITHMETIC(J, S)                                                                          \
  TRICEPT_INTERVAL_INLINE J operator*(const J& f, const J& g) noexcept {                                       \
    J h;                                                                                                       \
    h.a = f.a * g.a;                                                                                           \
    for (int k = 0; k < 3; ++k) h.v[k] = f.a * g.v[k] + f.v[k] * g.a;                                          \
    return h;                                                                                                  \
  }                                                                                                            \
  TRICEPT_INTERVAL_INLINE J operator*(const J& f, const S& s) noexcept {                                       \
    J h;                                                                                                       \
    h.a = f.a * s;                                                                                             \
    for (int k = 0; k < 3; ++k) h.v[k] = f.v[k] * s;                                                           \
    return h;                                                                                                  \
  }                                                                                                            \
  TRICEPT_INTERVAL_INLINE J operator*(const S& s, const J& f) noexcept { return f * s; }                       \
  TRICEPT_INTERVAL_INLINE J operator+(const J& f, const J& g) noexcept {                                       \
    J h;                                                                                                       \
    h.a = f.a + g.a;                                                                                           \
    for (int k = 0; k < 3; ++k) h.v[k] = f.v[k] + g.v[k];                                                      \
    return h;                                                                                                  \
  }                                                                                                            \
  TRICEPT_INTERVAL_INLINE J operator-(const J& f, const J& g) noexcept {                                       \
    J h;                                                                                                       \
    h.a = f.a - g.a;                                                                                           \
    for (int k = 0; k < 3; ++k) h.v[k] = f.v[k] - g.v[k];                                                      \
    return h;                                                                                                  \
  }                                                                                                            \
  TRICEPT_INTERVAL_INLINE J operator-(const J& f) noexcept {                                                   \
    J h;                                                                                                       \
    h.a = -f.a;                                                                                                \
    for (int k = 0; k < 3; ++k) h.v[k] = -f.v[k];                                                              \
    return h;                                                                                                  \
  }

TRICEPT_JET_ARITHMETIC(IntervalJet, Interval)
#undef TRICEPT_JET_ARITHMETIC

/// Layout of the quantity vector: [0, 6) the elements of U_y in `kUyElements` order [mm^2];
/// [6, 9) the rod lengths A_0, A_1, A_-1 [mm]; 9, 10: det W_3x3, det F; [11, 15) the squares
/// w^2, v^2, h^2, d^2 of the inverse kinematics [mm^2] (a pose exists and is determined where
/// all four are positive).
inline constexpr int kCertifyUyOffset = 0;
inline constexpr int kCertifyRodOffset = 6;
inline constexpr int kCertifyDetW = 9;
inline constexpr int kCertifyDetF = 10;
inline constexpr int kCertifySquaresOffset = 11;
inline constexpr int kCertifyQuantityCount = 15;

template <class S>
using CertifyQuantities = std::array<S, kCertifyQuantityCount>;

/// The box's midpoint m as the box evaluation sees it: the sensitivities there (value and
/// gradient, `IntervalJet`, rounding enclosed: the full model's J f_m, the closed form's columns
/// of A) and the offsets delta = B - m. `enclose_with` evaluates the midpoint first, which fills
/// `Jf` (`through_midpoint`); the box's evaluation then intersects each sensitivity over the box
/// with its second-order Taylor form around m (`taylor_tightened`), before U_y is formed.
struct CertifyMidpoint {
  std::vector<Eigen::Matrix<IntervalJet, 3, 1>> Jf;
  std::array<Interval, 3> delta;
};

/// The intersection of two enclosures of one quantity; an unbounded or NaN one (a division by an
/// interval around zero) gives way to the other.
inline Interval intersect_valid(const Interval& a, const Interval& b) noexcept {
  const bool a_ok = a.valid(), b_ok = b.valid();
  return a_ok && b_ok ? intersect(a, b) : a_ok ? a : b_ok ? b : Interval::entire();
}

/// Taylor's theorem for x's gradient over a box: g_k(m) + H(B)_k delta, from the gradient at the
/// box's midpoint m (`at_m`) and x's Hessian enclosure over the box (`over`), delta = B - m.
inline Interval taylor_gradient(const IntervalJet2& over, const IntervalJet& at_m, const std::array<Interval, 3>& delta, int k) noexcept {
  Interval g = at_m.v[k];
  for (int l = 0; l < 3; ++l) g += over.hessian(k, l) * delta[static_cast<std::size_t>(l)];
  return g;
}

/// x over a box (value, gradient and Hessian enclosures, `IntervalJet2`) intersected with what
/// Taylor's theorem gives from its value and gradient at the midpoint, `at_m`, and x's own
/// Hessian enclosure H(B): x(Q) in x(m) + g(m) delta + 1/2 delta^T H(B) delta and g(Q) in g(m) +
/// H(B) delta. The natural extension's value and gradient lose every cancellation of their
/// terms (first order in the box); these forms only meet it through H(B), times delta^2 or delta.
/// (`enclose_with` applies the same forms to the quantities, with the mean-value form too; its
/// sum is associated as linear part plus remainder, this one term by term, and the certified
/// outputs are pinned to both roundings.)
inline IntervalJet2 taylor_tightened(const IntervalJet2& x, const IntervalJet& at_m, const std::array<Interval, 3>& delta) noexcept {
  IntervalJet2 out = x;
  Interval value = at_m.a;
  for (int k = 0; k < 3; ++k) {
    out.g[k] = intersect_valid(x.g[k], taylor_gradient(x, at_m, delta, k));
    value += at_m.v[k] * delta[k];
    value += Interval(0.5) * x.hessian(k, k) * Interval(0.0, (delta[k] * delta[k]).hi());
    for (int l = k + 1; l < 3; ++l) value += x.hessian(k, l) * (delta[k] * delta[l]);
  }
  out.a = intersect_valid(x.a, value);
  return out;
}

/// Sensitivity i of `count` through the midpoint: the midpoint's evaluation (`IntervalJet`)
/// keeps it, the box's (`IntervalJet2`) is tightened by it once the midpoint has all `count`
/// (a midpoint the IFT refused keeps none); other scalars, or no midpoint, leave it.
template <class S>
void through_midpoint(CertifyMidpoint* midpoint, std::size_t i, std::size_t count, Eigen::Matrix<S, 3, 1>& b) {
  if (midpoint == nullptr) return;
  if constexpr (std::is_same_v<S, IntervalJet>) {
    if (midpoint->Jf.size() != count) midpoint->Jf.resize(count);
    midpoint->Jf[i] = b;
  } else if constexpr (std::is_same_v<S, IntervalJet2>) {
    if (midpoint->Jf.size() == count)
      for (int k = 0; k < 3; ++k) b[k] = taylor_tightened(b[k], midpoint->Jf[i][k], midpoint->delta);
  }
}

/// The quantities at the end point Q [mm] of the paper's model (`design` with its joint angles
/// 0, +-120 deg) and input covariance U_x [mm^2]. No branches: valid where the premises hold.
template <class S>
CertifyQuantities<S> certify_quantities(const CircularDesign& design, const Geometry<S>& geometry,
                                        const Eigen::Matrix<double, 5, 5>& U_x, const Eigen::Matrix<S, 3, 1>& Q,
                                        CertifyMidpoint* midpoint = nullptr) noexcept {
  CertifyQuantities<S> out;
  const Eigen::Matrix<S, 3, 1> q = geometry.tool;
  const InverseSquares<S> sq = inverse_squares(q, Q);
  PoseTrig<S> t;
  S z;
  inverse_trig(q, Q, sq, t, z);
  const Eigen::Matrix<S, 3, 1> rods = rod_lengths(geometry, t, z);
  const Eigen::Matrix<S, 3, 3> W33 = paper_W3x3(design.base_radius, design.platform_radius, t, z);
  Eigen::Matrix<S, 3, 5> A = paper_sensitivity_matrix(design, t, z, rods, W33);
  if (midpoint != nullptr)
    for (int i = 0; i < 5; ++i) {
      Eigen::Matrix<S, 3, 1> a = A.col(i);
      through_midpoint(midpoint, static_cast<std::size_t>(i), 5, a);
      A.col(i) = a;
    }
  for (int e = 0; e < 6; ++e) {
    const auto [k, l] = kUyElements[static_cast<std::size_t>(e)];
    S u = S(0.0);
    for (int i = 0; i < 5; ++i)
      for (int j = 0; j < 5; ++j)
        if (U_x(i, j) != 0.0) u += A(k, i) * A(l, j) * U_x(i, j);
    out[static_cast<std::size_t>(kCertifyUyOffset + e)] = u;
  }
  for (int i = 0; i < 3; ++i) out[static_cast<std::size_t>(kCertifyRodOffset + i)] = rods[i];
  out[kCertifyDetW] = W33.determinant();
  out[kCertifyDetF] = paper_F(t).determinant();
  out[kCertifySquaresOffset + 0] = sq.w2;
  out[kCertifySquaresOffset + 1] = sq.v2;
  out[kCertifySquaresOffset + 2] = sq.h2;
  out[kCertifySquaresOffset + 3] = sq.d2;
  return out;
}

/// A full error model prepared for the certification: its nominal geometry, its number of
/// inputs, and its covariance as theta sees it, D U_x D^T = sum_m weight_m f_m f_m^T with f_m =
/// D F e_m for U_x = F diag(weight) F^T, the batch kernel's factor (`covariance_factor`: F = I and
/// the variances for a diagonal U_x, whose f_m are then D's columns exactly; else the pivoted
/// Cholesky factor of U_x's correlation matrix, weights 1), each f_m by its nonzeros and the zero
/// weights left out. U_y = sum_m weight_m (J f_m)(J f_m)^T: a sum of squares for the diagonal
/// elements (no cancellation of the termwise sum over U_x's signed entries), and 3 r products of
/// J instead of one a nonzero of U_x. For a dense U_x the function enclosed is the one with F F^T
/// in place of U_x, within `covariance_residual` (max |F F^T - U_x|_ij / (s_i s_j), s_i the
/// standard uncertainties: a few 1e-15, the factor's rounding and its stop at m eps) of the
/// config's, as the closed form's constants are within 1e-16 of theirs.
struct CertifyModel {
  Geometry<double> geometry;
  int inputs = 0;
  std::vector<std::vector<std::pair<int, double>>> directions;  ///< f_m: (parameter, value) nonzeros
  std::vector<double> weights;                                  ///< weight_m [unit^2 of the input]
  double covariance_residual = 0.0;
};

inline CertifyModel certify_model(const ErrorModel& m) {
  CertifyModel out;
  out.geometry = m.geometry;
  out.inputs = m.size();
  const int n = m.size();
  if (n == 0) return out;
  const Eigen::MatrixXd& U_x = m.U_x;
  bool diagonal = true;
  for (int j = 0; j < n && diagonal; ++j) diagonal = !m.correlated(j);
  Eigen::MatrixXd F = Eigen::MatrixXd::Identity(n, n);
  Eigen::VectorXd weight = U_x.diagonal();
  if (!diagonal) {
    F = detail::covariance_factor(U_x);
    weight = Eigen::VectorXd::Ones(F.cols());
    const Eigen::MatrixXd rebuilt = F * F.transpose();
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) {
        const double scale = std::sqrt(U_x(i, i) * U_x(j, j));
        const double d = std::abs(rebuilt(i, j) - U_x(i, j));
        if (d > 0.0) out.covariance_residual = std::max(out.covariance_residual, scale > 0.0 ? d / scale : d);
      }
  }
  const Eigen::MatrixXd f = m.directions() * F;
  for (int j = 0; j < f.cols(); ++j) {
    if (weight[j] == 0.0) continue;
    std::vector<std::pair<int, double>> nonzeros;
    for (int p = 0; p < kParameterCount; ++p)
      if (f(p, j) != 0.0) nonzeros.emplace_back(p, f(p, j));
    if (nonzeros.empty()) continue;
    out.directions.push_back(std::move(nonzeros));
    out.weights.push_back(weight[j]);
  }
  return out;
}

/// The quantities of a full error model at Q [mm]: U_y = sum_m weight_m (J_Q_theta f_m)(J_Q_theta
/// f_m)^T by the implicit function theorem (`explicit_sensitivity_parts` with the rotation's
/// identities, then `explicit_sensitivity_times` for each f_m, over scalar S), the rods, det
/// J_f_pose in the place of det W_3x3 (the IFT's only inverse), 1 in the place of det F, and the
/// squares. Where the IFT refuses the pose, U_y is unbounded (never a false enclosure).
template <class S>
CertifyQuantities<S> certify_quantities(const CertifyModel& model, const Geometry<S>& geometry,
                                        const Eigen::Matrix<S, 3, 1>& Q_fixed, CertifyMidpoint* midpoint = nullptr) {
  CertifyQuantities<S> out;
  const Eigen::Matrix<S, 3, 1> q = geometry.tool;
  const Eigen::Matrix<S, 3, 1> Q = Q_fixed - geometry.central_joint;
  const InverseSquares<S> sq = inverse_squares(q, Q);
  PoseTrig<S> t;
  S z;
  inverse_trig(q, Q, sq, t, z);
  const Eigen::Matrix<S, 3, 1> rods = rod_lengths(geometry, t, z);
  const Eigen::Matrix<S, 3, 1> commanded = has_rod_calibration(model.geometry) ? commanded_of_joint_lengths(geometry, rods) : rods;
  ExplicitSensitivityParts<S> parts;
  explicit_sensitivity_parts<true>(geometry, t, z, rods, commanded, parts);
  // The singularity test of the double routes (the Hadamard ratio of the value part, threshold 0).
  const Status status =
      jacobian_hadamard_ratio(parts.J_f_pose, singularity_lever(model.geometry, value_of(z))) > 0.0 ? Status::ok : Status::singular;
  for (int e = 0; e < 6; ++e) out[static_cast<std::size_t>(kCertifyUyOffset + e)] = S(0.0);
  if (status == Status::ok) {
    for (std::size_t m = 0; m < model.directions.size(); ++m) {
      Eigen::Matrix<S, 3, 1> b = explicit_sensitivity_times(parts, model.directions[m]);
      through_midpoint(midpoint, m, model.directions.size(), b);
      const double w = model.weights[m];
      for (int e = 0; e < 6; ++e) {
        const auto [k, l] = kUyElements[static_cast<std::size_t>(e)];
        const S product = b[k] * b[l];
        out[static_cast<std::size_t>(kCertifyUyOffset + e)] += product * w;
      }
    }
  } else if constexpr (!detail::over_doubles<S>) {
    for (int e = 0; e < 6; ++e) out[static_cast<std::size_t>(kCertifyUyOffset + e)] = S(Interval::entire());
  }
  for (int i = 0; i < 3; ++i) out[static_cast<std::size_t>(kCertifyRodOffset + i)] = rods[i];
  out[kCertifyDetW] = parts.J_f_pose.determinant();
  out[kCertifyDetF] = S(1.0);
  out[kCertifySquaresOffset + 0] = sq.w2;
  out[kCertifySquaresOffset + 1] = sq.v2;
  out[kCertifySquaresOffset + 2] = sq.h2;
  out[kCertifySquaresOffset + 3] = sq.d2;
  return out;
}

/// An axis-aligned box of end points [mm].
struct Box {
  Eigen::Vector3d lo, hi;
  Eigen::Vector3d mid() const noexcept { return 0.5 * lo + 0.5 * hi; }
  Eigen::Vector3d corner(const std::array<bool, 3>& upper) const noexcept {
    return Eigen::Vector3d(upper[0] ? hi[0] : lo[0], upper[1] ? hi[1] : lo[1], upper[2] ? hi[2] : lo[2]);
  }
};

/// The enclosure of every quantity over a box, and the midpoint signs of the gradients (which
/// corner of the box a quantity grows towards).
struct BoxEnclosure {
  CertifyQuantities<Interval> value;
  std::array<std::array<bool, 3>, kCertifyQuantityCount> grows_towards_upper{};
  /// The enclosure of every quantity's gradient over the box [unit/mm] (monotonicity tests, the
  /// matrix mean-value form of lambda_max).
  std::array<std::array<Interval, 3>, kCertifyQuantityCount> gradient;
  /// For the matrix forms of lambda_max: U_y and its gradient at the box's midpoint (thin
  /// intervals, rounding enclosed), the magnitude of the second-order remainder of each element,
  /// 1/2 sum_kl |d^2 U/dQ_k dQ_l| r_k r_l over the box [mm^2], and the half-widths r_k [mm];
  /// elements in `kUyElements` order.
  std::array<Interval, 6> U_mid;
  std::array<std::array<Interval, 3>, 6> dU_dQ_mid;
  std::array<double, 6> U_remainder{};
  Eigen::Vector3d half_width = Eigen::Vector3d::Zero();
};

/// Enclosures over `box` of the quantities `f` computes (a generic callable of a 3-vector of
/// `IntervalJet` or of `IntervalJet2` and the box's `CertifyMidpoint*`), the intersection of three forms around the box's
/// midpoint m, with r the half-widths and g, H the gradient and Hessian:
///   the natural interval extension f(B);
///   the mean-value form f(m) + g(B) [-r, r], g(B) itself by g(m) + H(B) [-r, r] where tighter;
///   the second-order Taylor form f(m) + g(m) [-r, r] + 1/2 [-r, r]^T H(B) [-r, r].
/// The natural extensions of the derivatives overestimate by the cancellation of their many terms
/// (the closed form's gradient enclosures are some hundred times their true variation, the
/// general route's more); the Taylor form only meets that in H(B), multiplied by r^2.
template <class Quantities>
BoxEnclosure enclose_with(const Quantities& f, const Box& box) {
  const Eigen::Vector3d m = box.mid();
  Eigen::Matrix<IntervalJet2, 3, 1> Qb;
  Eigen::Matrix<IntervalJet, 3, 1> Qm;
  for (int k = 0; k < 3; ++k) {
    Qb[k] = IntervalJet2::variable(Interval(box.lo[k], box.hi[k]), k);
    Qm[k] = seed<IntervalJet>(Interval(m[k]), k);
  }
  // The midpoint first: the callable keeps its sensitivities there for the box's evaluation.
  CertifyMidpoint midpoint;  // delta = [-r_k, r_k]
  for (int k = 0; k < 3; ++k) midpoint.delta[static_cast<std::size_t>(k)] = Interval(box.lo[k], box.hi[k]) - Interval(m[k]);
  const std::array<Interval, 3>& delta = midpoint.delta;
  const CertifyQuantities<IntervalJet> at_mid = f(Qm, &midpoint);
  const CertifyQuantities<IntervalJet2> over = f(Qb, &midpoint);
  BoxEnclosure out;
  out.half_width = 0.5 * (box.hi - box.lo);
  std::array<Interval, 3> delta2;  // [0, r_k^2]
  for (int k = 0; k < 3; ++k) delta2[k] = Interval(0.0, (delta[k] * delta[k]).hi());
  for (int q = 0; q < kCertifyQuantityCount; ++q) {
    const IntervalJet2& F = over[static_cast<std::size_t>(q)];
    const IntervalJet& fm = at_mid[static_cast<std::size_t>(q)];
    Interval mv = fm.a, taylor = fm.a, remainder(0.0);
    for (int k = 0; k < 3; ++k) {
      const Interval g = intersect_valid(F.g[k], taylor_gradient(F, fm, delta, k));
      mv += g * delta[k];
      taylor += fm.v[k] * delta[k];
      remainder += Interval(0.5) * F.hessian(k, k) * delta2[k];
      for (int l = k + 1; l < 3; ++l) remainder += F.hessian(k, l) * (delta[k] * delta[l]);
      out.grows_towards_upper[static_cast<std::size_t>(q)][static_cast<std::size_t>(k)] = fm.v[k].mid() > 0.0;
      out.gradient[static_cast<std::size_t>(q)][static_cast<std::size_t>(k)] = g;
    }
    taylor += remainder;
    // Each contains the quantity's range.
    out.value[static_cast<std::size_t>(q)] = intersect_valid(intersect_valid(F.a, mv), taylor);
    if (q >= kCertifyUyOffset && q < kCertifyUyOffset + 6) {
      const std::size_t e = static_cast<std::size_t>(q - kCertifyUyOffset);
      out.U_mid[e] = fm.a;
      for (int k = 0; k < 3; ++k) out.dU_dQ_mid[e][static_cast<std::size_t>(k)] = fm.v[k];
      out.U_remainder[e] = remainder.valid() ? std::max(Interval::up(remainder.hi()), Interval::up(-remainder.lo()))
                                             : std::numeric_limits<double>::infinity();
    }
  }
  return out;
}

/// `enclose_with` for the paper's model (the midpoint's A tightening the box's).
inline BoxEnclosure enclose(const CircularDesign& design, const Geometry<IntervalJet>& geometry_j,
                            const Geometry<IntervalJet2>& geometry_jj, const Eigen::Matrix<double, 5, 5>& U_x,
                            const Box& box) {
  return enclose_with(
      [&](const auto& Q, CertifyMidpoint* midpoint) {
        using S = typename std::decay_t<decltype(Q)>::Scalar;
        if constexpr (std::is_same_v<S, IntervalJet>) {
          return certify_quantities(design, geometry_j, U_x, Q, midpoint);
        } else {
          return certify_quantities(design, geometry_jj, U_x, Q, midpoint);
        }
      },
      box);
}

}  // namespace tricept
