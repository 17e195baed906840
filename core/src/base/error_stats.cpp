#include "indoorfuse/base/error_stats.hpp"

#include <algorithm>
#include <cmath>

namespace indoorfuse {

Real percentile_sorted(Span<const Real> sorted, Real p) {
  const std::size_t n = sorted.size();
  if (n == 1) return sorted[0];
  const Real rank = p * static_cast<Real>(n - 1);
  const auto lo = static_cast<std::size_t>(rank);
  if (lo + 1 >= n) return sorted[n - 1];
  const Real frac = rank - static_cast<Real>(lo);
  return sorted[lo] + frac * (sorted[lo + 1] - sorted[lo]);
}

Status summarize_in_place(Span<Real> values, ErrorStats* stats) {
  const std::size_t n = values.size();
  if (n == 0) return Status::kNoData;
  for (Real v : values) {
    if (!is_finite(v)) return Status::kNonFiniteInput;
  }
  std::sort(values.begin(), values.end());

  // Two passes with a shifted mean keep float accuracy on long runs of similar values.
  Real sum = 0;
  Real sum_sq = 0;
  for (Real v : values) {
    sum += v;
    sum_sq += v * v;
  }
  const Real mean = sum / static_cast<Real>(n);
  Real centred_sq = 0;
  for (Real v : values) centred_sq += (v - mean) * (v - mean);

  ErrorStats s;
  s.n = n;
  s.mean = mean;
  s.std = n > 1 ? std::sqrt(centred_sq / static_cast<Real>(n - 1)) : Real(0);
  s.min = values[0];
  s.max = values[n - 1];
  s.range = s.max - s.min;
  const Span<const Real> sorted(values.data(), n);
  s.p25 = percentile_sorted(sorted, Real(0.25));
  s.p50 = percentile_sorted(sorted, Real(0.50));
  s.p75 = percentile_sorted(sorted, Real(0.75));
  s.p90 = percentile_sorted(sorted, Real(0.90));
  s.iqr = s.p75 - s.p25;
  s.rmse = std::sqrt(sum_sq / static_cast<Real>(n));
  *stats = s;
  return Status::kOk;
}

}  // namespace indoorfuse
