// Per-beacon RSSI smoothing: the two-term weighted average of seed report eq. 2.
//
//   smoothed_t = eta * reading_t + (1 - eta) * smoothed_{t-1}
//
// with eta = 0.2 by default and the first reading initialising the state. The seed's Algorithm 2
// (line 19) writes the update with eta multiplying the stored value instead of the new reading,
// and uses a stored 0 dBm as "no reading yet"; both are slips of the pseudo-code. This class
// implements the filter of eq. 2 as the text describes it, with an explicit "initialised" flag.
//
// Staleness: a beacon not heard for longer than `stale_after` drops out (smoothed() reports
// Status::kStale), and its next reading re-initialises the filter instead of being averaged
// with a value from another place in the room.
//
// Working set: the smoother has kMaxHeardBeacons slots, not one per mapped beacon, so a site of
// thousands of beacons costs what the beacons heard together cost. A beacon takes a free slot
// on its first reading, else the slot of the beacon heard longest ago (evictions() counts the
// slots taken from a beacon that was still fresh). Lookups scan the slots: O(kMaxHeardBeacons)
// per advert, whatever the site's size.
#pragma once

#include <cstddef>
#include <cstdint>

#include "indoorfuse/base/capacity.hpp"
#include "indoorfuse/base/real.hpp"
#include "indoorfuse/base/status.hpp"
#include "indoorfuse/base/time.hpp"

namespace indoorfuse::rssi {

struct RssiSmootherConfig {
  Real eta = Real(0.2);                              ///< Weight of the new reading, in (0, 1].
  Duration stale_after = Duration::from_seconds(5);  ///< Drop a beacon silent for this long.
  Real min_rssi_dbm = Real(-130);                    ///< Readings outside [min, max] are refused.
  Real max_rssi_dbm = Real(20);

  [[nodiscard]] Status validate() const;
};

/// What the smoother holds for one beacon.
struct SmoothedRssi {
  Real rssi_dbm = 0;
  Timestamp last_heard;
  std::uint32_t readings = 0;  ///< Readings averaged since the last (re-)initialisation.
};

/// A beacon of the working set and its smoothed value.
struct HeardBeacon {
  std::size_t beacon_index = 0;
  SmoothedRssi value;
};

class RssiSmoother {
 public:
  /// The config must pass validate(); an invalid one makes every update() fail with
  /// kInvalidConfig.
  explicit RssiSmoother(const RssiSmootherConfig& config = {});

  /// Feeds one advert of beacon `beacon_index` (an index into the site's beacon table, any
  /// value). Refuses, leaving the state untouched: kNonFiniteInput, kInvalidArgument (RSSI
  /// outside the configured range) and kTimeNotMonotonic (older than this beacon's last
  /// reading).
  [[nodiscard]] Status update(std::size_t beacon_index, Real rssi_dbm, Timestamp t);

  /// The smoothed RSSI of a beacon as seen at time `now`: kNoData if never heard, kStale if
  /// silent for more than stale_after, else kOk and *out filled.
  [[nodiscard]] Status smoothed(std::size_t beacon_index, Timestamp now, SmoothedRssi* out) const;

  /// Number of beacons with a fresh smoothed value at `now`.
  std::size_t fresh_count(Timestamp now) const;

  /// The beacons with a fresh smoothed value at `now`, in ascending beacon index (so results do
  /// not depend on slot order): fills up to `capacity` entries, returns how many.
  std::size_t fresh(Timestamp now, HeardBeacon* out, std::size_t capacity) const;

  /// Slots taken from a beacon that was still fresh (more beacons heard than the capacity).
  std::uint32_t evictions() const { return evictions_; }

  /// Forgets every beacon.
  void reset();

  const RssiSmootherConfig& config() const { return config_; }

 private:
  struct Channel {
    std::size_t beacon_index = 0;
    SmoothedRssi value;
    bool initialised = false;
  };
  /// The slot holding beacon_index, or kMaxHeardBeacons.
  std::size_t find(std::size_t beacon_index) const;

  RssiSmootherConfig config_;
  bool config_ok_;
  std::uint32_t evictions_ = 0;
  Channel channels_[kMaxHeardBeacons];
};

}  // namespace indoorfuse::rssi
