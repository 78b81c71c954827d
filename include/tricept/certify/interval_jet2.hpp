#pragma once
/// \file
/// `IntervalJet2`: a second-order Taylor scalar in the three coordinates of an end point Q [mm],
/// over intervals. It carries a quantity's enclosure over a box, its gradient's (per mm) and its
/// Hessian's (per mm^2), the Hessian as its upper triangle only. The certification's enclosures
/// evaluate every quantity with it once per box (`enclose_with`, the mean-value and Taylor forms).
///
/// It replaces a Jet of interval Jets (`ceres::Jet<ceres::Jet<Interval, 3>, 3>`), which holds the
/// gradient twice and the Hessian's off-diagonal twice. Its product costs 28 interval products
/// instead of 49, and it has 10 intervals instead of 16. The rules are the nested Jet's,
/// with each symmetric pair computed once:
///   (fg)_k = f g_k + f_k g,  (fg)_kl = f g_kl + f_kl g + f_k g_l + f_l g_k,
///   q = f/g:   q_k = (f_k - q g_k)/g,  q_kl = (f_kl - q g_kl - q_k g_l - q_l g_k)/g,
///   s = sqrt u: s_k = u_k/(2s),  s_kl = (u_kl - 2 s_k s_l)/(2s).
/// Every operation is an interval evaluation of these rules, so each part encloses the exact
/// derivative of the computed function over the box (interval arithmetic's inclusion property).

#include <limits>

#include <Eigen/Core>

#include "tricept/certify/interval.hpp"
#include "tricept/support/scalar.hpp"

namespace tricept {

struct IntervalJet2 {
  /// The value [unit], the gradient d/dQ_k [unit/mm] and the Hessian d^2/dQ_k dQ_l [unit/mm^2]
  /// in the order (0,0) (0,1) (0,2) (1,1) (1,2) (2,2) (`hessian_index`).
  Interval a;
  Interval g[3];
  Interval h[6];

  IntervalJet2() = default;
  // From double and int as the templated formulas need (`S(0)`, `S(2.0)`): constants.
  explicit IntervalJet2(const Interval& x) noexcept : a(x) {}
  explicit IntervalJet2(double x) noexcept : a(x) {}
  explicit IntervalJet2(int x) noexcept : a(static_cast<double>(x)) {}

  /// The index in `h` of d^2/dQ_k dQ_l (either order).
  static constexpr int hessian_index(int k, int l) noexcept {
    constexpr int table[3][3] = {{0, 1, 2}, {1, 3, 4}, {2, 4, 5}};
    return table[k][l];
  }
  const Interval& hessian(int k, int l) const noexcept { return h[hessian_index(k, l)]; }

  /// Q_k over [lo, hi] as the independent variable k.
  static IntervalJet2 variable(const Interval& x, int k) noexcept {
    IntervalJet2 out(x);
    out.g[k] = Interval(1.0);
    return out;
  }

