// The ESP32 receiver's logic on the host with fakes: two tasks feeding the engine, the SD log
// in the host's event-log format, replayable to the same estimate.
#include "receiver_app.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "test_support.hpp"
#include "indoorfuse/host/eval/scoring.hpp"
#include "indoorfuse/host/eval/truth.hpp"
#include "indoorfuse/host/io/event_log.hpp"
#include "indoorfuse/host/runtime/replay.hpp"
#include "indoorfuse/host/sim/simulator.hpp"

namespace indoorfuse::firmware {
namespace {

class FakeClock : public Clock {
 public:
  Timestamp now() override { return Timestamp::from_us(us_ += 1000); }  // 1 ms per reading

 private:
  std::int64_t us_ = 0;
};

class MutexLock : public Lock {
 public:
  void lock() override { m_.lock(); }
  void unlock() override { m_.unlock(); }

 private:
  std::mutex m_;
};

class FakeScanner : public BleScanner {
 public:
  std::size_t scan_window(ScanResult* out, std::size_t capacity) override {
    const char* ids[] = {"uuid-a", "uuid-b", "uuid-c", "stranger"};
    std::size_t n = 0;
    for (int k = 0; k < 3 && n + 4 <= capacity; ++k) {
      for (int b = 0; b < 4; ++b) {
        std::snprintf(out[n].id, sizeof out[n].id, "%s", ids[b]);
        out[n].rssi_dbm = -60.0f - 3.0f * static_cast<float>(b) - static_cast<float>(window_ % 3);
        ++n;
      }
    }
    ++window_;
    return n;
  }

 private:
  int window_ = 0;
};

class FakeImu : public Imu {
 public:
  bool read(ImuReading* r) override {
    if (left_ == 0) return false;
    --left_;
    ++k_;
    if (k_ % 2) {
      r->kind = ImuReading::Kind::kQuaternion;
      r->q = Quaternion::from_yaw(0.001f * static_cast<float>(k_));
    } else {
      r->kind = ImuReading::Kind::kAccel;
      r->vector = {0, 0, 9.80665f + 2.5f * std::sin(0.2f * static_cast<float>(k_))};
    }
    return true;
  }
  void refill(int n) { left_ = n; }

