// Accuracy protocols of the RSS-only datasets with fixed receivers and a moving tag
// (private to the host library; run_accuracy() calls them). See docs/accuracy-notes.md.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "indoorfuse/base/matrix.hpp"
#include "indoorfuse/host/accuracy.hpp"
#include "indoorfuse/host/importers.hpp"

namespace indoorfuse::host::detail {

/// kolakowski-ble-rss-flat: per-anchor path loss on the calibration part (a 1 m checkerboard
/// split by location when the test part is absent), then points (single frames) and tracks
/// (1 s windows): LSQ, Gauss-Newton, RSSI-only KF and PF; CRLB beside each.
void kolakowski_protocol(const std::string& dir, std::vector<AccuracyRow>* rows);

/// position-annotated-ble-rssi: static points scored leave-one-position-out on the static part;
/// tracks scored with the path loss fitted on the whole static part.
void position_annotated_protocol(const std::string& dir, std::vector<AccuracyRow>* rows);

struct TrackPoint {
  double t_s = 0;
  Vec2 p_m;
};

/// BLE alone: an RSSI-only particle filter over 1 s windows of the recording's adverts
/// (random walk 0.7 m/sqrt(s), tight likelihood with the site's calibrated models, 5000
/// particles), started in a 3 m disc around start_m. One point per window with adverts.
std::vector<TrackPoint> rssi_only_track(const ImportedRecording& r, const Site& site, Vec2 start_m,
                                        std::uint64_t seed);

}  // namespace indoorfuse::host::detail
