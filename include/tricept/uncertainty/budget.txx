#pragma once
/// \file
/// The budget's terms for correlated inputs (budget.hpp's `budget_directions`,
/// `budget_direction_contributions`): included by budget.hpp in header-only mode, compiled once
/// by src/lib/budget.cpp in compiled mode.

#include <algorithm>
#include <cmath>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Eigenvalues>

#include "tricept/uncertainty/budget.hpp"

namespace tricept {

/// The directions of U_x (n x n): the uncorrelated inputs in order, then each group's principal
/// directions, largest eigenvalue first (those below 1e-12 of the group's trace dropped: they
/// carry no variance). An input of zero variance stands alone.
TRICEPT_INLINE std::vector<BudgetDirection> budget_directions(const Eigen::MatrixXd& U_x) {
  const Eigen::Index n = U_x.rows();
  std::vector<int> group(static_cast<std::size_t>(n));
  for (Eigen::Index i = 0; i < n; ++i) group[static_cast<std::size_t>(i)] = static_cast<int>(i);
  const auto root = [&](int i) {
    while (group[static_cast<std::size_t>(i)] != i) i = group[static_cast<std::size_t>(i)] = group[static_cast<std::size_t>(group[static_cast<std::size_t>(i)])];
    return i;
  };
  const auto u = [&](Eigen::Index i) { return std::sqrt(std::max(U_x(i, i), 0.0)); };
  for (Eigen::Index i = 0; i < n; ++i)
    for (Eigen::Index j = i + 1; j < n; ++j)
      if (U_x(i, j) != 0.0 && u(i) > 0.0 && u(j) > 0.0) group[static_cast<std::size_t>(root(static_cast<int>(j)))] = root(static_cast<int>(i));
  std::vector<BudgetDirection> alone, grouped;
  std::vector<bool> done(static_cast<std::size_t>(n), false);
  for (Eigen::Index i = 0; i < n; ++i) {
    if (done[static_cast<std::size_t>(i)]) continue;
    std::vector<int> members;
    for (Eigen::Index j = i; j < n; ++j)
      if (root(static_cast<int>(j)) == root(static_cast<int>(i))) members.push_back(static_cast<int>(j));
    for (int j : members) done[static_cast<std::size_t>(j)] = true;
    if (members.size() == 1) {
      alone.push_back({members, Eigen::VectorXd::Ones(1), 1.0});
      continue;
    }
    const Eigen::Index g = static_cast<Eigen::Index>(members.size());
    // A row-major matrix: an eigensolver instantiation of its own, so that every front (the
    // command line, the Python module) runs this one's code and prints the same bits (a shared
    // SelfAdjointEigenSolver<MatrixXd> is whichever translation unit's copy the linker keeps).
    using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
    RowMatrix R(g, g);
    for (Eigen::Index a = 0; a < g; ++a)
      for (Eigen::Index b = 0; b < g; ++b) R(a, b) = U_x(members[static_cast<std::size_t>(a)], members[static_cast<std::size_t>(b)]) /
                                                       (u(members[static_cast<std::size_t>(a)]) * u(members[static_cast<std::size_t>(b)]));
    const Eigen::SelfAdjointEigenSolver<RowMatrix> es(RowMatrix(0.5 * (R + R.transpose())));
    // Equal eigenvalues (three lead errors equally correlated: 0.5 twice) span a subspace in
    // which any basis is the solver's; the canonical one is the inputs' unit vectors projected
    // into it, in input order, orthonormalised (the same on any compiler).
    RowMatrix W = es.eigenvectors();
    const Eigen::VectorXd& ev = es.eigenvalues();
    for (Eigen::Index hi = g - 1; hi >= 0;) {
      Eigen::Index lo = hi;
      while (lo > 0 && std::abs(ev[lo - 1] - ev[hi]) <= 1e-9 * std::max(1.0, std::abs(ev[g - 1]))) --lo;
      const Eigen::Index c = hi - lo + 1;
      if (c > 1) {
        const RowMatrix V = W.middleCols(lo, c);
        const RowMatrix P = V * V.transpose();
        Eigen::Index got = 0;
        for (Eigen::Index j = 0; j < g && got < c; ++j) {
          Eigen::VectorXd v = P.col(j);
          for (Eigen::Index q = 0; q < got; ++q) v -= W.col(hi - q).dot(v) * W.col(hi - q);
          if (v.norm() > 1e-6) W.col(hi - got++) = v.normalized();  // listed first to last: hi down to lo
        }
      }
      hi = lo - 1;
    }
    for (Eigen::Index m = g - 1; m >= 0; --m) {  // largest first
      const double lambda = ev[m];
      if (!(lambda > 1e-12 * static_cast<double>(g))) continue;
      Eigen::VectorXd w = W.col(m);
      Eigen::Index big = 0;
      w.cwiseAbs().maxCoeff(&big);
      if (w[big] < 0.0) w = -w;
      grouped.push_back({members, w, lambda});
    }
  }
  alone.insert(alone.end(), grouped.begin(), grouped.end());
  return alone;
}

/// Each direction's contribution to each coordinate [mm], |sum_i A_ki u_i W_im| sqrt(lambda_m)
/// (3 x directions): its share of u^2(Q_k) is its square over (A U_x A^T)_kk, and the shares of
/// a coordinate add up to 1.
TRICEPT_INLINE Eigen::Matrix<double, 3, Eigen::Dynamic> budget_direction_contributions(const Eigen::Matrix<double, 3, Eigen::Dynamic>& A,
                                                                               const Eigen::MatrixXd& U_x,
                                                                               const std::vector<BudgetDirection>& directions) {
  Eigen::Matrix<double, 3, Eigen::Dynamic> c(3, static_cast<Eigen::Index>(directions.size()));
  for (std::size_t m = 0; m < directions.size(); ++m) {
    const BudgetDirection& d = directions[m];
    for (int k = 0; k < 3; ++k) {
      double s = 0.0;
      for (std::size_t a = 0; a < d.inputs.size(); ++a)
        s += A(k, d.inputs[a]) * std::sqrt(std::max(U_x(d.inputs[a], d.inputs[a]), 0.0)) * d.weights[static_cast<Eigen::Index>(a)];
      c(k, static_cast<Eigen::Index>(m)) = std::abs(s) * std::sqrt(d.eigenvalue);
    }
  }
  return c;
}

}  // namespace tricept
