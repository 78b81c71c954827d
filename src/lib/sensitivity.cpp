// Compiled mode (tricept::compiled): the definitions of the heavy headers, compiled once.
// Built with TRICEPT_COMPILED, so the headers only declare and TRICEPT_INLINE is empty.
#include "tricept/autodiff/sensitivity.txx"
#include "tricept/autodiff/full_sensitivity.txx"
#include "tricept/uncertainty/propagation.hpp"

namespace tricept {
// The covariance checks (`extern template` in tricept/uncertainty/propagation.hpp).
template CovarianceCheck check_covariance<3>(const Eigen::Matrix<double, 3, 3>&) noexcept;
template CovarianceCheck check_covariance<5>(const Eigen::Matrix<double, 5, 5>&) noexcept;
template CovarianceCheck check_covariance<Eigen::Dynamic>(const Eigen::MatrixXd&) noexcept;
// The one instantiation of the double full-model sensitivity (`extern template` in its header).
template Status full_sensitivity_at_pose<double, double>(const Geometry<double>&, const PoseTrig<double>&, const double&,
                                                         const Eigen::Matrix<double, 3, 1>&,
                                                         Eigen::Matrix<double, 3, kParameterCount>&, double,
                                                         Eigen::Matrix<double, 3, 3>*) noexcept;
}  // namespace tricept
