// Radio consistency for the tight particle filter: per-beacon RSSI offsets learned online while
// the steps carry the position, and a scan gate that falls back to dead reckoning while the
// radio as a whole contradicts the motion.
//
// Every scan, before the likelihood update, each heard beacon's reading is compared with what
// the motion-predicted cloud expects. Linearising the path-loss model at the cloud's mean mu
// (covariance P):
//   h(mu) = P0 - 10 gamma log10 d(mu),   g = dh/dx = -(10 gamma / ln 10) (mu - a) / d^2,
//   innovation  e = rssi - b - h(mu),    S = g' P g + sigma^2 + p_b,    nis = e^2 / S,
// with b the beacon's learned offset and p_b its variance. For a beacon that agrees with the
// motion, nis ~ chi2(1).
//  * Offset: b is a scalar Kalman state per beacon, N(0, bias_prior_sigma_db^2) when first heard,
//    random walk bias_walk_db_per_sqrt_s; each scan updates it with e clipped to 3 sqrt(S) (an
//    outlier moves it no more than a 3-sigma reading). A phone differs from the calibration
//    phone by a few dB, a body or a shelf adds its own loss: the offset absorbs what is constant.
//    Offsets are learned only with inertial motion (learn_offsets): without steps the cloud comes
//    from these same readings, and an offset would absorb the tag's movement instead.
//  * Anchor shift (anchor_prior_sigma_m > 0, decision 0019): the offset and a correction of the
//    beacon's mapped position form one three-state Kalman filter; since h depends on mu - a,
//    the reading's row is H = (1, -g'), and the shift becomes observable as the walker passes
//    the beacon from different sides. The model is then evaluated at the corrected anchor and
//    S carries H Sigma H' in place of p_b.
//  * Gate: the summed nis of the scan against the chi-square quantile for as many degrees of
//    freedom as beacons heard (Wilson-Hilferty, gate_z standard deviations, 99.9 % by default):
//    a scan beyond it is not used, and the engine reports its estimate as dead reckoning
//    (Status::kDeadReckoning) until a scan passes again. The cloud widens with every step while
//    the radio is refused, so S grows and a radio that was right (the steps drifted) passes
//    again: the gate cannot lock the filter out for good.
// The adjusted readings carry rssi - b and sigma sqrt(sigma^2 + p_b); the particle filter caps
// each beacon's squared residual (ParticleFilterConfig::rssi_outlier_cap_sigma), the log of a
// Gaussian-plus-uniform mixture, so one wild reading cannot empty the cloud.
//
// Memory: kMaxHeardBeacons slots keyed by beacon index, the one updated longest ago reused when
// a new beacon is heard. No heap; O(beacons heard) per scan.
#pragma once

#include <cstddef>
#include <cstdint>

#include "indoorfuse/base/capacity.hpp"
#include "indoorfuse/base/chi_square.hpp"
#include "indoorfuse/base/matrix.hpp"
#include "indoorfuse/base/real.hpp"
#include "indoorfuse/base/span.hpp"
#include "indoorfuse/base/status.hpp"
#include "indoorfuse/base/time.hpp"
#include "indoorfuse/fusion/particle_filter.hpp"
#include "indoorfuse/fusion/radio_front_end.hpp"

namespace indoorfuse::fusion {

struct RadioMonitorConfig {
  bool enabled = true;
  Real bias_prior_sigma_db = Real(6);         ///< Offset prior of a newly heard beacon.
  Real bias_walk_db_per_sqrt_s = Real(0.05);  ///< Random walk of each offset.
  Real gate_z = Real(3.09);  ///< Scan gate: chi-square quantile at this z (99.9 %).
  /// Shadowing decorrelation distance (m of walking) for readings taken while the steps carry
  /// the position; 0: off. Two readings of a beacon taken d metres of walking apart share their
  /// error with correlation shadowing_repeat_corr * exp(-d / this) (decision 0021). Each slot
  /// counts the readings used where the walker is (the count decays by exp(-d / this) as the
  /// steps add up); a new reading among m such readings adds what one reading of an
  /// equicorrelated block adds, info(m + 1) - info(m) with info(n) = n / (1 + (n - 1) rho0)
  /// (linear below one reading), and its sigma^2 is scaled by the inverse, at most
  /// shadowing_max_inflation. A walker standing still thus gathers at most about 1 / rho0
  /// readings' worth from a beacon, however long it stands.
  Real shadowing_corr_m = 0;
  /// rho0: the correlation of two readings taken at the same spot (the shadowing's share of a
  /// reading's error; the rest, fading and receiver noise, is fresh in every reading); in [0, 1].
  Real shadowing_repeat_corr = Real(1);
  Real shadowing_max_inflation = Real(16);
  /// Prior sd (m, per axis) of each beacon's mapped position; 0: the map is taken as exact.
  /// A beacon that declares its own (BeaconInfo::position_sigma_m >= 0, the site file's
  /// "position_sigma_m") has that one instead.
  /// Above 0 each beacon's slot also learns a position correction with its offset (one
  /// three-state Kalman filter: offset, east and north shift), from the same innovations
  /// while the steps carry the position: a beacon mapped metres from where it hangs is moved
  /// to where its readings put it as the walker passes it from different sides.
  Real anchor_prior_sigma_m = 0;

