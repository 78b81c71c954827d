// Compiled mode (tricept::compiled): the coverage factors and quantiles (Boost.Math), compiled once.
#include "tricept/uncertainty/coverage.txx"
