// Danis et al. position-annotated BLE RSSI: static points and tracks.
#include "rss_common.hpp"

namespace indoorfuse::host::detail {

using namespace rss_protocol;  // NOLINT(google-build-using-namespace): the shared protocol pieces

void position_annotated_protocol(const std::string& dir, std::vector<AccuracyRow>* rows) {
  const std::vector<ImportedRecording> recs = import_dataset("position-annotated", dir);
  std::vector<std::vector<Reading>> stat, trk;
  std::vector<double> stat_z, trk_z;
  std::vector<std::pair<double, double>> stat_xy;  // sets at the same spot are left out together
  const ImportedRecording* any = &recs.front();
  for (const ImportedRecording& r : recs) {
    std::vector<Reading> rd = readings_of(r);
    if (rd.empty()) continue;
    if (comment_value(r, "part") == "static") {
      std::istringstream p(comment_value(r, "static_position_m"));
      double x = 0, y = 0, z = 1.8;
      p >> x >> y >> z;
      stat.push_back(std::move(rd));
      stat_z.push_back(z);
      stat_xy.push_back({x, y});
    } else {
      trk.push_back(std::move(rd));
      trk_z.push_back(parse_or(comment_value(r, "truth_median_z_m"), 1.8));
    }
  }
  auto mean_of = [](const std::vector<double>& v, std::size_t skip) {
    double s = 0;
    int n = 0;
    for (std::size_t i = 0; i < v.size(); ++i) {
      if (i == skip) continue;
      s += v[i];
      ++n;
    }
    return n ? s / n : 1.8;
  };
  const Site& site = any->site;
  // Static points: leave one position out (fit on the other static positions).
  if (stat.size() >= 2) {
    Scores s;
    Scores by_pf;  // the particle filter's two likelihoods, rows of their own protocol
    ranging::PathLossFit pooled;
    std::vector<Anchor> anchors;
    for (std::size_t i = 0; i < stat.size(); ++i) {
      anchors = anchors_of(site);
      std::vector<const std::vector<Reading>*> sets;
      for (std::size_t j = 0; j < stat.size(); ++j) {
        if (stat_xy[j] != stat_xy[i]) sets.push_back(&stat[j]);
      }
      if (sets.empty()) continue;
      const double tag_z = mean_of(stat_z, i);
      pooled = calibrate(sets, tag_z, &anchors);
      const std::vector<Frame> frames = frames_of(stat[i], kWindowS);
      score(frames, anchors, tag_z, site, &s);
      // The two likelihoods of the particle filter on the same windows; the radio map surveyed
      // by the static sets at other positions and every track (never this position's readings).
      std::vector<const std::vector<Reading>*> survey = sets;
      for (const auto& t : trk) survey.push_back(&t);
      if (site.bounds) {
        const BuiltRadioMap map = survey_map(survey, anchors, site);
        pf_window_errors(frames, anchors, tag_z, site, nullptr, &by_pf.pf_model);
        pf_window_errors(frames, anchors, tag_z, site, &map, &by_pf.pf_map);
      }
    }
    add_rows(
        "position-annotated-ble-rssi",
        "static points, path loss fitted leave-one-position-out on the static part, 1 s windows",
        "static points", s, false, rows);
    add_rows("position-annotated-ble-rssi",
             "static points, path loss fitted leave-one-position-out on the static part, 1 s windows; "
             "radio map from the static sets at the other positions and the tracks",
             "static points", by_pf, false, rows);
  }
  if (trk.empty()) return;
  // Tracks: fit on the whole static part (the dataset's calibration part); without one, leave
  // one track out.
  Scores s;
  Scores with_map;  // the engine with a radio map, rows of their own protocol
  std::string proto;
  for (std::size_t i = 0; i < trk.size(); ++i) {
    std::vector<Anchor> anchors = anchors_of(site);
    std::vector<const std::vector<Reading>*> sets;
    double tag_z = 0;
    if (!stat.empty()) {
      for (const auto& st : stat) sets.push_back(&st);
      tag_z = mean_of(stat_z, stat_z.size());
    } else {
      for (std::size_t j = 0; j < trk.size(); ++j) {
        if (j != i) sets.push_back(&trk[j]);
      }
      tag_z = mean_of(trk_z, i);
    }
    if (sets.empty()) return;
    const ranging::PathLossFit pooled = calibrate(sets, tag_z, &anchors);
    if (proto.empty() || stat.empty()) {
      proto = std::string(stat.empty() ? "tracks, path loss fitted leave-one-track-out"
                                       : "tracks, path loss fitted on the static part") +
              ", 1 s windows; " + model_summary(pooled, anchors);
    }
    score(frames_of(trk[i], kWindowS), anchors, tag_z, site, &s);
    engine_tracks(trk[i], anchors, site, tag_z, i + 1, &s);
    // The fingerprint likelihood: a radio map surveyed by the static part and the other
    // tracks (their readings at their truth), the held-out track scored.
    std::vector<const std::vector<Reading>*> survey;
    for (const auto& st : stat) survey.push_back(&st);
    for (std::size_t j = 0; j < trk.size(); ++j) {
      if (j != i) survey.push_back(&trk[j]);
    }
    if (site.bounds) {
      engine_errors(trk[i], anchors, site, tag_z, i + 1, detail::best_preset(),
                    &with_map.engine_map, nullptr, &survey);
    }
  }
  add_rows("position-annotated-ble-rssi", proto, "tracks", s, true, rows);
  add_rows("position-annotated-ble-rssi",
           proto + "; radio map from the static part and the other tracks (leave-one-track-out)", "tracks",
           with_map, true, rows);
}

}  // namespace indoorfuse::host::detail
