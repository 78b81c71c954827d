#pragma once
/// \file
/// A memo of a deterministic objective by the exact bits of its point (layer 0).

#include <array>
#include <bit>
#include <cstddef>
#include <cstdint>
#include <unordered_map>

#include <Eigen/Core>

namespace tricept {

/// The values a search has already computed, by the exact bits of the point (an N-vector of
/// doubles) with a payload beside each (what the objective reports besides its value). A point's
/// value is a function of its bits, so a hit returns what the computation would: the same
/// result, to the bit, without the work. The sweep's compass searches probe the same points
/// again (the centre they left, after each move; a probe clamped onto the cube's face it stands
/// on; the best corner, then the search from it): 41 % of stage 2's ray analyses and 47 % of
/// stage 3's evaluations on the paper's cube (tricept/sweep/sweep.txx). One per search (no
/// locking); -0.0 and +0.0 are different points.
template <int N, class Payload>
class ProbeMemo {
 public:
  using Key = std::array<std::uint64_t, N>;
  static Key key(const Eigen::Matrix<double, N, 1>& x) noexcept {
    Key k{};
    for (int i = 0; i < N; ++i) k[static_cast<std::size_t>(i)] = std::bit_cast<std::uint64_t>(x[i]);
    return k;
  }
  /// The value at x and its payload, computed by `compute(payload)` on the first call for x.
  template <class Compute>
  double operator()(const Eigen::Matrix<double, N, 1>& x, Payload& payload, Compute&& compute) {
    const auto [it, fresh] = seen_.try_emplace(key(x));
    if (fresh) it->second.value = compute(it->second.payload);
    payload = it->second.payload;
    return it->second.value;
  }

 private:
  struct Hash {
    std::size_t operator()(const Key& k) const noexcept {
      std::uint64_t h = 0x9e3779b97f4a7c15ULL;
      for (const std::uint64_t v : k) h = (h ^ v) * 0xff51afd7ed558ccdULL, h ^= h >> 32;
      return static_cast<std::size_t>(h);
    }
  };
  struct Entry {
    double value = 0.0;
    Payload payload{};
  };
  std::unordered_map<Key, Entry, Hash> seen_;
};

}  // namespace tricept
