// Compiled mode (tricept::compiled): the definitions of the heavy headers, compiled once.
// Built with TRICEPT_COMPILED, so the headers only declare and TRICEPT_INLINE is empty.
#include "tricept/certify/certify.txx"
#include "tricept/certify/cube_bound.txx"
