// Compiled mode (tricept::compiled): the calibration's definitions, with Ceres' solver, compiled once.
#include "tricept/calibration/calibrate.txx"
#include "tricept/calibration/plan.txx"
