#pragma once
/// \file
/// The uncertainty budget (the paper's "uncertainty balance", section 4): for every input, its
/// sensitivity coefficients, its contribution u_i(Q_k) = |c_ki| u(x_i) and its share of each
/// variance, with the covariance terms shown apart.

#include <array>
#include <cmath>

#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <vector>
#include <algorithm>

namespace tricept {

/// The budget of the end point for n inputs (columns in the order of the model's inputs).
struct UncertaintyBudget {
  Eigen::Matrix<double, 3, Eigen::Dynamic> sensitivity;   ///< c_ki [mm per unit of x_i]
  Eigen::VectorXd input_uncertainty;                      ///< u(x_i) [unit of x_i]
  Eigen::Matrix<double, 3, Eigen::Dynamic> contribution;  ///< |c_ki| u(x_i) [mm]
  /// c_ki^2 u(x_i)^2 / u^2(Q_k): the share of input i in the variance of Q_k.
  Eigen::Matrix<double, 3, Eigen::Dynamic> share;
  /// sum over i != j of c_ki c_kj U_x(i, j) / u^2(Q_k): the share of the covariance terms
  /// (0 for uncorrelated inputs; may be negative). The shares of a row and this sum to 1.
  Eigen::Vector3d covariance_share = Eigen::Vector3d::Zero();
  Eigen::Vector3d variance = Eigen::Vector3d::Zero();  ///< u^2(Q_k) = (A U_x A^T)_kk [mm^2]
};

/// The budget for the sensitivity A (3 x n) and the input covariance U_x (n x n).
inline UncertaintyBudget uncertainty_budget(const Eigen::Matrix<double, 3, Eigen::Dynamic>& A, const Eigen::MatrixXd& U_x) {
  const Eigen::Index n = A.cols();
  UncertaintyBudget b;
  b.sensitivity = A;
  b.input_uncertainty = U_x.diagonal().cwiseMax(0.0).cwiseSqrt();
  b.contribution.setZero(3, n);
  b.share.setZero(3, n);
  for (int k = 0; k < 3; ++k) {
    double diagonal = 0.0, off = 0.0;
    for (Eigen::Index i = 0; i < n; ++i) {
      b.contribution(k, i) = std::abs(A(k, i)) * b.input_uncertainty[i];
      diagonal += A(k, i) * A(k, i) * U_x(i, i);
      for (Eigen::Index j = 0; j < n; ++j)
        if (j != i) off += A(k, i) * A(k, j) * U_x(i, j);
    }
    b.variance[k] = diagonal + off;
    for (Eigen::Index i = 0; i < n; ++i) b.share(k, i) = b.variance[k] > 0.0 ? A(k, i) * A(k, i) * U_x(i, i) / b.variance[k] : 0.0;
    b.covariance_share[k] = b.variance[k] > 0.0 ? off / b.variance[k] : 0.0;
  }
  return b;
}

/// A term of the variance that is never negative, for correlated inputs too: an uncorrelated
/// input alone, or a principal direction of a group of correlated inputs (a connected set of
/// nonzero off-diagonals of U_x), taken in the inputs' standard units z_i = x_i / u(x_i) so that
/// it does not depend on their units: the group's correlation matrix R = W Lambda W^T, direction
/// m the combination sum_i W_im z_i with variance lambda_m. The terms' variances add up to
/// u^2(Q_k) exactly: sum_m (sum_i A_ki u_i W_im)^2 lambda_m = (A U_x A^T)_kk.
struct BudgetDirection {
  std::vector<int> inputs;  ///< the inputs it combines (ascending; one for an uncorrelated input)
  Eigen::VectorXd weights;  ///< W_im over `inputs`, a unit vector (1 alone); the sign of its largest entry positive
  double eigenvalue = 1.0;  ///< lambda_m, the variance of the combination in standard units (1 alone)
};

/// The directions of U_x (n x n): the uncorrelated inputs in order, then each group's principal
/// directions, largest eigenvalue first (those below 1e-12 of the group's trace dropped: they
/// carry no variance). An input of zero variance stands alone.
inline std::vector<BudgetDirection> budget_directions(const Eigen::MatrixXd& U_x) {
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
inline Eigen::Matrix<double, 3, Eigen::Dynamic> budget_direction_contributions(const Eigen::Matrix<double, 3, Eigen::Dynamic>& A,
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
