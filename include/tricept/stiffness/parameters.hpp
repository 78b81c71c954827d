#pragma once
/// \file
/// What the stiffness of tricept/stiffness takes: the springs and the loads (plain values, Eigen's
/// Core only, so that a config can hold them without the stiffness's linear algebra).

#include <array>
#include <vector>

#include <Eigen/Core>

#include "tricept/model/geometry.hpp"

namespace tricept {

/// The springs [N/mm, N/mm^2, mm^2, mm^4].
struct StiffnessParameters {
  std::array<double, kRodCount> drive{150e3, 150e3, 150e3};  ///< k_drive of each rod: screw, nut, bearings, motor [N/mm]
  std::array<double, kRodCount> rod_E{210000, 210000, 210000};  ///< the tubes' Young's modulus [N/mm^2]
  std::array<double, kRodCount> rod_A{864, 864, 864};       ///< the tubes' cross-section [mm^2]
  double central_E = 210000, central_G = 81000;              ///< [N/mm^2]
  double central_I = 2.7e7, central_J = 5.4e7;               ///< second moment of area, torsion constant [mm^4]
};

/// A point mass on the platform.
struct PointMass {
  double mass = 0.0;                            ///< [kg]
  Eigen::Vector3d at = Eigen::Vector3d::Zero();  ///< in the platform frame, from its origin P0 [mm]
};

/// The loads on the platform.
struct Loads {
  Eigen::Vector3d gravity = Eigen::Vector3d::Zero();  ///< [m/s^2], fixed frame
  std::vector<PointMass> masses;                      ///< under `gravity`
  Eigen::Vector3d force = Eigen::Vector3d::Zero();    ///< at the tool point [N], fixed frame
  Eigen::Vector3d moment = Eigen::Vector3d::Zero();   ///< on the platform [N mm], fixed frame
};

}  // namespace tricept
