// Seedable, fast, portable random numbers for the core (particle filter, simulator).
//
// xoshiro128+ (Blackman & Vigna, "Scrambled linear pseudorandom number generators", ACM TOMS
// 2021) on 32-bit words: four words of state, a handful of integer operations per draw, the same
// sequence on every platform for the same seed. The state is expanded from the 64-bit seed with
// SplitMix64, as the authors recommend. Not for cryptography.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>

#include "indoorfuse/base/real.hpp"

namespace indoorfuse {

/// One xoshiro128+ step on four state words: returns the output and advances the state. A
/// template so that one definition serves a scalar stream (std::uint32_t) and streams side by
/// side in SIMD vectors of 32-bit words (the particle filter's host lanes): every operation is
/// lane-wise.
template <class Word>
inline Word xoshiro128plus_step(Word& s0, Word& s1, Word& s2, Word& s3) {
  const Word result = s0 + s3;
  const Word t = s1 << 9;
  s2 ^= s0;
  s3 ^= s1;
  s1 ^= s2;
  s0 ^= s3;
  s2 ^= t;
  s3 = (s3 << 11) | (s3 >> 21);
  return result;
}

class Rng {
 public:
  explicit Rng(std::uint64_t seed = 0x1d00f05eULL) { reseed(seed); }

  void reseed(std::uint64_t seed) {
    expand_seed(seed, s_);
    has_spare_ = false;
  }

  /// The four state words for `seed` (SplitMix64); never all zero, a fixed point.
  static void expand_seed(std::uint64_t seed, std::uint32_t* state) {
    std::uint64_t x = seed;
    for (int k = 0; k < 4; ++k) {
      x += 0x9E3779B97F4A7C15ULL;
      std::uint64_t z = x;
      z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
      z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
      state[k] = static_cast<std::uint32_t>((z ^ (z >> 31)) >> 16);
    }
    if ((state[0] | state[1] | state[2] | state[3]) == 0) state[0] = 1;
  }

  std::uint32_t next_u32() { return xoshiro128plus_step(s_[0], s_[1], s_[2], s_[3]); }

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

/// K independent xoshiro128+ generators side by side, their state words in structure-of-arrays
/// form, so that one draw for all K lanes is K-wide integer arithmetic a compiler maps onto SIMD
/// registers. Lane l is seeded with seed + l + 1 through SplitMix64 (independent streams).
template <std::size_t K>
class RngLanes {
 public:
  explicit RngLanes(std::uint64_t seed = 0x1d00f05eULL) { reseed(seed); }

  void reseed(std::uint64_t seed) {
    for (std::size_t l = 0; l < K; ++l) {
      std::uint32_t w[4];
      Rng::expand_seed(seed + l + 1, w);
      s0_[l] = w[0];
      s1_[l] = w[1];
      s2_[l] = w[2];
      s3_[l] = w[3];
    }
  }

  /// `draws` consecutive draws of lane l alone into out[0..draws): the numbers next_u32 would
  /// give that lane over as many calls (for a scalar loop that finishes one lane at a time).
  void next_u32_lane(std::size_t l, std::uint32_t* out, int draws) {
    std::uint32_t s0 = s0_[l], s1 = s1_[l], s2 = s2_[l], s3 = s3_[l];
    for (int k = 0; k < draws; ++k) out[k] = xoshiro128plus_step(s0, s1, s2, s3);
    s0_[l] = s0;
    s1_[l] = s1;
    s2_[l] = s2;
    s3_[l] = s3;
  }

  /// The state words, word k of lane l at `words[k][l]`, for code that keeps the streams in
  /// its own registers (the particle filter's SIMD prediction) and writes them back after.
  void get_state(std::uint32_t (&words)[4][K]) const {
    for (std::size_t l = 0; l < K; ++l) {
      words[0][l] = s0_[l];
      words[1][l] = s1_[l];
      words[2][l] = s2_[l];
      words[3][l] = s3_[l];
    }
  }
  void set_state(const std::uint32_t (&words)[4][K]) {
    for (std::size_t l = 0; l < K; ++l) {
      s0_[l] = words[0][l];
      s1_[l] = words[1][l];
      s2_[l] = words[2][l];
      s3_[l] = words[3][l];
    }
  }

  /// One draw per lane into out[0..K).
  void next_u32(std::uint32_t* out) {
    for (std::size_t l = 0; l < K; ++l)
      out[l] = xoshiro128plus_step(s0_[l], s1_[l], s2_[l], s3_[l]);
  }

 private:
  std::uint32_t s0_[K]{}, s1_[K]{}, s2_[K]{}, s3_[K]{};
};

}  // namespace indoorfuse