  [[nodiscard]] Status validate() const;
};

/// The factor on a reading's sigma^2 when m readings (a real count, decayed with distance) of
/// its beacon already share its shadowing with correlation rho0: 1 / (info(m + 1) - info(m)),
/// info(n) = n / (1 + (n - 1) rho0) (n for n < 1), at most cap (RadioMonitorConfig::
/// shadowing_max_inflation). 1 for m = 0, (1 + rho0) / (1 - rho0) for m = 1, the cap for
/// rho0 = 1 and m >= 1.
Real shared_shadowing_inflation(Real m, Real rho0, Real cap);

/// What the monitor concluded about one scan.
struct RadioAssessment {
  Real scan_nis = 0;  ///< Summed normalised innovation squared of the scan.
  Real gate = 0;      ///< The chi-square bound it was held against.
  std::size_t beacons = 0;
  bool consistent = true;  ///< scan_nis <= gate: the scan may update the filter.
};

struct RadioMonitorDiagnostics {
  std::uint32_t scans = 0;
  std::uint32_t gated_scans = 0;  ///< Scans refused by the gate.
};

class RadioMonitor {
 public:
  explicit RadioMonitor(const RadioMonitorConfig& config = {});

  /// Assesses the readings `heard` (beacon indices in `beacon_index`, same order) against the
  /// predicted cloud (mean, covariance) at time t, learns the offsets when learn_offsets, and
  /// writes the adjusted readings to `adjusted` (same size); a scan the gate refuses teaches the
  /// offsets nothing. kInvalidConfig, kNonFiniteInput, kCapacityExceeded (> kMaxHeardBeacons).
  /// With `floors`, each beacon (on its `beacon_floors` entry) is modelled as `from_floor` sees
  /// it: the storeys between in the distance, the slabs' loss in the model.
  [[nodiscard]] Status assess(Timestamp t, Span<const BeaconRssi> heard,
                              const std::size_t* beacon_index, Vec2 mean_m,
                              const Mat2& covariance_m2, bool learn_offsets, BeaconRssi* adjusted,
                              RadioAssessment* out, const FloorModel* floors = nullptr,
                              std::int32_t from_floor = 0,
                              const std::int8_t* beacon_floors = nullptr,
                              const std::int16_t* beacon_fields = nullptr);

  /// The site's beacon table (the caller's, outliving the monitor; indexed as beacon_index):
  /// a beacon whose position_sigma_m is >= 0 has that position prior instead of the config's.
  /// Empty (the default): every beacon the config's.
  void set_site(Span<const BeaconInfo> beacons) { site_ = beacons; }
  /// The radio map (the particle filter's, already validated; null: none): a reading with a
  /// field (assess's beacon_fields, as ParticleFilter::update_rssi's) is predicted from the map at the cloud (its slope the map's gradient), and its
  /// beacon's position is not learned (the map does not depend on it).
  void set_radio_map(const RadioMap* map) { map_ = map; }

  /// A beacon's learned offset and its standard deviation; false if the monitor holds nothing
  /// for it.
  bool beacon_offset(std::size_t beacon_index, Real* bias_db, Real* bias_sigma_db) const;
  /// A beacon's learned anchor correction (zero unless its position prior is above 0); false if the
  /// monitor holds nothing for it.
  bool beacon_shift(std::size_t beacon_index, Vec2* shift_m) const;

  const RadioMonitorDiagnostics& diagnostics() const { return diag_; }
  /// The steps walked since the last call, in metres (the back end calls it at every step):
  /// the distance shadowing decorrelates with (shadowing_corr_m).
  void walked(Real metres) { walked_m_ += metres; }
  void reset();

 private:
  struct Slot {
    std::size_t beacon_index = 0;
    bool used = false;
    Timestamp last_t;
    Real bias_db = 0;
    Vec2 shift_m;         ///< Learned anchor correction (a position prior above 0).
    bool shifts = false;  ///< Its beacon's position prior is above 0: the shift is learned.
    /// Covariance of (offset dB, shift x m, shift y m); only cov[0][0], the offset's variance,
    /// is used when the map is taken as exact.
    Real cov[3][3] = {};
    bool has_used = false;  ///< used_walked_m holds the odometer at its last reading used.
    Real used_walked_m = 0;
    /// Readings of the beacon used where the walker is, each discounted by exp(-d /
    /// shadowing_corr_m) for the distance d walked since it was taken.
    Real shared_readings = 0;
  };
  Slot& slot_for(std::size_t beacon_index, Timestamp t);

  RadioMonitorConfig config_;
  bool config_ok_;
  Span<const BeaconInfo> site_;
  const RadioMap* map_ = nullptr;
  Slot slots_[kMaxHeardBeacons];
  RadioMonitorDiagnostics diag_;
  /// The steps' summed lengths since the reset (walked()). Float: at a metre per step its
  /// spacing stays under a millimetre for the first 8 km.
  Real walked_m_ = 0;
};

}  // namespace indoorfuse::fusion
