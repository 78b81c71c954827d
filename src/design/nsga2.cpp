// The NSGA-II search of `tricept-unc design` with pagmo 2, built as a module that tricept-unc
// loads (dlopen) when `design` runs: libpagmo's own start-up costs about 60 ms, which every other
// command would pay if tricept-unc linked it.
#include "design/search.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>
#include <stdexcept>

#include <pagmo/algorithms/nsga2.hpp>
#include <pagmo/bfe.hpp>
#include <pagmo/population.hpp>
#include <pagmo/problem.hpp>
#include <pagmo/utils/multi_objective.hpp>

namespace tricept::app {
namespace {

/// What pagmo's problem and batch evaluator call back into.
struct SearchContext {
  std::vector<double> lower, upper;
  std::size_t objectives = 2;
  const BatchFitness* evaluate = nullptr;
  int generation = 0;
};

/// The design problem for pagmo (box bounds, several objectives); its fitness is only used
/// through the batch evaluator below.
struct DesignProblem {
  SearchContext* ctx = nullptr;
  pagmo::vector_double fitness(const pagmo::vector_double& x) const { return (*ctx->evaluate)({x}, ctx->generation).at(0); }
  std::pair<pagmo::vector_double, pagmo::vector_double> get_bounds() const { return {ctx->lower, ctx->upper}; }
  pagmo::vector_double::size_type get_nobj() const { return ctx->objectives; }
  std::string get_name() const { return "tricept design"; }
};

/// pagmo's batch fitness evaluator: one generation's offspring as one batch (threads or MPI).
struct DesignBatch {
  SearchContext* ctx = nullptr;
  pagmo::vector_double operator()(const pagmo::problem& p, const pagmo::vector_double& dvs) const {
    const std::size_t d = p.get_nx();
    std::vector<std::vector<double>> xs;
    for (std::size_t k = 0; k + d <= dvs.size(); k += d) xs.emplace_back(dvs.begin() + static_cast<std::ptrdiff_t>(k),
                                                                          dvs.begin() + static_cast<std::ptrdiff_t>(k + d));
    const std::vector<std::vector<double>> f = (*ctx->evaluate)(xs, ctx->generation);
    pagmo::vector_double out;
    for (const auto& row : f) out.insert(out.end(), row.begin(), row.end());
    return out;
  }
  std::string get_name() const { return "tricept design batch"; }
};

}  // namespace

/// The module's entry point (C linkage, for dlsym); the types are the CLI's own, compiled by
/// the same compiler and flags.
extern "C" __attribute__((visibility("default"))) void tricept_nsga2_search(
    const DesignSpec& spec, const std::vector<std::vector<double>>& xs, const std::vector<std::vector<double>>& f,
    unsigned seed, const BatchFitness& evaluate) {
  if (spec.generations == 0) return;
  SearchContext ctx;
  for (const DesignParameter& p : spec.parameters) {
    ctx.lower.push_back(p.lower);
    ctx.upper.push_back(p.upper);
  }
  ctx.objectives = spec.objectives.size();
  ctx.evaluate = &evaluate;
  pagmo::problem prob{DesignProblem{&ctx}};
  pagmo::population pop{prob, 0u, seed};
  const std::vector<pagmo::pop_size_t> best =
      pagmo::select_best_N_mo(f, static_cast<pagmo::pop_size_t>(std::min<std::size_t>(f.size(), static_cast<std::size_t>(spec.population))));
  for (pagmo::pop_size_t i : best) pop.push_back(xs[i], f[i]);
  const double mutation = 1.0 / static_cast<double>(spec.parameters.size());
  pagmo::nsga2 algo(1u, 0.95, 10.0, mutation, 50.0, seed);
  algo.set_bfe(pagmo::bfe{DesignBatch{&ctx}});
  for (int g = 1; g <= spec.generations; ++g) {
    ctx.generation = g;
    pop = algo.evolve(pop);
  }
}


}  // namespace tricept::app
