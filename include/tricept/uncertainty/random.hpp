#pragma once
/// \file
/// Reproducible random numbers for Monte Carlo (JCGM 101 section 6): a counter-based stream per
/// trial, so that results do not depend on the number of threads or the order of trials, and the
/// samplers of the type-B distributions built from uniform numbers alone (portable: no
/// implementation-defined std:: distributions).

#include <cmath>
#include <cstdint>
#include <numbers>

#include <Eigen/Core>

#include "tricept/uncertainty/type_b.hpp"

namespace tricept {

/// SplitMix64 (Steele, Lea, Flood 2014): a bijective mixer, used to seed the stream of a trial.
constexpr std::uint64_t splitmix64(std::uint64_t& state) noexcept {
  std::uint64_t z = (state += 0x9E3779B97F4A7C15ULL);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

/// xoshiro256** (Blackman, Vigna 2018), seeded from (seed, trial) by SplitMix64.
class TrialRng {
 public:
  TrialRng(std::uint64_t seed, std::uint64_t trial) noexcept {
    std::uint64_t s = seed ^ (0xD1B54A32D192ED03ULL * (trial + 1));
    for (auto& w : state_) w = splitmix64(s);
  }
  std::uint64_t next() noexcept {
    const std::uint64_t result = rotl(state_[1] * 5, 7) * 9;
    const std::uint64_t t = state_[1] << 17;
    state_[2] ^= state_[0];
    state_[3] ^= state_[1];
    state_[1] ^= state_[2];
    state_[0] ^= state_[3];
    state_[2] ^= t;
    state_[3] = rotl(state_[3], 45);
    return result;
  }
  /// Uniform on {0, ..., n - 1} for n >= 1, without bias (Lemire 2019: the high word of a
  /// 64 x 64-bit product, rejecting the low words that would favour some values).
  std::uint64_t below(std::uint64_t n) noexcept {
    unsigned __int128 m = static_cast<unsigned __int128>(next()) * n;
    auto low = static_cast<std::uint64_t>(m);
    if (low < n) {
      const std::uint64_t threshold = (0 - n) % n;  // 2^64 mod n
      while (low < threshold) {
        m = static_cast<unsigned __int128>(next()) * n;
        low = static_cast<std::uint64_t>(m);
      }
    }
    return static_cast<std::uint64_t>(m >> 64);
  }
  /// Uniform on the open interval (0, 1), 53 random bits.
  double uniform() noexcept { return (static_cast<double>(next() >> 11) + 0.5) * 0x1.0p-53; }
  /// Standard normal by the Box-Muller transform (both values used).
  double normal() noexcept {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    const double r = std::sqrt(-2.0 * std::log(uniform()));
    const double t = 2.0 * std::numbers::pi * uniform();
    spare_ = r * std::sin(t);
    has_spare_ = true;
    return r * std::cos(t);
  }
  /// Three uniform draws as a vector (x, y, z), drawn in a fixed order: z first, then y, then x.
  /// C++ leaves the order of a call's arguments open, and `Vector3d(uniform(), uniform(),
  /// uniform())` gave other points under Clang than under GCC; this is GCC's order, the one the
  /// documented outputs were made with.
  Eigen::Vector3d uniform3() noexcept {
    const double z = uniform();
    const double y = uniform();
    return {uniform(), y, z};
  }
  /// Three standard normal draws as (x, y, z), in uniform3's order (z first).
  Eigen::Vector3d normal3() noexcept {
    const double z = normal();
    const double y = normal();
    return {normal(), y, z};
  }

 private:
  static constexpr std::uint64_t rotl(std::uint64_t x, int k) noexcept { return (x << k) | (x >> (64 - k)); }
  std::uint64_t state_[4];
  double spare_ = 0.0;
  bool has_spare_ = false;
};

/// A draw of an input error with zero mean: `scale` is the half-width a for the rectangular,
/// triangular and U-shaped distributions, and the standard deviation for the normal one.
///   rectangular a (2U - 1) (variance a^2/3), triangular a (U1 + U2 - 1) (a^2/6),
///   U-shaped a sin(pi (U - 1/2)) (arcsine, a^2/2), normal: scale * N(0, 1).
inline double draw(TrialRng& rng, Distribution d, double scale) noexcept {
  switch (d) {
    case Distribution::rectangular: return scale * (2.0 * rng.uniform() - 1.0);
    case Distribution::triangular: return scale * (rng.uniform() + rng.uniform() - 1.0);
    case Distribution::u_shaped: return scale * std::sin(std::numbers::pi * (rng.uniform() - 0.5));
    case Distribution::normal: return scale * rng.normal();
  }
  return 0.0;
}

}  // namespace tricept
