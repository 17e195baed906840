// Upper quantiles of the chi-square distribution, for consistency gates.
#pragma once

#include <cmath>
#include <cstddef>

#include "indoorfuse/base/real.hpp"

namespace indoorfuse {

/// Upper quantile of the chi-square distribution with k degrees of freedom at z standard normal
/// deviations (Wilson-Hilferty: k (1 - 2/(9k) + z sqrt(2/(9k)))^3). At z = 3.09 (99.9 %) it
/// errs 3 % high for k = 1, 2 % for k = 2, less above. 0 for k = 0.
inline Real chi_square_quantile(std::size_t k, Real z) {
  if (k == 0) return 0;
  const Real kk = static_cast<Real>(k);
  const Real a = Real(2) / (Real(9) * kk);
  const Real c = Real(1) - a + z * std::sqrt(a);
  return kk * c * c * c;
}

}  // namespace indoorfuse
