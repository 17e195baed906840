// Scalar type of the portable core.
//
// The core computes in `float` by default: the target MCUs (ESP32-S3, Cortex-M4F) have a
// single-precision FPU only, and double there is emulated in software. Define
// INDOORFUSE_REAL_DOUBLE=1 when building the core to switch every stage to `double`; the test
// suite is built and run in both configurations.
#pragma once

#include <limits>

namespace indoorfuse {

#if defined(INDOORFUSE_REAL_DOUBLE) && INDOORFUSE_REAL_DOUBLE
using Real = double;
#else
using Real = float;
#endif

/// Machine epsilon of Real, for tolerances that scale with the build's precision.
constexpr Real kRealEpsilon = std::numeric_limits<Real>::epsilon();
constexpr Real kRealInfinity = std::numeric_limits<Real>::infinity();
constexpr Real kPi = Real(3.14159265358979323846);
constexpr Real kLn10 = Real(2.30258509299404568402);

/// True when x is neither NaN nor infinite. Written without <cmath> classification so that it
/// stays correct under -ffast-math style flags on the MCU build.
constexpr bool is_finite(Real x) {
  return x == x && x <= std::numeric_limits<Real>::max() && x >= -std::numeric_limits<Real>::max();
}

}  // namespace indoorfuse
