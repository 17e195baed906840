// Log-distance path-loss model (seed report eq. 1) and its inverse (eq. 4).
//
//   RSSI(d) = RSSI(1 m) - 10 * gamma * log10(d / 1 m) + X,   X ~ N(0, sigma^2)   [dBm]
//   d(RSSI) = 10^((RSSI(1 m) - RSSI) / (10 * gamma))                             [m]
//
// Because the noise is Gaussian in dB, the range estimate of eq. 4 is log-normal: it is the
// median of the distance distribution, not its mean. The range variance below is the first-order
// (delta-method) propagation of sigma through eq. 4:
//   sigma_d = d * ln(10) * sigma / (10 * gamma).
#pragma once

#include "indoorfuse/base/real.hpp"
#include "indoorfuse/base/status.hpp"

namespace indoorfuse::ranging {

struct PathLossModel {
  Real rssi_at_1m_dbm = Real(-59);    ///< Gamma(d0) with d0 = 1 m.
  Real exponent = Real(2);            ///< gamma, > 0.
  Real shadowing_sigma_db = Real(4);  ///< sigma of X in eq. 1, >= 0.

  [[nodiscard]] Status validate() const;

  /// Noise-free RSSI at distance_m > 0 (eq. 1 without X).
  Real rssi_at_dbm(Real distance_m) const;

  /// Range from an RSSI reading (eq. 4). Always > 0 for finite input.
  Real range_m(Real rssi_dbm) const;

  /// Variance of range_m() at a given range from the shadowing sigma (delta method).
  Real range_variance_m2(Real range_m) const;
};

}  // namespace indoorfuse::ranging
