#pragma once
/// \file
/// The search of `tricept-unc design`: the quasi-random screening (Sobol with a digital shift,
/// or a Latin hypercube), NSGA-II (pagmo 2) from the best screened designs, and the Pareto front.
/// NSGA-II runs in a module that `design` loads (design_nsga2.cpp, libtricept_nsga2.so, the only
/// code that includes pagmo's headers or links libpagmo).

#include <functional>
#include <vector>

#include "design/spec.hpp"

namespace tricept::app {

/// `count` designs in the parameters' ranges: a Sobol sequence with a random digital shift, or a
/// Latin hypercube, both from `seed` alone.
std::vector<std::vector<double>> screening_designs(const DesignSpec& spec, long count, unsigned seed);

/// Evaluates a batch of designs of one generation (1-based) and returns their fitness rows
/// (minimised objectives), in order.
using BatchFitness = std::function<std::vector<std::vector<double>>(const std::vector<std::vector<double>>& xs, int generation)>;

/// NSGA-II (Deb et al. 2002, pagmo's `nsga2`: crossover 0.95, eta_c 10, mutation 1/d, eta_m 50)
/// for spec.generations generations from the best spec.population designs of (xs, f) (pagmo's
/// `select_best_N_mo`), every generation's offspring evaluated as one batch by `evaluate`. Loads
/// the module on first use (`require_nsga2`).
void nsga2_search(const DesignSpec& spec, const std::vector<std::vector<double>>& xs,
                  const std::vector<std::vector<double>>& f, unsigned seed, const BatchFitness& evaluate);

/// Loads the NSGA-II module (libtricept_nsga2.so, pagmo) once: $TRICEPT_NSGA2_MODULE, else beside
/// the binary that holds this code (tricept-unc, found through /proc/self/exe when started from
/// PATH; the Python package's _tricept), else in LIBDIR/tricept relative to it. `design` calls it
/// before the screening, so a missing module stops the run before any design is computed or a
/// checkpoint written. Throws std::runtime_error naming every path tried and the variable.
void require_nsga2();

/// The indices of the rows of f that no other row dominates (minimisation; a row equal to an
/// earlier one is left out), in index order.
std::vector<std::size_t> pareto_front(const std::vector<std::vector<double>>& f);

}  // namespace tricept::app
