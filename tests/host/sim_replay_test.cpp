// Event log, simulator and replay: round trips, refusals, simulator properties, golden replay.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>

#include <nlohmann/json.hpp>

#include "test_support.hpp"
#include "indoorfuse/base/rng.hpp"
#include "indoorfuse/host/io/event_log.hpp"
#include "indoorfuse/host/io/input_error.hpp"
#include "indoorfuse/host/eval/demo.hpp"
#include "indoorfuse/host/eval/scoring.hpp"
#include "indoorfuse/host/runtime/replay.hpp"
#include "indoorfuse/host/sim/simulator.hpp"
#include "indoorfuse/fusion/room_map.hpp"
#include "indoorfuse/ranging/path_loss_fit.hpp"

namespace indoorfuse::host {
namespace {

std::string temp(const std::string& name, const std::string& text) {
  const std::string p = indoorfuse::test::temp_dir() + "sim_" + name;
  std::ofstream(p) << text;
  return p;
}

void expect_error(const std::string& path, const std::string& fragment) {
  try {
    (void)read_event_log(path);
    ADD_FAILURE() << "expected InputError for " << path;
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
  }
}

TEST(EventLog, RoundTrips) {
  std::vector<LogEvent> events;
  LogEvent a;
  a.t_s = 0.008;
  a.type = EventType::kAccel;
  a.v[0] = 0.125;
  a.v[1] = -9.5e-3;
  a.v[2] = 9.80665;
  LogEvent q;
  q.t_s = 0.0;
  q.type = EventType::kQuat;
  q.v[0] = 1;
  LogEvent ad;
  ad.t_s = 0.5;
  ad.type = EventType::kAdvert;
  ad.beacon_id = "node-2";
  ad.v[0] = -67;
  LogEvent s;
  s.t_s = 1;
  s.type = EventType::kScanEnd;
  LogEvent tp;
  tp.t_s = 1;
  tp.type = EventType::kTruthPos;
  tp.v[0] = 1.5;
  tp.v[1] = -2.25;
  events = {a, q, ad, s, tp};
  const std::string path = indoorfuse::test::temp_dir() + "roundtrip.log";
  write_event_log_file(path, events);
  const EventLog log = read_event_log(path);
  ASSERT_EQ(log.events.size(), 5u);
  EXPECT_EQ(log.events[0].type, EventType::kQuat);  // sorted by time
  EXPECT_EQ(log.events[1].v[2], 9.80665);
  EXPECT_EQ(log.events[2].beacon_id, "node-2");
  EXPECT_EQ(log.events[2].v[0], -67);
  EXPECT_EQ(log.events[4].v[1], -2.25);
  EXPECT_TRUE(log.has_truth());
}

TEST(EventLog, EveryTypeRoundTripsAndReachesTheEngineAsItsKind) {
  // Every type the log has, written and read back with its values, and the engine's event of
  // each (truth types reach no engine).
  const struct {
    EventType type;
    int values;
    std::optional<fusion::EventKind> kind;
  } types[] = {{EventType::kAccel, 3, fusion::EventKind::kAccel},     {EventType::kGyro, 3, fusion::EventKind::kGyro},
               {EventType::kQuat, 4, fusion::EventKind::kOrientation}, {EventType::kAdvert, 1, fusion::EventKind::kAdvert},
               {EventType::kScanEnd, 0, fusion::EventKind::kScanEnd},  {EventType::kTruthPos, 2, std::nullopt},
               {EventType::kTruthStep, 1, std::nullopt},               {EventType::kPressure, 1, fusion::EventKind::kPressure},
               {EventType::kTruthFloor, 1, std::nullopt},
               {EventType::kMagnetometer, 3, fusion::EventKind::kMagnetometer}};
  std::vector<LogEvent> events;
  for (std::size_t i = 0; i < std::size(types); ++i) {
    LogEvent e;
    e.t_s = static_cast<double>(i);
    e.type = types[i].type;
    for (int k = 0; k < types[i].values; ++k) e.v[k] = 0.5 + static_cast<double>(k) + static_cast<double>(i);
    if (e.type == EventType::kQuat) e.v[0] = 1, e.v[1] = e.v[2] = e.v[3] = 0;
    if (e.type == EventType::kAdvert) e.beacon_id = "a";
    events.push_back(e);
  }
  const std::string path = indoorfuse::test::temp_dir() + "every_type.log";
  write_event_log_file(path, events);
  const EventLog log = read_event_log(path);
  ASSERT_EQ(log.events.size(), events.size());
  auto index = [](const std::string& id, std::uint32_t* i) {
    *i = 0;
    return id == "a";
  };
  for (std::size_t i = 0; i < events.size(); ++i) {
    SCOPED_TRACE(to_string(types[i].type));
    EXPECT_EQ(log.events[i].type, types[i].type);
    for (int k = 0; k < 4; ++k) EXPECT_EQ(log.events[i].v[k], events[i].v[k]);
    const std::optional<fusion::Event> engine_event = to_engine_event(log.events[i], path, index);
    ASSERT_EQ(engine_event.has_value(), types[i].kind.has_value());
    if (engine_event) EXPECT_EQ(engine_event->kind(), *types[i].kind);
  }
  const fusion::Event m = *to_engine_event(log.events.back(), path, index);
  EXPECT_EQ(m.as_magnetometer()->field_body_ut.z, Real(11.5));
}

TEST(EventLog, IdsWithCommasAndQuotesRoundTrip) {
  // Navigine-style ids "(major,minor,UUID)" and an id with a quote survive write and read.
  const std::vector<std::string> ids = {"(1,2,f7826da6-4fa2-4e98-8024-bc5b71e0893e)", "say \"hi\"", " padded ", "plain"};
  std::vector<LogEvent> events;
  for (std::size_t k = 0; k < ids.size(); ++k) events.push_back(make_advert(0.5 * static_cast<double>(k), ids[k], -60.0 - static_cast<double>(k)));
  std::ostringstream text;
  write_event_log(text, events);
  EXPECT_NE(text.str().find("\"(1,2,f7826da6-4fa2-4e98-8024-bc5b71e0893e)\""), std::string::npos) << text.str();
  EXPECT_NE(text.str().find(",plain,"), std::string::npos);  // no quotes where none are needed
  const EventLog back = read_event_log(temp("quoted.log", text.str()));
  ASSERT_EQ(back.events.size(), ids.size());
  for (std::size_t k = 0; k < ids.size(); ++k) {
    EXPECT_EQ(back.events[k].beacon_id, ids[k]);
    EXPECT_EQ(back.events[k].v[0], -60.0 - static_cast<double>(k));
  }
  expect_error(temp("open_quote.log", "# indoorfuse event log v1\nt_s,type,v1,v2,v3,v4\n1,advert,\"(1,2,-60,,\n"),
               ":3: a quoted field has no closing");
}

TEST(EventLog, RefusesMalformedLines) {
  const std::string head = std::string(kEventLogMagic) + "\nt_s,type,v1,v2,v3,v4\n";
  expect_error(temp("nomagic.log", "t_s,type,v1,v2,v3,v4\n"), ":1: expected the first line");
  expect_error(temp("empty.log", ""), "empty file");
  expect_error(temp("header.log", std::string(kEventLogMagic) + "\nt,type\n"), ":2: expected the header");
  expect_error(temp("type.log", head + "0,jump,1,2,3,\n"), ":3: unknown event type 'jump'");
  expect_error(temp("fields.log", head + "0,accel,1,2\n"), ":3: expected 6 fields");
  expect_error(temp("nan.log", head + "0,accel,1,nan,3,\n"), ":3: column 'v2'");
  expect_error(temp("id.log", head + "0,advert,,-60,,\n"), ":3: advert without a beacon id");
  expect_error(temp("extra.log", head + "0,scan_end,1,,,\n"), ":3: field v1 must be empty");
  expect_error(temp("back.log", head + "1,scan_end,,,,\n0.5,scan_end,,,,\n"), ":4: time goes backwards");
  expect_error("/nonexistent.log", "cannot open file");
}

sim::Scenario small_walk() {
  sim::Scenario sc;
  sc.name = "test";
  sc.site.beacons = {{"a", 0, 0, std::nullopt, -59.0, 2.0, std::nullopt},
                     {"b", 6, 0, std::nullopt, -60.0, 1.8, std::nullopt},
                     {"c", 3, 5, std::nullopt, -58.0, 2.2, std::nullopt}};
  sc.path = {{0, 0, 0}, {6, 0, 0}, {6, 4, 0}, {0, 4, 0}, {0, 0, 0}};
  sc.loops = 3;
  return sc;
}

TEST(Simulator, DeterministicForASeed) {
  const sim::Scenario sc = small_walk();
  const auto a = sim::simulate(sc, 5), b = sim::simulate(sc, 5), c = sim::simulate(sc, 6);
  ASSERT_EQ(a.events.size(), b.events.size());
  for (std::size_t i = 0; i < a.events.size(); i += 97) {
    EXPECT_EQ(a.events[i].t_s, b.events[i].t_s);
    EXPECT_EQ(a.events[i].v[0], b.events[i].v[0]);
  }
  bool differs = a.events.size() != c.events.size();
  for (std::size_t i = 0; !differs && i < a.events.size(); ++i) differs = a.events[i].v[0] != c.events[i].v[0];
  EXPECT_TRUE(differs);
}

TEST(Simulator, AMagnetometerSeesTheEarthsFieldBentByTheBuilding) {
  sim::Scenario sc = small_walk();
  const auto without = sim::simulate(sc, 4);
  sc.imu.mag_rate_hz = 50;
  const auto with = sim::simulate(sc, 4);
  std::vector<double> field;
  auto inertial = [](const LogEvent& e) {
    return e.type == EventType::kAccel || e.type == EventType::kGyro || e.type == EventType::kQuat;
  };
  std::vector<LogEvent> imu_with, imu_without;
  for (const LogEvent& e : with.events) {
    if (e.type == EventType::kMagnetometer) field.push_back(std::sqrt(e.v[0] * e.v[0] + e.v[1] * e.v[1] + e.v[2] * e.v[2]));
    if (inertial(e)) imu_with.push_back(e);
  }
  for (const LogEvent& e : without.events) {
    EXPECT_NE(e.type, EventType::kMagnetometer);
    if (inertial(e)) imu_without.push_back(e);
  }
  // The magnetometer draws from a stream of its own, seeded after the other inertial sensors:
  // they are as without it (the radio, drawn after, is another draw).
  ASSERT_EQ(imu_with.size(), imu_without.size());
  for (std::size_t i = 0; i < imu_with.size(); ++i) {
    ASSERT_EQ(imu_with[i].v[0], imu_without[i].v[0]) << i;
    ASSERT_EQ(imu_with[i].t_s, imu_without[i].t_s) << i;
  }
  EXPECT_NEAR(static_cast<double>(field.size()), with.duration_s * 50, 2);
  std::sort(field.begin(), field.end());
  // The median near the Earth's 48 uT; the steel makes a tail on either side.
  EXPECT_NEAR(field[field.size() / 2], 48, 5);
  EXPECT_GT(field.back() - field.front(), 5);
}

TEST(Simulator, StepCountFollowsCadenceAndPathLength) {
  sim::Scenario sc = small_walk();
  sc.walker.step_length_sd_m = 0;
  sc.walker.cadence_sd = 0;
  const auto out = sim::simulate(sc, 1);
  // 3 loops of 20 m at 0.7 m per step: ceil(60 / 0.7) steps, one every 60/110 s.
  int truth_steps = 0;
  double last_step_t = 0;
  for (const LogEvent& e : out.events) {
    if (e.type == EventType::kTruthStep) {
      ++truth_steps;
      last_step_t = e.t_s;
    }
  }
  EXPECT_EQ(truth_steps, static_cast<int>(std::ceil(60.0 / 0.7)));
  EXPECT_EQ(truth_steps, out.true_steps);
  EXPECT_NEAR(last_step_t, truth_steps * 60.0 / 110.0, 1e-6);
}

/// A sweep's rows (beacon_id,distance_m,rssi_dbm,...) as (distance, RSSI) samples per beacon.
std::map<std::string, std::vector<ranging::RssiDistanceSample>> sweep_samples(const sim::SimulationOutput& out) {
  std::map<std::string, std::vector<ranging::RssiDistanceSample>> samples;
  for (const std::string& row : out.sweep_csv_rows) {
    std::stringstream in(row);
    std::string id, d, r;
    std::getline(in, id, ',');
    std::getline(in, d, ',');
    std::getline(in, r, ',');
    samples[id].push_back({static_cast<Real>(std::stod(d)), static_cast<Real>(std::stod(r))});
  }
  return samples;
}

TEST(Simulator, RssiMeanFollowsThePathLossModel) {
  // A path-loss sweep: the joint fit over all readings recovers each beacon's true exponent and
  // RSSI at 1 m (shadowing has zero mean over the 41 spots).
  sim::Scenario sc = small_walk();
  sc.kind = "pathloss_sweep";
  for (int k = 0; k < 41; ++k) sc.sweep_distances_m.push_back(0.25 * (k + 1));
  sc.sweep_readings = 50;
  sc.radio.shadowing_sigma_db = 1.0;
  // One slope, one room, one receiver: what the fit's model is.
  sc.radio.far_exponent_extra = 0;
  sc.radio.receiver_offset_db = 0;
  sc.calibration.exponent_sd = 0;
  sc.calibration.body_loss_share = 0;
  auto samples = sweep_samples(sim::simulate(sc, 2));
  for (const SiteBeacon& b : sc.site.beacons) {
    ranging::PathLossFit fit;
    ASSERT_EQ(ranging::fit_joint(Span<const ranging::RssiDistanceSample>(samples[b.id].data(), samples[b.id].size()), &fit),
              Status::kOk);
    EXPECT_NEAR(fit.model.exponent, *b.path_loss_exponent, 0.1) << b.id;
    EXPECT_NEAR(fit.model.rssi_at_1m_dbm, *b.rssi_at_1m_dbm, 1.0) << b.id;
  }
}

TEST(Simulator, PathLossSteepensBeyondTheBreakpoint) {
  // Two slopes: fitted apart, the readings beyond radio.breakpoint_m fall far_exponent_extra
  // faster than those before it; one log-distance curve cannot fit both.
  sim::Scenario sc = small_walk();
  sc.kind = "pathloss_sweep";
  for (int k = 0; k < 80; ++k) sc.sweep_distances_m.push_back(0.5 + 0.25 * k);
  sc.sweep_readings = 40;
  sc.radio.breakpoint_m = 5;
  sc.radio.far_exponent_extra = 1.0;
  sc.calibration.exponent_sd = 0;
  std::vector<ranging::RssiDistanceSample> near, far;
  auto samples = sweep_samples(sim::simulate(sc, 2));  // kept: a range-for over a temporary's
  for (const ranging::RssiDistanceSample& r : samples["a"]) {  // element would dangle
    (r.distance_m <= 5 ? near : far).push_back(r);
  }
  ranging::PathLossFit fn, ff;
  ASSERT_EQ(ranging::fit_joint(Span<const ranging::RssiDistanceSample>(near.data(), near.size()), &fn), Status::kOk);
  ASSERT_EQ(ranging::fit_joint(Span<const ranging::RssiDistanceSample>(far.data(), far.size()), &ff), Status::kOk);
  EXPECT_NEAR(fn.model.exponent, 2.0, 0.25);
  EXPECT_NEAR(ff.model.exponent - fn.model.exponent, 1.0, 0.5);
}

TEST(Simulator, GyroIntegratesToTheTrueHeadingPlusScaleAndBias) {
  sim::Scenario sc = small_walk();
  sc.imu.gyro_noise_rps = 0;
  sc.imu.gyro_bias_rps = 0;
  sc.imu.yaw_scale_error = 0;
  sc.imu.initial_yaw_error_deg = 0;
  sc.imu.device_pitch_deg = 0;  // level: the body z axis is the vertical
  sc.imu.tilt_sway_deg = 0;
  const auto out = sim::simulate(sc, 3);
  double yaw = 0, last_t = -1;
  for (const LogEvent& e : out.events) {
    if (e.type != EventType::kGyro) continue;
    if (last_t >= 0) yaw += e.v[2] * (e.t_s - last_t);
    last_t = e.t_s;
  }
  // Three anticlockwise loops of four corners, ending on the last side before its final turn:
  // 11 quarter turns.
  EXPECT_NEAR(yaw, 11 * M_PI / 2, 0.05);
}

TEST(Simulator, RotationVectorDriftsAtTheConfiguredRate) {
  sim::Scenario sc = small_walk();
  sc.imu.yaw_scale_error = 0;
  sc.imu.initial_yaw_error_deg = 0;
  sc.imu.quat_noise_rad = 0;
  sc.imu.yaw_wander_deg = 0;
  sc.imu.quat_tilt_error_deg = 0;
  sc.imu.yaw_drift_deg_per_min = 0.5;
  const auto out = sim::simulate(sc, 4);
  // Unwrapped reported yaw change minus the true heading change (11 quarter turns) is the
  // drift: 0.5 deg/min over the log, either sign.
  double unwrapped = 0, prev = 0, last_t = 0;
  bool first = true;
  for (const LogEvent& e : out.events) {
    if (e.type != EventType::kQuat) continue;
    const double yaw = std::atan2(2 * (e.v[0] * e.v[3] + e.v[1] * e.v[2]), 1 - 2 * (e.v[2] * e.v[2] + e.v[3] * e.v[3]));
    if (!first) unwrapped += std::remainder(yaw - prev, 2 * M_PI);
    first = false;
    prev = yaw;
    last_t = e.t_s;
  }
  const double drift = std::fabs(unwrapped - 11 * M_PI / 2);
  EXPECT_NEAR(drift, 0.5 * M_PI / 180 / 60 * last_t, 2e-3);
}

// The reported quaternion's yaw minus the true heading's, unwrapped, at each quaternion sample
// of a level device (body x forward).
std::vector<double> yaw_errors(const sim::Scenario& sc, std::uint64_t seed) {
  const auto out = sim::simulate(sc, seed);
  std::vector<double> errors;
  double unwrapped = 0, prev = 0;
  bool first = true;
  for (const LogEvent& e : out.events) {
    if (e.type != EventType::kQuat) continue;
    const double yaw = std::atan2(2 * (e.v[0] * e.v[3] + e.v[1] * e.v[2]), 1 - 2 * (e.v[2] * e.v[2] + e.v[3] * e.v[3]));
    unwrapped = first ? yaw : unwrapped + std::remainder(yaw - prev, 2 * M_PI);
    first = false;
    prev = yaw;
    errors.push_back(unwrapped);
  }
  return errors;
}

// A level device whose quaternion errs only in what a test sets after: no initial yaw error,
// noise, wander, drift or tilt error, and no building steel or bend of the field.
void quiet_quaternion(sim::Scenario* sc) {
  sc->imu.initial_yaw_error_deg = 0;
  sc->imu.quat_noise_rad = 0;
  sc->imu.yaw_wander_deg = 0;
  sc->imu.yaw_drift_deg_per_min = 0;
  sc->imu.quat_tilt_error_deg = 0;
  sc->imu.device_pitch_deg = 0;
  sc->imu.tilt_sway_deg = 0;
  sc->imu.mag_dipoles_per_100m2 = 0;
  sc->imu.mag_smooth_ut = 0;
}

TEST(Simulator, ARotationVectorReferencedToTheFieldDoesNotCollectItsScaleErrorOverTurns) {
  // Eleven quarter turns with a 5 % gyro scale error: a game rotation vector ends about
  // 0.05 * 11 pi / 2 = 0.86 rad off; one pulled to magnetic north (the building's field left
  // undisturbed) ends near the truth and is off only for a few seconds after each turn.
  sim::Scenario sc = small_walk();
  quiet_quaternion(&sc);
  sc.imu.yaw_scale_error = 0.05;  // sd of the run's draw (the same draw for both: seed 4)
  const std::vector<double> game_scaled = yaw_errors(sc, 4);
  sc.imu.quat_mag_time_constant_s = 2;
  const std::vector<double> magnetic_scaled = yaw_errors(sc, 4);
  const double game_off = std::fabs((game_scaled.back() - game_scaled.front()) - 11 * M_PI / 2);
  const double magnetic_off = std::fabs((magnetic_scaled.back() - magnetic_scaled.front()) - 11 * M_PI / 2);
  EXPECT_GT(game_off, 0.01);  // the draw put some scale error in
  EXPECT_LT(magnetic_off, 0.25 * game_off + 0.01);
}

TEST(Simulator, ARotationVectorFollowsTheBuildingsDeflectionOfTheField) {
  // With steel about, the reported yaw's error is the field's local deflection, smoothed: it
  // varies along the walk and stays bounded.
  sim::Scenario sc = small_walk();
  quiet_quaternion(&sc);
  sc.imu.yaw_scale_error = 0;
  sc.imu.quat_mag_time_constant_s = 2;
  const std::vector<double> clean = yaw_errors(sc, 5);
  sc.imu.mag_smooth_ut = 6;
  const std::vector<double> bent = yaw_errors(sc, 5);
  ASSERT_EQ(clean.size(), bent.size());
  double largest = 0, sum2 = 0;
  for (std::size_t k = 0; k < clean.size(); ++k) {
    const double d = bent[k] - clean[k];
    largest = std::max(largest, std::fabs(d));
    sum2 += d * d;
  }
  const double rms = std::sqrt(sum2 / static_cast<double>(clean.size()));
  EXPECT_GT(rms, 0.01);   // the bend moves the heading (6 uT against the Earth's 24 uT horizontal) ...
  EXPECT_LT(largest, 0.8);  // ... but no further than a field that strong can turn it
}

// Rotates a body-frame vector into the reference frame of a reported quaternion (w, x, y, z).
void rotate_by(const double q[4], const double v[3], double out[3]) {
  const double w = q[0], x = q[1], y = q[2], z = q[3];
  out[0] = (1 - 2 * (y * y + z * z)) * v[0] + 2 * (x * y - w * z) * v[1] + 2 * (x * z + w * y) * v[2];
  out[1] = 2 * (x * y + w * z) * v[0] + (1 - 2 * (x * x + z * z)) * v[1] + 2 * (y * z - w * x) * v[2];
  out[2] = 2 * (x * z - w * y) * v[0] + 2 * (y * z + w * x) * v[1] + (1 - 2 * (x * x + y * y)) * v[2];
}

TEST(Simulator, TheDeviceIsTiltedAndItsSensorsAreInItsFrame) {
  // Held at 25 degrees of pitch: gravity shows on the body x axis; the gyro turns with the
  // body, so only its rates taken into the vertical integrate to the route's 11 quarter turns.
  sim::Scenario sc = small_walk();
  sc.imu.device_pitch_deg = 25;
  sc.imu.gyro_noise_rps = 0;
  sc.imu.gyro_bias_rps = 0;
  sc.imu.yaw_scale_error = 0;
  sc.imu.initial_yaw_error_deg = 0;
  sc.imu.quat_tilt_error_deg = 0;
  sc.imu.accel_bias_mps2 = 0;
  sc.imu.accel_scale_error = 0;
  const auto out = sim::simulate(sc, 3);
  double mean_f[3] = {0, 0, 0}, q[4] = {1, 0, 0, 0}, world_yaw = 0, body_yaw = 0, last_t = -1;
  int n_accel = 0;
  for (const LogEvent& e : out.events) {
    if (e.type == EventType::kAccel) {
      for (int a = 0; a < 3; ++a) mean_f[a] += e.v[static_cast<std::size_t>(a)];
      ++n_accel;
    } else if (e.type == EventType::kQuat) {
      for (int a = 0; a < 4; ++a) q[a] = e.v[static_cast<std::size_t>(a)];
    } else if (e.type == EventType::kGyro) {
      const double w_body[3] = {e.v[0], e.v[1], e.v[2]};
      double w_ref[3];
      rotate_by(q, w_body, w_ref);
      if (last_t >= 0) {
        world_yaw += w_ref[2] * (e.t_s - last_t);
        body_yaw += e.v[2] * (e.t_s - last_t);
      }
      last_t = e.t_s;
    }
  }
  for (double& f : mean_f) f /= n_accel;
  const double g = 9.80665, pitch = 25 * M_PI / 180;
  EXPECT_NEAR(mean_f[0], -g * std::sin(pitch), 0.15);
  EXPECT_NEAR(mean_f[1], 0, 0.15);
  EXPECT_NEAR(mean_f[2], g * std::cos(pitch), 0.15);
  EXPECT_NEAR(world_yaw, 11 * M_PI / 2, 0.1);
  EXPECT_NEAR(body_yaw, 11 * M_PI / 2 * std::cos(pitch), 0.3);  // what a level-device model would take
}

TEST(Simulator, TheSwingOfAStepIsNotTheInverseOfItsLength) {
  // The walker's swing follows its Weinberg law only with noise of its own: the length that law
  // gives back from each swing errs by about walker.step_model_noise.
  sim::Scenario sc = small_walk();
  sc.walker.step_model_noise = 0.07;
  sc.walker.gait_harmonic = 0;
  sc.imu.device_pitch_deg = 0;
  sc.imu.tilt_sway_deg = 0;
  sc.imu.accel_noise_mps2 = 0;
  sc.imu.accel_scale_error = 0;
  const auto out = sim::simulate(sc, 9);
  // Per true step: the vertical specific force's peak-to-trough within the step's time.
  std::vector<std::pair<double, double>> steps;  // end time, length
  for (const LogEvent& e : out.events) {
    if (e.type == EventType::kTruthStep) steps.push_back({e.t_s, e.v[0]});
  }
  std::size_t k = 0;
  double lo = 1e9, hi = -1e9, sum_sq = 0;
  int n = 0;
  const double period = 60.0 / 110.0;
  for (const LogEvent& e : out.events) {
    if (e.type != EventType::kAccel || k >= steps.size()) continue;
    if (e.t_s > steps[k].first) {
      const double weinberg = sc.walker.kappa_true * std::pow(std::max(hi - lo, 1e-9), 0.25);
      if (steps[k].second > 0.6) {  // whole steps only (not one cut at a corner's pause)
        const double rel = weinberg / steps[k].second - 1;
        sum_sq += rel * rel;
        ++n;
      }
      ++k;
      lo = 1e9;
      hi = -1e9;
    }
    if (k < steps.size() && e.t_s > steps[k].first - period * 0.97) {
      lo = std::min(lo, e.v[2]);
      hi = std::max(hi, e.v[2]);
    }
  }
  ASSERT_GT(n, 50);
  const double rms = std::sqrt(sum_sq / n);
  EXPECT_GT(rms, 0.04);  // with no noise of its own, the law inverts the swing exactly (< 1 %)
  EXPECT_LT(rms, 0.11);
}

TEST(Simulator, ADuplicateFilteringScannerReportsEachBeaconOncePerScan) {
  const std::string dir = std::string(INDOORFUSE_SOURCE_DIR) + "/scenarios";
  const sim::SimulationOutput every = sim::simulate(sim::load_scenario("fc132", dir), 4);
  const sim::SimulationOutput nimble = sim::simulate(sim::load_scenario("fc132-nimble", dir), 4);
  std::map<std::pair<std::string, long>, int> per_scan;
  std::size_t adverts_every = 0, adverts_nimble = 0;
  for (const LogEvent& e : every.events) adverts_every += e.type == EventType::kAdvert;
  for (const LogEvent& e : nimble.events) {
    if (e.type != EventType::kAdvert) continue;
    ++adverts_nimble;
    ++per_scan[{e.beacon_id, static_cast<long>(std::floor(e.t_s / 1.0))}];
  }
  for (const auto& [key, n] : per_scan) EXPECT_EQ(n, 1) << key.first << " in scan " << key.second;
  // Three beacons, about one report each per 1 s scan (some scans miss a beacon), against
  // several packets per scan without the filter.
  EXPECT_GT(adverts_nimble, 2.5 * nimble.duration_s);
  EXPECT_LE(adverts_nimble, 3 * static_cast<std::size_t>(nimble.duration_s + 1));
  EXPECT_GT(adverts_every, 3 * adverts_nimble);
}

TEST(Scenario, ShippedScenariosLoadAndBadParametersAreNamed) {
  const std::string dir = std::string(INDOORFUSE_SOURCE_DIR) + "/scenarios";
  for (const char* name : {"fc132", "fc132-nimble", "fc112", "hall-12x12", "multi-room", "office-drift", "two-floor",
                           "tp-b08-sweep", "museum-hall", "museum-hall-misplaced", "museum-hall-misplaced-declared", "museum-hall-phone", "fc132-phone",
                           "museum-hall-one-moved", "museum-hall-one-moved-declared", "museum-visit"}) {
    EXPECT_NO_THROW((void)sim::load_scenario(name, dir)) << name;
  }
  const std::string walk =
      R"("kind": "walk", "site": {"beacons": [{"id": "a", "x_m": 0, "y_m": 0, "rssi_at_1m_dbm": -59, "path_loss_exponent": 2}]}, "path": [[0, 0], [4, 0]])";
  const struct {
    const char* extra;
    const char* named;
  } cases[] = {{R"("walker": {"cadence_spm": 1e-9})", "walker.cadence_spm"},
               {R"("imu": {"gyro_rate_hz": 1e9})", "imu rates"},
               {R"("radio": {"shadowing_corr_m": 0})", "correlation lengths"},
               {R"("radio": {"miss_probability": 1.5})", "miss_probability"},
               {R"("imu": {"accel_noise_mps2": -1})", "imu noise"},
               {R"("imu": {"mag_rate_hz": 0.5})", "imu.mag_rate_hz"},
               {R"("imu": {"mag_dip_deg": 95})", "mag_dip_deg"},
               {R"("imu": {"pressure_rate_hz": 0.01})", "imu.pressure_rate_hz"},
               {R"("radio": {"storey_m": 0.5})", "radio.storey_m"},
               {R"("loops": 100000)", "20 km"},
               {R"("loop": 2)", "unknown key 'loop'"},
               {R"("walker": {"cadence": 100})", "walker: unknown key 'cadence'"},
               {R"("radio": {"duplicate_filter": 1})", "duplicate_filter must be true or false"},
               {R"("imu": {"quat_mag_time_constant_s": 0.001})", "imu.quat_mag_time_constant_s"},
               {R"("engine_config": [1])", "engine_config must be a config object"},
               {R"("engine_config": {"orientation": {"alignment": "north"}})", "alignment"},
               {R"("engine_config": {"pf": {"heading_bias_walks": 1}})", "heading_bias_walks"},
               {R"("engine_position_error_by_beacon_m": {"b": 3})", "no beacon 'b'"},
               {R"("engine_position_error_by_beacon_m": {"a": -1})", "'a' needs a number in [0, 100] m"},
               {R"("engine_position_error_by_beacon_m": [1])", "must be an object"}};
  const std::string good = indoorfuse::test::temp_dir() + "good_scenario.json";
  std::ofstream(good) << "{" << walk << "}";
  EXPECT_NO_THROW((void)sim::load_scenario(good, dir));  // so each case below fails by its extra
  for (const auto& c : cases) {
    const std::string path = indoorfuse::test::temp_dir() + "bad_scenario.json";
    std::ofstream(path) << "{" << walk << ", " << c.extra << "}";
    try {
      (void)sim::load_scenario(path, dir);
      ADD_FAILURE() << "accepted " << c.extra;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(c.named), std::string::npos) << c.extra << ": " << e.what();
    }
  }
}

TEST(Scenario, OneMovedBeaconIsMisplacedAloneAndItsDeclarationReachesTheEngine) {
  // museum-hall-one-moved: m2's mapped position off by its own 8 m sd, the others by the tape's
  // 0.1 m (the same draws as museum-hall's, so the others are exactly museum-hall's); the
  // declared variant carries m2's "position_sigma_m" into the engine's site and nothing else.
  const std::string dir = std::string(INDOORFUSE_SOURCE_DIR) + "/scenarios";
  const sim::Scenario moved = sim::load_scenario("museum-hall-one-moved", dir);
  const sim::Scenario declared = sim::load_scenario("museum-hall-one-moved-declared", dir);
  const sim::Scenario plain = sim::load_scenario("museum-hall", dir);
  double moved_m2 = 0;
  for (std::uint64_t seed : {1u, 2u, 3u, 4u}) {
    const Site e_moved = sim::simulate(moved, seed).engine_site;
    const Site e_plain = sim::simulate(plain, seed).engine_site;
    const Site e_declared = sim::simulate(declared, seed).engine_site;
    for (std::size_t i = 0; i < e_moved.beacons.size(); ++i) {
      const SiteBeacon& b = e_moved.beacons[i];
      const SiteBeacon& truth = moved.site.beacons[i];
      const double off = std::hypot(b.x_m - truth.x_m, b.y_m - truth.y_m);
      if (b.id == "m2") {
        moved_m2 += off / 4;
        EXPECT_EQ(*e_declared.beacons[i].position_sigma_m, 8.0);
      } else {
        EXPECT_EQ(b.x_m, e_plain.beacons[i].x_m) << b.id;
        EXPECT_EQ(b.y_m, e_plain.beacons[i].y_m) << b.id;
        EXPECT_FALSE(e_declared.beacons[i].position_sigma_m.has_value()) << b.id;
      }
      EXPECT_FALSE(b.position_sigma_m.has_value()) << b.id;
    }
  }
  EXPECT_GT(moved_m2, 3.0);  // an 8 m sd per axis: about 10 m on average
}

TEST(Scenario, TheDemoRunsEveryEngineWithTheScenariosEngineConfig) {
  // museum-hall-phone as shipped (its quaternion east-north-up) and a copy whose engine_config
  // also flattens the radio's likelihood: best then walks on its steps alone, PDR is untouched.
  const std::string dir = std::string(INDOORFUSE_SOURCE_DIR) + "/scenarios";
  nlohmann::json sc;
  std::ifstream(dir + "/museum-hall-phone.json") >> sc;
  sc["name"] = "phone-flat-radio";
  sc["engine_config"]["rssi"] = {{"sigma_scale", 100}};
  const std::string tmp = indoorfuse::test::temp_dir();
  std::ofstream(tmp + "phone-flat-radio.json") << sc.dump();
  std::ofstream(tmp + "museum-hall-phone.json") << std::ifstream(dir + "/museum-hall-phone.json").rdbuf();
  DemoOptions opt;
  opt.scenarios = {"museum-hall-phone", "phone-flat-radio"};
  opt.runs = 1;
  opt.first_seed = 7;
  opt.scenario_dir = tmp;
  const nlohmann::json d = run_demo(opt);
  const nlohmann::json& shipped = d["museum-hall-phone"];
  const nlohmann::json& flat = d["phone-flat-radio"];
  EXPECT_EQ(shipped["pdr"]["mean_m"], flat["pdr"]["mean_m"]);
  EXPECT_NE(shipped["best"]["mean_m"], flat["best"]["mean_m"]);
  // Read as east-north-up, the phone's quaternion gives a dead-reckoned track that keeps to the
  // walk (a few metres' mean error, not the tens of a heading off by a constant).
  EXPECT_LT(shipped["pdr"]["mean_m"].get<double>(), 6.0);
}

TEST(ScoreTrack, ScoresOkPointsAgainstInterpolatedTruthAndCapsTheCount) {
  EventLog truth;
  truth.events = {make_event(0, EventType::kTruthPos, 0, 0), make_event(10, EventType::kTruthPos, 10, 0)};
  std::vector<TrackPoint> track;
  for (int k = 0; k <= 12; ++k) {
    TrackPoint p;
    p.t_s = k;
    p.x_m = k;      // on the truth, which moves 1 m/s along x
    p.y_m = k + 1;  // error k + 1 metres
    track.push_back(p);
  }
  track[2].status = Status::kNoData;  // not an estimate: skipped, not counted
  const TrackErrors all = score_track(track, truth);
  ASSERT_EQ(all.stats.n, 10u);  // t = 0..10 without t = 2; t = 11, 12 lie past the truth
  EXPECT_DOUBLE_EQ(all.sorted.front(), 1.0);
  EXPECT_DOUBLE_EQ(all.sorted.back(), 11.0);
  const TrackErrors first = score_track(track, truth, 3);
  ASSERT_EQ(first.stats.n, 3u);  // t = 0, 1, 3
  EXPECT_DOUBLE_EQ(first.sorted.back(), 4.0);
  EXPECT_NEAR(static_cast<double>(first.stats.mean), (1.0 + 2.0 + 4.0) / 3, 1e-6);
}

TEST(Coverage, ACalibratedGaussianGivesTheTextbookShares) {
  // Errors drawn from N(0, C) with a correlated C: 1 - exp(-1/2) = 39.35 % inside 1 sigma,
  // 1 - exp(-2) = 86.47 % inside 2 sigma; an overconfident covariance (C / 4) covers less.
  Rng rng(11);
  const double sx = 2.0, sy = 0.5, rho = 0.6;
  const double cxx = sx * sx, cyy = sy * sy, cxy = rho * sx * sy;
  std::vector<double> calibrated, overconfident;
  for (int k = 0; k < 40000; ++k) {
    const double u = static_cast<double>(rng.gaussian(0, 1)), v = static_cast<double>(rng.gaussian(0, 1));
    const double ex = sx * u, ey = sy * (rho * u + std::sqrt(1 - rho * rho) * v);
    calibrated.push_back(mahalanobis2(ex, ey, cxx, cxy, cyy));
    overconfident.push_back(mahalanobis2(ex, ey, cxx / 4, cxy / 4, cyy / 4));
  }
  const Coverage c = coverage(calibrated), o = coverage(overconfident);
  EXPECT_NEAR(c.one_sigma_pct, 39.35, 1.0);
  EXPECT_NEAR(c.two_sigma_pct, 86.47, 1.0);
  EXPECT_NEAR(o.one_sigma_pct, 11.75, 1.0);  // 1 - exp(-1/8)
  EXPECT_EQ(c.n, 40000u);
  EXPECT_TRUE(std::isinf(mahalanobis2(1, 0, 0, 0, 0)));  // no uncertainty claimed: covers nothing
  EXPECT_EQ(coverage({}).n, 0u);
}

/// The track equals a committed one: same times, positions within 1e-4 m.
void expect_committed_track(const std::vector<TrackPoint>& track, const std::string& file, const std::string& what) {
  const std::vector<TrackPoint> golden = read_track_csv(file);
  ASSERT_EQ(track.size(), golden.size()) << what;
  for (std::size_t i = 0; i < golden.size(); ++i) {
    ASSERT_NEAR(track[i].t_s, golden[i].t_s, 1e-6) << what << " point " << i;
    ASSERT_NEAR(track[i].x_m, golden[i].x_m, 1e-4) << what << " point " << i;
    ASSERT_NEAR(track[i].y_m, golden[i].y_m, 1e-4) << what << " point " << i;
  }
}

// Every mode and preset against its committed track; regenerate with scripts/update-goldens.sh.
TEST(GoldenReplay, TracksMatchTheCommittedFiles) {
  const std::string dir = std::string(INDOORFUSE_SOURCE_DIR) + "/tests/data/";
  const EventLog log = read_event_log(dir + "golden.log");
  const Site site = load_site(dir + "golden.site.json");
  for (const char* mode_name : {"lsq", "pdr", "kf", "pf", "seed-kf", "seed-pf", "best"}) {
    fusion::Mode mode;
    ASSERT_EQ(fusion::parse_mode(mode_name, &mode), Status::kOk);
    ReplayOptions ro;
    ro.particles = 500;
    ro.seed = 1;
    const ReplayResult r = replay(log, site, fusion::LocalizerConfig::preset(mode), ro);
    expect_committed_track(r.track, dir + "golden." + mode_name + ".track.csv", mode_name);
  }
}

TEST(GoldenReplay, TheCommittedDeviceTrackIsWhatTheHostComputes) {
  // The Cortex-M4F image compares its replay with device.best.track.csv (docs/embedded.md); the
  // file must be the host's track of today, or the device check proves nothing.
  const std::string dir = std::string(INDOORFUSE_SOURCE_DIR) + "/tests/data/";
  const EventLog log = read_event_log(dir + "golden.log");
  const Site site = load_site(dir + "golden.site.json");
  ReplayOptions ro;
  ro.particles = 5000;
  ro.seed = 1;
  const ReplayResult r = replay(log, site, fusion::LocalizerConfig::preset(fusion::Mode::kBest), ro);
  expect_committed_track(r.track, dir + "device.best.track.csv", "device");
}

TEST(GoldenReplay, AClockJumpForwardLeavesTheLogReplayable) {
  // Everything after 6 s an hour later (a device that slept): the accelerometer rate is the
  // rate between the jumps, the log replays, and the track before the jump is the committed one.
  const std::string dir = std::string(INDOORFUSE_SOURCE_DIR) + "/tests/data/";
  const EventLog log = read_event_log(dir + "golden.log");
  EventLog jumped = log;
  for (LogEvent& e : jumped.events) {
    if (e.t_s > 6) e.t_s += 3600;
  }
  const std::optional<double> before = accel_rate_hz(log.events), after = accel_rate_hz(jumped.events);
  ASSERT_TRUE(before && after);
  EXPECT_NEAR(*after, *before, 0.01 * *before);
  const Site site = load_site(dir + "golden.site.json");
  ReplayOptions ro;
  ro.particles = 500;
  ro.seed = 1;
  const ReplayResult r = replay(jumped, site, fusion::LocalizerConfig::preset(fusion::Mode::kBest), ro);
  const std::vector<TrackPoint> golden = read_track_csv(dir + "golden.best.track.csv");
  ASSERT_FALSE(r.track.empty());
  std::size_t compared = 0;
  for (std::size_t i = 0; i < golden.size() && i < r.track.size() && golden[i].t_s <= 6; ++i, ++compared) {
    EXPECT_NEAR(r.track[i].x_m, golden[i].x_m, 0.05) << i;  // the rate in the last digits only
    EXPECT_NEAR(r.track[i].y_m, golden[i].y_m, 0.05) << i;
  }
  EXPECT_GT(compared, 10u);
  EXPECT_GT(r.track.back().t_s, 3600.0);  // and it goes on after the jump
}

TEST(GoldenReplay, StreamingFromTheFileGivesTheSameTrackAsTheLoadedLog) {
  // replay_file reads the log as it feeds it (constant memory); scan_event_log finds the truth
  // and the accelerometer rate first. Same track, point for point, as replaying the loaded log.
  const std::string dir = std::string(INDOORFUSE_SOURCE_DIR) + "/tests/data/";
  const EventLog log = read_event_log(dir + "golden.log");
  const LogScan scan = scan_event_log(dir + "golden.log");
  std::size_t truth = 0;
  for (const LogEvent& e : log.events) truth += e.type == EventType::kTruthPos || e.type == EventType::kTruthStep;
  EXPECT_EQ(scan.events, log.events.size());
  EXPECT_EQ(scan.truth.events.size(), truth);
  EXPECT_TRUE(scan.truth.has_truth());
  ASSERT_TRUE(scan.accel_rate_hz && accel_rate_hz(log.events));
  EXPECT_DOUBLE_EQ(*scan.accel_rate_hz, *accel_rate_hz(log.events));
  const Site site = load_site(dir + "golden.site.json");
  ReplayOptions ro;
  ro.particles = 500;
  ro.seed = 1;
  for (const fusion::Mode mode : {fusion::Mode::kBest, fusion::Mode::kSeedKf}) {
    const fusion::LocalizerConfig cfg = fusion::LocalizerConfig::preset(mode);
    const ReplayResult loaded = replay(log, site, cfg, ro);
    const ReplayResult streamed = replay_file(dir + "golden.log", scan, site, cfg, ro);
    ASSERT_EQ(streamed.track.size(), loaded.track.size());
    ASSERT_GT(loaded.track.size(), 10u);
    for (std::size_t i = 0; i < loaded.track.size(); ++i) {
      ASSERT_EQ(streamed.track[i].t_s, loaded.track[i].t_s) << i;
      ASSERT_EQ(streamed.track[i].x_m, loaded.track[i].x_m) << i;
      ASSERT_EQ(streamed.track[i].y_m, loaded.track[i].y_m) << i;
    }
    EXPECT_EQ(streamed.updates, loaded.updates);
  }
}

TEST(EventLog, TheStreamingRateFindsAClockJumpAfterItsMedianWasFixed) {
  // 100 Hz for 100 s (10,000 intervals, past the 4,096 the median is taken over), a one-hour
  // jump at 80 s, then 10 s more: the rate is 100 Hz, as the whole-log median gives.
  std::vector<LogEvent> events;
  for (int i = 0; i < 10000; ++i) events.push_back(make_event(i * 0.01 + (i >= 8000 ? 3600 : 0), EventType::kAccel));
  AccelRateEstimator streaming;
  for (const LogEvent& e : events) streaming.add(e.t_s);
  ASSERT_TRUE(streaming.rate_hz());
  EXPECT_NEAR(*streaming.rate_hz(), 100.0, 1e-6);
  ASSERT_TRUE(accel_rate_hz(events));
  EXPECT_NEAR(*accel_rate_hz(events), 100.0, 1e-6);
  // Without the jump the rate is (n - 1) / span exactly; two samples at one time give none.
  AccelRateEstimator even;
  for (int i = 0; i < 5000; ++i) even.add(i * 0.008);
  EXPECT_NEAR(*even.rate_hz(), 125.0, 1e-9);
  AccelRateEstimator none;
  none.add(1);
  none.add(1);
  EXPECT_FALSE(none.rate_hz());
}

TEST(GoldenReplay, ASiteOfThousandsOfBeaconsGivesTheSameTrack) {
  // The golden site's beacons after 5000 decoys a kilometre away that are never heard: the
  // engine's working set holds the heard ones only, so the track is the committed one.
  const std::string dir = std::string(INDOORFUSE_SOURCE_DIR) + "/tests/data/";
  const EventLog log = read_event_log(dir + "golden.log");
  const Site small = load_site(dir + "golden.site.json");
  std::ostringstream json;
  json.precision(17);
  json << "{\"beacons\": [\n";
  for (int k = 0; k < 5000; ++k) {
    json << "  {\"id\": \"decoy" << k << "\", \"x_m\": " << 1000 + k % 70 << ", \"y_m\": " << k / 70
         << ", \"rssi_at_1m_dbm\": -59, \"path_loss_exponent\": 2},\n";
  }
  for (std::size_t b = 0; b < small.beacons.size(); ++b) {
    const SiteBeacon& sb = small.beacons[b];
    json << "  {\"id\": \"" << sb.id << "\", \"x_m\": " << sb.x_m << ", \"y_m\": " << sb.y_m
         << ", \"rssi_at_1m_dbm\": " << *sb.rssi_at_1m_dbm << ", \"path_loss_exponent\": " << *sb.path_loss_exponent;
    if (sb.shadowing_sigma_db) json << ", \"shadowing_sigma_db\": " << *sb.shadowing_sigma_db;
    json << "}" << (b + 1 < small.beacons.size() ? "," : "") << "\n";
  }
  json << "]";
  if (small.bounds) {
    json << ", \"bounds\": {\"min_x_m\": " << small.bounds->min_x_m << ", \"min_y_m\": " << small.bounds->min_y_m
         << ", \"max_x_m\": " << small.bounds->max_x_m << ", \"max_y_m\": " << small.bounds->max_y_m << "}";
  }
  json << "}\n";
  const Site big = load_site(temp("big.site.json", json.str()));
  ASSERT_EQ(big.beacons.size(), 5000 + small.beacons.size());
  ReplayOptions ro;
  ro.particles = 500;
  ro.seed = 1;
  const ReplayResult r = replay(log, big, fusion::LocalizerConfig::preset(fusion::Mode::kBest), ro);
  expect_committed_track(r.track, dir + "golden.best.track.csv", "5000 decoys");
}

}  // namespace
}  // namespace indoorfuse::host

