#pragma once
/// \file
/// The certification's internals, for the branch and bound (`certify.txx`) and for tests of the
/// enclosures: a machine prepared for interval evaluation, the targets and their states. The
/// interval evaluation itself (`CertifyContext::at`, `over`) is defined in `certify.txx`.

#include <array>
#include <cmath>
#include <limits>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Eigenvalues>

#include "tricept/certify/certify.hpp"
#include "tricept/certify/enclosure.hpp"
#include "tricept/certify/interval.hpp"
#include "tricept/uncertainty/propagation.hpp"

namespace tricept {
namespace detail {

/// What a bound maximises over a box: an upper bound, and attained values at points.
struct BoundTarget {
  int quantity = 0;           ///< index in the quantity vector, or -1 for sqrt(lambda_max)
  bool maximum = true;
};

/// An upper bound of the largest absolute row sum of a symmetric matrix of non-negative
/// elements (its spectral norm's bound).
inline double row_sum_upper(const Eigen::Matrix3d& a) noexcept {
  double rho = 0.0;
  for (int k = 0; k < 3; ++k) rho = std::max(rho, (Interval(a(k, 0)) + Interval(a(k, 1)) + Interval(a(k, 2))).hi());
  return rho;
}

/// An upper bound of lambda_max over all U in the interval matrix (elements `u`, kUyElements
/// order): Weyl's inequality around the midpoint matrix C, lambda_max(U) <= lambda_max(C) + r
/// with r the largest row sum of the radii, and lambda_max(C) < t certified by the positive
/// definiteness of t I - C (its leading principal minors in interval arithmetic).
inline double lambda_max_upper(const std::array<Interval, 6>& u) noexcept {
  Eigen::Matrix3d C, radius;
  for (int e = 0; e < 6; ++e) {
    const auto [k, l] = kUyElements[static_cast<std::size_t>(e)];
    const Interval& x = u[static_cast<std::size_t>(e)];
    if (!x.valid()) return std::numeric_limits<double>::infinity();
    const double c = x.mid();
    C(k, l) = C(l, k) = c;
    radius(k, l) = radius(l, k) = x.radius_up();
  }
  const double r = row_sum_upper(radius);
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig;
  eig.computeDirect(C, Eigen::EigenvaluesOnly);
  const double scale = C.cwiseAbs().maxCoeff();
  double margin = 1e-13 * scale + std::numeric_limits<double>::denorm_min();
  for (int attempt = 0; attempt < 8; ++attempt, margin *= 16.0) {
    const Interval t(eig.eigenvalues()[2] + margin);
    const Interval a = t - Interval(C(0, 0)), b = t - Interval(C(1, 1)), c = t - Interval(C(2, 2));
    const Interval p = -Interval(C(0, 1)), q = -Interval(C(0, 2)), s = -Interval(C(1, 2));
    const Interval m1 = a;
    const Interval m2 = a * b - p * p;
    const Interval m3 = a * (b * c - s * s) - p * (p * c - s * q) + q * (p * s - b * q);
    if (m1.lo() > 0.0 && m2.lo() > 0.0 && m3.lo() > 0.0) return (t + Interval(r)).hi();
  }
  return std::numeric_limits<double>::infinity();
}

/// Upper bounds of lambda_max(U_y(Q)) over a box by matrix forms that keep the correlation of
/// the elements (Weyl's bound on the elements' enclosures loses it: its overestimate is first
/// order in the box's width). With every element of G_k in its enclosure over the box,
///   mean value:   U_y(Q) = U_y(m) + sum_k G_k (Q_k - m_k),
///   second order: U_y(Q) = U_y(m) + sum_k dU_y/dQ_k(m) (Q_k - m_k) + E, |E_ij| <= the remainder.
/// The first part is affine in Q, and lambda_max of an affine matrix function is convex, so its
/// maximum over the box is at one of the 8 corners (certified there by `lambda_max_upper`); the
/// rest is a symmetric matrix whose spectral norm is at most its largest absolute row sum
/// (mean value: sum_k rad(G_k) r_k).
inline double lambda_max_upper_matrix_forms(const BoxEnclosure& e) noexcept {
  const auto worst_corner = [&](const std::array<std::array<double, 3>, 6>& slope) {
    double worst = -std::numeric_limits<double>::infinity();
    for (int c = 0; c < 8; ++c) {
      std::array<Interval, 6> M;
      for (int el = 0; el < 6; ++el) {
        Interval x = e.U_mid[static_cast<std::size_t>(el)];
        for (int a = 0; a < 3; ++a) {
          const double d = (c >> a) & 1 ? e.half_width[a] : -e.half_width[a];
          x += Interval(slope[static_cast<std::size_t>(el)][static_cast<std::size_t>(a)]) * Interval(d);
        }
        M[static_cast<std::size_t>(el)] = x;
      }
      worst = std::max(worst, lambda_max_upper(M));
    }
    return worst;
  };
  // Midpoints of the slopes, and what they leave out: rad(G) r over the box for the mean value
  // form; the midpoint gradient's rounding plus the remainder for the second-order form.
  std::array<std::array<double, 3>, 6> slope_box{}, slope_mid{};
  Eigen::Matrix3d rest_box = Eigen::Matrix3d::Zero(), rest_mid = Eigen::Matrix3d::Zero();
  for (int el = 0; el < 6; ++el) {
    const auto [k, l] = kUyElements[static_cast<std::size_t>(el)];
    if (!e.U_mid[static_cast<std::size_t>(el)].valid()) return std::numeric_limits<double>::infinity();
    Interval sb(0.0), sm(e.U_remainder[static_cast<std::size_t>(el)]);
    for (int a = 0; a < 3; ++a) {
      const Interval& gb = e.gradient[static_cast<std::size_t>(kCertifyUyOffset + el)][static_cast<std::size_t>(a)];
      const Interval& gm = e.dU_dQ_mid[static_cast<std::size_t>(el)][static_cast<std::size_t>(a)];
      if (!gb.valid() || !gm.valid()) return std::numeric_limits<double>::infinity();
      slope_box[static_cast<std::size_t>(el)][static_cast<std::size_t>(a)] = gb.mid();
      slope_mid[static_cast<std::size_t>(el)][static_cast<std::size_t>(a)] = gm.mid();
      sb += Interval(gb.radius_up()) * Interval(e.half_width[a]);
      sm += Interval(gm.radius_up()) * Interval(e.half_width[a]);
    }
    rest_box(k, l) = rest_box(l, k) = sb.hi();
    rest_mid(k, l) = rest_mid(l, k) = sm.hi();
  }
  const double mean_value = (Interval(worst_corner(slope_box)) + Interval(row_sum_upper(rest_box))).hi();
  const double second_order = (Interval(worst_corner(slope_mid)) + Interval(row_sum_upper(rest_mid))).hi();
  return std::min(mean_value, second_order);
}

/// sqrt(lambda_max) at a point (floating point: the attained value).
inline double largest_uncertainty_at(const CertifyQuantities<double>& v) noexcept {
  Eigen::Matrix3d U;
  for (int e = 0; e < 6; ++e) {
    const auto [k, l] = kUyElements[static_cast<std::size_t>(e)];
    U(k, l) = U(l, k) = v[static_cast<std::size_t>(e)];
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig;
  eig.computeDirect(U, Eigen::EigenvaluesOnly);
  return std::sqrt(std::max(eig.eigenvalues()[2], 0.0));
}

/// Everything a bound needs about the machine, shared read-only by the tasks: the paper's model
/// (closed form) or a full error model (autodiff IFT).
struct CertifyContext {
  bool full = false;
  CircularDesign design;
  Eigen::Matrix<double, 5, 5> U_x = Eigen::Matrix<double, 5, 5>::Zero();
  CertifyModel model;
  Geometry<double> geometry_d;
  Geometry<IntervalJet> geometry_j;
  Geometry<IntervalJet2> geometry_jj;

  /// Sets the nominal geometry and its casts to the enclosures' scalars.
  void set_geometry(const Geometry<double>& g) {
    geometry_d = g;
    geometry_j = geometry_cast<IntervalJet>(g);
    geometry_jj = geometry_cast<IntervalJet2>(g);
  }

  /// The quantities at a point (floating point: attained values).
  TRICEPT_INLINE CertifyQuantities<double> at(const Eigen::Vector3d& Q) const;
  /// The enclosure of the quantities over a box.
  TRICEPT_INLINE BoxEnclosure over(const Box& box) const;
};

/// One bound being certified: its target, tolerance and progress.
struct TargetState {
  BoundTarget target;
  double tolerance = 0.0;  ///< absolute: options.tolerance times the range
  double attained = -std::numeric_limits<double>::infinity();  ///< of sign * f (lambda_max for -1)
  Eigen::Vector3d where = Eigen::Vector3d::Zero();
  double discarded = -std::numeric_limits<double>::infinity();  ///< largest upper bound given up
  long boxes = 0;  ///< boxes in which this bound was still open
  /// A limit of sign * f to decide as well (the stroke, for the rods): a box stays open while its
  /// upper bound exceeds the limit and no point has been found beyond it.
  double limit = std::numeric_limits<double>::infinity();
  bool open(double upper) const noexcept {
    return upper > attained + tolerance || (upper > limit && !(attained > limit));
  }
};

/// What one box contributes: its enclosure and the values at its midpoint and at corners.
struct BoxWork {
  Box box;
  BoxEnclosure enclosure;
  std::vector<std::pair<Eigen::Vector3d, CertifyQuantities<double>>> points;
  std::vector<double> upper;  ///< per target: `upper_bound` over the box
};

/// The upper bound of sign * f (of lambda_max for the -1 target) over a box.
inline double upper_bound(const BoundTarget& t, const BoxEnclosure& e) noexcept {
  if (t.quantity < 0)
    return std::min(lambda_max_upper({e.value[0], e.value[1], e.value[2], e.value[3], e.value[4], e.value[5]}),
                    lambda_max_upper_matrix_forms(e));
  const Interval& x = e.value[static_cast<std::size_t>(t.quantity)];
  return t.maximum ? x.hi() : -x.lo();
}

/// sign * f (lambda_max for the -1 target) at a point.
inline double point_value(const BoundTarget& t, const CertifyQuantities<double>& v) noexcept {
  if (t.quantity < 0) {
    const double l = largest_uncertainty_at(v);
    return l * l;
  }
  const double x = v[static_cast<std::size_t>(t.quantity)];
  return t.maximum ? x : -x;
}

}  // namespace detail
}  // namespace tricept
