// Calibration of the log-distance model from RSSI-vs-distance samples.
//
// With x_i = 10 log10(d_i) the model of seed eq. 1 is linear in its parameters:
//   r_i = P0 - gamma * x_i + e_i.
// * fit_exponent(): gamma alone for a given P0 = RSSI(1 m), the least-squares problem of seed
//   eq. 3, in closed form gamma = sum x_i (P0 - r_i) / sum x_i^2.
// * fit_joint(): (P0, gamma) together by ordinary least squares (the straight-line fit of r on
//   x), with the classical standard errors of both parameters.
// Residuals are measured minus model (negative = weaker than the curve), the sign of seed
// Table 5.
#pragma once

#include <cstddef>

#include "indoorfuse/base/real.hpp"
#include "indoorfuse/base/span.hpp"
#include "indoorfuse/base/status.hpp"
#include "indoorfuse/ranging/path_loss.hpp"

namespace indoorfuse::ranging {

struct RssiDistanceSample {
  Real distance_m = 0;  ///< > 0
  Real rssi_dbm = 0;
};

struct PathLossFit {
  PathLossModel model;            ///< shadowing_sigma_db is the residual standard deviation.
  std::size_t n = 0;              ///< Samples used.
  Real residual_rms_db = 0;       ///< Root mean square of the residuals.
  Real exponent_stderr = 0;       ///< Standard error of gamma.
  Real rssi_at_1m_stderr_db = 0;  ///< Standard error of P0 (0 when P0 was given).
};

/// Fits gamma with P0 fixed (seed eq. 3). Needs at least one sample away from 1 m.
/// kNonFiniteInput / kInvalidArgument (distance <= 0) for bad samples; kInsufficientData when
/// every sample is at 1 m or the fitted gamma is not positive (RSSI not falling with distance).
[[nodiscard]] Status fit_exponent(Span<const RssiDistanceSample> samples, Real rssi_at_1m_dbm,
                                  PathLossFit* fit);

/// Fits P0 and gamma jointly. Needs samples at two or more distinct distances.
[[nodiscard]] Status fit_joint(Span<const RssiDistanceSample> samples, PathLossFit* fit);

/// residuals_db[i] = samples[i].rssi_dbm - model.rssi_at_dbm(samples[i].distance_m).
/// residuals_db must have samples.size() elements.
[[nodiscard]] Status compute_residuals(const PathLossModel& model,
                                       Span<const RssiDistanceSample> samples,
                                       Span<Real> residuals_db);

}  // namespace indoorfuse::ranging
