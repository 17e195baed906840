// A short event log compiled into the Cortex-M test image, with the host's track for it.
#pragma once

#include <cstddef>
#include <cstdint>

namespace indoorfuse::device {

struct EmbeddedBeacon {
  float x_m, y_m, rssi_at_1m_dbm, path_loss_exponent;
};

/// kind: 0 accel, 1 gyro, 2 quat, 3 advert (v[0] beacon index, v[1] RSSI), 4 scan end.
struct EmbeddedEvent {
  std::int64_t t_us;
  int kind;
  float v[4];
};

struct EmbeddedTrackPoint {
  std::int64_t t_us;
  float x_m, y_m;
};

extern const EmbeddedBeacon kBeacons[];
extern const std::size_t kBeaconCount;
extern const double kAccelRateHz;
extern const float kStartX, kStartY, kStartHeading;
extern const float kBounds[4];  ///< min x, min y, max x, max y
extern const EmbeddedEvent kEvents[];
extern const std::size_t kEventCount;
extern const EmbeddedTrackPoint kHostTrack[];
extern const std::size_t kHostTrackCount;

}  // namespace indoorfuse::device
