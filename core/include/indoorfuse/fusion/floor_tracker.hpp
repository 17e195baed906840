// The floor from the barometer: relative altitude from pressure, smoothed, and a floor that
// changes when the altitude has moved most of a storey from the current floor's level.
//
// Altitude from pressure by the international barometric formula, relative to the first
// reading: h = 44330.8 m x (1 - (p / p0)^0.190263); only differences matter, so the weather's
// slow drift (about 1 hPa an hour, 8 m) reaches the floor only through the level's re-centring
// below. The altitude is smoothed by an exponential average of time constant smoothing_s
// (a barometer's noise is some 0.1 hPa, about a metre, sample to sample). The floor starts at
// start_floor with the first smoothed altitude as its level; when the altitude is more than
// switch_fraction of floor_height_m above (below) the level the floor goes up (down) by one and
// the level by a storey. While the floor holds, the level follows the altitude with a slow
// average (level_tracking_s, 60 s), so that the weather's drift does not add up to the
// switching distance between two climbs; a flight of stairs (some 10 s) loses about a sixth of
// its rise to it (docs/decisions/0016-barometer-level-tracking.md).
#pragma once

#include <cstdint>

#include "indoorfuse/base/real.hpp"
#include "indoorfuse/base/status.hpp"
#include "indoorfuse/base/time.hpp"

namespace indoorfuse::fusion {

struct FloorTrackerConfig {
  Real floor_height_m = Real(4);      ///< One storey.
  Real smoothing_s = Real(1);         ///< The altitude's exponential average.
  Real switch_fraction = Real(0.6);   ///< Of a storey, from the level, to change floor.
  Real level_tracking_s = Real(60);   ///< The level's slow average while the floor holds.
  std::int32_t start_floor = 0;
  /// A beacon on another floor of a multi-floor site: the first floor between attenuates its
  /// signal by beacon_loss_db, each further one by beacon_loss_extra_db (ITU-R P.1238's office
  /// floor-penetration factor at 2 GHz, 15 + 4 (n - 1) dB), and the storeys add to the distance.
  Real beacon_loss_db = Real(15);
  Real beacon_loss_extra_db = Real(4);
  [[nodiscard]] Status validate() const;
};

class FloorTracker {
 public:
  explicit FloorTracker(const FloorTrackerConfig& config = {});

  /// One barometer reading. kNonFiniteInput, kInvalidArgument (pressure not in (100, 1200) hPa),
  /// kTimeNotMonotonic; the state untouched on refusal.
  [[nodiscard]] Status on_pressure(Timestamp t, Real pressure_hpa);
  bool has_floor() const { return started_; }
  std::int32_t floor() const { return floor_; }
  /// Smoothed altitude above the first reading's (m).
  Real altitude_m() const { return altitude_m_; }
  std::uint32_t changes() const { return changes_; }
  void reset() { *this = FloorTracker(config_); }

 private:
  FloorTrackerConfig config_;
  bool started_ = false;
  Timestamp last_t_;
  Real p0_hpa_ = 0;
  Real altitude_m_ = 0;
  Real level_m_ = 0;
  std::int32_t floor_ = 0;
  std::uint32_t changes_ = 0;
};

}  // namespace indoorfuse::fusion
