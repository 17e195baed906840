// Constants the particle filter's two files share (particle_filter.cpp: configuration,
// spreading and prediction; particle_filter_update.cpp: likelihoods, recovery, resampling and
// the estimate).
#pragma once

#include <cstddef>

#include "indoorfuse/base/real.hpp"

namespace indoorfuse::fusion::detail {

constexpr Real kImpossible = Real(-1e30);  // log-weight of a particle outside the site
/// 10 log10(d) = (5 / log2 10) log2(d^2).
constexpr Real kTenLog10PerLog2Sq = Real(5.0 / 3.32192809488736234787);

/// A scalar FPU (a Cortex-M): the loops that are split into straight-line passes for SIMD on
/// a host keep their fused single pass there, where every extra pass is a load and a store
/// per particle. Same arithmetic, other rounding order (the device report bounds the
/// host/device track difference).
#if defined(__ARM_ARCH_PROFILE) && __ARM_ARCH_PROFILE == 'M'
#define INDOORFUSE_PF_SCALAR 1
#else
#define INDOORFUSE_PF_SCALAR 0
#endif

/// Particles per block in the loops that take the beacons (or another inner loop) outside:
/// small enough for the block's scratch to stay in L1 and on a small stack, large enough to
/// amortise the per-block work.
constexpr std::size_t kBlock = 32;

/// Lanes of the per-lane partial sums and maxima: 8 floats fill an AVX register, two SSE ones.
constexpr std::size_t kLanes = 8;
static_assert(kLanes == 8, "the lane accumulators below list eight initial values");

/// A running maximum kept per lane, so that the loop feeding it has no loop-carried branch or
/// serial dependency and vectorises (a float max reduction does not, without -ffast-math).
struct LaneMax {
  Real lane[kLanes] = {kImpossible, kImpossible, kImpossible, kImpossible,
                       kImpossible, kImpossible, kImpossible, kImpossible};
  void add(const Real* v, std::size_t n) {
    std::size_t i = 0;
    for (; i + kLanes <= n; i += kLanes) {
      for (std::size_t l = 0; l < kLanes; ++l) lane[l] = v[i + l] > lane[l] ? v[i + l] : lane[l];
    }
    for (; i < n; ++i) lane[0] = v[i] > lane[0] ? v[i] : lane[0];
  }
  Real value() const {
    Real m = lane[0];
    for (std::size_t l = 1; l < kLanes; ++l) m = lane[l] > m ? lane[l] : m;
    return m;
  }
};

/// A running sum kept per lane (the normaliser's sums of weights and squared weights): the
/// loop feeding it has no serial dependency, so it vectorises; the lanes are added at the end.
struct LaneSum {
  Real lane[kLanes] = {0, 0, 0, 0, 0, 0, 0, 0};
  Real value() const {
    Real s = 0;
    for (std::size_t l = 0; l < kLanes; ++l) s += lane[l];
    return s;
  }
};

/// v[i] <- v[0] + ... + v[i], in kLanes contiguous segments summed side by side (independent
/// add chains instead of one serial chain), then each segment shifted by the totals before it.
/// Non-decreasing for non-negative v: a segment's first sum is its offset plus a value >= 0.
inline void inclusive_prefix_sum(Real* v, std::size_t n) {
#if INDOORFUSE_PF_SCALAR
  Real sum = 0;
  for (std::size_t i = 0; i < n; ++i) {
    sum += v[i];
    v[i] = sum;
  }
#else
  const std::size_t len = n / kLanes;
  Real acc[kLanes] = {0, 0, 0, 0, 0, 0, 0, 0};
  for (std::size_t i = 0; i < len; ++i) {
    for (std::size_t s = 0; s < kLanes; ++s) {
      acc[s] += v[s * len + i];
      v[s * len + i] = acc[s];
    }
  }
  Real offset = acc[0];
  for (std::size_t s = 1; s < kLanes; ++s) {
    Real* const seg = v + s * len;
    for (std::size_t i = 0; i < len; ++i) seg[i] += offset;
    offset += acc[s];
  }
  for (std::size_t i = kLanes * len; i < n; ++i) {
    offset += v[i];
    v[i] = offset;
  }
#endif
}

}  // namespace indoorfuse::fusion::detail
