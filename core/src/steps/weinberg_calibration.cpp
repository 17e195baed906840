#include "indoorfuse/steps/weinberg_calibration.hpp"

#include <algorithm>
#include <cmath>

namespace indoorfuse::steps {

Status fit_weinberg_kappa(Span<const WeinbergSample> samples, Span<KappaCandidate> scratch,
                          Real* kappa) {
  if (scratch.size() < samples.size()) return Status::kInvalidArgument;
  std::size_t n = 0;
  Real total_weight = 0;
  for (const WeinbergSample& s : samples) {
    if (!is_finite(s.step_length_m) || !is_finite(s.swing_mps2)) return Status::kNonFiniteInput;
    if (!(s.swing_mps2 > 0) || !(s.step_length_m > 0)) continue;
    const Real root = std::sqrt(std::sqrt(s.swing_mps2));
    scratch[n++] = {s.step_length_m / root, root};
    total_weight += root;
  }
  if (n == 0) return Status::kInsufficientData;
  std::sort(scratch.begin(), scratch.begin() + n,
            [](const KappaCandidate& a, const KappaCandidate& b) { return a.value < b.value; });
  // Weighted median: the first value where the cumulative weight reaches half the total.
  Real cumulative = 0;
  for (std::size_t i = 0; i < n; ++i) {
    cumulative += scratch[i].weight;
    if (cumulative >= total_weight * Real(0.5)) {
      *kappa = scratch[i].value;
      return Status::kOk;
    }
  }
  *kappa = scratch[n - 1].value;
  return Status::kOk;
}

Status kappa_scale_spread(Span<const Real> per_walk_kappa, Real prior_relative_sd, Real* relative_sd) {
  const std::size_t n = per_walk_kappa.size();
  if (n < 2) return Status::kInsufficientData;
  if (!is_finite(prior_relative_sd)) return Status::kNonFiniteInput;
  if (prior_relative_sd < 0) return Status::kInvalidArgument;
  Real mean = 0;
  for (Real k : per_walk_kappa) {
    if (!is_finite(k)) return Status::kNonFiniteInput;
    if (!(k > 0)) return Status::kInvalidArgument;
    mean += k;
  }
  mean /= static_cast<Real>(n);
  Real ss = 0;  // sum of squared relative deviations: (n - 1) s^2
  for (Real k : per_walk_kappa) ss += (k - mean) * (k - mean) / (mean * mean);
  *relative_sd = std::sqrt((prior_relative_sd * prior_relative_sd + ss) / static_cast<Real>(n));
  return Status::kOk;
}

}  // namespace indoorfuse::steps
