#pragma once
/// \file
/// The one place where Ceres enters: `ceres::Jet` and its scalar traits. Include this only in
/// translation units that differentiate; the kinematics headers do not need it.

#include <ceres/jet.h>

#include "tricept/support/scalar.hpp"

namespace tricept {

/// The value part of a Jet, for branches (Ceres jet.h: decide on `a`, never on the derivatives).
template <class T, int N>
struct ScalarTraits<ceres::Jet<T, N>> {
  static double value(const ceres::Jet<T, N>& x) noexcept { return value_of(x.a); }
  static ceres::Jet<T, N> constant(double x) noexcept { return ceres::Jet<T, N>(tricept::constant<T>(x)); }
};

}  // namespace tricept
