#pragma once
/// \file
/// Definitions of `tricept/sweep/face_map.hpp`: included by that header in header-only mode,
/// compiled once into `tricept::compiled` otherwise (`tricept/support/compiled.hpp`).

#include "tricept/autodiff/full_sensitivity.hpp"
#include "tricept/support/parallel.hpp"
#include "tricept/sweep/face_map.hpp"
#include "tricept/uncertainty/propagation.hpp"

namespace tricept {

TRICEPT_INLINE FaceGrid largest_uncertainty_on_faces(const ErrorModel& model, const Cube& cube, int n, int threads,
                                                     const std::atomic<bool>* cancel) {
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
      if (!has_pose(s.status)) continue;
      grid.value[f][k] = largest_standard_uncertainty(propagate(s.J_Q_theta, U_theta));
      grid.valid[f][k] = 1;
    }
  }, cancel);
  return grid;
}

TRICEPT_INLINE SliceGrid largest_uncertainty_on_slice(const ErrorModel& model, const Cube& cube, int axis, double at, int n,
                                                      int threads, const std::atomic<bool>* cancel) {
  SliceGrid grid;
  grid.n = n;
  grid.axis = axis;
  grid.at = at;
  grid.point.resize(static_cast<std::size_t>(n * n));
  grid.value.assign(static_cast<std::size_t>(n * n), 0.0);
  grid.valid.assign(static_cast<std::size_t>(n * n), 0);
  const Eigen::Matrix<double, kParameterCount, Eigen::Dynamic> D = model.directions();
  const Eigen::Matrix<double, kParameterCount, kParameterCount> U_theta = D * model.U_x * D.transpose();
  const Eigen::Vector3d lo = cube.lower(), hi = cube.upper();
  const std::array<int, 2> uv = FaceGrid::face_axes(2 * axis);
  const int u = uv[0], v = uv[1];
  parallel_for(n, threads, [&](int iu) {
    for (int iv = 0; iv < n; ++iv) {
      Eigen::Vector3d Q;
      Q[axis] = at;
      Q[u] = lo[u] + (hi[u] - lo[u]) * iu / (n - 1);
      Q[v] = lo[v] + (hi[v] - lo[v]) * iv / (n - 1);
      const std::size_t k = static_cast<std::size_t>(iu * n + iv);
      grid.point[k] = Q;
      const FullSensitivity s = full_sensitivity_at_point(model.geometry, Q);
      if (!has_pose(s.status)) continue;
      grid.value[k] = largest_standard_uncertainty(propagate(s.J_Q_theta, U_theta));
      grid.valid[k] = 1;
    }
  }, cancel);
  return grid;
}

TRICEPT_INLINE FaceGrid largest_uncertainty_on_faces(const CircularDesign& design, const Eigen::Matrix<double, 5, 5>& U_x,
                                                     const Cube& cube, int n, int threads,
                                                     const std::atomic<bool>* cancel) {
  return largest_uncertainty_on_faces(paper_error_model(design, U_x), cube, n, threads, cancel);
}

}  // namespace tricept