 private:
  int left_ = 0;
  int k_ = 0;
};

/// The card: what was flushed survives a reboot; what was only written is lost with it.
class StringStorage : public Storage {
 public:
  bool write(const char* data, std::size_t size) override {
    pending.append(data, size);
    return true;
  }
  bool flush() override {
    text += pending;
    pending.clear();
    ++flushes;
    return true;
  }
  bool empty() override { return text.empty() && pending.empty(); }
  std::string text;
  std::string pending;
  int flushes = 0;
};

const char* const kIds[3] = {"uuid-a", "uuid-b", "uuid-c"};

ReceiverConfig three_beacons() {
  ReceiverConfig rc;
  rc.beacon_ids = kIds;
  rc.beacon_count = 3;
  return rc;
}

fusion::SiteInfo site3() {
  static const fusion::BeaconInfo beacons[3] = {
      {{0, 0}, {-59, 2, 4}}, {{3.5f, 0}, {-59, 2, 4}}, {{1.75f, 4.6f}, {-59, 2, 4}}};
  fusion::SiteInfo s;
  s.beacons = beacons;
  return s;
}

host::Site host_site3() {
  host::Site site;
  for (const char* id : {"uuid-a", "uuid-b", "uuid-c"}) site.beacons.push_back({id, 0, 0, std::nullopt, -59.0, 2.0, 4.0});
  site.beacons[1].x_m = 3.5;
  site.beacons[2].x_m = 1.75;
  site.beacons[2].y_m = 4.6;
  return site;
}

TEST(ReceiverApp, TasksFeedTheEngineAndTheLogReplaysToTheSameEstimate) {
  fusion::LocalizerConfig cfg = fusion::LocalizerConfig::preset(fusion::Mode::kKf);
  auto engine = std::make_unique<fusion::Localizer>(cfg, site3(), fusion::ParticleBuffers{});
  ASSERT_EQ(engine->init_status(), Status::kOk);
  FakeClock clock;
  MutexLock lock;
  StringStorage sd;
  const ReceiverConfig rc = three_beacons();
  ReceiverApp app(rc, *engine, lock, clock, &sd);
  FakeScanner scanner;
  FakeImu imu;
  for (int w = 0; w < 20; ++w) {
    imu.refill(250);
    EXPECT_EQ(app.imu_task_iteration(imu), 250u);
    app.ble_task_iteration(scanner);
    app.flush_log();
  }
  const ReceiverStats st = app.stats();
  EXPECT_EQ(st.log_dropped, 0u);
  EXPECT_EQ(sd.flushes, 20);
  EXPECT_EQ(st.windows, 20u);
  EXPECT_EQ(st.adverts_used, 20u * 9u);
  EXPECT_EQ(st.adverts_ignored, 20u * 3u);
  EXPECT_EQ(st.refused, 0u);
  fusion::Estimate on_device;
  ASSERT_TRUE(app.latest(&on_device));
  char line[96];
  EXPECT_GT(ReceiverApp::format_estimate(on_device, line, sizeof line), 10);

  // The SD log is a valid event log; replaying it on the host gives the same final estimate.
  const std::string path = indoorfuse::test::temp_dir() + "receiver.log";
  std::ofstream(path) << sd.text;
  const host::EventLog log = host::read_event_log(path);
  const host::Site site = host_site3();
  host::ReplayOptions ro;
  ro.start_from_truth = false;
  ro.rate_from_log = false;  // the device's config, not the log's mean rate
  fusion::LocalizerConfig host_cfg = cfg;
  const host::ReplayResult replayed = host::replay(log, site, host_cfg, ro);
  ASSERT_FALSE(replayed.track.empty());
  EXPECT_NEAR(replayed.track.back().x_m, static_cast<double>(on_device.x_m), 1e-4);
  EXPECT_NEAR(replayed.track.back().y_m, static_cast<double>(on_device.y_m), 1e-4);
}

host::ReplayResult replay_text(const std::string& text, const std::string& name, const fusion::LocalizerConfig& cfg,
                               host::EventLog* log_out = nullptr) {
  const std::string path = indoorfuse::test::temp_dir() + name + ".log";
  std::ofstream(path) << text;
  const host::EventLog log = host::read_event_log(path);
  if (log_out) *log_out = log;
  host::ReplayOptions ro;
  ro.start_from_truth = false;
  ro.rate_from_log = false;
  return host::replay(log, host_site3(), cfg, ro);
}

/// A walk of `windows` scan windows through one app, flushing the log after each.
void walk(ReceiverApp& app, FakeScanner& scanner, FakeImu& imu, int windows) {
  for (int w = 0; w < windows; ++w) {
    imu.refill(250);
    (void)app.imu_task_iteration(imu);
    app.ble_task_iteration(scanner);
    app.flush_log();
  }
}

TEST(ReceiverApp, ARebootMidWalkAppendsAndTheLogReplaysAsOneUninterruptedRun) {
  const fusion::LocalizerConfig cfg = fusion::LocalizerConfig::preset(fusion::Mode::kKf);
  const ReceiverConfig rc = three_beacons();
  MutexLock lock;
  // Uninterrupted: 20 windows.
  StringStorage whole;
  {
    fusion::Localizer engine(cfg, site3(), fusion::ParticleBuffers{});
    FakeClock clock;
    FakeScanner scanner;
    FakeImu imu;
    ReceiverApp app(rc, engine, lock, clock, &whole);
    walk(app, scanner, imu, 20);
  }
  // The same walk with a reboot after 10 windows: a new engine, a clock from 0, the same card.
  StringStorage card;
  FakeScanner scanner;
  FakeImu imu;
  {
    fusion::Localizer engine(cfg, site3(), fusion::ParticleBuffers{});
    FakeClock clock;
    ReceiverApp app(rc, engine, lock, clock, &card);
    walk(app, scanner, imu, 10);
    // Events after the last flush die with the power: the buffer holds them, the card does not.
    imu.refill(30);
    (void)app.imu_task_iteration(imu);
    card.pending.clear();
  }
  {
    fusion::Localizer engine(cfg, site3(), fusion::ParticleBuffers{});
    FakeClock clock;
    ReceiverApp app(rc, engine, lock, clock, &card);
    walk(app, scanner, imu, 10);
  }
  EXPECT_EQ(card.text.find("# indoorfuse event log v1"), 0u);
  EXPECT_NE(card.text.find("\n# boot\n"), std::string::npos);
  host::EventLog joined;
  const host::ReplayResult a = replay_text(whole.text, "uninterrupted", cfg);
  const host::ReplayResult b = replay_text(card.text, "rebooted", cfg, &joined);
  EXPECT_EQ(joined.boots, 1u);
  ASSERT_EQ(a.track.size(), b.track.size());
  // The IMU samples lost with the power shift the second half's clock by 30 ms; the filter's
  // track is otherwise the same run.
  double worst = 0;
  for (std::size_t i = 0; i < a.track.size(); ++i) {
    worst = std::max(worst, std::hypot(a.track[i].x_m - b.track[i].x_m, a.track[i].y_m - b.track[i].y_m));
  }
  EXPECT_LT(worst, 0.05);
}

TEST(ReceiverApp, AFullLogBufferDropsEventsAndSaysSoInTheLog) {
  const fusion::LocalizerConfig cfg = fusion::LocalizerConfig::preset(fusion::Mode::kKf);
  fusion::Localizer engine(cfg, site3(), fusion::ParticleBuffers{});
  FakeClock clock;
  MutexLock lock;
  StringStorage sd;
  const ReceiverConfig rc = three_beacons();
  ReceiverApp app(rc, engine, lock, clock, &sd);
  FakeScanner scanner;
  FakeImu imu;
  // Ten seconds without a flush: far more than the buffer holds.
  for (int w = 0; w < 10; ++w) {
    imu.refill(250);
    (void)app.imu_task_iteration(imu);
    app.ble_task_iteration(scanner);
  }
  app.flush_log();
  walk(app, scanner, imu, 2);
  const ReceiverStats st = app.stats();
  EXPECT_GT(st.log_dropped, 0u);
  EXPECT_EQ(st.refused, 0u);  // the engine saw every event; only the log lost some
  host::EventLog log;
  (void)replay_text(sd.text, "dropped", cfg, &log);
  EXPECT_EQ(log.dropped_events, st.log_dropped);
  EXPECT_EQ(log.events.size() + st.log_dropped, st.imu_samples + st.adverts_used + st.windows);
}

/// The app's clock when a simulated walk is played to it: the time of the event being handled.
class PlayClock : public Clock {
 public:
  Timestamp now() override { return t; }
  Timestamp t;
};

/// One IMU reading at a time, as the BNO085 hands them over.
class OneReadingImu : public Imu {
 public:
  bool read(ImuReading* r) override {
    if (!pending) return false;
    *r = reading;
    pending = false;
    return true;
  }
  ImuReading reading;
  bool pending = false;
};

/// The scan's reports, handed over when the scan ends (NimBLE's scan->start(1, false) returns
/// them all at once): the app stamps each with the scan's end, as on the device.
class ScanBuffer : public BleScanner {
 public:
  std::size_t scan_window(ScanResult* out, std::size_t capacity) override {
    const std::size_t n = std::min(capacity, reports.size());
    for (std::size_t i = 0; i < n; ++i) out[i] = reports[i];
    reports.clear();
    return n;
  }
  std::vector<ScanResult> reports;
};

TEST(ReceiverApp, BestModeOnTheRealScanPatternTracksTheWalkAndItsLogReplays) {
  // The simulated FC-132 walk as the receiver hears it: one report per beacon per 1 s scan
  // (NimBLE's duplicate filter), delivered at the scan's end.
  const std::string dir = std::string(INDOORFUSE_SOURCE_DIR) + "/scenarios";
  const host::sim::Scenario sc = host::sim::load_scenario("fc132-nimble", dir);
  const host::sim::SimulationOutput sim = host::sim::simulate(sc, 5);
  host::EventLog truth_log;
  truth_log.events = sim.events;
  const host::TruthTrack truth = host::TruthTrack::of(truth_log);
  ASSERT_GT(truth.size(), 10u);
  std::vector<std::string> ids;
  for (const host::SiteBeacon& b : sim.engine_site.beacons) ids.push_back(b.id);
  std::vector<const char*> id_table;
  for (const std::string& id : ids) id_table.push_back(id.c_str());
  const host::EngineSite engine_site(sim.engine_site);

  fusion::LocalizerConfig cfg = fusion::LocalizerConfig::preset(fusion::Mode::kBest);
  cfg.start_m = {static_cast<Real>(truth.x(0)), static_cast<Real>(truth.y(0))};
  for (std::size_t i = 1; i < truth.size(); ++i) {
    const double dx = truth.x(i) - truth.x(0), dy = truth.y(i) - truth.y(0);
    if (dx * dx + dy * dy > 0.25) {
      cfg.inertial.frame.initial_heading_rad = static_cast<Real>(std::atan2(dy, dx));
      break;
    }
  }
  cfg.inertial.steps.filter.rate_hz = sc.imu.accel_rate_hz;
  auto engine = std::make_unique<fusion::LocalizerWithStorage<5000>>(cfg, engine_site.info());
  ASSERT_EQ(engine->engine().init_status(), Status::kOk);
  PlayClock clock;
  MutexLock lock;
  StringStorage sd;
  ReceiverConfig rc;
  rc.beacon_ids = id_table.data();
  rc.beacon_count = id_table.size();
  ReceiverApp app(rc, engine->engine(), lock, clock, &sd);
  OneReadingImu imu;
  ScanBuffer scanner;
  std::vector<host::TrackPoint> track;
  for (const host::LogEvent& e : sim.events) {
    switch (e.type) {
      case host::EventType::kAccel:
      case host::EventType::kGyro:
      case host::EventType::kQuat: {
        clock.t = Timestamp::from_seconds(e.t_s);
        ImuReading& r = imu.reading;
        r.kind = e.type == host::EventType::kAccel  ? ImuReading::Kind::kAccel
                 : e.type == host::EventType::kGyro ? ImuReading::Kind::kGyro
                                                    : ImuReading::Kind::kQuaternion;
        r.vector = {static_cast<Real>(e.v[0]), static_cast<Real>(e.v[1]), static_cast<Real>(e.v[2])};
        r.q = {static_cast<Real>(e.v[0]), static_cast<Real>(e.v[1]), static_cast<Real>(e.v[2]), static_cast<Real>(e.v[3])};
        imu.pending = true;
        (void)app.imu_task_iteration(imu);
        break;
      }
      case host::EventType::kAdvert: {
        ScanResult res;
        std::snprintf(res.id, sizeof res.id, "%s", e.beacon_id.c_str());
        res.rssi_dbm = static_cast<float>(e.v[0]);
        scanner.reports.push_back(res);
        break;
      }
      case host::EventType::kScanEnd: {
        clock.t = Timestamp::from_seconds(e.t_s);
        app.ble_task_iteration(scanner);
        app.flush_log();
        fusion::Estimate est;
        if (app.latest(&est)) {
          track.push_back({est.t.seconds(), static_cast<double>(est.x_m), static_cast<double>(est.y_m), 0, 0, 0, est.status});
        }
        break;
      }
      default:
        break;
    }
  }
  const ReceiverStats st = app.stats();
  EXPECT_EQ(st.refused, 0u);
  EXPECT_EQ(st.adverts_ignored, 0u);
  EXPECT_EQ(st.log_dropped, 0u);
  EXPECT_GT(st.windows, 150u);
  // Tracked: the estimate at each scan's end against the truth (host run of the same walk:
  // `indoorfuse run --mode best` on fc132-nimble, about 1.1 m mean).
  const host::TrackErrors err = host::score_track(track, truth_log);
  ASSERT_GT(err.stats.n, 150u);
  std::printf("best on the device's scan pattern: mean %.3f m, p75 %.3f m over %zu scans\n",
              static_cast<double>(err.stats.mean), static_cast<double>(err.stats.p75), err.stats.n);
  // 25 % above the 1.06 m this walk reaches on the device's scan pattern.
  EXPECT_LT(err.stats.mean, 1.33) << "mean error on the device's scan pattern";
  // The card's log replays on the host to the device's last estimate.
  const std::string path = indoorfuse::test::temp_dir() + "receiver_nimble.log";
  std::ofstream(path) << sd.text;
  const host::EventLog log = host::read_event_log(path);
  host::ReplayOptions ro;
  ro.start_from_truth = false;
  ro.rate_from_log = false;
  const host::ReplayResult replayed = host::replay(log, sim.engine_site, cfg, ro);
  ASSERT_FALSE(replayed.track.empty());
  fusion::Estimate last;
  ASSERT_TRUE(app.latest(&last));
  EXPECT_NEAR(replayed.track.back().x_m, static_cast<double>(last.x_m), 0.05);
  EXPECT_NEAR(replayed.track.back().y_m, static_cast<double>(last.y_m), 0.05);
}

TEST(ReceiverApp, TwoTasksOnTwoThreads) {
  fusion::LocalizerConfig cfg = fusion::LocalizerConfig::preset(fusion::Mode::kLsq);
  fusion::Localizer engine(cfg, site3(), fusion::ParticleBuffers{});
  FakeClock clock;
  MutexLock lock;
  const ReceiverConfig rc = three_beacons();
  ReceiverApp app(rc, engine, lock, clock, nullptr);
  std::thread ble([&] {
    FakeScanner scanner;
    for (int w = 0; w < 200; ++w) app.ble_task_iteration(scanner);
  });
  std::thread imu_thread([&] {
    FakeImu imu;
    for (int k = 0; k < 200; ++k) {
      imu.refill(20);
      (void)app.imu_task_iteration(imu);
    }
  });
  ble.join();
  imu_thread.join();
  EXPECT_EQ(app.stats().refused, 0u);
  EXPECT_EQ(app.stats().windows, 200u);
  EXPECT_EQ(app.stats().imu_samples, 4000u);
}

}  // namespace
}  // namespace indoorfuse::firmware
