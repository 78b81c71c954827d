// Compiled mode (tricept::compiled): the compensation's Jet code, compiled once.
#include "tricept/compensation/compensate.txx"
