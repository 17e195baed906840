// Accuracy protocols of the RSS-only datasets with fixed receivers and a moving tag
// (private to the host library; run_accuracy() calls them). See docs/accuracy-notes.md.
#pragma once

#include <string>
#include <vector>

#include "accuracy/accuracy.hpp"

namespace indoorfuse::host::detail {

/// kolakowski-ble-rss-flat: per-anchor path loss on the calibration part (a 1 m checkerboard
/// split by location when the test part is absent), then points (single frames) and tracks
/// (1 s windows): LSQ, Gauss-Newton, RSSI-only KF and PF; CRLB beside each.
void kolakowski_protocol(const std::string& dir, std::vector<AccuracyRow>* rows);  // kolakowski_protocol.cpp

/// position-annotated-ble-rssi: static points scored leave-one-position-out on the static part;
/// tracks scored with the path loss fitted on the whole static part.
void position_annotated_protocol(const std::string& dir, std::vector<AccuracyRow>* rows);  // position_annotated_protocol.cpp

}  // namespace indoorfuse::host::detail
