// Compiled mode (tricept::compiled): the calibration's definitions, with Ceres' solver, compiled once.
// The planning is in calibration_plan.cpp: the two heaviest definitions of the library compile
// side by side.
#include "tricept/calibration/calibrate.txx"
