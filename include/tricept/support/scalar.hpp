#pragma once
/// \file
/// Scalar traits: the value part of a scalar (double, or the `a` of a `ceres::Jet`).
/// Every branch in the templated kinematics is decided on this value, as Ceres `jet.h` asks.

namespace tricept {

/// Extracts the plain value of a scalar. Specialised for `ceres::Jet` in `tricept/autodiff/jet.hpp`.
template <class Scalar>
struct ScalarTraits {
  static double value(const Scalar& x) noexcept { return static_cast<double>(x); }
  static Scalar constant(double x) noexcept { return Scalar(x); }
};

/// The value part of `x` as a double.
template <class Scalar>
inline double value_of(const Scalar& x) noexcept {
  return ScalarTraits<Scalar>::value(x);
}

/// The constant x as a `Scalar` (zero derivative parts); unlike `Scalar(x)` it also builds
/// nested Jets, whose constructor takes the inner scalar only.
template <class Scalar>
inline Scalar constant(double x) noexcept {
  return ScalarTraits<Scalar>::constant(x);
}

/// True when the value part of `x` is a finite number.
template <class Scalar>
inline bool is_finite(const Scalar& x) noexcept {
  const double v = value_of(x);
  return v - v == 0.0;  // false for inf and NaN, without <cmath> fast-math surprises
}

}  // namespace tricept

namespace tricept {

/// `condition ? a : b`, the one way a kernel that also runs on SIMD batches picks per lane
/// (overloaded for batches and their masks in `tricept/support/simd.hpp`).
inline double where(bool condition, double a, double b) noexcept { return condition ? a : b; }

}  // namespace tricept
