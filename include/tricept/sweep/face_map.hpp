#pragma once
/// \file
/// The largest standard uncertainty of the end point, sqrt(lambda_max(U_y)) [mm], over the six
/// faces of the cube: the number a designer quotes, where it is worst.

#include <array>
#include <atomic>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Eigenvalues>

#include "tricept/model/error_model.hpp"
#include "tricept/support/compiled.hpp"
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
TRICEPT_INLINE FaceGrid largest_uncertainty_on_faces(const ErrorModel& model, const Cube& cube, int n, int threads,
                                                     const std::atomic<bool>* cancel = nullptr);

/// sqrt(lambda_max(U_y)) [mm] on an n x n grid over an interior slice of the cube: the plane
/// Q[axis] = at (axis 0, 1, 2 for x, y, z), its other two axes in increasing order the grid's
/// (u, v), point iu * n + iv. The same per-point computation as the faces'.
struct SliceGrid {
  int n = 0, axis = 2;
  double at = 0.0;  ///< [mm]
  std::vector<Eigen::Vector3d> point;
  std::vector<double> value;
  std::vector<char> valid;
};
TRICEPT_INLINE SliceGrid largest_uncertainty_on_slice(const ErrorModel& model, const Cube& cube, int axis, double at, int n,
                                                      int threads, const std::atomic<bool>* cancel = nullptr);

/// `largest_uncertainty_on_faces` for the paper's model.
TRICEPT_INLINE FaceGrid largest_uncertainty_on_faces(const CircularDesign& design, const Eigen::Matrix<double, 5, 5>& U_x,
                                                     const Cube& cube, int n, int threads,
                                                     const std::atomic<bool>* cancel = nullptr);

}  // namespace tricept

#if !defined(TRICEPT_COMPILED)
#include "tricept/sweep/face_map.txx"
#endif
