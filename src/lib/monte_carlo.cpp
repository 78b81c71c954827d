// Compiled mode (tricept::compiled): the definitions of the heavy headers, compiled once.
// Built with TRICEPT_COMPILED, so the headers only declare and TRICEPT_INLINE is empty.
#include "tricept/uncertainty/monte_carlo.txx"
#include "tricept/uncertainty/input_sampler.txx"
#include "tricept/uncertainty/budget.txx"
