#pragma once
/// \file
/// Enclosures over a box of end points Q of everything the certification bounds: the premises of
/// the inverse kinematics, the rod lengths, det W_3x3 and det F, and U_y = A U_x A^T for the
/// paper's model (eq. 20) or for a full error model (the autodiff IFT, with nested Jets). One templated evaluation serves three scalars: double (values at a
/// point), `Interval` (a point with its rounding enclosed) and `ceres::Jet<Interval, 3>` (the
/// natural interval extension and the gradient enclosure over the box), which together give the
/// mean-value form f(B) in f(m) + sum_k f_k'(B) (B_k - m_k), whose overestimate shrinks
/// quadratically with the box.
///
/// The enclosed function is the one the double code computes with its constants (2/3, sqrt 3 and
/// the joints' cos/sin of 120 deg rounded to doubles): a relative difference of about 1e-16 from
/// the exact formulas, far below any gap the certification reaches.

#include <array>
#include <tuple>
#include <type_traits>
#include <vector>

#include <Eigen/Core>
#include <Eigen/LU>

#include "tricept/autodiff/full_sensitivity_at_pose.hpp"
#include "tricept/autodiff/jet.hpp"
#include "tricept/autodiff/seed.hpp"
#include "tricept/certify/interval.hpp"
#include "tricept/uncertainty/propagation.hpp"
#include "tricept/kinematics/inverse.hpp"
#include "tricept/kinematics/rods.hpp"
#include "tricept/model/error_model.hpp"
#include "tricept/model/geometry.hpp"
#include "tricept/uncertainty/sensitivity_paper.hpp"

