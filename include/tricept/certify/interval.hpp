#pragma once
/// \file
/// A closed interval [lo, hi] of doubles with outward rounding, for certified enclosures.
/// Every operation computes its end points in round-to-nearest (the default mode, so no rounding
/// mode switches and no -frounding-math) and then moves each at least one ulp outwards
/// (`Interval::down`, `Interval::up`). IEEE 754 rounds +, -, *, / and sqrt correctly (error at most half an ulp),
/// so the result contains the exact result of the operation on every pair of points of the
/// operands: the inclusion property, the soundness Boost.Interval gets from directed rounding,
/// at the cost of one extra ulp per operation.
///
/// Not an ordered field: the comparison operators compare midpoints, which is what Ceres' Jet
/// and Eigen need for pivoting-free 3x3 algebra; certified decisions use `lo` and `hi`.

#include <algorithm>
#include <cmath>
#include <limits>
#include <ostream>

#include <Eigen/Core>

#include "tricept/support/scalar.hpp"

/// Interval arithmetic sits at the bottom of nested Jets, where GCC stops inlining it (a call per
/// operation was 80 % of a full model's certification): forced inline.
#if defined(__GNUC__)
#define TRICEPT_INTERVAL_INLINE inline __attribute__((always_inline))
#else
#define TRICEPT_INTERVAL_INLINE inline
#endif

namespace tricept {

class Interval {
 public:
  Interval() noexcept = default;
  /// The degenerate interval [x, x] (x itself is exact: it is already a double).
  Interval(double x) noexcept : lo_(x), hi_(x) {}  // NOLINT: implicit, as a scalar type needs
  Interval(double lo, double hi) noexcept : lo_(lo), hi_(hi) {}

  double lo() const noexcept { return lo_; }
  double hi() const noexcept { return hi_; }
  double mid() const noexcept { return 0.5 * lo_ + 0.5 * hi_; }
  double width() const noexcept { return hi_ - lo_; }
  /// An upper bound of the distance from mid() to either end point.
  double radius_up() const noexcept {
    const double c = mid();
    return up(std::max(up(hi_ - c), up(c - lo_)));
  }
  /// True when x in [lo, hi].
  bool contains(double x) const noexcept { return lo_ <= x && x <= hi_; }
  bool contains_zero() const noexcept { return lo_ <= 0.0 && 0.0 <= hi_; }
  /// True for finite end points with lo <= hi.
  bool valid() const noexcept { return std::isfinite(lo_) && std::isfinite(hi_) && lo_ <= hi_; }

  /// The absolute floor of every outward step, 2^-900 (about 1.2e-271): a normal number, so
  /// that no operation of the rounding has a subnormal operand or result. With the smallest
  /// subnormal, 2^-1074, there, every step added a subnormal, and a zero end point became one:
  /// Intel cores take a microcode assist for each such operation, which made the full model's
  /// certification seven times slower than with subnormals flushed (measured, docs/methods.md).
  /// For |x| above 2^-795 the floor is below half an ulp of |x| 2^-52 and vanishes in the sum, so
  /// those steps are the same doubles as before; below, an end point moves by up to 2^-900 more.
  static constexpr double kStepFloor = 0x1p-900;
  /// One ulp down and up: the outward rounding of every operation.
  /// A double below x by at least one ulp (at most about two for |x| above 2^-795):
  /// x - (|x| 2^-52 + 2^-900). |x| 2^-52 is at least ulp(x) for a normal x and exact, 2^-900
  /// is at least the ulp of any smaller x; rounding to nearest is monotonic and x - ulp(x) is a
  /// double, so the result is at most the predecessor of x. Three flops and no branch, instead
  /// of a std::nextafter call.
  static TRICEPT_INTERVAL_INLINE double down(double x) noexcept { return x - (std::abs(x) * 0x1p-52 + kStepFloor); }
  /// A double above x by at least one ulp (at most about two for |x| above 2^-795).
  static TRICEPT_INTERVAL_INLINE double up(double x) noexcept { return x + (std::abs(x) * 0x1p-52 + kStepFloor); }
  /// [down(lo), up(hi)]: an interval whose end points were rounded to nearest.
  static TRICEPT_INTERVAL_INLINE Interval outward(double lo, double hi) noexcept { return Interval(down(lo), up(hi)); }

  TRICEPT_INTERVAL_INLINE Interval& operator+=(const Interval& b) noexcept { return *this = *this + b; }
  TRICEPT_INTERVAL_INLINE Interval& operator-=(const Interval& b) noexcept { return *this = *this - b; }
  TRICEPT_INTERVAL_INLINE Interval& operator*=(const Interval& b) noexcept { return *this = *this * b; }
  Interval& operator/=(const Interval& b) noexcept { return *this = *this / b; }

