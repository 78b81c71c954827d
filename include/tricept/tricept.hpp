#pragma once
/// \file
/// Umbrella header of tricept: kinematics and positioning uncertainty of Tricept-type parallel
/// kinematic machines. Ceres (`ceres::Jet`) enters only through `tricept/autodiff/`.

#include "tricept/kinematics/forward.hpp"
#include "tricept/kinematics/inverse.hpp"
#include "tricept/kinematics/rods.hpp"
#include "tricept/kinematics/status.hpp"
#include "tricept/model/geometry.hpp"
#include "tricept/model/paper.hpp"
#include "tricept/model/pose.hpp"
#include "tricept/model/scalar.hpp"
#include "tricept/uncertainty/propagation.hpp"
#include "tricept/uncertainty/sensitivity.hpp"
#include "tricept/uncertainty/sensitivity_paper.hpp"
#include "tricept/uncertainty/type_b.hpp"
#include "tricept/autodiff/sensitivity.hpp"
#include "tricept/version.hpp"
#include "tricept/sweep/sweep.hpp"
#include "tricept/workspace/cube.hpp"
#include "tricept/sweep/face_map.hpp"
#include "tricept/workspace/inscribed_cube.hpp"
#include "tricept/uncertainty/budget.hpp"
#include "tricept/uncertainty/coverage.hpp"
#include "tricept/uncertainty/monte_carlo.hpp"
#include "tricept/uncertainty/random.hpp"
