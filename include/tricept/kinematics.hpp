#pragma once
/// \file
/// Entry header of layers 0-2, for controllers: the machine (geometry, pose, the 31 deviations,
/// the paper's machine), the closed-form inverse kinematics, the forward kinematics by Newton,
/// rod lengths and strokes, and the status of every result. Eigen only: no Ceres header is
/// reached (tests/consumer proves it from the compiler's dependency output). Allocation-free and
/// `noexcept` for doubles.

#include "tricept/support/scalar.hpp"
#include "tricept/model/geometry.hpp"
#include "tricept/model/parameters.hpp"
#include "tricept/model/paper.hpp"
#include "tricept/model/pose.hpp"
#include "tricept/kinematics/status.hpp"
#include "tricept/kinematics/rods.hpp"
#include "tricept/kinematics/inverse.hpp"
#include "tricept/kinematics/forward.hpp"
#include "tricept/version.hpp"
