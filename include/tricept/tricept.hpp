#pragma once
/// \file
/// Umbrella header of tricept: kinematics and positioning uncertainty of Tricept-type parallel
/// kinematic machines. The layers, each complete on its own:
///  - `tricept/kinematics.hpp`: machine, IK, FK, rods, status (Eigen only; for controllers);
///  - `tricept/uncertainty.hpp`: sensitivities, propagation, type-B (Ceres Jets only in autodiff/);
///  - `tricept/analysis.hpp`: sweep, workspace, Monte Carlo, budget, certification;
///  - `tricept/calibration.hpp`: identification of a machine from measurements, planning.

#include "tricept/kinematics.hpp"
#include "tricept/uncertainty.hpp"
#include "tricept/analysis.hpp"
#include "tricept/calibration.hpp"
#include "tricept/compensation.hpp"
#include "tricept/acceptance.hpp"
#include "tricept/batch.hpp"