  friend Interval operator+(const Interval& a) noexcept { return a; }
  friend TRICEPT_INTERVAL_INLINE Interval operator-(const Interval& a) noexcept { return Interval(-a.hi_, -a.lo_); }  // exact
  friend TRICEPT_INTERVAL_INLINE Interval operator+(const Interval& a, const Interval& b) noexcept {
    return outward(a.lo_ + b.lo_, a.hi_ + b.hi_);
  }
  friend TRICEPT_INTERVAL_INLINE Interval operator-(const Interval& a, const Interval& b) noexcept {
    return outward(a.lo_ - b.hi_, a.hi_ - b.lo_);
  }
  friend TRICEPT_INTERVAL_INLINE Interval operator*(const Interval& a, const Interval& b) noexcept {
    // An unbounded or NaN operand (from a division by an interval around 0) gives the whole
    // line; the finite products below are then never NaN.
    const double g = a.lo_ + a.hi_ + b.lo_ + b.hi_;
    if (!(g - g == 0.0)) return entire();
    const double p0 = a.lo_ * b.lo_, p1 = a.lo_ * b.hi_, p2 = a.hi_ * b.lo_, p3 = a.hi_ * b.hi_;
    return outward(std::min(std::min(p0, p1), std::min(p2, p3)), std::max(std::max(p0, p1), std::max(p2, p3)));
  }
  /// By a double: two products instead of four.
  friend TRICEPT_INTERVAL_INLINE Interval operator*(const Interval& a, double s) noexcept {
    const double g = a.lo_ + a.hi_ + s;
    if (!(g - g == 0.0)) return entire();
    const double p = a.lo_ * s, q = a.hi_ * s;
    return outward(std::min(p, q), std::max(p, q));
  }
  friend TRICEPT_INTERVAL_INLINE Interval operator*(double s, const Interval& a) noexcept { return a * s; }
  friend TRICEPT_INTERVAL_INLINE Interval operator/(const Interval& a, const Interval& b) noexcept {
    const double g = a.lo_ + a.hi_ + b.lo_ + b.hi_;
    if (!(g - g == 0.0) || b.contains_zero()) return entire();
    const double p0 = a.lo_ / b.lo_, p1 = a.lo_ / b.hi_, p2 = a.hi_ / b.lo_, p3 = a.hi_ / b.hi_;
    return outward(std::min(std::min(p0, p1), std::min(p2, p3)), std::max(std::max(p0, p1), std::max(p2, p3)));
  }
  /// sqrt over the part of `a` where it is real ([0, hi]); the caller certifies lo >= 0 where
  /// that matters (the premises of the inverse kinematics).
  friend Interval sqrt(const Interval& a) noexcept {
    if (a.hi_ < 0.0) return Interval(std::numeric_limits<double>::quiet_NaN());
    const double l = a.lo_ > 0.0 ? down(std::sqrt(a.lo_)) : 0.0;
    return Interval(std::max(l, 0.0), up(std::sqrt(a.hi_)));
  }
  friend Interval abs(const Interval& a) noexcept {
    if (a.lo_ >= 0.0) return a;
    if (a.hi_ <= 0.0) return -a;
    return Interval(0.0, std::max(-a.lo_, a.hi_));
  }
  /// The interval hull.
  friend Interval hull(const Interval& a, const Interval& b) noexcept {
    return Interval(std::min(a.lo_, b.lo_), std::max(a.hi_, b.hi_));
  }
  /// The intersection (both must contain the same quantity, so it is not empty).
  friend Interval intersect(const Interval& a, const Interval& b) noexcept {
    return Interval(std::max(a.lo_, b.lo_), std::min(a.hi_, b.hi_));
  }

  // Midpoint comparisons, for code that orders scalars (not used for certified decisions).
  friend bool operator<(const Interval& a, const Interval& b) noexcept { return a.mid() < b.mid(); }
  friend bool operator>(const Interval& a, const Interval& b) noexcept { return a.mid() > b.mid(); }
  friend bool operator<=(const Interval& a, const Interval& b) noexcept { return a.mid() <= b.mid(); }
  friend bool operator>=(const Interval& a, const Interval& b) noexcept { return a.mid() >= b.mid(); }
  friend bool operator==(const Interval& a, const Interval& b) noexcept { return a.lo_ == b.lo_ && a.hi_ == b.hi_; }
  friend bool operator!=(const Interval& a, const Interval& b) noexcept { return !(a == b); }

  friend std::ostream& operator<<(std::ostream& os, const Interval& a) { return os << '[' << a.lo_ << ", " << a.hi_ << ']'; }

  static Interval entire() noexcept {
    return Interval(-std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity());
  }

 private:
  double lo_ = 0.0, hi_ = 0.0;
};

/// The midpoint is an Interval's value part: the branches of the templated code follow it.
template <>
struct ScalarTraits<Interval> {
  static double value(const Interval& x) noexcept { return x.mid(); }
  static Interval constant(double x) noexcept { return Interval(x); }
};

}  // namespace tricept

namespace Eigen {
template <>
struct NumTraits<tricept::Interval> : GenericNumTraits<double> {
  using Real = tricept::Interval;
  using NonInteger = tricept::Interval;
  using Nested = tricept::Interval;
  using Literal = tricept::Interval;
  enum { IsComplex = 0, IsInteger = 0, IsSigned = 1, RequireInitialization = 1, ReadCost = 2, AddCost = 6, MulCost = 12 };
  static tricept::Interval epsilon() { return tricept::Interval(std::numeric_limits<double>::epsilon()); }
  static tricept::Interval dummy_precision() { return tricept::Interval(1e-12); }
  static tricept::Interval highest() { return tricept::Interval(std::numeric_limits<double>::max()); }
  static tricept::Interval lowest() { return tricept::Interval(std::numeric_limits<double>::lowest()); }
  static int digits10() { return 15; }
};

template <typename BinaryOp>
struct ScalarBinaryOpTraits<tricept::Interval, double, BinaryOp> {
  using ReturnType = tricept::Interval;
};
template <typename BinaryOp>
struct ScalarBinaryOpTraits<double, tricept::Interval, BinaryOp> {
  using ReturnType = tricept::Interval;
};
}  // namespace Eigen
