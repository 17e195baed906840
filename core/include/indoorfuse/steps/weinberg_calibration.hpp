// Weinberg coefficient from walks of known length (seed report eq. 36).
//
// Each detected step i of a walk of known length D with N steps is taken to be D / N long
// (the seed's walks kept a fixed stride on tape marks), and kappa minimises the sum of absolute
// deviations  sum_i | D/N - kappa * s_i |  with s_i = (a_peak - a_trough)^(1/4). Written as
// sum_i s_i | D/(N s_i) - kappa |, the minimiser is the s-weighted median of D/(N s_i), which is
// computed exactly here (no iterative solver). Several walks pool their steps.
#pragma once

#include <cstddef>

#include "indoorfuse/base/real.hpp"
#include "indoorfuse/base/span.hpp"
#include "indoorfuse/base/status.hpp"

namespace indoorfuse::steps {

struct WeinbergSample {
  Real step_length_m = 0;  ///< Target length of this step (D / N of its walk).
  Real swing_mps2 = 0;     ///< a_peak - a_trough of this step.
};

/// Scratch for fit_weinberg_kappa: one per sample.
struct KappaCandidate {
  Real value = 0;
  Real weight = 0;
};

/// Least-absolute-deviation kappa (seed eq. 36). scratch must hold samples.size() entries.
/// kInsufficientData when no sample has a positive swing and length; kNonFiniteInput.
[[nodiscard]] Status fit_weinberg_kappa(Span<const WeinbergSample> samples,
                                        Span<KappaCandidate> scratch, Real* kappa);

/// How far a new walk's step-length scale may stray from the calibrated kappa: the walks'
/// own kappas (each fitted on its walk alone) disagree by a relative sample variance s^2 with
/// n - 1 degrees of freedom; `prior_relative_sd` (what the filter assumes without calibration
/// walks) counts as one degree more, the conjugate (scaled inverse chi-square) pooling:
///   sqrt((prior^2 + (n - 1) s^2) / n).
/// Two walks that agree by chance cannot make the prior vanish, many walks outweigh it. A
/// filter with a step-scale state starts it with this spread (pf.step_scale_init_sigma) when
/// its kappa came from such walks (docs/decisions/0018-step-scale-from-the-calibration.md).
/// kInsufficientData below two walks; kNonFiniteInput; kInvalidArgument (a kappa <= 0 or a
/// negative prior).
[[nodiscard]] Status kappa_scale_spread(Span<const Real> per_walk_kappa, Real prior_relative_sd, Real* relative_sd);

}  // namespace indoorfuse::steps
