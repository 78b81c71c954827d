#include "design_search.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>
#include <stdexcept>

#include <boost/random/sobol.hpp>
#include <pagmo/algorithms/nsga2.hpp>
#include <pagmo/bfe.hpp>
#include <pagmo/population.hpp>
#include <pagmo/problem.hpp>
#include <pagmo/utils/multi_objective.hpp>

namespace tricept::cli {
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

std::vector<std::vector<double>> screening_designs(const DesignSpec& spec, long count, unsigned seed) {
  const std::size_t d = spec.parameters.size();
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::vector<std::vector<double>> u(static_cast<std::size_t>(count), std::vector<double>(d));
  if (spec.sampling == "sobol") {
    // A random digital shift (each coordinate's bits XORed with the seed's mask): still a
    // (t, m, s)-net, so every 2^-k stratum of a parameter holds its share of 2^m points.
    std::vector<std::uint64_t> mask(d);
    for (auto& m : mask) m = rng();
    boost::random::sobol qrng(d);
    std::vector<std::uint64_t> raw(d, 0);
    for (std::size_t k = 0; k < u.size(); ++k) {
      auto& row = u[k];
      // Point 0 of the sequence is the origin, which Boost's generator skips: without it the
      // first 2^m points would not be a net.
      if (k > 0) qrng.generate(raw.begin(), raw.end());
      for (std::size_t j = 0; j < d; ++j) row[j] = std::ldexp(static_cast<double>((raw[j] ^ mask[j]) >> 11), -53);
    }
  } else {
    // Latin hypercube: each dimension's strata in a random order, a random point in each stratum.
    for (std::size_t j = 0; j < d; ++j) {
      std::vector<long> perm(static_cast<std::size_t>(count));
      std::iota(perm.begin(), perm.end(), 0L);
      for (std::size_t k = perm.size(); k > 1; --k) {
        std::uniform_int_distribution<std::size_t> pick(0, k - 1);
        std::swap(perm[k - 1], perm[pick(rng)]);
      }
      for (std::size_t k = 0; k < perm.size(); ++k) u[k][j] = (static_cast<double>(perm[k]) + unit(rng)) / static_cast<double>(count);
    }
  }
  for (auto& row : u)
    for (std::size_t j = 0; j < d; ++j) {
      const DesignParameter& p = spec.parameters[j];
      row[j] = std::clamp(p.lower + row[j] * (p.upper - p.lower), p.lower, p.upper);
    }
  return u;
}

void nsga2_search(const DesignSpec& spec, const std::vector<std::vector<double>>& xs,
                  const std::vector<std::vector<double>>& f, unsigned seed, const BatchFitness& evaluate) {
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

std::vector<std::size_t> pareto_front(const std::vector<std::vector<double>>& f) {
  std::vector<std::size_t> out;
  const auto dominates = [](const std::vector<double>& a, const std::vector<double>& b) {
    bool better = false;
    for (std::size_t k = 0; k < a.size(); ++k) {
      if (a[k] > b[k]) return false;
      better = better || a[k] < b[k];
    }
    return better;
  };
  for (std::size_t i = 0; i < f.size(); ++i) {
    bool keep = true;
    for (std::size_t j = 0; j < f.size() && keep; ++j)
      keep = !(dominates(f[j], f[i]) || (j < i && f[j] == f[i]));
    if (keep) out.push_back(i);
  }
  return out;
}

}  // namespace tricept::cli
