#include "indoorfuse/rssi/rssi_smoother.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "test_support.hpp"

namespace indoorfuse::rssi {
namespace {

Timestamp at_s(double s) { return Timestamp::from_seconds(s); }

TEST(RssiSmoother, FirstReadingInitialises) {
  RssiSmoother f;
  ASSERT_EQ(f.update(0, -70, at_s(0)), Status::kOk);
  SmoothedRssi s;
  ASSERT_EQ(f.smoothed(0, at_s(0), &s), Status::kOk);
  EXPECT_EQ(s.rssi_dbm, -70);
  EXPECT_EQ(s.readings, 1u);
}

TEST(RssiSmoother, StepResponseIsGeometric) {
  // After a step from -70 to -60 dBm the output closes (1 - eta)^k of the gap in k readings:
  // the closed form of seed eq. 2 applied to a constant input.
  RssiSmootherConfig cfg;
  cfg.eta = Real(0.2);
  RssiSmoother f(cfg);
  ASSERT_EQ(f.update(3, -70, at_s(0)), Status::kOk);
  for (int k = 1; k <= 30; ++k) {
    ASSERT_EQ(f.update(3, -60, at_s(0.1 * k)), Status::kOk);
    SmoothedRssi s;
    ASSERT_EQ(f.smoothed(3, at_s(0.1 * k), &s), Status::kOk);
    const double expected = -60.0 - 10.0 * std::pow(0.8, k);
    EXPECT_NEAR(s.rssi_dbm, expected, test::tol(1e-4, 1e-10)) << "k = " << k;
  }
}

TEST(RssiSmoother, WeightsTheNewReadingByEta) {
  // The seed's Algorithm 2 line 19 weights the stored value by eta; eq. 2 weights the reading.
  RssiSmootherConfig cfg;
  cfg.eta = Real(0.2);
  RssiSmoother f(cfg);
  ASSERT_EQ(f.update(0, -50, at_s(0)), Status::kOk);
  ASSERT_EQ(f.update(0, -100, at_s(1)), Status::kOk);
  SmoothedRssi s;
  ASSERT_EQ(f.smoothed(0, at_s(1), &s), Status::kOk);
  EXPECT_NEAR(s.rssi_dbm, 0.2 * -100 + 0.8 * -50, 1e-4);
}

TEST(RssiSmoother, StaleBeaconDropsOutAndReinitialises) {
  RssiSmootherConfig cfg;
  cfg.stale_after = Duration::from_seconds(2);
  RssiSmoother f(cfg);
  ASSERT_EQ(f.update(1, -80, at_s(0)), Status::kOk);
  SmoothedRssi s;
  EXPECT_EQ(f.smoothed(1, at_s(2), &s), Status::kOk);
  EXPECT_EQ(f.smoothed(1, at_s(2.5), &s), Status::kStale);
  EXPECT_EQ(f.fresh_count(at_s(2.5)), 0u);
  ASSERT_EQ(f.update(1, -60, at_s(3)), Status::kOk);
  ASSERT_EQ(f.smoothed(1, at_s(3), &s), Status::kOk);
  EXPECT_EQ(s.rssi_dbm, -60);  // not averaged with the stale -80
  EXPECT_EQ(f.smoothed(2, at_s(3), &s), Status::kNoData);
}

TEST(RssiSmoother, RefusesBadInputAndKeepsState) {
  RssiSmoother f;
  ASSERT_EQ(f.update(0, -70, at_s(5)), Status::kOk);
  EXPECT_EQ(f.update(0, std::numeric_limits<Real>::quiet_NaN(), at_s(6)), Status::kNonFiniteInput);
  EXPECT_EQ(f.update(0, std::numeric_limits<Real>::infinity(), at_s(6)), Status::kNonFiniteInput);
  EXPECT_EQ(f.update(0, -60, at_s(4)), Status::kTimeNotMonotonic);
  EXPECT_EQ(f.update(0, 50, at_s(6)), Status::kInvalidArgument);
  SmoothedRssi s;
  ASSERT_EQ(f.smoothed(0, at_s(6), &s), Status::kOk);
  EXPECT_EQ(s.rssi_dbm, -70);
  EXPECT_EQ(s.readings, 1u);
}

TEST(RssiSmoother, InvalidConfigIsReported) {
  RssiSmootherConfig cfg;
  cfg.eta = 0;
  EXPECT_EQ(cfg.validate(), Status::kInvalidConfig);
  RssiSmoother f(cfg);
  EXPECT_EQ(f.update(0, -70, at_s(0)), Status::kInvalidConfig);
}

TEST(RssiSmoother, AnyBeaconIndexAndAWorkingSetOfTheRecentlyHeard) {
  // Indices are site positions of any size; the slots hold the kMaxHeardBeacons heard last.
  RssiSmoother f;
  const std::size_t base = 100000;
  for (std::size_t k = 0; k < kMaxHeardBeacons; ++k) {
    ASSERT_EQ(f.update(base + k, -60 - static_cast<Real>(k % 20), at_s(static_cast<double>(k) * 0.01)), Status::kOk);
  }
  EXPECT_EQ(f.fresh_count(at_s(1)), kMaxHeardBeacons);
  EXPECT_EQ(f.evictions(), 0u);
  // One more beacon takes the slot of the one heard longest ago (base + 0), a fresh one.
  ASSERT_EQ(f.update(7, -50, at_s(1)), Status::kOk);
  EXPECT_EQ(f.evictions(), 1u);
  SmoothedRssi s;
  EXPECT_EQ(f.smoothed(base, at_s(1), &s), Status::kNoData);
  ASSERT_EQ(f.smoothed(7, at_s(1), &s), Status::kOk);
  EXPECT_EQ(s.rssi_dbm, -50);
  ASSERT_EQ(f.smoothed(base + 1, at_s(1), &s), Status::kOk);
  EXPECT_EQ(s.rssi_dbm, -61);
  // fresh() lists the working set in ascending beacon index.
  HeardBeacon heard[kMaxHeardBeacons];
  const std::size_t n = f.fresh(at_s(1), heard, kMaxHeardBeacons);
  ASSERT_EQ(n, kMaxHeardBeacons);
  EXPECT_EQ(heard[0].beacon_index, 7u);
  for (std::size_t k = 1; k < n; ++k) EXPECT_LT(heard[k - 1].beacon_index, heard[k].beacon_index);
  // A stale slot is reused without counting an eviction.
  ASSERT_EQ(f.update(8, -55, at_s(60)), Status::kOk);
  EXPECT_EQ(f.evictions(), 1u);
  EXPECT_EQ(f.fresh_count(at_s(60)), 1u);
  EXPECT_EQ(f.fresh(at_s(60), heard, 0), 0u);
}

}  // namespace
}  // namespace indoorfuse::rssi
