// The Cramér-Rao lower bound of a position observed through log-distance RSSI (seed eq. 1 with
// Gaussian shadowing): J = sum k_i (b_i / sigma_i)^2 g_i g_i^T, b_i = 10 gamma_i / ln 10,
// g_i = (p - a_i) / d_i^2 (d_i the slant distance, at least 0.1 m), k_i readings of anchor i;
// the bound on the RMS position error is sqrt(trace(J^-1)). It assumes independent readings
// and an unbiased estimator without prior: a floor, not a target.
#pragma once

#include <vector>

namespace indoorfuse::host {

struct CrlbAnchorTerm {
  double dx_m = 0, dy_m = 0;  ///< Horizontal offset of the position from the anchor.
  double slant_m = 0;         ///< Slant distance (heights included).
  double exponent = 2;        ///< gamma.
  double sigma_db = 4;        ///< Shadowing sigma.
  double readings = 1;        ///< Independent readings of this anchor.
};

/// sqrt(trace(J^-1)) [m]; negative when J is singular (fewer than two directions).
double rssi_position_crlb_m(const std::vector<CrlbAnchorTerm>& terms);

}  // namespace indoorfuse::host