  TRICEPT_INTERVAL_INLINE IntervalJet2& operator+=(const IntervalJet2& f) noexcept {
    a = a + f.a;
    for (int k = 0; k < 3; ++k) g[k] = g[k] + f.g[k];
    for (int i = 0; i < 6; ++i) h[i] = h[i] + f.h[i];
    return *this;
  }
  TRICEPT_INTERVAL_INLINE IntervalJet2& operator-=(const IntervalJet2& f) noexcept {
    a = a - f.a;
    for (int k = 0; k < 3; ++k) g[k] = g[k] - f.g[k];
    for (int i = 0; i < 6; ++i) h[i] = h[i] - f.h[i];
    return *this;
  }
  IntervalJet2& operator*=(const IntervalJet2& f) noexcept;
  IntervalJet2& operator/=(const IntervalJet2& f) noexcept;
};

TRICEPT_INTERVAL_INLINE IntervalJet2 operator+(IntervalJet2 f, const IntervalJet2& g) noexcept { return f += g; }
TRICEPT_INTERVAL_INLINE IntervalJet2 operator-(IntervalJet2 f, const IntervalJet2& g) noexcept { return f -= g; }
TRICEPT_INTERVAL_INLINE IntervalJet2 operator+(const IntervalJet2& f) noexcept { return f; }
TRICEPT_INTERVAL_INLINE IntervalJet2 operator-(const IntervalJet2& f) noexcept {
  IntervalJet2 r;
  r.a = -f.a;
  for (int k = 0; k < 3; ++k) r.g[k] = -f.g[k];
  for (int i = 0; i < 6; ++i) r.h[i] = -f.h[i];
  return r;
}

TRICEPT_INTERVAL_INLINE IntervalJet2 operator*(const IntervalJet2& f, const IntervalJet2& g) noexcept {
  IntervalJet2 r;
  r.a = f.a * g.a;
  for (int k = 0; k < 3; ++k) r.g[k] = f.a * g.g[k] + f.g[k] * g.a;
  for (int k = 0; k < 3; ++k) {
    const int d = IntervalJet2::hessian_index(k, k);
    const Interval c = f.g[k] * g.g[k];
    r.h[d] = f.a * g.h[d] + f.h[d] * g.a + (c + c);
    for (int l = k + 1; l < 3; ++l) {
      const int i = IntervalJet2::hessian_index(k, l);
      r.h[i] = f.a * g.h[i] + f.h[i] * g.a + (f.g[k] * g.g[l] + f.g[l] * g.g[k]);
    }
  }
  return r;
}

/// Scaled by an interval or a double: every part once (not a product with a constant whose
/// zero parts would be multiplied too).
template <class S>
TRICEPT_INTERVAL_INLINE IntervalJet2 scaled(const IntervalJet2& f, const S& s) noexcept {
  IntervalJet2 r;
  r.a = f.a * s;
  for (int k = 0; k < 3; ++k) r.g[k] = f.g[k] * s;
  for (int i = 0; i < 6; ++i) r.h[i] = f.h[i] * s;
  return r;
}
TRICEPT_INTERVAL_INLINE IntervalJet2 operator*(const IntervalJet2& f, const Interval& s) noexcept { return scaled(f, s); }
TRICEPT_INTERVAL_INLINE IntervalJet2 operator*(const Interval& s, const IntervalJet2& f) noexcept { return scaled(f, s); }
TRICEPT_INTERVAL_INLINE IntervalJet2 operator*(const IntervalJet2& f, double s) noexcept { return scaled(f, s); }
TRICEPT_INTERVAL_INLINE IntervalJet2 operator*(double s, const IntervalJet2& f) noexcept { return scaled(f, s); }

/// f/g by the quotient rules above, with 1/g once.
inline IntervalJet2 operator/(const IntervalJet2& f, const IntervalJet2& g) noexcept {
  const Interval inv = Interval(1.0) / g.a;
  IntervalJet2 q;
  q.a = f.a * inv;
  for (int k = 0; k < 3; ++k) q.g[k] = (f.g[k] - q.a * g.g[k]) * inv;
  for (int k = 0; k < 3; ++k)
    for (int l = k; l < 3; ++l) {
      const int i = IntervalJet2::hessian_index(k, l);
      const Interval cross = k == l ? q.g[k] * g.g[k] + q.g[k] * g.g[k] : q.g[k] * g.g[l] + q.g[l] * g.g[k];
      q.h[i] = (f.h[i] - q.a * g.h[i] - cross) * inv;
    }
  return q;
}
/// s/g for a constant s: the quotient rules with f's derivatives zero.
inline IntervalJet2 operator/(const Interval& s, const IntervalJet2& g) noexcept {
  const Interval inv = Interval(1.0) / g.a;
  IntervalJet2 q;
  q.a = s * inv;
  for (int k = 0; k < 3; ++k) q.g[k] = -(q.a * g.g[k]) * inv;
  for (int k = 0; k < 3; ++k)
    for (int l = k; l < 3; ++l) {
      const int i = IntervalJet2::hessian_index(k, l);
      const Interval cross = k == l ? q.g[k] * g.g[k] + q.g[k] * g.g[k] : q.g[k] * g.g[l] + q.g[l] * g.g[k];
      q.h[i] = -(q.a * g.h[i] + cross) * inv;
    }
  return q;
}
inline IntervalJet2 operator/(double s, const IntervalJet2& g) noexcept { return Interval(s) / g; }
inline IntervalJet2 operator/(const IntervalJet2& f, const Interval& s) noexcept {
  IntervalJet2 r;
  r.a = f.a / s;
  for (int k = 0; k < 3; ++k) r.g[k] = f.g[k] / s;
  for (int i = 0; i < 6; ++i) r.h[i] = f.h[i] / s;
  return r;
}
inline IntervalJet2 operator/(const IntervalJet2& f, double s) noexcept { return f / Interval(s); }

inline IntervalJet2& IntervalJet2::operator*=(const IntervalJet2& f) noexcept { return *this = *this * f; }
inline IntervalJet2& IntervalJet2::operator/=(const IntervalJet2& f) noexcept { return *this = *this / f; }

// Constants on either side of a sum or difference (the value part only).
TRICEPT_INTERVAL_INLINE IntervalJet2 operator+(IntervalJet2 f, double s) noexcept {
  f.a = f.a + Interval(s);
  return f;
}
TRICEPT_INTERVAL_INLINE IntervalJet2 operator+(double s, const IntervalJet2& f) noexcept { return f + s; }
TRICEPT_INTERVAL_INLINE IntervalJet2 operator-(IntervalJet2 f, double s) noexcept {
  f.a = f.a - Interval(s);
  return f;
}
TRICEPT_INTERVAL_INLINE IntervalJet2 operator-(double s, const IntervalJet2& f) noexcept { return -f + s; }

/// sqrt by the rules above; where u's enclosure reaches below zero the value part is NaN-free
/// only as far as `sqrt(Interval)` makes it, and the derivative parts are unbounded there.
inline IntervalJet2 sqrt(const IntervalJet2& u) noexcept {
  IntervalJet2 s;
  s.a = sqrt(u.a);
  const Interval inv2s = Interval(0.5) / s.a;
  for (int k = 0; k < 3; ++k) s.g[k] = u.g[k] * inv2s;
  for (int k = 0; k < 3; ++k)
    for (int l = k; l < 3; ++l) {
      const int i = IntervalJet2::hessian_index(k, l);
      const Interval c = s.g[k] * s.g[l];
      s.h[i] = (u.h[i] - (c + c)) * inv2s;
    }
  return s;
}

// Branches decide on the value part's midpoint, as for Interval (Ceres jet.h: never on the
// derivatives).
inline bool operator<(const IntervalJet2& f, const IntervalJet2& g) noexcept { return f.a < g.a; }
inline bool operator>(const IntervalJet2& f, const IntervalJet2& g) noexcept { return f.a > g.a; }
inline bool operator<=(const IntervalJet2& f, const IntervalJet2& g) noexcept { return f.a <= g.a; }
inline bool operator>=(const IntervalJet2& f, const IntervalJet2& g) noexcept { return f.a >= g.a; }

template <>
struct ScalarTraits<IntervalJet2> {
  static double value(const IntervalJet2& x) noexcept { return value_of(x.a); }
  static IntervalJet2 constant(double x) noexcept { return IntervalJet2(x); }
};

}  // namespace tricept

namespace Eigen {
template <>
struct NumTraits<tricept::IntervalJet2> : GenericNumTraits<double> {
  using Real = tricept::IntervalJet2;
  using NonInteger = tricept::IntervalJet2;
  using Nested = tricept::IntervalJet2;
  using Literal = tricept::IntervalJet2;
  enum { IsComplex = 0, IsInteger = 0, IsSigned = 1, RequireInitialization = 1, ReadCost = 20, AddCost = 60, MulCost = 300 };
  static tricept::IntervalJet2 epsilon() { return tricept::IntervalJet2(std::numeric_limits<double>::epsilon()); }
  static tricept::IntervalJet2 dummy_precision() { return tricept::IntervalJet2(1e-12); }
  static tricept::IntervalJet2 highest() { return tricept::IntervalJet2(std::numeric_limits<double>::max()); }
  static tricept::IntervalJet2 lowest() { return tricept::IntervalJet2(std::numeric_limits<double>::lowest()); }
  static int digits10() { return 15; }
};
}  // namespace Eigen
