#pragma once
/// \file
/// The draws of a model's input errors x (JCGM 101 6.4), for every Monte Carlo of tricept (the
/// end point's, the acceptance tests' machines and moves): inputs correlated with another jointly
/// normal from their block of U_x, every other input from its own distribution.

#include <utility>
#include <vector>

#include <Eigen/Core>

#include "tricept/model/error_model.hpp"
#include "tricept/support/compiled.hpp"
#include "tricept/uncertainty/random.hpp"
#include "tricept/uncertainty/type_b.hpp"

namespace tricept {
namespace detail {

/// Draws the input errors x of one trial (JCGM 101 6.4): inputs correlated with another
/// jointly normal, N(0, U_x) restricted to them, from the eigendecomposition V Lambda V^T (a
/// positive semi-definite block allowed); every other input from its own distribution.
class InputSampler {
 public:
  /// U_x's correlated block factored (the eigendecomposition of a dynamic matrix: compiled once
  /// in compiled mode, input_sampler.txx).
  TRICEPT_INLINE InputSampler(const ErrorModel& model, std::vector<InputDistribution> distributions);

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

#if !defined(TRICEPT_COMPILED)
#include "tricept/uncertainty/input_sampler.txx"
#endif
