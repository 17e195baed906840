// Kolakowski BLE RSS (flat): snapshot fixes, the engine on the tracks, the CRLB.
#include "rss_common.hpp"

namespace indoorfuse::host::detail {

using namespace rss_protocol;  // NOLINT(google-build-using-namespace): the shared protocol pieces

void kolakowski_protocol(const std::string& dir, std::vector<AccuracyRow>* rows) {
  const std::vector<ImportedRecording> recs = import_dataset("kolakowski", dir);
  std::vector<std::vector<Reading>> calib, test;
  for (const ImportedRecording& r : recs) {
    (comment_value(r, "part") == "calibration" ? calib : test).push_back(readings_of(r));
  }
  test.erase(std::remove_if(test.begin(), test.end(), [](const auto& v) { return v.empty(); }),
             test.end());
  const double tag_z = parse_or(comment_value(recs.front(), "tag_height_m"), 1.3);
  std::string split;
  if (test.empty()) {
    // Declared split by location: 1 m checkerboard cells, even cells calibrate, odd cells test.
    std::vector<Reading> c, t;
    for (const auto& set : calib) {
      for (const Reading& r : set) {
        const long cell =
            static_cast<long>(std::floor(r.truth.x)) + static_cast<long>(std::floor(r.truth.y));
        (cell % 2 == 0 ? c : t).push_back(r);
      }
    }
    calib = {c};
    test = {t};
    split =
        "calibration part split by location (1 m checkerboard: even cells fit, odd cells scored)";
  } else {
    split = "path loss fitted on the calibration part, scored on the test part";
  }
  std::vector<Anchor> anchors = anchors_of(recs.front().site);
  std::vector<const std::vector<Reading>*> sets;
  for (const auto& c : calib) sets.push_back(&c);
  const ranging::PathLossFit pooled = calibrate(sets, tag_z, &anchors);
  Scores points, tracks;
  std::uint64_t seed = 1;
  for (const auto& t : test) {
    score(frames_of(t, 0), anchors, tag_z, recs.front().site, &points);
    score(frames_of(t, kWindowS), anchors, tag_z, recs.front().site, &tracks);
    engine_tracks(t, anchors, recs.front().site, tag_z, seed++, &tracks);
  }
  const std::string proto = split + "; " + model_summary(pooled, anchors);
  add_rows("kolakowski-ble-rss-flat", proto, "points (one frame each)", points, false, rows);
  add_rows("kolakowski-ble-rss-flat", proto, "track (1 s windows)", tracks, true, rows);
}

}  // namespace indoorfuse::host::detail
