#pragma once
/// \file
/// Entry header of the compensation layer: a program corrected for a calibrated machine whose
/// controller keeps its nominal kinematics (`compensate_point`).

#include "tricept/compensation/compensate.hpp"
