#pragma once
/// \file
/// The uncertainty of a set of points after a rigid registration: what an instrument that is
/// itself registered to the machine by a best fit (a laser tracker's frame, a part probed and
/// aligned) sees of the machine's errors. A rigid motion of the whole workspace is invisible
/// there, so it is taken out: the points' stacked errors e (covariance C = J U_x J^T) minus the
/// rigid motion that best fits them in least squares, (I - P_G) e, with P_G the orthogonal
/// projector onto the rigid motions' first-order displacements G.

#include <vector>

#include <Eigen/Core>
#include <Eigen/QR>

namespace tricept {

/// G (3N x 6): the first-order displacements of N points [mm] under a rigid motion about their
/// centroid c, translation t [mm] and small rotation w [rad]: point i moves by
/// t + w x (p_i - c) = [I, -[p_i - c]_x] (t; w). Rows 3i..3i+2 are point i.
inline Eigen::MatrixXd rigid_motion_basis(const std::vector<Eigen::Vector3d>& points) {
  const Eigen::Index n = static_cast<Eigen::Index>(points.size());
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& p : points) c += p;
  if (n > 0) c /= static_cast<double>(n);
  Eigen::MatrixXd G = Eigen::MatrixXd::Zero(3 * n, 6);
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::Vector3d r = points[static_cast<std::size_t>(i)] - c;
    G.block<3, 3>(3 * i, 0).setIdentity();
    // w x r = -[r]_x w
    G.block<3, 3>(3 * i, 3) << 0.0, r.z(), -r.y(), -r.z(), 0.0, r.x(), r.y(), -r.x(), 0.0;
  }
  return G;
}

/// The covariance [mm^2] of N points' errors after the least-squares rigid registration over
/// them: (I - P_G) C (I - P_G), P_G = Q Q^T with Q an orthonormal basis of G's columns
/// (`rigid_motion_basis`). `C` is 3N x 3N, point i in rows 3i..3i+2. Needs N >= 3 points not on
/// one line: else G has rank < 6, the registration is not unique, and the result means nothing.
inline Eigen::MatrixXd registered_covariance(const std::vector<Eigen::Vector3d>& points, const Eigen::MatrixXd& C) {
  const Eigen::MatrixXd G = rigid_motion_basis(points);
  const Eigen::HouseholderQR<Eigen::MatrixXd> qr(G);
  const Eigen::MatrixXd Q = qr.householderQ() * Eigen::MatrixXd::Identity(G.rows(), G.cols());
  const Eigen::MatrixXd CQ = C * Q;             // 3N x 6
  const Eigen::MatrixXd QtCQ = Q.transpose() * CQ;  // 6 x 6
  Eigen::MatrixXd out = C - CQ * Q.transpose() - Q * CQ.transpose() + Q * QtCQ * Q.transpose();
  return 0.5 * (out + out.transpose());
}

}  // namespace tricept
