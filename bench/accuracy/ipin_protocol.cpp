#include "accuracy_protocols.hpp"
#include "indoorfuse/host/eval/truth.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <optional>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "indoorfuse/fusion/localizer.hpp"
#include "indoorfuse/host/io/csv.hpp"
#include "indoorfuse/host/import/importers.hpp"
#include "indoorfuse/host/eval/imu_calibration.hpp"
#include "indoorfuse/host/io/imu_logs.hpp"
#include "indoorfuse/host/io/input_error.hpp"
#include "indoorfuse/host/eval/scoring.hpp"
#include "indoorfuse/host/runtime/replay.hpp"
#include "indoorfuse/host/eval/report.hpp"
#include "indoorfuse/host/eval/step_counting.hpp"
#include "indoorfuse/orientation/mahony_ahrs.hpp"
#include "indoorfuse/ranging/path_loss_fit.hpp"
#include "indoorfuse/steps/step_detector.hpp"
#include "indoorfuse/steps/weinberg_calibration.hpp"
#include "indoorfuse/trilateration/trilaterator.hpp"

namespace indoorfuse::host::detail {

/// IPIN 2023 Track 3 protocol: the engine from the first landmark, errors at every later
/// landmark, pooled over the trials; beacons calibrated leave-one-trial-out (one path-loss model
/// fitted to the other trials' RSSI against the distance to the landmark-interpolated truth).
void ipin_protocol(const std::string& dir, std::vector<AccuracyRow>* rows) {
  const std::vector<ImportedRecording> trials = import_dataset("ipin2023", dir + "/logfiles");
  // Per trial: the log from the first landmark on, the landmarks, and (for the step-length
  // calibration) the walked landmark-to-landmark length against the sum of the steps' Weinberg
  // swings (a PDR replay with kappa = 1).
  auto engine_config = [](fusion::Mode mode, Real kappa) {
    fusion::LocalizerConfig cfg = mode == fusion::Mode::kBest ? best_preset() : fusion::LocalizerConfig::preset(mode);
    // Android's rotation vector is referenced to east-north-up; the phone is held with its
    // top towards the walking direction.
    cfg.inertial.frame.alignment = orientation::FrameAlignment::kReferenceIsEnu;
    cfg.inertial.frame.forward_yaw_offset_rad = kPi / 2;
    cfg.inertial.steps.detector.weinberg_kappa = kappa;
    return cfg;
  };
  std::vector<EventLog> logs(trials.size());
  std::vector<std::vector<std::array<double, 3>>> marks(trials.size());
  std::vector<std::vector<int>> mark_floors(trials.size());  // truth_floor at each landmark
  std::vector<double> truth_length(trials.size(), 0), swing_sum(trials.size(), 0);
  for (std::size_t j = 0; j < trials.size(); ++j) {
    for (const LogEvent& e : trials[j].events) {
      if (e.type == EventType::kTruthPos) marks[j].push_back({e.t_s, e.v[0], e.v[1]});
      if (e.type == EventType::kTruthFloor) mark_floors[j].push_back(static_cast<int>(e.v[0]));
    }
    if (marks[j].size() < 2) continue;
    logs[j].path = trials[j].source;
    for (const LogEvent& e : trials[j].events) {
      if (e.t_s >= marks[j].front()[0]) logs[j].events.push_back(e);
    }
    for (std::size_t l = 1; l < marks[j].size(); ++l) {
      truth_length[j] +=
          std::hypot(marks[j][l][1] - marks[j][l - 1][1], marks[j][l][2] - marks[j][l - 1][2]);
    }
    ReplayOptions ro;
    ro.seed = 1;
    const ReplayResult r =
        replay(logs[j], trials[j].site, engine_config(fusion::Mode::kPdr, Real(1)), ro);
    for (std::size_t k = 1; k < r.track.size(); ++k) {
      if (r.track[k].t_s > marks[j].back()[0]) break;
      swing_sum[j] +=
          std::hypot(r.track[k].x_m - r.track[k - 1].x_m, r.track[k].y_m - r.track[k - 1].y_m);
    }
  }
  std::vector<Real> fused, pdr, ble, evaal, gyro_only, gyro_mag;
  std::vector<double> fused_m2;
  std::size_t floor_hits = 0, floor_scored = 0;
  std::size_t ok_outside_bounds = 0;
  for (std::size_t i = 0; i < trials.size(); ++i) {
    if (marks[i].size() < 2) continue;
    // Weinberg kappa from the other trials only: their walked length over their summed swings.
    double other_length = 0, other_swing = 0;
    for (std::size_t j = 0; j < trials.size(); ++j) {
      if (j == i) continue;
      other_length += truth_length[j];
      other_swing += swing_sum[j];
    }
    const Real kappa =
        other_swing > 0 ? static_cast<Real>(other_length / other_swing) : Real(0.5309);
    // How much the other trials' own kappas disagree: best's step-scale prior (decision 0018).
    std::vector<Real> other_kappas;
    for (std::size_t j = 0; j < trials.size(); ++j) {
      if (j != i && swing_sum[j] > 0) other_kappas.push_back(static_cast<Real>(truth_length[j] / swing_sum[j]));
    }
    const std::optional<Real> scale_sigma = calibrated_step_scale_sigma(other_kappas);
    std::vector<ranging::RssiDistanceSample> samples;
    for (std::size_t j = 0; j < trials.size(); ++j) {
      if (j == i) continue;
      const TruthTrack truth = TruthTrack::of(trials[j].events);
      for (const LogEvent& e : trials[j].events) {
        if (e.type != EventType::kAdvert) continue;
        double x = 0, y = 0;
        if (!truth.at(e.t_s, &x, &y)) continue;
        const SiteBeacon& b = trials[j].site.beacons[trials[j].site.find(e.beacon_id)];
        samples.push_back({static_cast<Real>(std::max(0.5, std::hypot(x - b.x_m, y - b.y_m))),
                           static_cast<Real>(e.v[0])});
      }
    }
    ranging::PathLossFit fit;
    const bool calibrated =
        ranging::fit_joint(Span<const ranging::RssiDistanceSample>(samples.data(), samples.size()),
                           &fit) == Status::kOk;
    Site site = trials[i].site;
    for (SiteBeacon& b : site.beacons) {
      b.rssi_at_1m_dbm = calibrated ? static_cast<double>(fit.model.rssi_at_1m_dbm) : -59.0;
      b.path_loss_exponent = calibrated ? static_cast<double>(fit.model.exponent) : 2.0;
      b.shadowing_sigma_db = calibrated ? static_cast<double>(fit.model.shadowing_sigma_db) : 6.0;
    }
    const EventLog& log = logs[i];
    const std::vector<std::array<double, 3>>& landmarks = marks[i];
    // Error at each later landmark: the last estimate at or before its time.
    // With `mahalanobis`, also each error's squared Mahalanobis distance under the estimate's
    // own covariance (the coverage rows); every track point is checked against the bounds.
    auto score_at_landmarks = [&](const std::vector<TrackPoint>& track, std::vector<Real>* errors,
                                  std::vector<double>* mahalanobis = nullptr, std::vector<Real>* evaal_score = nullptr) {
      for (const TrackPoint& tp : track) {
        if (tp.status == Status::kOk && site.bounds &&
            (tp.x_m < site.bounds->min_x_m || tp.x_m > site.bounds->max_x_m ||
             tp.y_m < site.bounds->min_y_m || tp.y_m > site.bounds->max_y_m)) {
          ++ok_outside_bounds;
        }
      }
      std::size_t k = 0;
      TrackPoint at;
      at.x_m = landmarks[0][1];
      at.y_m = landmarks[0][2];
      for (std::size_t l = 1; l < landmarks.size(); ++l) {
        for (; k < track.size() && track[k].t_s <= landmarks[l][0]; ++k) at = track[k];
        const double ex = at.x_m - landmarks[l][1], ey = at.y_m - landmarks[l][2];
        errors->push_back(static_cast<Real>(std::hypot(ex, ey)));
        if (mahalanobis) mahalanobis->push_back(mahalanobis2(ex, ey, at.cov_xx, at.cov_xy, at.cov_yy));
        if (evaal_score && l < mark_floors[i].size()) {
          // EvAAL: horizontal error plus 15 m per floor wrong, the floor the estimate had then
          // (the start floor before the barometer's first reading).
          const int floor = at.has_floor ? at.floor : mark_floors[i][0];
          const int wrong = std::abs(floor - mark_floors[i][l]);
          evaal_score->push_back(static_cast<Real>(std::hypot(ex, ey) + 15.0 * wrong));
          floor_hits += wrong == 0 ? 1 : 0;
          ++floor_scored;
        }
      }
    };
    ReplayOptions ro;
    ro.seed = 1;
    for (fusion::Mode mode : {fusion::Mode::kBest, fusion::Mode::kPdr}) {
      fusion::LocalizerConfig cfg = engine_config(mode, kappa);
      // The competition gives each trial's start, floor included.
      if (!mark_floors[i].empty()) cfg.floors.start_floor = mark_floors[i][0];
      if (scale_sigma) cfg.pf.filter.step_scale_init_sigma = *scale_sigma;
      const ReplayResult r = replay(log, site, cfg, ro);
      const bool best = mode == fusion::Mode::kBest;
      score_at_landmarks(r.track, best ? &fused : &pdr, best ? &fused_m2 : nullptr, best ? &evaal : nullptr);
    }
    // The gyro alone for the heading (the rotation vector, which has the magnetometer in it,
    // taken out: the Mahony AHRS on gyro and accelerometer, as a device without a fused
    // orientation runs), with and without the magnetometer's heading aid. The start heading is
    // the rotation vector's first (the trial's start is given; its direction is then known).
    {
      EventLog gyro_log;
      const LogEvent* first_q = nullptr;
      for (const LogEvent& e : log.events) {
        if (e.type == EventType::kQuat) {
          if (!first_q) first_q = &e;
          continue;
        }
        gyro_log.events.push_back(e);
      }
      if (first_q) {
        // The body +y axis (the phone's top, the walking direction) in ENU: q (0, 1, 0) q*.
        const double w = first_q->v[0], x = first_q->v[1], y = first_q->v[2], z = first_q->v[3];
        const double ex = 2 * (x * y - w * z), ey = 1 - 2 * (x * x + z * z);
        for (const bool magnetic : {false, true}) {
          fusion::LocalizerConfig cfg = engine_config(fusion::Mode::kPdr, kappa);
          cfg.inertial.frame.alignment = orientation::FrameAlignment::kYawOnly;
          cfg.inertial.frame.initial_heading_rad = static_cast<Real>(std::atan2(ey, ex));
          cfg.inertial.magnetic.enabled = magnetic;
          score_at_landmarks(replay(gyro_log, site, cfg, ro).track, magnetic ? &gyro_mag : &gyro_only);
        }
      }
    }
    // BLE alone: the same engine with the inertial events taken out (its IMU-less motion
    // model: a random walk between scans).
    EventLog ble_log;
    for (const LogEvent& e : log.events) {
      if (e.type == EventType::kAdvert || e.type == EventType::kScanEnd ||
          e.type == EventType::kTruthPos) {
        ble_log.events.push_back(e);
      }
    }
    score_at_landmarks(replay(ble_log, site, engine_config(fusion::Mode::kBest, kappa), ro).track,
                       &ble);
  }
  const ErrorStats f = summarize(fused), p = summarize(pdr), b = summarize(ble);
  const int n = static_cast<int>(f.n);
  const char* proto =
      "engine from the first landmark, errors at later landmarks; beacons (one pooled path-loss "
      "fit) and Weinberg kappa "
      "calibrated leave-one-trial-out";
  rows->push_back({"ipin2023-track3", proto, "fused (best) mean error", "m",
                   static_cast<double>(f.mean), std::nullopt, "lower", n});
  rows->push_back({"ipin2023-track3", proto, "fused (best) p75 error", "m",
                   static_cast<double>(f.p75), 5.75, "lower", n});
  rows->push_back({"ipin2023-track3", proto, "PDR alone mean error", "m",
                   static_cast<double>(p.mean), std::nullopt, "lower", n});
  rows->push_back({"ipin2023-track3", proto, "PDR alone p75 error", "m", static_cast<double>(p.p75),
                   std::nullopt, "lower", n});
  rows->push_back({"ipin2023-track3", proto, "BLE alone (engine, no IMU) mean error", "m",
                   static_cast<double>(b.mean), std::nullopt, "lower", n});
  rows->push_back({"ipin2023-track3", proto, "BLE alone (engine, no IMU) p75 error", "m",
                   static_cast<double>(b.p75), std::nullopt, "lower", n});
  const double better_single = std::min(static_cast<double>(p.p75), static_cast<double>(b.p75));
  rows->push_back({"ipin2023-track3", proto, "fusion gain: fused p75 / better single source's p75", "",
                   better_single > 0 ? static_cast<double>(f.p75) / better_single : 0.0, 1.0, "lower", n});
  const Coverage cov = coverage(fused_m2);
  rows->push_back({"ipin2023-track3", proto, "fused errors inside the estimate's 1-sigma ellipse", "%",
                   cov.one_sigma_pct, 39.35, "higher", n});
  rows->push_back({"ipin2023-track3", proto, "fused errors inside the estimate's 2-sigma ellipse", "%",
                   cov.two_sigma_pct, 86.47, "higher", n});
  if (!gyro_only.empty()) {
    const ErrorStats g = summarize(gyro_only), gm = summarize(gyro_mag);
    const int ng = static_cast<int>(g.n);
    rows->push_back({"ipin2023-track3", proto, "PDR, gyro heading (no rotation vector) mean error", "m",
                     static_cast<double>(g.mean), std::nullopt, "lower", ng});
    rows->push_back({"ipin2023-track3", proto, "PDR, gyro heading (no rotation vector) p75 error", "m",
                     static_cast<double>(g.p75), std::nullopt, "lower", ng});
    rows->push_back({"ipin2023-track3", proto, "PDR, gyro heading with the magnetometer aid mean error", "m",
                     static_cast<double>(gm.mean), std::nullopt, "lower", ng});
    rows->push_back({"ipin2023-track3", proto, "PDR, gyro heading with the magnetometer aid p75 error", "m",
                     static_cast<double>(gm.p75), std::nullopt, "lower", ng});
  }
  if (floor_scored > 0) {
    const ErrorStats ev = summarize(evaal);
    rows->push_back({"ipin2023-track3", proto,
                     "fused (best) EvAAL score p75: horizontal error + 15 m per floor wrong (barometric floor)", "m",
                     static_cast<double>(ev.p75), std::nullopt, "lower", static_cast<int>(ev.n)});
    rows->push_back({"ipin2023-track3", proto, "fused (best) floor hit rate at the landmarks", "%",
                     100.0 * static_cast<double>(floor_hits) / static_cast<double>(floor_scored), 100.0, "higher",
                     static_cast<int>(floor_scored)});
  }
  rows->push_back({"ipin2023-track3", proto, "estimates with status ok outside the site bounds", "",
                   static_cast<double>(ok_outside_bounds), 0.0, "lower", n});
}

}  // namespace indoorfuse::host::detail
