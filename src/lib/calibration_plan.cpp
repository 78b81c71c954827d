// Compiled mode (tricept::compiled): the measurement planning's definitions, compiled once.
#include "tricept/calibration/plan.txx"
