// The two-thread runtime driven hard from a BLE thread and an IMU thread, plus a reader.
// Built and run under ThreadSanitizer by `make test-tsan`.
#include "indoorfuse/host/runtime/threaded_runtime.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <memory>
#include <thread>

namespace indoorfuse::host {
namespace {

fusion::SiteInfo site3() {
  static const fusion::BeaconInfo beacons[3] = {
      {{0, 0}, {-59, 2, 4}}, {{Real(3.5), 0}, {-59, 2, 4}}, {{Real(1.75), Real(4.6)}, {-59, 2, 4}}};
  fusion::SiteInfo site;
  site.beacons = beacons;
  return site;
}

TEST(Runtime, TwoProducerThreadsAndAReader) {
  fusion::LocalizerConfig cfg = fusion::LocalizerConfig::preset(fusion::Mode::kBest);
  cfg.pf.filter.particles = 500;
  cfg.start_m = {1, 1};
  auto engine = std::make_unique<fusion::LocalizerWithStorage<500>>(cfg, site3());
  // A shared counter as the clock: strictly increasing whatever thread reads it.
  std::atomic<std::int64_t> tick{0};
  ThreadedRuntime rt(engine->engine(), [&] { return Timestamp::from_us(tick.fetch_add(1000) + 1000); });
  constexpr int kImuSamples = 20000;
  constexpr int kScans = 400;
  std::atomic<bool> done{false};
  std::atomic<int> imu_failures{0}, ble_failures{0};
  std::thread imu([&] {
    for (int k = 0; k < kImuSamples; ++k) {
      const Real bounce = Real(2.5) * std::sin(Real(0.09) * static_cast<Real>(k));
      if (k % 5 == 0 && rt.push_orientation(Quaternion::from_yaw(Real(0.001) * static_cast<Real>(k))) != Status::kOk) ++imu_failures;
      if (rt.push_accel({0, 0, Real(9.80665) + bounce}) != Status::kOk) ++imu_failures;
      if (k % 4 == 0 && rt.push_gyro({0, 0, Real(0.01)}) != Status::kOk) ++imu_failures;
    }
  });
  std::thread ble([&] {
    for (int s = 0; s < kScans; ++s) {
      for (std::size_t b = 0; b < 3; ++b) {
        if (rt.push_advert(b, Real(-62) - static_cast<Real>(b)) != Status::kOk) ++ble_failures;
      }
      if (rt.push_scan_end() != Status::kOk) ++ble_failures;
    }
  });
  std::thread reader([&] {
    while (!done.load()) {
      const fusion::Estimate e = rt.latest();
      ASSERT_TRUE(std::isfinite(e.x_m) && std::isfinite(e.y_m));
    }
  });
  imu.join();
  ble.join();
  done = true;
  reader.join();
  EXPECT_EQ(imu_failures.load(), 0);
  EXPECT_EQ(ble_failures.load(), 0);
  EXPECT_EQ(rt.events_refused(), 0u);
  EXPECT_GE(rt.estimates_published(), static_cast<std::uint64_t>(kScans));
  EXPECT_EQ(engine->engine().diagnostics().scans, static_cast<std::uint32_t>(kScans));
  EXPECT_GT(engine->engine().diagnostics().steps, 50u);  // timing depends on the interleaving
}

TEST(Runtime, RefusedEventsAreCounted) {
  fusion::LocalizerConfig cfg = fusion::LocalizerConfig::preset(fusion::Mode::kLsq);
  fusion::Localizer engine(cfg, site3(), fusion::ParticleBuffers{});
  ThreadedRuntime rt(engine);
  EXPECT_EQ(rt.push_advert(9, -60), Status::kUnknownBeacon);
  EXPECT_EQ(rt.push_advert(0, std::numeric_limits<Real>::quiet_NaN()), Status::kNonFiniteInput);
  EXPECT_EQ(rt.events_refused(), 2u);
}

}  // namespace
}  // namespace indoorfuse::host
