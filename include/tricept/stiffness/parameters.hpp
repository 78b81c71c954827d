#pragma once
/// \file
/// What the stiffness of tricept/stiffness takes: the springs and the loads (plain values, Eigen's
/// Core only, so that a config can hold them without the stiffness's linear algebra).

#include <array>
#include <string>
#include <string_view>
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

/// The springs' parameters in the order of their sensitivities' columns: each rod's drive
/// stiffness [N/mm], its tube's E [N/mm^2] and A [mm^2] (rods A0, A1, A-1), then the central
/// rod's E, G [N/mm^2], I, J [mm^4].
inline constexpr int kSpringParameterCount = 3 * kRodCount + 4;
inline constexpr std::array<const char*, kSpringParameterCount> kSpringParameterNames = {
    "stiffness.rods.A0.drive", "stiffness.rods.A1.drive", "stiffness.rods.A-1.drive",
    "stiffness.rods.A0.E",     "stiffness.rods.A1.E",     "stiffness.rods.A-1.E",
    "stiffness.rods.A0.A",     "stiffness.rods.A1.A",     "stiffness.rods.A-1.A",
    "stiffness.central.E",     "stiffness.central.G",     "stiffness.central.I",
    "stiffness.central.J"};

/// The springs' and loads' values as one list, the entries a config may give an uncertainty
/// (docs/config.md, "Stiffness and loads"): the 13 spring parameters (kSpringParameterNames'
/// order), the tool force's x, y, z [N], the moment's x, y, z [N mm], then each mass [kg].
/// The columns of `deflection_input_sensitivity` follow it.
inline int stiffness_input_count(const Loads& loads) noexcept {
  return kSpringParameterCount + 6 + static_cast<int>(loads.masses.size());
}

/// The entry `index` of that list in s and loads; nullptr out of range.
inline double* stiffness_input(StiffnessParameters& s, Loads& loads, int index) noexcept {
  if (index < 0) return nullptr;
  if (index < kRodCount) return &s.drive[static_cast<std::size_t>(index)];
  if (index < 2 * kRodCount) return &s.rod_E[static_cast<std::size_t>(index - kRodCount)];
  if (index < 3 * kRodCount) return &s.rod_A[static_cast<std::size_t>(index - 2 * kRodCount)];
  switch (index - 3 * kRodCount) {
    case 0: return &s.central_E;
    case 1: return &s.central_G;
    case 2: return &s.central_I;
    case 3: return &s.central_J;
    default: break;
  }
  const int l = index - kSpringParameterCount;
  if (l < 3) return &loads.force[l];
  if (l < 6) return &loads.moment[l - 3];
  if (l - 6 < static_cast<int>(loads.masses.size())) return &loads.masses[static_cast<std::size_t>(l - 6)].mass;
  return nullptr;
}

/// Whether the entry `index` must stay positive (a spring, a mass) or may take any sign (a force's
/// or a moment's component).
inline bool stiffness_input_positive(int index) noexcept {
  return index < kSpringParameterCount || index >= kSpringParameterCount + 6;
}

/// The index in that list of the config's input name ("stiffness.rods.A0.drive",
/// "loads.force.x", "loads.moment.z", "loads.masses[0].mass"); -1 for no such entry.
inline int stiffness_input_index(std::string_view name, const Loads& loads) {
  for (int j = 0; j < kSpringParameterCount; ++j)
    if (name == kSpringParameterNames[static_cast<std::size_t>(j)]) return j;
  for (int i = 0; i < 3; ++i) {
    if (name == std::string("loads.force.") + "xyz"[i]) return kSpringParameterCount + i;
    if (name == std::string("loads.moment.") + "xyz"[i]) return kSpringParameterCount + 3 + i;
  }
  for (std::size_t j = 0; j < loads.masses.size(); ++j)
    if (name == "loads.masses[" + std::to_string(j) + "].mass") return kSpringParameterCount + 6 + static_cast<int>(j);
  return -1;
}

}  // namespace tricept
