// The particle filter's lane helpers (core/src/fusion/particle_lanes.hpp) against the scalar
// functions they stand for: every lane must give the scalar function's bits, so that the
// host's SIMD loops weigh and move particles as the device's scalar loops do.
#include "fusion/particle_lanes.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <vector>

#include "indoorfuse/base/fast_math.hpp"
#include "indoorfuse/base/rng.hpp"

namespace indoorfuse::fusion::detail::lanes {
namespace {

/// Applies `vector_fn` to `xs` a vector at a time and expects each lane bit-equal to
/// `scalar_fn` of its argument.
template <class VectorFn, class ScalarFn>
void expect_lanes_equal(const std::vector<Real>& xs, VectorFn vector_fn, ScalarFn scalar_fn,
                        const char* what) {
  ASSERT_EQ(xs.size() % kN, 0u);
  for (std::size_t i = 0; i < xs.size(); i += kN) {
    const RealV out = vector_fn(load(&xs[i]));
    for (std::size_t l = 0; l < kN; ++l) {
      const Real want = scalar_fn(xs[i + l]);
      const Real got = out[l];
      ASSERT_EQ(std::memcmp(&want, &got, sizeof want), 0)
          << what << "(" << xs[i + l] << "): " << got << " vs " << want;
    }
  }
}

std::vector<Real> grid(double lo, double hi, std::size_t n) {
  std::vector<Real> v(n);
  for (std::size_t i = 0; i < n; ++i)
    v[i] = static_cast<Real>(lo + (hi - lo) * static_cast<double>(i) / static_cast<double>(n - 1));
  return v;
}

TEST(ParticleLanes, ExpMatchesFastExpEverywhere) {
  std::vector<Real> xs = grid(-200, 120, 64000);
  for (Real x : {Real(-87), Real(-86.999), Real(88), Real(88.001), Real(0), Real(-0.0), Real(-1e30),
                 Real(1e30)})
    xs.push_back(x);
  while (xs.size() % kN != 0) xs.push_back(0);
  expect_lanes_equal(
      xs, [](const RealV& x) { return exp(x); }, [](Real x) { return fast_exp(x); }, "exp");
}

TEST(ParticleLanes, ExpNonpositiveMatchesForWeightsAndImpossibleOnes) {
  std::vector<Real> xs = grid(-200, 0, 64000);
  for (Real x : {Real(-87), Real(-86.999), Real(-86.6), Real(-1e30), Real(-3e38), Real(-0.0)})
    xs.push_back(x);
  while (xs.size() % kN != 0) xs.push_back(0);
  expect_lanes_equal(
      xs, [](const RealV& x) { return exp_nonpositive(x); },
      [](Real x) { return fast_exp_nonpositive(x); }, "exp_nonpositive");
}

TEST(ParticleLanes, Log2CoarseMatchesOverEveryDistanceSquared) {
  std::vector<Real> xs;
  for (double e = -7; e < 24; e += 0.001) xs.push_back(static_cast<Real>(std::exp2(e)));
  while (xs.size() % kN != 0) xs.push_back(1);
  expect_lanes_equal(
      xs, [](const RealV& x) { return log2_coarse(x); }, [](Real x) { return fast_log2_coarse(x); },
      "log2_coarse");
}

TEST(ParticleLanes, StreamsAndNibbleVariatesAreRngLanesOnes) {
  // The vector streams, seeded from RngLanes' state, draw what RngLanes draws lane by lane; the
  // two variates of a draw are its nibble sums, centred on 30 and scaled.
  RngLanes<kN> reference(1234);
  std::uint32_t words[4][kN];
  reference.get_state(words);
  RngV r;
  std::memcpy(&r.s0, words[0], sizeof r.s0);
  std::memcpy(&r.s1, words[1], sizeof r.s1);
  std::memcpy(&r.s2, words[2], sizeof r.s2);
  std::memcpy(&r.s3, words[3], sizeof r.s3);
  const Real scale = Real(0.25);
  for (int k = 0; k < 1000; ++k) {
    std::uint32_t want[kN];
    reference.next_u32(want);
    const U32V got = r.next();
    RealV lo, hi;
    nibble_pair(got, scale, &lo, &hi);
    for (std::size_t l = 0; l < kN; ++l) {
      ASSERT_EQ(got[l], want[l]) << "draw " << k << " lane " << l;
      std::uint32_t sum_lo = 0, sum_hi = 0;
      for (int nib = 0; nib < 4; ++nib) sum_lo += (want[l] >> (4 * nib)) & 0xFu;
      for (int nib = 4; nib < 8; ++nib) sum_hi += (want[l] >> (4 * nib)) & 0xFu;
      ASSERT_EQ(lo[l], static_cast<Real>(static_cast<std::int32_t>(sum_lo) - 30) * scale);
      ASSERT_EQ(hi[l], static_cast<Real>(static_cast<std::int32_t>(sum_hi) - 30) * scale);
    }
  }
}

TEST(ParticleLanes, MaxIsTheTernaryWithItsNaNsAndZeros) {
  const Real nan = std::numeric_limits<Real>::quiet_NaN();
  const std::vector<Real> values = {Real(-2), Real(-0.0), Real(0), Real(0.01), Real(0.0099), Real(3e38), nan};
  for (Real a : values) {
    for (Real b : values) {
      const RealV m = max(splat(a), splat(b));
      const Real want = a > b ? a : b;
      for (std::size_t l = 0; l < kN; ++l) {
        const Real got = m[l];
        ASSERT_EQ(std::memcmp(&got, &want, sizeof got), 0) << a << " " << b;
      }
    }
  }
}

TEST(ParticleLanes, PartialVectorsAndMasks) {
  Real data[kN], out[kN];
  for (std::size_t l = 0; l < kN; ++l) data[l] = static_cast<Real>(l + 1);
  for (std::size_t n = 0; n <= kN; ++n) {
    const RealV v = load_n(data, n);
    const RealV f = first_lanes_or(v, n, Real(-7));
    for (std::size_t l = 0; l < kN; ++l) {
      out[l] = Real(99);
      EXPECT_EQ(v[l], l < n ? data[l] : Real(0)) << n;
      EXPECT_EQ(f[l], l < n ? data[l] : Real(-7)) << n;
    }
    store_n(out, v * Real(2), n);
    for (std::size_t l = 0; l < kN; ++l) EXPECT_EQ(out[l], l < n ? 2 * data[l] : Real(99)) << n;
  }
  for (std::size_t l = 0; l < kN; ++l) {
    RealV x{};
    x[l] = 1;
    EXPECT_TRUE(any(x > Real(0.5))) << l;
    EXPECT_FALSE(any(x > Real(1.5))) << l;
  }
}

}  // namespace
}  // namespace indoorfuse::fusion::detail::lanes
