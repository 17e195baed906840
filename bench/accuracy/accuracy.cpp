#include "accuracy_protocols.hpp"
#include "indoorfuse/fusion/inertial_front_end.hpp"
#include "indoorfuse/host/eval/beacon_fits.hpp"

#include <algorithm>
#include <array>
#include <cmath>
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
#include "indoorfuse/host/runtime/replay.hpp"
#include "indoorfuse/host/eval/report.hpp"
#include "indoorfuse/host/eval/step_counting.hpp"
#include "indoorfuse/orientation/mahony_ahrs.hpp"
#include "indoorfuse/ranging/path_loss_fit.hpp"
#include "indoorfuse/steps/step_detector.hpp"
#include "indoorfuse/steps/weinberg_calibration.hpp"
#include "indoorfuse/trilateration/trilaterator.hpp"

namespace indoorfuse::host::detail {

/// The |a| detector's Delta a chosen leave-one-log-out: for each log, the grid value with the
/// least summed error over the other logs (ties to the value nearest the shipped default), and
/// that log's error with it. `error[log][g]`: lower is better. Returns the held-out errors.
std::vector<double> leave_one_log_out(const std::vector<std::vector<double>>& error, const std::vector<double>& grid,
                                      double default_value) {
  std::vector<double> out;
  for (std::size_t i = 0; i < error.size(); ++i) {
    std::size_t best = 0;
    double best_sum = 0;
    for (std::size_t g = 0; g < grid.size(); ++g) {
      double sum = 0;
      for (std::size_t j = 0; j < error.size(); ++j) sum += j == i ? 0 : error[j][g];
      const bool better = g == 0 || sum < best_sum - 1e-12 ||
                          (std::fabs(sum - best_sum) <= 1e-12 &&
                           std::fabs(grid[g] - default_value) < std::fabs(grid[best] - default_value));
      if (better) {
        best = g;
        best_sum = sum;
      }
    }
    out.push_back(error[i][best]);
  }
  return out;
}

/// Delta a values the leave-one-log-out rows choose from, m/s^2.
const std::vector<double> kSwingGrid = {1.0, 1.25, 1.5, 1.75, 2.0, 2.25, 2.5, 2.75, 3.0, 3.5};

/// Steps detected in `log` with the default options and the |a| detector's Delta a = swing.
double steps_with_swing(const ImuLog& log, double swing) {
  StepCountOptions o = default_step_count_options();
  o.min_swing_mps2 = static_cast<Real>(swing);
  return static_cast<double>(count_steps(log, o).steps.size());
}

void navigine_protocol(const std::string& dir, std::vector<AccuracyRow>* rows) {
  int summed = 0, n = 0;
  std::vector<std::vector<double>> grid_error;
  for (const ImportedRecording& r : import_dataset("navigine-steps", dir)) {
    const ImuLog& log = *r.imu;  // read once, by the importer
    const int detected =
        static_cast<int>(count_steps(log, default_step_count_options()).steps.size());
    summed += std::abs(detected - *log.true_steps);
    ++n;
    std::vector<double> e;
    for (double g : kSwingGrid) e.push_back(std::fabs(steps_with_swing(log, g) - *log.true_steps));
    grid_error.push_back(e);
  }
  rows->push_back(
      {"navigine-pedometer-logs", "steps per log vs line-1 truth, default magnitude detector",
       "summed absolute step error", "steps", static_cast<double>(summed), 2.0, "lower", n});
  double lolo = 0;
  for (double e : leave_one_log_out(grid_error, kSwingGrid, static_cast<double>(kMagnitudeMinSwingMps2))) lolo += e;
  rows->push_back({"navigine-pedometer-logs",
                   "steps per log vs line-1 truth, magnitude detector with Delta a chosen leave-one-log-out "
                   "(grid 1-3.5 m/s^2)",
                   "summed absolute step error, leave-one-log-out", "steps", lolo, 2.0, "lower", n});
}

void oxford_protocol(const std::string& dir, std::vector<AccuracyRow>* rows) {
  // Validation files (the peer's figure) and, when present, the optimisation trials apart.
  double acc[2] = {0, 0};
  int n[2] = {0, 0};
  std::vector<std::vector<double>> grid_error;
  for (const ImportedRecording& r : import_dataset("oxford-steps", dir)) {
    const ImuLog& log = *r.imu;  // read once, by the importer
    if (!log.true_steps || *log.true_steps <= 0) continue;
    const int set = log.layout == "optimisation" ? 1 : 0;
    const double detected =
        static_cast<double>(count_steps(log, default_step_count_options()).steps.size());
    acc[set] += 100.0 * (1.0 - std::fabs(detected - *log.true_steps) / *log.true_steps);
    ++n[set];
    if (set == 0) {
      std::vector<double> e;  // relative count error, %: lower is better
      for (double g : kSwingGrid) e.push_back(100.0 * std::fabs(steps_with_swing(log, g) - *log.true_steps) / *log.true_steps);
      grid_error.push_back(e);
    }
  }
  if (n[0] > 0 || n[1] == 0) {
    rows->push_back({"oxford-step-counter", "step count per file vs foot-sensor truth",
                     "mean step-count accuracy", "%", n[0] ? acc[0] / n[0] : 0, 95.0, "higher",
                     n[0]});
  }
  if (grid_error.size() >= 2) {
    double mean_acc = 0;
    for (double e : leave_one_log_out(grid_error, kSwingGrid, static_cast<double>(kMagnitudeMinSwingMps2))) {
      mean_acc += (100.0 - e) / static_cast<double>(grid_error.size());
    }
    rows->push_back({"oxford-step-counter",
                     "step count per file vs foot-sensor truth, magnitude detector with Delta a chosen "
                     "leave-one-log-out (grid 1-3.5 m/s^2)",
                     "mean step-count accuracy, leave-one-log-out", "%", mean_acc, 95.0, "higher",
                     static_cast<int>(grid_error.size())});
  }
  if (n[1] > 0) {
    rows->push_back({"oxford-step-counter", "step count per optimisation trial vs its foot sensors",
                     "mean step-count accuracy, optimisation set", "%", acc[1] / n[1], std::nullopt,
                     "higher", n[1]});
  }
}

void ng_protocol(const std::string& dir, std::vector<AccuracyRow>* rows) {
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

void mpu_protocol(const std::string& dir, std::vector<AccuracyRow>* rows) {
  // Calibrate on the multi-pose log, verify on the other (static) one.
  const std::vector<ImportedRecording> recs = import_dataset("mpu6050-calib", dir);
  const ImuLog* poses = nullptr;
  const ImuLog* still = nullptr;
  for (const ImportedRecording& r : recs) {
    const auto segments = find_still_segments(*r.imu, false, StillOptions{});
    (segments.size() > 1 ? poses : still) = &*r.imu;
  }
  if (!poses || !still) return;
  const AccelCalibrationReport cal = calibrate_accelerometer(*poses, AccelFitMethod::kAuto, StillOptions{});
  const ImuLog& s = *still;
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

void xio_protocol(const std::string& dir, std::vector<AccuracyRow>* rows) {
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
void ilc_protocol(const std::string& dir, std::vector<AccuracyRow>* rows) {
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
    // The engine's inertial front end: Android's rotation vector is referenced to ENU, and the
    // phone is held flat with its top (body +y) towards the walking direction.
    fusion::InertialFrontEndConfig front;
    front.steps.filter.prewarp = true;
    front.steps.filter.rate_hz = accel_rate_hz(r.events).value_or(50);
    front.frame.alignment = orientation::FrameAlignment::kReferenceIsEnu;
    front.frame.forward_yaw_offset_rad = kPi / 2;
    fusion::InertialFrontEnd inertial(front);
    for (const LogEvent& e : r.events) {
      if (e.type == EventType::kTruthPos) tr.waypoints.push_back({e.t_s, e.v[0], e.v[1]});
      const auto event = to_engine_event(e, r.source, [](const std::string&, std::uint32_t*) { return false; });
      if (!event) continue;
      if (const fusion::OrientationSample* o = event->as_orientation()) (void)inertial.on_orientation(o->ref_q_body);
      const fusion::AccelSample* a = event->as_accel();
      bool step = false;
      fusion::Step st;
      if (!a || inertial.on_accel(event->t(), a->accel_body_mps2, &step, &st) != Status::kOk || !step) continue;
      const steps::StepEvent& s = inertial.last_step_event();
      tr.steps.push_back({s.t.seconds(), static_cast<double>(s.peak_mps2 - s.trough_mps2), static_cast<double>(st.heading_rad)});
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

/// UJI BLE library zone: per phone, per-beacon path loss fitted on campaign 2 (training),
/// Gauss-Newton trilateration of every campaign-3 fingerprint (test) from its detected beacons.
void uji_protocol(const std::string& dir, std::vector<AccuracyRow>* rows) {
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
    std::vector<BeaconSample> samples;
    for (std::size_t i = 0; i < rss.size(); ++i) {
      if (phone_of(ids[i][0]) != phone || campaign_of(ids[i][0]) != 2) continue;
      const Vec2 p{static_cast<Real>(crd[i][0]), static_cast<Real>(crd[i][1])};
      for (std::size_t b = 0; b < beacons.size() && b < rss[i].size(); ++b) {
        if (rss[i][b] >= 100) continue;  // not detected
        samples.push_back({b, {std::max(Real(0.5), (p - beacons[b]).norm()), static_cast<Real>(rss[i][b])}});
      }
    }
    const std::vector<ranging::PathLossModel> models = fit_beacons(samples, beacons.size(), BeaconFitRule{}).models;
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
    // The radio map instead of the path-loss model: k-nearest-neighbour fingerprinting on the
    // same split (training campaign 2 as the map, campaign 3 scored), k = 3, Euclidean distance
    // in dBm with a beacon not heard read as -105 dBm, the mean of the k map positions.
    std::vector<std::size_t> map;
    for (std::size_t i = 0; i < rss.size(); ++i) {
      if (phone_of(ids[i][0]) == phone && campaign_of(ids[i][0]) == 2) map.push_back(i);
    }
    auto level = [&](std::size_t i, std::size_t b) {
      return b < rss[i].size() && rss[i][b] < 100 ? rss[i][b] : -105.0;
    };
    std::vector<Real> knn;
    constexpr std::size_t kNeighbours = 3;
    for (std::size_t i = 0; i < rss.size() && map.size() >= kNeighbours; ++i) {
      if (phone_of(ids[i][0]) != phone || campaign_of(ids[i][0]) != 3) continue;
      bool heard = false;
      for (std::size_t b = 0; b < beacons.size(); ++b) heard = heard || level(i, b) > -105.0;
      if (!heard) continue;  // as above: nothing heard, no estimate
      std::vector<std::pair<double, std::size_t>> d;
      for (std::size_t m : map) {
        double d2 = 0;
        for (std::size_t b = 0; b < beacons.size(); ++b) d2 += (level(i, b) - level(m, b)) * (level(i, b) - level(m, b));
        d.emplace_back(d2, m);
      }
      std::partial_sort(d.begin(), d.begin() + kNeighbours, d.end());
      double x = 0, y = 0;
      for (std::size_t k = 0; k < kNeighbours; ++k) {
        x += crd[d[k].second][0] / kNeighbours;
        y += crd[d[k].second][1] / kNeighbours;
      }
      knn.push_back(static_cast<Real>(std::hypot(x - crd[i][0], y - crd[i][1])));
    }
    if (!knn.empty()) {
      const ErrorStats ks = summarize(knn);
      const std::string kproto = std::string("phone ") + phones[phone] +
                                 ": radio map = campaign 2, 3-nearest-neighbour fingerprints on campaign 3";
      rows->push_back({"uji-ble-rss", kproto, std::string("fingerprint kNN mean error, ") + phones[phone], "m",
                       static_cast<double>(ks.mean), std::nullopt, "lower", static_cast<int>(ks.n)});
      rows->push_back({"uji-ble-rss", kproto, std::string("fingerprint kNN p75 error, ") + phones[phone], "m",
                       static_cast<double>(ks.p75), peer_p75[phone], "lower", static_cast<int>(ks.n)});
    }
  }
}

}  // namespace indoorfuse::host::detail
