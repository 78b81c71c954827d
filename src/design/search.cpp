#include "design/search.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <numeric>
#include <stdexcept>

#include <dlfcn.h>
#include <unistd.h>

#include <boost/random/sobol.hpp>

#include "io/errors.hpp"
#include "tricept/uncertainty/random.hpp"

namespace tricept::app {

std::vector<std::vector<double>> screening_designs(const DesignSpec& spec, long count, unsigned seed) {
  const std::size_t d = spec.parameters.size();
  // The project's one generator (tricept/uncertainty/random.hpp): its draws are the same with
  // every standard library, as std::uniform_*_distribution's are not. Stream 0 of the seed.
  TrialRng rng(seed, 0);
  std::vector<std::vector<double>> u(static_cast<std::size_t>(count), std::vector<double>(d));
  if (spec.sampling == "sobol") {
    // A random digital shift (each coordinate's bits XORed with the seed's mask): still a
    // (t, m, s)-net, so every 2^-k stratum of a parameter holds its share of 2^m points.
    std::vector<std::uint64_t> mask(d);
    for (auto& m : mask) m = rng.next();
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
      for (std::size_t k = perm.size(); k > 1; --k) std::swap(perm[k - 1], perm[rng.below(k)]);  // Fisher-Yates
      for (std::size_t k = 0; k < perm.size(); ++k) u[k][j] = (static_cast<double>(perm[k]) + rng.uniform()) / static_cast<double>(count);
    }
  }
  for (auto& row : u)
    for (std::size_t j = 0; j < d; ++j) {
      const DesignParameter& p = spec.parameters[j];
      row[j] = std::clamp(p.lower + row[j] * (p.upper - p.lower), p.lower, p.upper);
    }
  return u;
}

namespace {

using Nsga2Entry = void(const DesignSpec&, const std::vector<std::vector<double>>&, const std::vector<std::vector<double>>&,
                        unsigned, const BatchFitness&);

/// The NSGA-II module (design/nsga2.cpp): $TRICEPT_NSGA2_MODULE, else beside the binary that
/// holds this code (tricept-unc in the build tree, the Python package's _tricept), else in its
/// installed place relative to it.
Nsga2Entry* load_nsga2() {
  constexpr const char* name = "libtricept_nsga2.so";
  std::vector<std::string> tried;
  if (const char* env = std::getenv("TRICEPT_NSGA2_MODULE")) {
    tried.push_back(env);
  } else {
    Dl_info info{};
    std::string here = ".";
    if (dladdr(reinterpret_cast<void*>(&load_nsga2), &info) != 0 && info.dli_fname) {
      here = info.dli_fname;
      // The executable itself is named as it was started (argv[0]: no folder when found on PATH):
      // the kernel's link names the file.
      char exe[4096];
      if (here.find('/') == std::string::npos) {
        const ssize_t n = readlink("/proc/self/exe", exe, sizeof exe - 1);
        if (n > 0) here.assign(exe, static_cast<std::size_t>(n));
      }
      const std::size_t slash = here.rfind('/');
      here = slash == std::string::npos ? "." : here.substr(0, slash);
    }
    tried.push_back(here + "/" + name);
    tried.push_back(here + "/" TRICEPT_NSGA2_RELATIVE_DIR "/" + name);
  }
  std::string errors;
  for (const std::string& path : tried) {
    if (void* h = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL)) {
      if (void* f = dlsym(h, "tricept_nsga2_search")) return reinterpret_cast<Nsga2Entry*>(f);
      errors += std::string(errors.empty() ? "" : "; ") + dlerror();
    } else {
      const char* e = dlerror();
      errors += std::string(errors.empty() ? "" : "; ") + (e ? e : path);
    }
  }
  throw std::runtime_error("design: cannot load the NSGA-II module (" + errors +
                           "); an incomplete installation: set TRICEPT_NSGA2_MODULE to the path of libtricept_nsga2.so (docs/design.md)");
}

Nsga2Entry* nsga2_entry() {
  static Nsga2Entry* const entry = load_nsga2();
  return entry;
}

}  // namespace

void nsga2_search(const DesignSpec& spec, const std::vector<std::vector<double>>& xs,
                  const std::vector<std::vector<double>>& f, unsigned seed, const BatchFitness& evaluate) {
  if (spec.generations == 0) return;
  nsga2_entry()(spec, xs, f, seed, evaluate);
}

void require_nsga2() { (void)nsga2_entry(); }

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

}  // namespace tricept::app
