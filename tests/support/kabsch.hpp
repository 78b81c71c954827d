#pragma once
// The rigid motion that best maps points p_i onto q_i in least squares (Kabsch 1976: the SVD of
// the centred cross-covariance, a reflection refused), and the residuals q_i - (R p_i + t): the
// exact registration the tests hold the first-order projection of registration.hpp against.
#include <vector>

#include <Eigen/Core>
#include <Eigen/SVD>

namespace tricept::test {

/// The residuals q_i - (R p_i + t) after the best rigid fit, stacked (3N).
inline Eigen::VectorXd kabsch_residuals(const std::vector<Eigen::Vector3d>& p, const std::vector<Eigen::Vector3d>& q) {
  const std::size_t N = p.size();
  Eigen::Vector3d a = Eigen::Vector3d::Zero(), b = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < N; ++i) a += p[i], b += q[i];
  a /= static_cast<double>(N);
  b /= static_cast<double>(N);
  Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
  for (std::size_t i = 0; i < N; ++i) H += (p[i] - a) * (q[i] - b).transpose();
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(H, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d F = Eigen::Matrix3d::Identity();
  F(2, 2) = (svd.matrixV() * svd.matrixU().transpose()).determinant();
  const Eigen::Matrix3d R = svd.matrixV() * F * svd.matrixU().transpose();
  Eigen::VectorXd r(3 * static_cast<Eigen::Index>(N));
  for (std::size_t i = 0; i < N; ++i) r.segment<3>(3 * static_cast<Eigen::Index>(i)) = q[i] - (R * (p[i] - a) + b);
  return r;
}

}  // namespace tricept::test
