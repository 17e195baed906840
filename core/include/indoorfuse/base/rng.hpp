// Seedable, fast, portable random numbers for the core (particle filter, simulator).
//
// xoshiro128+ (Blackman & Vigna, "Scrambled linear pseudorandom number generators", ACM TOMS
// 2021) on 32-bit words: four words of state, a handful of integer operations per draw, the same
// sequence on every platform for the same seed. The state is expanded from the 64-bit seed with
// SplitMix64, as the authors recommend. Not for cryptography.
#pragma once

#include <cmath>
#include <cstdint>

#include "indoorfuse/base/real.hpp"

namespace indoorfuse {

class Rng {
 public:
  explicit Rng(std::uint64_t seed = 0x1d00f05eULL) { reseed(seed); }

  void reseed(std::uint64_t seed) {
    std::uint64_t x = seed;
    for (std::uint32_t& word : s_) {
      x += 0x9E3779B97F4A7C15ULL;
      std::uint64_t z = x;
      z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
      z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
      word = static_cast<std::uint32_t>((z ^ (z >> 31)) >> 16);
    }
    if ((s_[0] | s_[1] | s_[2] | s_[3]) == 0) s_[0] = 1;  // the all-zero state is a fixed point
    has_spare_ = false;
  }

  std::uint32_t next_u32() {
    const std::uint32_t result = s_[0] + s_[3];
    const std::uint32_t t = s_[1] << 9;
    s_[2] ^= s_[0];
    s_[3] ^= s_[1];
    s_[1] ^= s_[2];
    s_[0] ^= s_[3];
    s_[2] ^= t;
    s_[3] = (s_[3] << 11) | (s_[3] >> 21);
    return result;
  }

  /// Uniform in [0, 1): the top 24 bits (exact in float) scaled by 2^-24.
  Real uniform() { return static_cast<Real>(next_u32() >> 8) * Real(5.9604644775390625e-8); }

  /// Uniform in [lo, hi).
  Real uniform(Real lo, Real hi) { return lo + (hi - lo) * uniform(); }

  /// Standard normal by the Marsaglia polar method; caches the second variate.
  Real gaussian() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    Real u = 0;
    Real v = 0;
    Real s = 0;
    do {
      u = uniform() * Real(2) - Real(1);
      v = uniform() * Real(2) - Real(1);
      s = u * u + v * v;
    } while (s >= Real(1) || s == Real(0));
    const Real factor = std::sqrt(Real(-2) * std::log(s) / s);
    spare_ = v * factor;
    has_spare_ = true;
    return u * factor;
  }

  Real gaussian(Real mean, Real stddev) { return mean + stddev * gaussian(); }

 private:
  std::uint32_t s_[4]{};
  Real spare_ = 0;
  bool has_spare_ = false;
};

}  // namespace indoorfuse
