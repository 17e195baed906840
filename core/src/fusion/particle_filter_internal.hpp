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

/// Particles per block in the loops that take the beacons (or another inner loop) outside:
/// small enough for the block's scratch to stay in L1 and on a small stack, large enough to
/// amortise the per-block work.
constexpr std::size_t kBlock = 32;

/// Lanes of the per-lane partial sums and maxima: 8 floats fill an AVX register, two SSE ones.
constexpr std::size_t kLanes = 8;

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

}  // namespace indoorfuse::fusion::detail
