// Per-beacon path-loss calibration with a pooled fallback: the one rule the demo and the
// accuracy protocols calibrate beacons by. Each beacon's log-distance model (seed eq. 3-4) is
// fitted jointly (P0, gamma, sigma) to its own RSSI-distance samples; a beacon with too few
// samples, a failed fit or an implausible exponent takes the fit pooled over all beacons.
#pragma once

#include <cstddef>
#include <vector>

#include "indoorfuse/ranging/path_loss.hpp"
#include "indoorfuse/ranging/path_loss_fit.hpp"

namespace indoorfuse::host {

struct BeaconSample {
  std::size_t beacon = 0;
  ranging::RssiDistanceSample sample;
};

struct BeaconFitRule {
  std::size_t min_samples = 30;
  Real min_exponent = Real(0.5);  ///< A beacon's own fit is kept for exponents in (min, max).
  Real max_exponent = Real(6);
  /// The model when even the pooled fit fails.
  ranging::PathLossModel fallback;
};

struct BeaconFits {
  std::vector<ranging::PathLossModel> models;  ///< One per beacon.
  std::vector<bool> own;                       ///< The beacon's own fit was kept.
  ranging::PathLossFit pooled;                 ///< pooled.model is rule.fallback when it failed.
  bool pooled_ok = false;
};

/// `samples` in the order they were read (the pooled fit sums them in that order).
BeaconFits fit_beacons(const std::vector<BeaconSample>& samples, std::size_t beacons, const BeaconFitRule& rule);

}  // namespace indoorfuse::host
