#pragma once
/// \file
/// Eq. (21) for a model's inputs, prepared once for many points: A = dQ/dx = J_Q_theta D and
/// U_y = A U_x A^T from the full sensitivity J_Q_theta (3 x 31). D's nonzeros are kept (an input
/// moves a few of the 31 deviations), so that A costs 3 multiplications a nonzero; with
/// independent inputs (U_x diagonal) U_y = sum_c U_x(c, c) a_c a_c^T, 6 a column; with correlated
/// ones U_theta = D U_x D^T (31 x 31) once, then U_y = J_Q_theta (U_theta J_Q_theta^T), fixed-size.
/// Every full-model route (the batch kernel, `point`, `mc`, `budget`, `compensate`, `calibrate`)
/// propagates through this one, so their numbers agree to the bit. Allocation-free per point
/// once constructed.

#include <vector>

#include <Eigen/Core>

#include "tricept/model/error_model.hpp"
#include "tricept/model/parameters.hpp"

namespace tricept {

class ModelPropagation {
 public:
  explicit ModelPropagation(const ErrorModel& model) : m_(model.size()), U_x_(model.U_x) {
    const Eigen::Matrix<double, kParameterCount, Eigen::Dynamic> D = model.directions();
    for (int c = 0; c < m_; ++c)
      for (int r = 0; r < kParameterCount; ++r)
        if (D(r, c) != 0.0) nonzeros_.push_back({r, c, D(r, c)});
    for (int r = 0; r < m_ && diagonal_; ++r)
      for (int c = 0; c < m_; ++c)
        if (r != c && U_x_(r, c) != 0.0) {
          diagonal_ = false;
          break;
        }
    if (!diagonal_) U_theta_ = D * U_x_ * D.transpose();
  }

  int inputs() const noexcept { return m_; }
  bool independent() const noexcept { return diagonal_; }

  /// A = J_Q_theta D (3 x inputs) [mm per unit of each input]; `A` must have `inputs()` columns.
  void sensitivity(const Eigen::Matrix<double, 3, kParameterCount>& J_Q_theta, Eigen::Matrix<double, 3, Eigen::Dynamic>& A) const noexcept {
    A.setZero();
    for (const Nonzero& e : nonzeros_) A.col(e.col) += e.value * J_Q_theta.col(e.row);
  }

  /// U_y [mm^2], symmetrised, from J_Q_theta and its A (from `sensitivity`).
  Eigen::Matrix3d covariance(const Eigen::Matrix<double, 3, kParameterCount>& J_Q_theta,
                             const Eigen::Matrix<double, 3, Eigen::Dynamic>& A) const noexcept {
    Eigen::Matrix3d U_y = Eigen::Matrix3d::Zero();
    if (diagonal_) {
      for (int c = 0; c < m_; ++c) {
        const Eigen::Vector3d a = A.col(c);
        U_y.noalias() += U_x_(c, c) * (a * a.transpose());
      }
    } else {
      Eigen::Matrix<double, kParameterCount, 3> W;
      W.noalias() = U_theta_ * J_Q_theta.transpose();
      U_y.noalias() = J_Q_theta * W;
    }
    return 0.5 * (U_y + U_y.transpose());
  }

 private:
  struct Nonzero {
    int row, col;
    double value;
  };
  int m_;
  Eigen::MatrixXd U_x_;
  std::vector<Nonzero> nonzeros_;
  bool diagonal_ = true;
  Eigen::Matrix<double, kParameterCount, kParameterCount> U_theta_ = Eigen::Matrix<double, kParameterCount, kParameterCount>::Zero();
};

}  // namespace tricept
