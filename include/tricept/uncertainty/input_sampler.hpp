#pragma once
/// \file
/// The draws of a model's input errors x (JCGM 101 6.4), for every Monte Carlo of tricept (the
/// end point's, the acceptance tests' machines and moves): inputs correlated with another jointly
/// normal from their block of U_x, every other input from its own distribution.

#include <utility>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Eigenvalues>

#include "tricept/model/error_model.hpp"
#include "tricept/uncertainty/random.hpp"
#include "tricept/uncertainty/type_b.hpp"

namespace tricept {
namespace detail {

/// Draws the input errors x of one trial (JCGM 101 6.4): inputs correlated with another
/// jointly normal, N(0, U_x) restricted to them, from the eigendecomposition V Lambda V^T (a
/// positive semi-definite block allowed); every other input from its own distribution.
class InputSampler {
 public:
  InputSampler(const ErrorModel& model, std::vector<InputDistribution> distributions)
      : n_(model.size()), distributions_(std::move(distributions)) {
    for (int j = 0; j < n_; ++j) (model.correlated(j) ? joint_ : single_).push_back(j);
    const int nj = static_cast<int>(joint_.size());
    L_ = Eigen::MatrixXd::Zero(nj, nj);
    if (nj > 0) {
      Eigen::MatrixXd U(nj, nj);
      for (int a = 0; a < nj; ++a)
        for (int b = 0; b < nj; ++b) U(a, b) = model.U_x(joint_[static_cast<std::size_t>(a)], joint_[static_cast<std::size_t>(b)]);
      const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(U);
      L_ = eig.eigenvectors() * eig.eigenvalues().cwiseMax(0.0).cwiseSqrt().asDiagonal();
    }
  }

  /// The errors of the trial whose random stream is `rng`.
  Eigen::VectorXd draw_inputs(TrialRng& rng) const {
    Eigen::VectorXd x = Eigen::VectorXd::Zero(n_);
    for (int j : single_) {
      const InputDistribution& in = distributions_[static_cast<std::size_t>(j)];
      x[j] = draw(rng, in.distribution, in.scale);
    }
    const int nj = static_cast<int>(joint_.size());
    if (nj > 0) {
      Eigen::VectorXd z(nj);
      for (int a = 0; a < nj; ++a) z[a] = rng.normal();
      const Eigen::VectorXd e = L_ * z;
      for (int a = 0; a < nj; ++a) x[joint_[static_cast<std::size_t>(a)]] = e[a];
    }
    return x;
  }

 private:
  int n_;
  std::vector<InputDistribution> distributions_;
  std::vector<int> joint_, single_;
  Eigen::MatrixXd L_;
};

}  // namespace detail
}  // namespace tricept
