// Compiled mode (tricept::compiled): the design metrics, compiled once.
#include "tricept/analysis/design_metrics.txx"
