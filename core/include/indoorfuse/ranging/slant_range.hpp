// From a slant range to the horizontal one: a beacon mounted dz above (or below) the receiver
// at slant range r is sqrt(r^2 - dz^2) away on the floor plan. The variance follows the
// derivative d(horizontal) / d(slant) = r / horizontal, capped at 10: near the foot of a beacon
// the horizontal range says little, and its variance must say so without going infinite.
#pragma once

#include <cmath>

#include "indoorfuse/base/real.hpp"

namespace indoorfuse::ranging {

struct HorizontalRange {
  Real range_m = 0;
  Real range_var_m2 = 0;
};

/// Horizontal range and variance for a slant range `slant_m` with variance `slant_var_m2` and
/// a height difference `dz_m`. A slant range shorter than |dz| (noise) gives 0.1 m.
inline HorizontalRange horizontal_range(Real slant_m, Real slant_var_m2, Real dz_m) {
  if (dz_m == 0) return {slant_m, slant_var_m2};
  const Real h2 = slant_m * slant_m - dz_m * dz_m;
  const Real horizontal = h2 > Real(0.01) ? std::sqrt(h2) : Real(0.1);
  const Real gain = slant_m / horizontal < Real(10) ? slant_m / horizontal : Real(10);
  return {horizontal, slant_var_m2 * gain * gain};
}

}  // namespace indoorfuse::ranging
