// Compiled mode (tricept::compiled): the double kinematics, the one copy of the program
// (`extern template` in tricept/kinematics/inverse.hpp and forward.hpp for every other file).
#include "tricept/kinematics/forward.hpp"
#include "tricept/kinematics/inverse.hpp"

namespace tricept {
template InverseResult<double> detail::inverse_kinematics_impl<true, double>(const Geometry<double>&,
                                                                            const Eigen::Matrix<double, 3, 1>&) noexcept;
template InverseResult<double> detail::inverse_kinematics_impl<false, double>(const Geometry<double>&,
                                                                             const Eigen::Matrix<double, 3, 1>&) noexcept;
template ForwardResult<double> forward_kinematics<double>(const Geometry<double>&, const Eigen::Matrix<double, 3, 1>&,
                                                          const Pose<double>&, const ForwardOptions&) noexcept;
}  // namespace tricept
