#include "indoorfuse/host/accuracy.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "accuracy_rss.hpp"
#include "indoorfuse/fusion/localizer.hpp"
#include "indoorfuse/host/csv.hpp"
#include "indoorfuse/host/importers.hpp"
#include "indoorfuse/host/imu_calibration.hpp"
#include "indoorfuse/host/imu_logs.hpp"
#include "indoorfuse/host/input_error.hpp"
#include "indoorfuse/host/replay.hpp"
#include "indoorfuse/host/report.hpp"
#include "indoorfuse/host/step_counting.hpp"
#include "indoorfuse/orientation/mahony_ahrs.hpp"
#include "indoorfuse/ranging/path_loss_fit.hpp"
#include "indoorfuse/steps/step_detector.hpp"
#include "indoorfuse/steps/weinberg_calibration.hpp"
#include "indoorfuse/trilateration/trilaterator.hpp"

namespace indoorfuse::host {
namespace {

namespace fs = std::filesystem;

bool exists(const std::string& p) {
  std::error_code ec;
  return fs::exists(p, ec);
}

void navigine(const std::string& dir, std::vector<AccuracyRow>* rows) {
  int summed = 0, n = 0;
  for (const ImportedRecording& r : import_dataset("navigine-steps", dir)) {
    const ImuLog log = read_imu_log(r.source, ImuLogFormat::kNavigine);
    const int detected =
        static_cast<int>(count_steps(log, default_step_count_options()).steps.size());
    summed += std::abs(detected - *log.true_steps);
    ++n;
  }
  rows->push_back(
      {"navigine-pedometer-logs", "steps per log vs line-1 truth, default magnitude detector",
       "summed absolute step error", "steps", static_cast<double>(summed), 2.0, "lower", n});
}

void oxford(const std::string& dir, std::vector<AccuracyRow>* rows) {
  // Validation files (the peer's figure) and, when present, the optimisation trials apart.
  double acc[2] = {0, 0};
  int n[2] = {0, 0};
  for (const ImportedRecording& r : import_dataset("oxford-steps", dir)) {
    const ImuLog log = read_imu_log(r.source, ImuLogFormat::kOxford);
    if (!log.true_steps || *log.true_steps <= 0) continue;
    const int set = log.layout == "optimisation" ? 1 : 0;
    const double detected =
        static_cast<double>(count_steps(log, default_step_count_options()).steps.size());
    acc[set] += 100.0 * (1.0 - std::fabs(detected - *log.true_steps) / *log.true_steps);
    ++n[set];
  }
  if (n[0] > 0 || n[1] == 0) {
    rows->push_back({"oxford-step-counter", "step count per file vs foot-sensor truth",
                     "mean step-count accuracy", "%", n[0] ? acc[0] / n[0] : 0, 95.0, "higher",
                     n[0]});
  }
  if (n[1] > 0) {
    rows->push_back({"oxford-step-counter", "step count per optimisation trial vs its foot sensors",
                     "mean step-count accuracy, optimisation set", "%", acc[1] / n[1], std::nullopt,
                     "higher", n[1]});
  }
}

void ng(const std::string& dir, std::vector<AccuracyRow>* rows) {
  std::vector<ranging::RssiDistanceSample> samples;
  for (const ImportedRecording& r : import_dataset("ng-rss-distance", dir)) {
    for (std::size_t i = 1; i < r.csv.size(); ++i) {
      const auto c1 = r.csv[i].find(','), c2 = r.csv[i].find(',', c1 + 1);
      samples.push_back({static_cast<Real>(std::stod(r.csv[i].substr(c1 + 1, c2 - c1 - 1))),
                         static_cast<Real>(std::stod(r.csv[i].substr(c2 + 1)))});
    }
  }
  ranging::PathLossFit fit;
  if (ranging::fit_joint(Span<const ranging::RssiDistanceSample>(samples.data(), samples.size()),
                         &fit) != Status::kOk)
    return;
  const int n = static_cast<int>(fit.n);
  char protocol[160];
  std::snprintf(protocol, sizeof protocol,
                "joint log-distance fit of all readings: gamma %.3f, RSSI(1 m) %.2f dBm",
                static_cast<double>(fit.model.exponent),
                static_cast<double>(fit.model.rssi_at_1m_dbm));
  rows->push_back({"ng-ble-rss-distance", protocol, "residual sigma", "dB",
                   static_cast<double>(fit.model.shadowing_sigma_db), std::nullopt, "lower", n});
  rows->push_back({"ng-ble-rss-distance", protocol, "exponent standard error", "",
                   static_cast<double>(fit.exponent_stderr), std::nullopt, "lower", n});
}

void mpu(const std::string& dir, std::vector<AccuracyRow>* rows) {
  // Calibrate on the multi-pose log, verify on the other (static) one.
  std::string poses, still;
  for (const ImportedRecording& r : import_dataset("mpu6050-calib", dir)) {
    const ImuLog log = read_imu_log(r.source, ImuLogFormat::kMpu6050);
    const auto segments = find_still_segments(log, false, StillOptions{});
    (segments.size() > 1 ? poses : still) = r.source;
  }
  if (poses.empty() || still.empty()) return;
  const AccelCalibrationReport cal = calibrate_accelerometer(
      read_imu_log(poses, ImuLogFormat::kMpu6050), AccelFitMethod::kAuto, StillOptions{});
  const ImuLog s = read_imu_log(still, ImuLogFormat::kMpu6050);
  std::vector<Real> raw, after;
  for (const ImuSample& x : s.samples) {
    raw.push_back(imu::linear_acceleration_mps2(x.accel_mps2, imu::kStandardGravityMps2));
    after.push_back(imu::linear_acceleration_mps2(cal.calibration.apply(x.accel_mps2),
                                                  imu::kStandardGravityMps2));
  }
  const int n = static_cast<int>(raw.size());
  char protocol[160];
  std::snprintf(protocol, sizeof protocol,
                "calibrate on the pose log, verify on the static log (raw RMSE %.4f m/s^2)",
                static_cast<double>(summarize(raw).rmse));
  rows->push_back({"mpu6050-imu-calibration", protocol, "norm(a) - g RMSE after calibration",
                   "m/s^2", static_cast<double>(summarize(after).rmse), std::nullopt, "lower", n});
  const GyroCalibrationReport g = calibrate_gyroscope(s, StillOptions{0.5, 1.0, 0.01});
  rows->push_back({"mpu6050-imu-calibration", "gyro bias from still periods of the static log",
                   "gyro RMSE after bias removal (mean of axes)", "rad/s",
                   (g.after.rmse[0] + g.after.rmse[1] + g.after.rmse[2]) / 3, std::nullopt, "lower",
                   static_cast<int>(g.samples)});
}

void xio(const std::string& dir, std::vector<AccuracyRow>* rows) {
  for (const ImportedRecording& r : import_dataset("xio-fusion", dir)) {
    orientation::MahonyAhrs ahrs;
    Vec3 gyro{};
    double max_norm_error = 0, still_yaw0 = 0, still_yaw1 = 0;
    bool have0 = false;
    int n = 0;
    for (const LogEvent& e : r.events) {
      if (e.type == EventType::kGyro) {
        gyro = {static_cast<Real>(e.v[0]), static_cast<Real>(e.v[1]), static_cast<Real>(e.v[2])};
        continue;
      }
      if (e.type != EventType::kAccel) continue;
      const Vec3 a{static_cast<Real>(e.v[0]), static_cast<Real>(e.v[1]), static_cast<Real>(e.v[2])};
      if (ahrs.update(gyro, a, Timestamp::from_seconds(e.t_s)) != Status::kOk) continue;
      ++n;
      max_norm_error =
          std::max(max_norm_error, std::fabs(static_cast<double>(ahrs.ref_q_body().norm()) - 1));
      // The file starts still: heading drift over its first 5 s.
      if (e.t_s >= 0.5 && !have0) {
        still_yaw0 = static_cast<double>(ahrs.ref_q_body().yaw_rad());
        have0 = true;
      }
      if (e.t_s <= 5.0) still_yaw1 = static_cast<double>(ahrs.ref_q_body().yaw_rad());
    }
    rows->push_back({"xio-fusion-sample", "Mahony AHRS over the whole log", "max abs(norm(q) - 1)",
                     "", max_norm_error, std::nullopt, "lower", n});
    rows->push_back(
        {"xio-fusion-sample", "Mahony AHRS, still start (0.5-5 s)", "heading drift", "deg/s",
         std::fabs(std::remainder(still_yaw1 - still_yaw0, 2 * M_PI)) * 180 / M_PI / 4.5,
         std::nullopt, "lower", n});
  }
}

/// ILC 2.0 protocol: open-loop PDR from the first waypoint, heading from the rotation vector,
/// Weinberg kappa calibrated leave-one-trace-out; errors at every later waypoint, pooled.
void ilc(const std::string& dir, std::vector<AccuracyRow>* rows) {
  struct StepRec {
    double t, swing, heading;
  };
  struct Trace {
    std::vector<StepRec> steps;
    std::vector<std::array<double, 3>> waypoints;  // t, x, y
  };
  std::vector<Trace> traces;
  for (const ImportedRecording& r : import_dataset("ilc2020", dir)) {
    Trace tr;
    double first_acc = -1, last_acc = 0;
    int n_acc = 0;
    for (const LogEvent& e : r.events) {
      if (e.type == EventType::kAccel) {
        if (first_acc < 0) first_acc = e.t_s;
        last_acc = e.t_s;
        ++n_acc;
      }
    }
    steps::StepDetectorConfig cfg;
    cfg.filter.prewarp = true;
    cfg.filter.rate_hz = n_acc > 1 ? (n_acc - 1) / (last_acc - first_acc) : 50;
    steps::VerticalStepDetector detector(cfg);
    Quaternion q;
    bool have_q = false;
    for (const LogEvent& e : r.events) {
      if (e.type == EventType::kTruthPos) tr.waypoints.push_back({e.t_s, e.v[0], e.v[1]});
      if (e.type == EventType::kQuat) {
        q = Quaternion{static_cast<Real>(e.v[0]), static_cast<Real>(e.v[1]),
                       static_cast<Real>(e.v[2]), static_cast<Real>(e.v[3])}
                .normalized();
        have_q = true;
      }
      if (e.type != EventType::kAccel || !have_q) continue;
      const Vec3 a = q.rotate(
          {static_cast<Real>(e.v[0]), static_cast<Real>(e.v[1]), static_cast<Real>(e.v[2])});
      bool step = false;
      (void)detector.update(a.z - imu::kStandardGravityMps2, Timestamp::from_seconds(e.t_s), &step);
      if (!step) continue;
      // The phone is held flat, its top towards the walking direction: heading of body +y.
      const Vec3 forward = q.rotate({0, 1, 0});
      const steps::StepEvent& s = detector.last_step();
      tr.steps.push_back(
          {s.t.seconds(), static_cast<double>(s.peak_mps2 - s.trough_mps2),
           std::atan2(static_cast<double>(forward.y), static_cast<double>(forward.x))});
    }
    if (tr.waypoints.size() >= 2) traces.push_back(std::move(tr));
  }
  if (traces.size() < 2) return;
  std::vector<Real> raw_errors, rotated_errors;
  for (std::size_t i = 0; i < traces.size(); ++i) {
    // kappa from the other traces only (seed eq. 36 with each step = path length / steps).
    std::vector<steps::WeinbergSample> samples;
    for (std::size_t j = 0; j < traces.size(); ++j) {
      if (j == i) continue;
      const Trace& o = traces[j];
      double length = 0;
      for (std::size_t k = 1; k < o.waypoints.size(); ++k) {
        length += std::hypot(o.waypoints[k][1] - o.waypoints[k - 1][1],
                             o.waypoints[k][2] - o.waypoints[k - 1][2]);
      }
      std::vector<const StepRec*> inside;
      for (const StepRec& s : o.steps) {
        if (s.t >= o.waypoints.front()[0] && s.t <= o.waypoints.back()[0]) inside.push_back(&s);
      }
      for (const StepRec* s : inside) {
        samples.push_back({static_cast<Real>(length / static_cast<double>(inside.size())),
                           static_cast<Real>(s->swing)});
      }
    }
    std::vector<steps::KappaCandidate> scratch(samples.size());
    Real kappa = Real(0.5309);
    (void)steps::fit_weinberg_kappa(
        Span<const steps::WeinbergSample>(samples.data(), samples.size()),
        Span<steps::KappaCandidate>(scratch.data(), scratch.size()), &kappa);
    const Trace& tr = traces[i];
    // Open-loop PDR from the first waypoint; position at each later waypoint's time.
    double x = tr.waypoints[0][1], y = tr.waypoints[0][2];
    std::size_t s = 0;
    std::vector<std::array<double, 4>> pairs;  // pdr dx, dy, truth dx, dy (from the start)
    for (std::size_t k = 1; k < tr.waypoints.size(); ++k) {
      while (s < tr.steps.size() && tr.steps[s].t <= tr.waypoints[k][0]) {
        if (tr.steps[s].t > tr.waypoints[0][0]) {
          const double len = static_cast<double>(
              steps::weinberg_length_m(static_cast<Real>(tr.steps[s].swing), kappa));
          x += len * std::cos(tr.steps[s].heading);
          y += len * std::sin(tr.steps[s].heading);
        }
        ++s;
      }
      pairs.push_back({x - tr.waypoints[0][1], y - tr.waypoints[0][2],
                       tr.waypoints[k][1] - tr.waypoints[0][1],
                       tr.waypoints[k][2] - tr.waypoints[0][2]});
    }
    double cross = 0, dot = 0;
    for (const auto& p : pairs) {
      raw_errors.push_back(static_cast<Real>(std::hypot(p[0] - p[2], p[1] - p[3])));
      cross += p[0] * p[3] - p[1] * p[2];
      dot += p[0] * p[2] + p[1] * p[3];
    }
    // The best constant rotation of this trace about its start (an oracle: it uses the truth).
    const double th = std::atan2(cross, dot), c = std::cos(th), sn = std::sin(th);
    for (const auto& p : pairs) {
      rotated_errors.push_back(
          static_cast<Real>(std::hypot(c * p[0] - sn * p[1] - p[2], sn * p[0] + c * p[1] - p[3])));
    }
  }
  const ErrorStats raw = summarize(raw_errors), rot = summarize(rotated_errors);
  const int n = static_cast<int>(raw.n);
  const char* proto =
      "open-loop PDR from the first waypoint, rotation-vector heading, kappa leave-one-trace-out";
  rows->push_back({"ilc2020-sample", proto, "mean error at later waypoints, raw heading", "m",
                   static_cast<double>(raw.mean), 6.84, "lower", n});
  rows->push_back({"ilc2020-sample", proto, "p75 error at later waypoints, raw heading", "m",
                   static_cast<double>(raw.p75), 9.79, "lower", n});
  rows->push_back({"ilc2020-sample", proto, "mean error, best constant rotation per trace (oracle)",
                   "m", static_cast<double>(rot.mean), 5.76, "lower", n});
  rows->push_back({"ilc2020-sample", proto, "p75 error, best constant rotation per trace (oracle)",
                   "m", static_cast<double>(rot.p75), 8.97, "lower", n});
}

/// IPIN 2023 Track 3 protocol: the engine from the first landmark, errors at every later
/// landmark, pooled over the trials; beacons calibrated leave-one-trial-out (one path-loss model
/// fitted to the other trials' RSSI against the distance to the landmark-interpolated truth).
void ipin(const std::string& dir, std::vector<AccuracyRow>* rows) {
  const std::vector<ImportedRecording> trials = import_dataset("ipin2023", dir + "/logfiles");
  auto truth_at = [](const ImportedRecording& r, double t, double* x, double* y) {
    const LogEvent* prev = nullptr;
    for (const LogEvent& e : r.events) {
      if (e.type != EventType::kTruthPos) continue;
      if (e.t_s >= t) {
        if (!prev) return false;
        const double f = (t - prev->t_s) / std::max(1e-9, e.t_s - prev->t_s);
        *x = prev->v[0] + f * (e.v[0] - prev->v[0]);
        *y = prev->v[1] + f * (e.v[1] - prev->v[1]);
        return true;
      }
      prev = &e;
    }
    return false;
  };
  // Per trial: the log from the first landmark on, the landmarks, and (for the step-length
  // calibration) the walked landmark-to-landmark length against the sum of the steps' Weinberg
  // swings (a PDR replay with kappa = 1).
  auto engine_config = [](fusion::Mode mode, Real kappa) {
    fusion::LocalizerConfig cfg = fusion::LocalizerConfig::preset(mode);
    // Android's rotation vector is referenced to east-north-up; the phone is held with its
    // top towards the walking direction.
    cfg.frame.alignment = orientation::FrameAlignment::kReferenceIsEnu;
    cfg.frame.forward_yaw_offset_rad = kPi / 2;
    cfg.steps.detector.weinberg_kappa = kappa;
    return cfg;
  };
  std::vector<EventLog> logs(trials.size());
  std::vector<std::vector<std::array<double, 3>>> marks(trials.size());
  std::vector<double> truth_length(trials.size(), 0), swing_sum(trials.size(), 0);
  for (std::size_t j = 0; j < trials.size(); ++j) {
    for (const LogEvent& e : trials[j].events) {
      if (e.type == EventType::kTruthPos) marks[j].push_back({e.t_s, e.v[0], e.v[1]});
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
  std::vector<Real> fused, pdr, ble;
  std::vector<double> fused_m2;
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
    std::vector<ranging::RssiDistanceSample> samples;
    for (std::size_t j = 0; j < trials.size(); ++j) {
      if (j == i) continue;
      for (const LogEvent& e : trials[j].events) {
        if (e.type != EventType::kAdvert) continue;
        double x = 0, y = 0;
        if (!truth_at(trials[j], e.t_s, &x, &y)) continue;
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
                                  std::vector<double>* mahalanobis = nullptr) {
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
      }
    };
    ReplayOptions ro;
    ro.seed = 1;
    for (fusion::Mode mode : {fusion::Mode::kBest, fusion::Mode::kPdr}) {
      const ReplayResult r = replay(log, site, engine_config(mode, kappa), ro);
      score_at_landmarks(r.track, mode == fusion::Mode::kBest ? &fused : &pdr,
                         mode == fusion::Mode::kBest ? &fused_m2 : nullptr);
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
  rows->push_back({"ipin2023-track3", proto, "estimates with status ok outside the site bounds", "",
                   static_cast<double>(ok_outside_bounds), 0.0, "lower", n});
}

/// UJI BLE library zone: per phone, per-beacon path loss fitted on campaign 2 (training),
/// Gauss-Newton trilateration of every campaign-3 fingerprint (test) from its detected beacons.
void uji(const std::string& dir, std::vector<AccuracyRow>* rows) {
  const auto dep = read_csv(dir + "/dep/lib.csv", {"id", "x", "y"});
  std::vector<Vec2> beacons;
  for (const CsvRow& r : dep.rows) {
    beacons.push_back({static_cast<Real>(parse_finite(r.fields[1], dep.path, r.line, "x")),
                       static_cast<Real>(parse_finite(r.fields[2], dep.path, r.line, "y"))});
  }
  const auto rss = read_number_table(dir + "/rss/lib_rss.csv");
  const auto crd = read_number_table(dir + "/rss/lib_crd.csv");
  const auto ids = read_number_table(dir + "/rss/lib_ids.csv");
  if (rss.size() != crd.size() || rss.size() != ids.size()) {
    throw InputError(dir + "/rss", 0,
                     "lib_rss, lib_crd and lib_ids must have the same number of rows");
  }
  const char* phones[] = {"", "Samsung A5", "BQ", "Samsung S6"};
  const double peer_p75[] = {0, 3.53, 1.96, 1.99};
  for (int phone = 1; phone <= 3; ++phone) {
    auto phone_of = [](double id) { return static_cast<int>(id / 10000000); };
    auto campaign_of = [](double id) { return static_cast<int>(id / 100000) % 10; };
    std::vector<ranging::PathLossModel> models(beacons.size());
    std::vector<ranging::RssiDistanceSample> pooled;
    std::vector<std::vector<ranging::RssiDistanceSample>> per(beacons.size());
    for (std::size_t i = 0; i < rss.size(); ++i) {
      if (phone_of(ids[i][0]) != phone || campaign_of(ids[i][0]) != 2) continue;
      const Vec2 p{static_cast<Real>(crd[i][0]), static_cast<Real>(crd[i][1])};
      for (std::size_t b = 0; b < beacons.size() && b < rss[i].size(); ++b) {
        if (rss[i][b] >= 100) continue;  // not detected
        const ranging::RssiDistanceSample smp{std::max(Real(0.5), (p - beacons[b]).norm()),
                                              static_cast<Real>(rss[i][b])};
        per[b].push_back(smp);
        pooled.push_back(smp);
      }
    }
    ranging::PathLossFit pooled_fit;
    const bool have_pooled =
        ranging::fit_joint(Span<const ranging::RssiDistanceSample>(pooled.data(), pooled.size()),
                           &pooled_fit) == Status::kOk;
    for (std::size_t b = 0; b < beacons.size(); ++b) {
      ranging::PathLossFit f;
      const bool own =
          per[b].size() >= 30 &&
          ranging::fit_joint(Span<const ranging::RssiDistanceSample>(per[b].data(), per[b].size()),
                             &f) == Status::kOk &&
          f.model.exponent > Real(0.5) && f.model.exponent < Real(6);
      models[b] = own ? f.model : (have_pooled ? pooled_fit.model : ranging::PathLossModel{});
    }
    std::vector<Real> errors;
    trilateration::TrilaterationConfig tc;
    tc.gauss_newton = true;
    tc.check_intersections = false;
    // The protocol's fallback is for fewer than three beacons; every fix from three or more is
    // scored as the authors' estimator always gives one (with the residual gate, refused fixes
    // would take the centroid: docs/accuracy-notes.md).
    tc.residual_gate_z = 0;
    for (std::size_t i = 0; i < rss.size(); ++i) {
      if (phone_of(ids[i][0]) != phone || campaign_of(ids[i][0]) != 3) continue;
      const Vec2 truth{static_cast<Real>(crd[i][0]), static_cast<Real>(crd[i][1])};
      std::vector<trilateration::RangeObservation> obs;
      Vec2 centroid{};
      Real weight = 0;
      for (std::size_t b = 0; b < beacons.size() && b < rss[i].size(); ++b) {
        if (rss[i][b] >= 100) continue;
        const Real range = models[b].range_m(static_cast<Real>(rss[i][b]));
        obs.push_back({beacons[b], range, models[b].range_variance_m2(range)});
        const Real w = Real(1) / std::max(Real(0.5), range);
        centroid += beacons[b] * w;
        weight += w;
      }
      if (obs.empty()) continue;  // nothing heard: no estimate (as the peer)
      trilateration::TrilaterationResult res;
      Vec2 estimate = centroid * (Real(1) / weight);
      if (trilateration::trilaterate(
              tc, Span<const trilateration::RangeObservation>(obs.data(), obs.size()), &res) ==
          Status::kOk) {
        estimate = res.position_m;
      }
      errors.push_back((estimate - truth).norm());
    }
    const ErrorStats st = summarize(errors);
    const std::string proto =
        std::string("phone ") + phones[phone] +
        ": per-beacon path loss fitted on campaign 2, Gauss-Newton on campaign 3 "
        "(weighted centroid below 3 beacons)";
    rows->push_back({"uji-ble-rss", proto, std::string("mean error, ") + phones[phone], "m",
                     static_cast<double>(st.mean), std::nullopt, "lower", static_cast<int>(st.n)});
    rows->push_back({"uji-ble-rss", proto, std::string("p75 error, ") + phones[phone], "m",
                     static_cast<double>(st.p75), peer_p75[phone], "lower",
                     static_cast<int>(st.n)});
  }
}

}  // namespace

namespace {

struct Protocol {
  const char* folder;
  void (*run)(const std::string&, std::vector<AccuracyRow>*);
};

const Protocol kProtocols[] = {{"navigine-pedometer-logs", navigine},
                               {"oxford-step-counter", oxford},
                               {"ng-ble-rss-distance", ng},
                               {"mpu6050-imu-calibration", mpu},
                               {"xio-fusion-sample", xio},
                               {"ilc2020-sample", ilc},
                               {"ipin2023-track3", ipin},
                               {"uji-ble-rss", uji},
                               {"kolakowski-ble-rss-flat", detail::kolakowski_protocol},
                               {"position-annotated-ble-rssi", detail::position_annotated_protocol}};

/// A folder of the user's own RSS tables (`import rss-table`) with truth and a calibrated
/// beacon list: the engine (`best`, no IMU) and the trilaterator (`lsq`) replay each table as
/// `indoorfuse run` does (started at the first truth position), every estimate scored.
/// False when the folder is not such a folder.
bool rss_table_protocol(const std::string& dir, const std::string& name, std::vector<AccuracyRow>* rows) {
  std::vector<ImportedRecording> recs;
  try {
    recs = import_dataset("rss-table", dir);
  } catch (const InputError&) {
    return false;
  }
  bool truth = false, calibrated = !recs.empty() && !recs.front().site.beacons.empty();
  for (const ImportedRecording& r : recs) {
    for (const LogEvent& e : r.events) truth = truth || e.type == EventType::kTruthPos;
  }
  for (const SiteBeacon& b : recs.empty() ? std::vector<SiteBeacon>{} : recs.front().site.beacons) {
    calibrated = calibrated && b.rssi_at_1m_dbm && b.path_loss_exponent;
  }
  if (!truth || !calibrated) return false;
  const std::string proto = "rss-table: each table replayed from its first truth position, every estimate scored";
  for (fusion::Mode mode : {fusion::Mode::kBest, fusion::Mode::kLsq}) {
    std::vector<Real> errors;
    std::vector<double> m2;
    for (const ImportedRecording& r : recs) {
      EventLog log;
      log.path = r.source;
      log.events = r.events;
      ReplayOptions ro;
      ro.seed = 1;
      const TrackErrors e = score_track(replay(log, r.site, fusion::LocalizerConfig::preset(mode), ro).track, log);
      for (double v : e.sorted) errors.push_back(static_cast<Real>(v));
      m2.insert(m2.end(), e.mahalanobis2.begin(), e.mahalanobis2.end());
    }
    if (errors.empty()) continue;
    const ErrorStats st = summarize(errors);
    const int n = static_cast<int>(st.n);
    const std::string what = mode == fusion::Mode::kBest ? "engine (best, no IMU)" : "LSQ";
    rows->push_back({name, proto, what + " mean error", "m", static_cast<double>(st.mean), std::nullopt, "lower", n});
    rows->push_back({name, proto, what + " p75 error", "m", static_cast<double>(st.p75), std::nullopt, "lower", n});
    if (mode == fusion::Mode::kBest) {
      const Coverage cv = coverage(m2);
      rows->push_back({name, proto, what + " errors inside its 1-sigma ellipse", "%", cv.one_sigma_pct, 39.35, "higher", n});
      rows->push_back({name, proto, what + " errors inside its 2-sigma ellipse", "%", cv.two_sigma_pct, 86.47, "higher", n});
    }
  }
  return true;
}

}  // namespace

std::vector<std::string> unscored_folders(const std::string& data_dir) {
  std::vector<std::string> out;
  std::error_code ec;
  std::vector<std::string> folders;
  for (const auto& e : std::filesystem::directory_iterator(data_dir, ec)) {
    if (e.is_directory(ec)) folders.push_back(e.path().filename().string());
  }
  std::sort(folders.begin(), folders.end());
  for (const std::string& f : folders) {
    bool scored = false;
    for (const Protocol& p : kProtocols) scored = scored || f == p.folder;
    std::vector<AccuracyRow> probe;
    if (scored || rss_table_protocol(data_dir + "/" + f, f, &probe)) continue;
    std::string by;
    for (const std::string& format : importer_formats()) {
      try {
        if (!import_dataset(format, data_dir + "/" + f).empty()) {
          by = format;
          break;
        }
      } catch (const std::exception&) {
        // not this format
      }
    }
    out.push_back(f + ": " + (by.empty() ? "no importer recognises it" : "importer '" + by + "' reads it") +
                  ", no accuracy protocol: not scored");
  }
  return out;
}

std::vector<AccuracyRow> run_accuracy(const std::string& data_dir,
                                      std::vector<std::string>* missing,
                                      std::vector<std::string>* failures) {
  std::vector<AccuracyRow> rows;
  for (const Protocol& p : kProtocols) {
    const std::string dir = data_dir + "/" + p.folder;
    if (!exists(dir)) {
      if (missing) missing->push_back(p.folder);
      continue;
    }
    if (!failures) {
      p.run(dir, &rows);
      continue;
    }
    std::vector<AccuracyRow> these;
    try {
      p.run(dir, &these);
    } catch (const InputError& e) {
      failures->push_back(std::string(p.folder) + ": " + e.what());
      continue;  // none of a failed dataset's rows: a partial protocol would mislead
    }
    rows.insert(rows.end(), these.begin(), these.end());
  }
  // Every other folder that holds the user's own RSS tables with truth.
  std::error_code ec;
  std::vector<std::string> others;
  for (const auto& e : std::filesystem::directory_iterator(data_dir, ec)) {
    if (!e.is_directory(ec)) continue;
    const std::string f = e.path().filename().string();
    bool known = false;
    for (const Protocol& p : kProtocols) known = known || f == p.folder;
    if (!known) others.push_back(f);
  }
  std::sort(others.begin(), others.end());
  for (const std::string& f : others) {
    try {
      (void)rss_table_protocol(data_dir + "/" + f, f, &rows);
    } catch (const InputError& e) {
      if (!failures) throw;
      failures->push_back(f + ": " + e.what());
    }
  }
  return rows;
}

nlohmann::json rows_to_json(const std::vector<AccuracyRow>& rows) {
  nlohmann::json out = nlohmann::json::array();
  for (const AccuracyRow& r : rows) {
    out.push_back({{"dataset", r.dataset},
                   {"protocol", r.protocol},
                   {"metric", r.metric},
                   {"unit", r.unit},
                   {"value", r.value},
                   {"peer", r.peer ? nlohmann::json(*r.peer) : nlohmann::json(nullptr)},
                   {"better", r.better},
                   {"n", r.n}});
  }
  return out;
}

std::string rows_to_markdown(const std::vector<AccuracyRow>& rows) {
  std::string md =
      "| dataset | protocol | metric | indoorfuse | peer | ratio | n |\n| --- | --- | --- | --- | "
      "--- | --- | --- |\n";
  char buf[512];
  for (const AccuracyRow& r : rows) {
    char peer[32] = "-", ratio[32] = "-";
    if (r.peer) {
      std::snprintf(peer, sizeof peer, "%.4g", *r.peer);
      if (*r.peer != 0) std::snprintf(ratio, sizeof ratio, "%.2f", r.value / *r.peer);
    }
    std::snprintf(buf, sizeof buf, "| %s | %s | %s | %.4g %s | %s | %s | %d |\n", r.dataset.c_str(),
                  r.protocol.c_str(), r.metric.c_str(), r.value, r.unit.c_str(), peer, ratio, r.n);
    md += buf;
  }
  return md;
}

}  // namespace indoorfuse::host