namespace indoorfuse::host {
namespace {

TEST(Simulator, AScenarioWalkingThroughAWallIsRefused) {
  // Walls block walking: multi-room's path goes through its door; a leg through the wall is an
  // error with the leg named.
  std::ifstream in(std::string(INDOORFUSE_SOURCE_DIR) + "/scenarios/multi-room.json");
  nlohmann::json sc = nlohmann::json::parse(in);
  EXPECT_NO_THROW(sim::load_scenario("multi-room", std::string(INDOORFUSE_SOURCE_DIR) + "/scenarios"));
  sc["path"][4] = {2, 1};
  sc["path"][5] = {7, 1};  // across x = 6 at y = 1: the wall, not the door (y 2..3)
  const std::string path = indoorfuse::test::temp_dir() + "through_wall.json";
  std::ofstream(path) << sc.dump();
  try {
    (void)sim::load_scenario(path, "");
    ADD_FAILURE() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("path leg 5"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("through a wall"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace indoorfuse::host

namespace indoorfuse::host {
namespace {

TEST(TrackCsv, APressureLogsTrackCarriesItsFloor) {
  // A short simulated walk with a barometer added: 10 s on the floor, then 4 m up (a storey);
  // the track gets a floor column, the floor goes from floors.start (1) to 2, and the CSV reads
  // back with its positions.
  const sim::Scenario sc = sim::load_scenario("fc132", std::string(INDOORFUSE_SOURCE_DIR) + "/scenarios");
  const sim::SimulationOutput out = sim::simulate(sc, 3);
  std::vector<LogEvent> events = out.events;
  const double t_end = events.back().t_s;
  for (double t = 0; t <= t_end; t += 0.2) {
    const double h = t < 10 ? 0.0 : (t < 20 ? 0.4 * (t - 10) : 4.0);
    events.push_back(make_event(t, EventType::kPressure, 1000.0 * std::pow(1.0 - h / 44330.8, 1.0 / 0.190263)));
  }
  std::stable_sort(events.begin(), events.end(), [](const LogEvent& a, const LogEvent& b) { return a.t_s < b.t_s; });
  EventLog log;
  log.path = "pressure.log";
  log.events = events;
  fusion::LocalizerConfig cfg = fusion::LocalizerConfig::preset(fusion::Mode::kBest);
  cfg.floors.start_floor = 1;
  ReplayOptions ro;
  const ReplayResult r = replay(log, out.engine_site, cfg, ro);
  ASSERT_GT(r.track.size(), 20u);
  EXPECT_EQ(r.track.back().floor, 2);
  EXPECT_TRUE(r.track.back().has_floor);
  std::ostringstream csv;
  write_track_csv(csv, r.track);
  const std::string text = csv.str();
  EXPECT_EQ(text.substr(0, text.find('\n')), "t_s,x_m,y_m,status,source,cov_xx_m2,cov_xy_m2,cov_yy_m2,floor");
  EXPECT_EQ(text.substr(text.rfind(',', text.size() - 2) + 1), "2\n");
}

}  // namespace
}  // namespace indoorfuse::host

namespace indoorfuse::host {
namespace {

TEST(Simulator, TwoFloorsWithStairsAndABarometerAndTheEngineKeepsToTheFloor) {
  // two-floor: the walker climbs and descends a staircase twice; the phone's barometer sees it,
  // and the beacons of the other floor are heard through a slab. The engine with the site's
  // floors (a floor per particle, beacons weighed through the floors between) against the same
  // log with the floors left out of the site.
  const sim::Scenario sc = sim::load_scenario("two-floor", std::string(INDOORFUSE_SOURCE_DIR) + "/scenarios");
  const sim::SimulationOutput out = sim::simulate(sc, 3);
  std::size_t pressure = 0;
  std::vector<double> truth_floors;
  for (const LogEvent& e : out.events) {
    pressure += e.type == EventType::kPressure ? 1 : 0;
    if (e.type == EventType::kTruthFloor) truth_floors.push_back(e.v[0]);
  }
  EXPECT_NEAR(static_cast<double>(pressure), out.duration_s * 10, 2);
  EXPECT_EQ(truth_floors, (std::vector<double>{0, 1, 0, 1, 0}));
  ASSERT_TRUE(out.engine_site.multi_floor());
  EventLog log;
  log.events = out.events;
  Site flat = out.engine_site;
  flat.floors.clear();
  for (SiteBeacon& b : flat.beacons) b.floor = 0;
  ReplayOptions ro;
  ro.seed = 1;
  fusion::LocalizerConfig cfg = fusion::LocalizerConfig::preset(fusion::Mode::kBest);
  cfg.start_m = {2, 2};
  const ReplayResult with = replay(log, out.engine_site, cfg, ro);
  const ReplayResult without = replay(log, flat, cfg, ro);
  const TrackErrors ew = score_track(with.track, log), eo = score_track(without.track, log);
  EXPECT_LT(ew.stats.mean, 0.85 * eo.stats.mean) << "the other floor's beacons through a slab, not as if beside";
  const FloorScore fs = score_floors(with.track, log, out.engine_site);
  EXPECT_GT(fs.accuracy_pct, 85.0) << "the published floor lags each flight by a few seconds at most";
  EXPECT_NEAR(fs.changes_per_min, fs.truth_changes_per_min, 0.5) << "no flapping between the floors";
  // A start nobody knows: the particles on both floors, the radio finds which.
  cfg.start = fusion::StartPolicy::kUnknown;
  const FloorScore fu = score_floors(replay(log, out.engine_site, cfg, ro).track, log, out.engine_site);
  EXPECT_GT(fu.accuracy_pct, 85.0);
}

TEST(Site, FloorsOfBeaconsAndTheFloorsListRoundTripAndBadOnesAreNamed) {
  const std::string text =
      R"({"beacons": [{"id": "a", "x_m": 0, "y_m": 0}, {"id": "b", "x_m": 1, "y_m": 0, "floor": 2}],
          "floors": [{"id": 0, "name": "ground"}, {"id": 2, "name": "second"}]})";
  const Site s = parse_site_text(text, "floors.json");
  EXPECT_EQ(s.beacons[1].floor, 2);
  ASSERT_EQ(s.floors.size(), 2u);
  EXPECT_EQ(s.floors[1].name, "second");
  int lo = 0, hi = 0;
  s.floor_range(&lo, &hi);
  EXPECT_EQ(lo, 0);
  EXPECT_EQ(hi, 2);
  EXPECT_TRUE(s.multi_floor());
  const Site back = parse_site_text(site_to_json(s), "back.json");
  EXPECT_EQ(back.beacons[1].floor, 2);
  EXPECT_EQ(back.floors.size(), 2u);
  // Walls with a floor: on a multi-floor site, one map per floor (a wall without a floor is on
  // every floor's).
  const Site walled = parse_site_text(
      R"({"beacons": [{"id": "a", "x_m": 0, "y_m": 0}, {"id": "b", "x_m": 1, "y_m": 0, "floor": 1}],
          "walls": [{"x1_m": 5, "y1_m": 0, "x2_m": 5, "y2_m": 4, "attenuation_db": 6, "floor": 1},
                    {"x1_m": 0, "y1_m": 9, "x2_m": 9, "y2_m": 9, "attenuation_db": 6}]})",
      "walled.json");
  ASSERT_TRUE(walled.walls[0].floor.has_value());
  EXPECT_EQ(*walled.walls[0].floor, 1);
  EXPECT_EQ(*parse_site_text(site_to_json(walled), "back.json").walls[0].floor, 1);
  const EngineSite es(walled);
  ASSERT_EQ(es.info().wall_maps, 2u);
  EXPECT_EQ(es.info().walls[0].walls().size(), 1u);  // floor 0: the wall of every floor
  EXPECT_EQ(es.info().walls[1].walls().size(), 2u);
  EXPECT_FALSE(es.info().walls[0].crosses({4, 2}, {6, 2}));
  EXPECT_TRUE(es.info().walls[1].crosses({4, 2}, {6, 2}));
  for (const char* bad : {R"({"beacons": [{"id": "a", "x_m": 0, "y_m": 0, "floor": 1.5}]})",
                          R"({"beacons": [{"id": "a", "x_m": 0, "y_m": 0}], "walls": [{"x1_m": 0, "y1_m": 0, "x2_m": 1, "y2_m": 0, "attenuation_db": 1, "floor": "x"}]})",
                          R"({"beacons": [{"id": "a", "x_m": 0, "y_m": 0}], "floors": [{"name": "x"}]})",
                          R"({"beacons": [{"id": "a", "x_m": 0, "y_m": 0}], "floors": [{"id": 0}, {"id": 0}]})",
                          R"({"beacons": [{"id": "a", "x_m": 0, "y_m": 0}], "floors": [{"id": 0}, {"id": 40}]})"}) {
    EXPECT_THROW((void)parse_site_text(bad, "bad.json"), InputError) << bad;
  }
}

}  // namespace
}  // namespace indoorfuse::host

namespace indoorfuse::host {
namespace {

TEST(Walkable, TheKfAndLsqPresetsKeepTheirEstimatesInTheRooms) {
  // multi-room: every kf and lsq estimate is in a room, or more than the 2 m of reach from
  // every room (then left where it is); without the projection some are just outside.
  const sim::Scenario sc = sim::load_scenario("multi-room", std::string(INDOORFUSE_SOURCE_DIR) + "/scenarios");
  const sim::SimulationOutput out = sim::simulate(sc, 3);
  EventLog log;
  log.events = out.events;
  const EngineSite es(out.engine_site);
  const fusion::RoomGrid& rooms = *es.info().rooms;
  ReplayOptions ro;
  ro.seed = 1;
  for (const fusion::Mode mode : {fusion::Mode::kKf, fusion::Mode::kLsq}) {
    SCOPED_TRACE(fusion::to_string(mode));
    fusion::LocalizerConfig cfg = fusion::LocalizerConfig::preset(mode);
    ASSERT_EQ(cfg.walkable.room_snap_m, Real(2));
    // Estimates outside every room but within 2 m of one.
    auto just_outside = [&](const fusion::LocalizerConfig& c) {
      std::size_t n = 0;
      for (const TrackPoint& p : replay(log, out.engine_site, c, ro).track) {
        Vec2 q;
        const Vec2 at{static_cast<Real>(p.x_m), static_cast<Real>(p.y_m)};
        if (rooms.at(at) == fusion::kNoRoom && fusion::nearest_room_point(rooms, at, 2, &q)) ++n;
      }
      return n;
    };
    const std::size_t outside_within_reach = just_outside(cfg);
    cfg.walkable.room_snap_m = 0;
    const std::size_t outside_before = just_outside(cfg);
    EXPECT_EQ(outside_within_reach, 0u);
    EXPECT_GT(outside_before, 0u) << "the walk does put estimates just outside the rooms";
  }
}

}  // namespace
}  // namespace indoorfuse::host

namespace indoorfuse::host {
namespace {

TEST(Rooms, RoomsOfTwoFloorsAboveEachOtherAreToldApartByTheFloor) {
  // two-floor with a west and an east room on each floor, the upper ones right above the lower:
  // the published room must be the truth floor's, which one raster for both floors cannot do.
  const sim::Scenario sc = sim::load_scenario("two-floor", std::string(INDOORFUSE_SOURCE_DIR) + "/scenarios");
  const sim::SimulationOutput out = sim::simulate(sc, 3);
  EventLog log;
  log.events = out.events;
  Site site = out.engine_site;
  const char* names[4] = {"ground west", "ground east", "first west", "first east"};
  for (int k = 0; k < 4; ++k) {
    SiteRoom r;
    r.name = names[k];
    r.floor = k / 2;
    const double x0 = k % 2 == 0 ? 0 : 10;
    r.polygon = {{x0, 0}, {x0 + 10, 0}, {x0 + 10, 12}, {x0, 12}};
    site.rooms.push_back(r);
  }
  ReplayOptions ro;
  ro.seed = 1;
  fusion::LocalizerConfig cfg = fusion::LocalizerConfig::preset(fusion::Mode::kBest);
  cfg.start_m = {2, 2};
  const ReplayResult r = replay(log, site, cfg, ro);
  const RoomScore rs = score_rooms(r.track, log, site);
  EXPECT_GT(rs.accuracy_pct, 80.0);
  bool upper = false, lower = false;
  for (const TrackPoint& p : r.track) {
    upper = upper || p.room == 2 || p.room == 3;
    lower = lower || p.room == 0 || p.room == 1;
  }
  EXPECT_TRUE(upper && lower) << "both floors' rooms are published";
}

}  // namespace
}  // namespace indoorfuse::host
