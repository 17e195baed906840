// The ESP32 receiver's logic on the host with fakes: two tasks feeding the engine, the SD log
// in the host's event-log format, replayable to the same estimate.
#include "receiver_app.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "indoorfuse/host/io/event_log.hpp"
#include "indoorfuse/host/runtime/replay.hpp"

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

class StringStorage : public Storage {
 public:
  bool write(const char* data, std::size_t size) override {
    text.append(data, size);
    return true;
  }
  std::string text;
};

const char* const kIds[3] = {"uuid-a", "uuid-b", "uuid-c"};

fusion::SiteInfo site3() {
  static const fusion::BeaconInfo beacons[3] = {
      {{0, 0}, {-59, 2, 4}}, {{3.5f, 0}, {-59, 2, 4}}, {{1.75f, 4.6f}, {-59, 2, 4}}};
  fusion::SiteInfo s;
  s.beacons = beacons;
  return s;
}

TEST(ReceiverApp, TasksFeedTheEngineAndTheLogReplaysToTheSameEstimate) {
  fusion::LocalizerConfig cfg = fusion::LocalizerConfig::preset(fusion::Mode::kKf);
  auto engine = std::make_unique<fusion::Localizer>(cfg, site3(), fusion::ParticleBuffers{});
  ASSERT_EQ(engine->init_status(), Status::kOk);
  FakeClock clock;
  MutexLock lock;
  StringStorage sd;
  ReceiverConfig rc;
  rc.beacon_ids = kIds;
  rc.beacon_count = 3;
  ReceiverApp app(rc, *engine, lock, clock, &sd);
  FakeScanner scanner;
  FakeImu imu;
  for (int w = 0; w < 20; ++w) {
    imu.refill(250);
    EXPECT_EQ(app.imu_task_iteration(imu), 250u);
    app.ble_task_iteration(scanner);
  }
  const ReceiverStats st = app.stats();
  EXPECT_EQ(st.windows, 20u);
  EXPECT_EQ(st.adverts_used, 20u * 9u);
  EXPECT_EQ(st.adverts_ignored, 20u * 3u);
  EXPECT_EQ(st.refused, 0u);
  fusion::Estimate on_device;
  ASSERT_TRUE(app.latest(&on_device));
  char line[96];
  EXPECT_GT(ReceiverApp::format_estimate(on_device, line, sizeof line), 10);

  // The SD log is a valid event log; replaying it on the host gives the same final estimate.
  const std::string path = ::testing::TempDir() + "indoorfuse_receiver.log";
  std::ofstream(path) << sd.text;
  const host::EventLog log = host::read_event_log(path);
  host::Site site;
  for (const char* id : {"uuid-a", "uuid-b", "uuid-c"}) site.beacons.push_back({id, 0, 0, std::nullopt, -59.0, 2.0, 4.0});
  site.beacons[1].x_m = 3.5;
  site.beacons[2].x_m = 1.75;
  site.beacons[2].y_m = 4.6;
  host::ReplayOptions ro;
  ro.start_from_truth = false;
  ro.rate_from_log = false;  // the device's config, not the log's mean rate
  fusion::LocalizerConfig host_cfg = cfg;
  const host::ReplayResult replayed = host::replay(log, site, host_cfg, ro);
  ASSERT_FALSE(replayed.track.empty());
  EXPECT_NEAR(replayed.track.back().x_m, static_cast<double>(on_device.x_m), 1e-4);
  EXPECT_NEAR(replayed.track.back().y_m, static_cast<double>(on_device.y_m), 1e-4);
}

TEST(ReceiverApp, TwoTasksOnTwoThreads) {
  fusion::LocalizerConfig cfg = fusion::LocalizerConfig::preset(fusion::Mode::kLsq);
  fusion::Localizer engine(cfg, site3(), fusion::ParticleBuffers{});
  FakeClock clock;
  MutexLock lock;
  ReceiverConfig rc;
  rc.beacon_ids = kIds;
  rc.beacon_count = 3;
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
