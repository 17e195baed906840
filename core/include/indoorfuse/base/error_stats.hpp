// The error-statistics shape used in every table of the seed report (Tables 4-11): n, mean,
// standard deviation, min, max, range, 25/50/75/90th percentiles and the interquartile range.
#pragma once

#include <cstddef>

#include "indoorfuse/base/real.hpp"
#include "indoorfuse/base/span.hpp"
#include "indoorfuse/base/status.hpp"

namespace indoorfuse {

struct ErrorStats {
  std::size_t n = 0;
  Real mean = 0;
  Real std = 0;  ///< Sample standard deviation (divisor n - 1; 0 when n == 1).
  Real min = 0;
  Real max = 0;
  Real range = 0;
  Real p25 = 0;
  Real p50 = 0;
  Real p75 = 0;
  Real p90 = 0;
  Real iqr = 0;
  Real rmse = 0;  ///< Root mean square of the values (Table 7 reports it for |a| - |g|).
};

/// Percentile p in [0, 1] of ascending-sorted values by linear interpolation between closest
/// ranks (Hyndman & Fan type 7, the default of numpy and R). Precondition: n >= 1.
Real percentile_sorted(Span<const Real> sorted, Real p);

/// Summarises values, sorting them in place (the caller passes a copy it may reorder).
/// Returns kNoData for an empty span and kNonFiniteInput if any value is NaN or infinite
/// (stats is then left unchanged).
[[nodiscard]] Status summarize_in_place(Span<Real> values, ErrorStats* stats);

}  // namespace indoorfuse
