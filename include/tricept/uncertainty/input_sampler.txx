#pragma once
/// \file
/// InputSampler's constructor (input_sampler.hpp): in header-only mode included by the header, in
/// compiled mode compiled once by src/lib/monte_carlo.cpp.

#include <Eigen/Eigenvalues>

#include "tricept/uncertainty/input_sampler.hpp"

namespace tricept {
namespace detail {

TRICEPT_INLINE InputSampler::InputSampler(const ErrorModel& model, std::vector<InputDistribution> distributions)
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

}  // namespace detail
}  // namespace tricept
