#pragma once
/// \file
/// The largest standard uncertainty of the end point, sqrt(lambda_max(U_y)) [mm], over the six
/// faces of the cube: the number a designer quotes, where it is worst.

#include <array>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Eigenvalues>

#include "tricept/autodiff/full_sensitivity.hpp"
#include "tricept/model/error_model.hpp"
#include "tricept/sweep/parallel.hpp"
#include "tricept/uncertainty/propagation.hpp"
#include "tricept/workspace/cube.hpp"

namespace tricept {

/// sqrt of the largest eigenvalue of a covariance matrix [its unit's square root]: the standard
/// uncertainty along the worst direction.
inline double largest_standard_uncertainty(const Eigen::Matrix3d& U_y) noexcept {
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(U_y, Eigen::EigenvaluesOnly);
  return std::sqrt(std::max(eig.eigenvalues().maxCoeff(), 0.0));
}

/// Face f of the cube: axis f / 2 fixed at its lower (f even) or upper (f odd) value; the other
/// two axes, in increasing order, are the face's (u, v) coordinates.
struct FaceGrid {
  int n = 0;  ///< points per side of each face, corners included
  /// Per face, n * n points (index iu * n + iv): Q [mm] and the value [mm]; `valid` false where
  /// the inverse kinematics or the sensitivity has no result (singular or unreachable).
  std::array<std::vector<Eigen::Vector3d>, 6> point;
  std::array<std::vector<double>, 6> value;
  std::array<std::vector<char>, 6> valid;
  static std::array<int, 2> face_axes(int f) noexcept {
    const int a = f / 2;
    return a == 0 ? std::array<int, 2>{1, 2} : a == 1 ? std::array<int, 2>{0, 2} : std::array<int, 2>{0, 1};
  }
};

/// sqrt(lambda_max(U_y)) on an n x n grid over each face (the full model's autodiff route, any
/// geometry). With `cancel` set, it stops early and the grid is incomplete (the caller checks).
inline FaceGrid largest_uncertainty_on_faces(const ErrorModel& model, const Cube& cube, int n, int threads,
                                             const std::atomic<bool>* cancel = nullptr) {
  FaceGrid grid;
  grid.n = n;
  for (int f = 0; f < 6; ++f) {
    grid.point[f].resize(static_cast<std::size_t>(n * n));
    grid.value[f].assign(static_cast<std::size_t>(n * n), 0.0);
    grid.valid[f].assign(static_cast<std::size_t>(n * n), 0);
  }
  const Geometry<double>& geometry = model.geometry;
  const Eigen::Matrix<double, kParameterCount, Eigen::Dynamic> D = model.directions();
  const Eigen::Matrix<double, kParameterCount, kParameterCount> U_theta = D * model.U_x * D.transpose();
  const Eigen::Vector3d lo = cube.lower(), hi = cube.upper();
  parallel_for(6 * n, threads, [&](int row) {
    const int f = row / n, iu = row % n;
    const auto [u, v] = FaceGrid::face_axes(f);
    for (int iv = 0; iv < n; ++iv) {
      Eigen::Vector3d Q;
      Q[f / 2] = f % 2 == 0 ? lo[f / 2] : hi[f / 2];
      Q[u] = lo[u] + (hi[u] - lo[u]) * iu / (n - 1);
      Q[v] = lo[v] + (hi[v] - lo[v]) * iv / (n - 1);
      const std::size_t k = static_cast<std::size_t>(iu * n + iv);
      grid.point[f][k] = Q;
      const FullSensitivity s = full_sensitivity_at_point(geometry, Q);
      if (s.status != Status::ok && s.status != Status::out_of_stroke) continue;
      grid.value[f][k] = largest_standard_uncertainty(propagate(s.J_Q_theta, U_theta));
      grid.valid[f][k] = 1;
    }
  }, cancel);
  return grid;
}

/// `largest_uncertainty_on_faces` for the paper's model.
inline FaceGrid largest_uncertainty_on_faces(const CircularDesign& design, const Eigen::Matrix<double, 5, 5>& U_x,
                                             const Cube& cube, int n, int threads,
                                             const std::atomic<bool>* cancel = nullptr) {
  return largest_uncertainty_on_faces(paper_error_model(design, U_x), cube, n, threads, cancel);
}

}  // namespace tricept
