#pragma once
/// \file
/// The one place where Jets are seeded and their derivatives read back (the pattern of Ceres'
/// `tiny_solver_autodiff_function.h`): every autodiff pass of tricept (the sensitivities, the
/// sweep's d/dz, the certification's gradient enclosures) goes through these helpers.

#include <Eigen/Core>

#include "tricept/autodiff/jet.hpp"

namespace tricept {

/// x as the independent variable k of the Jet type J: value x, derivative part e_k.
/// x may be of J's inner scalar (a double, an interval or a Jet itself, for nested Jets).
template <class J, class T>
J seed(const T& x, int k) {
  return J(x, k);
}

/// A Jet with one derivative slot from its value and its derivative [per unit of the variable].
template <class J, class T>
J jet_of(const T& value, const T& derivative) {
  J x(value);
  x.v[0] = derivative;
  return x;
}

/// The derivative parts of a vector of Jets as a Jacobian: row i holds df_i/d(variables
/// [first, first + Cols)).
template <int Cols, class T, int N, int Rows>
Eigen::Matrix<T, Rows, Cols> jacobian_of(const Eigen::Matrix<ceres::Jet<T, N>, Rows, 1>& f, int first = 0) {
  static_assert(Cols <= N, "more columns than derivative slots");
  Eigen::Matrix<T, Rows, Cols> J;
  for (int i = 0; i < Rows; ++i)
    for (int c = 0; c < Cols; ++c) J(i, c) = f[i].v[first + c];
  return J;
}

}  // namespace tricept