namespace tricept {

// Mixed double / Jet<Interval, N> arithmetic, which the templated formulas use for their
// constants (Ceres defines it for Jet<T, N> with T only). Found by ADL through Interval.
template <int N>
ceres::Jet<Interval, N> operator*(double s, const ceres::Jet<Interval, N>& f) { return Interval(s) * f; }
template <int N>
ceres::Jet<Interval, N> operator*(const ceres::Jet<Interval, N>& f, double s) { return f * Interval(s); }
template <int N>
ceres::Jet<Interval, N> operator/(const ceres::Jet<Interval, N>& f, double s) { return f / Interval(s); }
template <int N>
ceres::Jet<Interval, N> operator/(double s, const ceres::Jet<Interval, N>& f) { return Interval(s) / f; }
template <int N>
ceres::Jet<Interval, N> operator+(double s, const ceres::Jet<Interval, N>& f) { return Interval(s) + f; }
template <int N>
ceres::Jet<Interval, N> operator+(const ceres::Jet<Interval, N>& f, double s) { return f + Interval(s); }
template <int N>
ceres::Jet<Interval, N> operator-(double s, const ceres::Jet<Interval, N>& f) { return Interval(s) - f; }
template <int N>
ceres::Jet<Interval, N> operator-(const ceres::Jet<Interval, N>& f, double s) { return f - Interval(s); }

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

/// The quantities at the end point Q [mm] of the paper's model (`design` with its joint angles
/// 0, +-120 deg) and input covariance U_x [mm^2]. No branches: valid where the premises hold.
template <class S>
CertifyQuantities<S> certify_quantities(const CircularDesign& design, const Geometry<S>& geometry,
                                        const Eigen::Matrix<double, 5, 5>& U_x, const Eigen::Matrix<S, 3, 1>& Q) noexcept {
  CertifyQuantities<S> out;
  const Eigen::Matrix<S, 3, 1> q = geometry.tool;
  const InverseSquares<S> sq = inverse_squares(q, Q);
  PoseTrig<S> t;
  S z;
  inverse_trig(q, Q, sq, t, z);
  const Eigen::Matrix<S, 3, 1> rods = rod_lengths(geometry, t, z);
  const Eigen::Matrix<S, 3, 3> W33 = paper_W3x3(design.base_radius, design.platform_radius, t, z);
  const Eigen::Matrix<S, 3, 5> A = paper_sensitivity_matrix(design, t, z, rods, W33);
  for (int e = 0; e < 6; ++e) {
    const auto [k, l] = kUyElements[static_cast<std::size_t>(e)];
    S u = S(0.0);
    for (int i = 0; i < 5; ++i)
      for (int j = 0; j < 5; ++j)
        if (U_x(i, j) != 0.0) u += S(U_x(i, j)) * A(k, i) * A(l, j);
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
/// inputs and its nonzeros (`nonzeros_of`, the sweep's indexing).
struct CertifyModel {
  Geometry<double> geometry;
  int inputs = 0;
  ModelNonzeros nonzeros;
};

inline CertifyModel certify_model(const ErrorModel& m) { return {m.geometry, m.size(), nonzeros_of(m)}; }

/// The quantities of a full error model at Q [mm]: U_y = J_Q_theta D U_x D^T J_Q_theta^T by the
/// autodiff IFT (`full_sensitivity_at_pose` with the pose's trig of scalar S), the rods, det
/// J_f_pose in the place of det W_3x3 (the IFT's only inverse), 1 in the place of det F, and the
/// squares. Where the IFT refuses the pose, U_y is unbounded (never a false enclosure).
template <class S>
CertifyQuantities<S> certify_quantities(const CertifyModel& model, const Geometry<S>& geometry,
                                        const Eigen::Matrix<S, 3, 1>& Q_fixed) {
  CertifyQuantities<S> out;
  const Eigen::Matrix<S, 3, 1> q = geometry.tool;
  const Eigen::Matrix<S, 3, 1> Q = Q_fixed - geometry.central_joint;
  const InverseSquares<S> sq = inverse_squares(q, Q);
  PoseTrig<S> t;
  S z;
  inverse_trig(q, Q, sq, t, z);
  const Eigen::Matrix<S, 3, 1> rods = rod_lengths(geometry, t, z);
  Eigen::Matrix<S, 3, kParameterCount> J;
  Eigen::Matrix<S, 3, 3> J_f_pose;
  const Status status = full_sensitivity_at_pose<S, S>(model.geometry, t, z, rods, J, 0.0, &J_f_pose);
  std::vector<S> A(static_cast<std::size_t>(3 * model.inputs), S(0.0));
  for (const auto& [p, j, d] : model.nonzeros.direction)
    for (int k = 0; k < 3; ++k) A[static_cast<std::size_t>(3 * j + k)] += J(k, p) * S(d);
  for (int e = 0; e < 6; ++e) {
    const auto [k, l] = kUyElements[static_cast<std::size_t>(e)];
    S u = S(0.0);
    for (const auto& [i, j, w] : model.nonzeros.covariance) {
      const S& ki = A[static_cast<std::size_t>(3 * i + k)];
      const S& li = A[static_cast<std::size_t>(3 * i + l)];
      const S& kj = A[static_cast<std::size_t>(3 * j + k)];
      const S& lj = A[static_cast<std::size_t>(3 * j + l)];
      u += i == j ? S(w) * ki * li : S(w) * (ki * lj + kj * li);
    }
    out[static_cast<std::size_t>(kCertifyUyOffset + e)] = u;
  }
  if (status != Status::ok) {
    if constexpr (!std::is_same_v<S, double>) {
      for (int e = 0; e < 6; ++e) out[static_cast<std::size_t>(kCertifyUyOffset + e)] = S(Interval::entire());
    }
  }
  for (int i = 0; i < 3; ++i) out[static_cast<std::size_t>(kCertifyRodOffset + i)] = rods[i];
  out[kCertifyDetW] = J_f_pose.determinant();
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
};

/// Enclosures over `box` of the quantities `f` computes (a generic callable of a 3-vector of
/// `Interval` or of `ceres::Jet<Interval, 3>`): the intersection of the natural interval
/// extension (the Jet's value) and the mean-value form around the box's midpoint.
template <class Quantities>
BoxEnclosure enclose_with(const Quantities& f, const Box& box) {
  using J = ceres::Jet<Interval, 3>;
  const Eigen::Vector3d m = box.mid();
  Eigen::Matrix<J, 3, 1> Qj;
  Eigen::Matrix<Interval, 3, 1> Qm;
  for (int k = 0; k < 3; ++k) {
    Qj[k] = seed<J>(Interval(box.lo[k], box.hi[k]), k);
    Qm[k] = Interval(m[k]);
  }
  const CertifyQuantities<J> over = f(Qj);
  const CertifyQuantities<Interval> at_mid = f(Qm);
  BoxEnclosure out;
  for (int q = 0; q < kCertifyQuantityCount; ++q) {
    const J& g = over[static_cast<std::size_t>(q)];
    Interval mv = at_mid[static_cast<std::size_t>(q)];
    for (int k = 0; k < 3; ++k) {
      mv += g.v[k] * (Interval(box.lo[k], box.hi[k]) - Interval(m[k]));
      out.grows_towards_upper[static_cast<std::size_t>(q)][static_cast<std::size_t>(k)] = g.v[k].mid() > 0.0;
    }
    // Both contain the quantity's range; an unbounded or NaN one (a division by an interval
    // around zero) gives way to the other.
    const bool a_ok = g.a.valid(), mv_ok = mv.valid();
    out.value[static_cast<std::size_t>(q)] = a_ok && mv_ok ? intersect(g.a, mv) : a_ok ? g.a : mv_ok ? mv : Interval::entire();
  }
  return out;
}

/// `enclose_with` for the paper's model.
inline BoxEnclosure enclose(const CircularDesign& design, const Geometry<Interval>& geometry_i,
                            const Geometry<ceres::Jet<Interval, 3>>& geometry_j, const Eigen::Matrix<double, 5, 5>& U_x,
                            const Box& box) {
  return enclose_with(
      [&](const auto& Q) {
        using S = typename std::decay_t<decltype(Q)>::Scalar;
        if constexpr (std::is_same_v<S, Interval>) {
          return certify_quantities(design, geometry_i, U_x, Q);
        } else {
          return certify_quantities(design, geometry_j, U_x, Q);
        }
      },
      box);
}

}  // namespace tricept
