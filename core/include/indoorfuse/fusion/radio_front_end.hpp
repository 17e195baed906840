// The radio front end: adverts in, per-scan observations out.
//
// Each advert updates its beacon's EWMA (seed eq. 2) in the smoother's working set. At a scan
// end the front end turns every beacon with a fresh smoothed value into
//   * a range observation for trilateration: the path-loss range (seed eq. 4) and its variance,
//     made horizontal when heights count (ranging/slant_range.hpp);
//   * an RSSI observation for the tight particle filter, for the beacons heard since the last
//     scan end only: a silent beacon's smoothed value is evidence already weighed.
#pragma once

#include <cstddef>

#include "indoorfuse/base/capacity.hpp"
#include "indoorfuse/base/real.hpp"
#include "indoorfuse/base/span.hpp"
#include "indoorfuse/base/status.hpp"
#include "indoorfuse/base/time.hpp"
#include "indoorfuse/fusion/particle_filter.hpp"
#include "indoorfuse/ranging/path_loss.hpp"
#include "indoorfuse/rssi/rssi_smoother.hpp"
#include "indoorfuse/trilateration/trilaterator.hpp"

namespace indoorfuse::fusion {

/// One beacon as the engine knows it: position and calibrated radio.
struct BeaconInfo {
  Vec2 position_m;
  ranging::PathLossModel model;
  Real height_m = 0;       ///< Above the floor; used when RadioFrontEndConfig::use_heights is set.
  std::int32_t floor = 0;  ///< The storey it is on (a multi-floor site; 0 otherwise).
  /// How far position_m may be from where the beacon hangs (sd per axis, m): the radio
  /// monitor learns this beacon's position correction with that prior (decision 0019). Below
  /// 0: the config's radio.anchor_prior_sigma_m; 0: the position is exact.
  Real position_sigma_m = -1;
  /// Its field in the site's radio map (SiteInfo::radio_map; at most kMaxRadioMapField), or -1:
  /// the particle filter weighs its readings against the path-loss model (ranges always come
  /// from the model).
  std::int32_t map_field = -1;
  /// A mapped beacon's reading spread about the map [dB] (the map's held-out error; > 0), in
  /// place of the model's shadowing sigma in the particle filter's likelihood.
  Real map_sigma_db = 0;
};

struct RadioFrontEndConfig {
  rssi::RssiSmootherConfig rssi;
  /// Shadowing sigma for beacons whose calibration gives none.
  Real default_sigma_db = Real(4);
  /// The tight likelihood's sigma is the beacon's sigma times this: shadowing is correlated in
  /// space, so successive scans are not independent evidence and the nominal sigma overweights
  /// them.
  Real likelihood_sigma_scale = Real(1);
  /// Beacons mounted high (ceilings, walls) and a device carried at hand height: with
  /// use_heights the path-loss ranges are slant ranges; range observations take the horizontal
  /// range and RSSI observations the height difference dz = beacon height - device_height_m.
  /// Off: the site is planar.
  bool use_heights = false;
  Real device_height_m = Real(1.2);

  [[nodiscard]] Status validate() const;
};

/// What one scan end gives the back ends.
struct RadioScan {
  std::size_t range_count = 0;
  trilateration::RangeObservation ranges[kMaxHeardBeacons];
  /// Beacons heard since the previous scan end, with their site index.
  std::size_t rssi_count = 0;
  BeaconRssi rssi[kMaxHeardBeacons];
  std::size_t rssi_beacon[kMaxHeardBeacons];
  std::int8_t rssi_floor[kMaxHeardBeacons];  ///< Each RSSI observation's beacon's floor.
  /// Each RSSI observation's beacon's radio-map field (BeaconInfo::map_field), or -1.
  std::int16_t rssi_field[kMaxHeardBeacons];

  Span<const trilateration::RangeObservation> range_span() const { return {ranges, range_count}; }
  Span<const BeaconRssi> rssi_span() const { return {rssi, rssi_count}; }
};

class RadioFrontEnd {
 public:
  /// `beacons` is the caller's table (it must outlive the front end).
  RadioFrontEnd(const RadioFrontEndConfig& config, Span<const BeaconInfo> beacons);

  /// kUnknownBeacon for an index beyond the table; the smoother's refusals (non-finite, out of
  /// range, time going backwards); the state untouched on refusal.
  [[nodiscard]] Status on_advert(Timestamp t, std::size_t beacon_index, Real rssi_dbm);
  /// Fills *scan for a scan ending at t; the next scan's "heard since" starts here.
  void end_scan(Timestamp t, RadioScan* scan);
  /// The same, seen from `walker_floor` of a multi-floor site: a beacon on another floor is
  /// further (the storeys between) and attenuated (`floors`) for the ranges; the RSSI
  /// observations carry each beacon's own floor (the particle filter applies its floors).
  void end_scan(Timestamp t, RadioScan* scan, std::int32_t walker_floor, const FloorModel& floors);

  const rssi::RssiSmoother& smoother() const { return smoother_; }

 private:
  RadioFrontEndConfig config_;
  Span<const BeaconInfo> beacons_;
  rssi::RssiSmoother smoother_;
  Timestamp last_scan_t_;
  bool have_scan_ = false;
};

}  // namespace indoorfuse::fusion
