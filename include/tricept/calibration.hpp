#pragma once
/// \file
/// Entry header of layer 5 (with layers 0-4 it needs): calibration of a machine from tool-point
/// measurements (identification, covariance, identifiability), synthetic measurements and
/// measurement planning. The identification's Ceres solver is compiled into `tricept::compiled`.

#include "tricept/calibration/measurement.hpp"
#include "tricept/calibration/calibrate.hpp"
#include "tricept/calibration/simulate.hpp"
#include "tricept/calibration/plan.hpp"
