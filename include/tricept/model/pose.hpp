#pragma once
/// \file
/// Pose of the moving platform and the end point map of eq. (1).

#include <Eigen/Core>

#include "tricept/support/scalar.hpp"

namespace tricept {

/// Pose of the moving platform: rotation alpha about x, then beta about y, after a shift z
/// along the central rod (paper section 2).
template <class Scalar>
struct Pose {
  Scalar alpha = Scalar(0);  ///< [rad], rotation O_x(alpha)
  Scalar beta = Scalar(0);   ///< [rad], rotation O_y(beta)
  Scalar z = Scalar(0);      ///< [mm], distance |PP'| along the central rod
};

/// sin and cos of a pose's angles, computed once (the inverse kinematics gets them without trig).
template <class Scalar>
struct PoseTrig {
  Scalar sin_alpha, cos_alpha, sin_beta, cos_beta;
};

/// sin and cos of alpha and beta.
template <class Scalar>
PoseTrig<Scalar> trig_of(const Pose<Scalar>& pose) noexcept {
  using std::cos;
  using std::sin;
  return {sin(pose.alpha), cos(pose.alpha), sin(pose.beta), cos(pose.beta)};
}

/// R_fixed_platform = O_y(beta) O_x(alpha) with the matrices exactly as printed under eq. (1):
/// O_x(a) = [[1,0,0],[0,cos a,sin a],[0,-sin a,cos a]], O_y(b) = [[cos b,0,sin b],[0,1,0],[-sin b,0,cos b]].
/// Its third column is the central rod's direction d = (sin b cos a, sin a, cos a cos b).
template <class Scalar>
Eigen::Matrix<Scalar, 3, 3> rotation_fixed_platform(const PoseTrig<Scalar>& t) noexcept {
  Eigen::Matrix<Scalar, 3, 3> R;
  R << t.cos_beta, -t.sin_beta * t.sin_alpha, t.sin_beta * t.cos_alpha,  //
      constant<Scalar>(0.0), t.cos_alpha, t.sin_alpha,                               //
      -t.sin_beta, -t.cos_beta * t.sin_alpha, t.cos_beta * t.cos_alpha;
  return R;
}

/// Eq. (1): end point Q = O_y(beta) O_x(alpha) (q + z e3) in the fixed frame [mm], for the tool
/// vector q in the platform frame [mm].
template <class Scalar>
Eigen::Matrix<Scalar, 3, 1> end_point(const Pose<Scalar>& pose,
                                      const Eigen::Matrix<Scalar, 3, 1>& tool) noexcept {
  Eigen::Matrix<Scalar, 3, 1> v = tool;
  v[2] += pose.z;
  return rotation_fixed_platform(trig_of(pose)) * v;
}

}  // namespace tricept
