#include "indoorfuse/fusion/radio_monitor.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <vector>

#include "indoorfuse/base/rng.hpp"
#include "indoorfuse/fusion/localizer.hpp"
#include "support/synthetic_walk.hpp"
#include "test_support.hpp"

namespace indoorfuse::fusion {
namespace {

using indoorfuse::chi_square_quantile;

Timestamp at_s(double s) { return Timestamp::from_seconds(s); }

TEST(ChiSquareQuantile, WilsonHilfertyIsCloseToTheTable) {
  // 99.9 % quantiles (any statistics table): k = 1, 2, 4, 10, 30.
  const double table[][2] = {{1, 10.828}, {2, 13.816}, {4, 18.467}, {10, 29.588}, {30, 59.703}};
  for (const auto& row : table) {
    const double q =
        static_cast<double>(chi_square_quantile(static_cast<std::size_t>(row[0]), Real(3.0902)));
    EXPECT_NEAR(q / row[1], 1.0, 0.035) << "k = " << row[0];
  }
  EXPECT_EQ(chi_square_quantile(0, 3), 0);
}

BeaconRssi beacon_at(Vec2 anchor, Real rssi) {
  return {anchor, rssi, {Real(-59), Real(2), Real(4)}, 0};
}

TEST(RadioMonitor, ABeaconMappedMetresOffIsMovedToWhereItsReadingsPutIt) {
  // The beacon hangs at (3, -2) but the map says (0, 0). A walker circles the mapped spot at
  // 6 m, its position known to 0.1 m; the readings follow the true distance.
  const Vec2 mapped{0, 0}, truth{3, -2};
  const ranging::PathLossModel model{Real(-59), Real(2), Real(4)};
  const std::size_t index[1] = {5};
  auto circle = [&](Real prior_m, Vec2* shift, double* last_abs_innovation) {
    RadioMonitorConfig cfg;
    cfg.anchor_prior_sigma_m = prior_m;
    RadioMonitor m(cfg);
    Rng rng(9);
    BeaconRssi adjusted[1];
    double sum = 0;
    for (int k = 0; k < 600; ++k) {
      const double angle = 2 * M_PI * k / 120.0;  // five laps
      const Vec2 at{Real(6 * std::cos(angle)), Real(6 * std::sin(angle))};
      const Real d = (at - truth).norm();
      const BeaconRssi heard[1] = {beacon_at(mapped, model.rssi_at_dbm(d) + rng.gaussian(0, 2))};
      RadioAssessment a;
      EXPECT_EQ(m.assess(at_s(k), heard, index, at, Mat2::diagonal(Real(0.01), Real(0.01)), true,
                         adjusted, &a),
                Status::kOk);
      if (k >= 480) {  // the last lap: the adjusted reading against the adjusted model
        const Real predicted = model.rssi_at_dbm((at - adjusted[0].anchor_m).norm());
        sum += std::fabs(static_cast<double>(adjusted[0].rssi_dbm - predicted));
      }
    }
    EXPECT_TRUE(m.beacon_shift(5, shift));
    *last_abs_innovation = sum / 120;
  };
  Vec2 shift;
  double learned = 0, exact = 0;
  circle(Real(5), &shift, &learned);
  EXPECT_NEAR(static_cast<double>(shift.x), 3.0, 1.0);
  EXPECT_NEAR(static_cast<double>(shift.y), -2.0, 1.0);
  circle(Real(0), &shift, &exact);  // the map taken as exact: nothing moves
  EXPECT_EQ(shift.x, 0);
  EXPECT_EQ(shift.y, 0);
  // Moved, the beacon's readings fit: the mean absolute residual near the noise's (1.6 dB),
  // well below what the mapped position leaves even after its offset is learned.
  EXPECT_LT(learned, 2.5);
  EXPECT_GT(exact, learned + 1.0);
}

TEST(RadioMonitor, ABeaconsOwnPositionPriorOverridesTheConfigs) {
  // Two beacons mapped at (0, 0) and (12, 0); the first hangs at (3, -2), the second where the
  // map says. With the config's prior 0 (maps exact) and the first declaring 5 m of its own, the
  // first is moved and the second is not; with the config's prior 5 and the second declaring
  // 0, the same. And a beacon declaring the config's own value changes nothing, to the bit.
  const ranging::PathLossModel model{Real(-59), Real(2), Real(4)};
  const Vec2 mapped[2] = {{0, 0}, {12, 0}}, truth[2] = {{3, -2}, {12, 0}};
  const std::size_t index[2] = {5, 6};
  auto circle = [&](Real config_prior, const Real* declared, Vec2 shift[2], Real* bias) {
    RadioMonitorConfig cfg;
    cfg.anchor_prior_sigma_m = config_prior;
    RadioMonitor m(cfg);
    BeaconInfo site[7];  // the site's table, indexed as the readings' beacon indices
    if (declared) {
      for (int b = 0; b < 2; ++b) site[index[b]].position_sigma_m = declared[b];
      m.set_site(Span<const BeaconInfo>(site, 7));
    }
    Rng rng(9);
    BeaconRssi adjusted[2];
    for (int k = 0; k < 600; ++k) {
      const double angle = 2 * M_PI * k / 120.0;
      const Vec2 at{Real(6 + 6 * std::cos(angle)), Real(6 * std::sin(angle))};
      BeaconRssi heard[2];
      for (int b = 0; b < 2; ++b)
        heard[b] =
            beacon_at(mapped[b], model.rssi_at_dbm((at - truth[b]).norm()) + rng.gaussian(0, 2));
      RadioAssessment a;
      ASSERT_EQ(m.assess(at_s(k), Span<const BeaconRssi>(heard, 2), index, at,
                         Mat2::diagonal(Real(0.01), Real(0.01)), true, adjusted, &a),
                Status::kOk);
    }
    for (int b = 0; b < 2; ++b) {
      ASSERT_TRUE(m.beacon_shift(index[b], &shift[b]));
      ASSERT_TRUE(m.beacon_offset(index[b], &bias[b], nullptr));
    }
  };
  Vec2 shift[2];
  Real bias[2];
  const Real first_declares[2] = {Real(5), Real(-1)};
  circle(Real(0), first_declares, shift, bias);
  EXPECT_NEAR(static_cast<double>(shift[0].x), 3.0, 1.0);
  EXPECT_NEAR(static_cast<double>(shift[0].y), -2.0, 1.0);
  EXPECT_EQ(shift[1].x, 0);
  EXPECT_EQ(shift[1].y, 0);
  const Real second_exact[2] = {Real(-1), Real(0)};
  Vec2 shift_b[2];
  Real bias_b[2];
  circle(Real(5), second_exact, shift_b, bias_b);
  EXPECT_NEAR(static_cast<double>(shift_b[0].x), 3.0, 1.0);
  EXPECT_EQ(shift_b[1].x, 0);
  EXPECT_EQ(shift_b[1].y, 0);
  const Real both_config[2] = {Real(5), Real(5)};
  Vec2 shift_c[2], shift_d[2];
  Real bias_c[2], bias_d[2];
  circle(Real(5), both_config, shift_c, bias_c);
  circle(Real(5), nullptr, shift_d, bias_d);
  for (int b = 0; b < 2; ++b) {
    EXPECT_EQ(shift_c[b].x, shift_d[b].x);
    EXPECT_EQ(shift_c[b].y, shift_d[b].y);
    EXPECT_EQ(bias_c[b], bias_d[b]);
  }
}

TEST(RadioMonitor, LearnsAConstantOffsetWhileTheStepsCarryThePosition) {
  RadioMonitorConfig cfg;
  RadioMonitor m(cfg);
  const Vec2 anchor{0, 0}, at{5, 0};
  const ranging::PathLossModel model{Real(-59), Real(2), Real(4)};
  Rng rng(3);
  const std::size_t index[1] = {41};
  BeaconRssi adjusted[1];
  for (int k = 0; k < 200; ++k) {
    const Real rssi = model.rssi_at_dbm(5) - 8 + rng.gaussian(0, 4);
    const BeaconRssi heard[1] = {beacon_at(anchor, rssi)};
    RadioAssessment a;
    ASSERT_EQ(m.assess(at_s(k), heard, index, at, Mat2::diagonal(Real(0.01), Real(0.01)), true,
                       adjusted, &a),
              Status::kOk);
    if (a.consistent) {
      Real b = 0;
      ASSERT_TRUE(m.beacon_offset(41, &b, nullptr));
      EXPECT_NEAR(static_cast<double>(adjusted[0].rssi_dbm), static_cast<double>(rssi - b), 1e-4);
    }
  }
  Real bias = 0, sigma = 0;
  ASSERT_TRUE(m.beacon_offset(41, &bias, &sigma));
  // 200 readings of sigma 4 dB: the offset to within about 3 standard errors (0.3 dB each).
  EXPECT_NEAR(static_cast<double>(bias), -8.0, 1.0);
  EXPECT_LT(static_cast<double>(sigma), 1.0);
  EXPECT_FALSE(m.beacon_offset(7, &bias, &sigma));
}

TEST(SharedShadowing, ReadingsAtOneSpotAddUpToAnEquicorrelatedBlock) {
  // n readings sharing their error with correlation rho carry n / (1 + (n - 1) rho) readings'
  // worth (the variance of their mean is sigma^2 (1 + (n - 1) rho) / n): the inflations'
  // inverses, reading by reading, must sum to it.
  for (const double rho : {0.0, 0.3, 0.67, 1.0}) {
    double info = 0;
    for (int n = 1; n <= 40; ++n) {
      info += 1.0 / static_cast<double>(shared_shadowing_inflation(
                        static_cast<Real>(n - 1), static_cast<Real>(rho), Real(1e6)));
      EXPECT_NEAR(info, n / (1 + (n - 1) * rho), 1e-3 * n) << "rho " << rho << ", n " << n;
    }
  }
  // The first reading counts fully, the second as an AR(1) pair's, the cap holds.
  EXPECT_NEAR(static_cast<double>(shared_shadowing_inflation(0, Real(0.5), 16)), 1.0, 1e-6);
  EXPECT_NEAR(static_cast<double>(shared_shadowing_inflation(1, Real(0.5), 16)), 3.0, 1e-5);
  EXPECT_NEAR(static_cast<double>(shared_shadowing_inflation(30, Real(0.5), 16)), 16.0, 1e-6);
  // A fraction of a reading (one taken a few metres back) costs less than a whole one.
  EXPECT_LT(shared_shadowing_inflation(Real(0.2), Real(0.5), 16),
            shared_shadowing_inflation(1, Real(0.5), 16));
  EXPECT_GT(shared_shadowing_inflation(Real(0.2), Real(0.5), 16), Real(1));
}

TEST(RadioMonitor, ShadowingDecorrelationDiscountsReadingsTakenWithoutWalking) {
  // With shadowing_corr_m = 2 and shadowing_repeat_corr = 0.5: a beacon's first reading keeps
  // its sigma (plus the offset's variance); a second where the first was (no step between)
  // counts as an AR(1) pair's, (1 + 0.5) / (1 - 0.5) = 3; after 3 m of steps the two earlier
  // readings count exp(-3 / 2) each. The cloud's own position does not matter, the steps do.
  RadioMonitorConfig cfg;
  cfg.shadowing_corr_m = 2;
  cfg.shadowing_repeat_corr = Real(0.5);
  cfg.shadowing_max_inflation = 16;
  cfg.bias_walk_db_per_sqrt_s = 0;
  RadioMonitor m(cfg);
  RadioMonitor plain{RadioMonitorConfig{}};
  const Vec2 anchor{0, 0};
  const ranging::PathLossModel model{Real(-59), Real(2), Real(4)};
  const std::size_t index[1] = {5};
  const Mat2 cov = Mat2::diagonal(Real(0.01), Real(0.01));
  auto variance_at = [&](RadioMonitor& mon, double t, Vec2 at, Real* bias_var) {
    const BeaconRssi heard[1] = {beacon_at(anchor, model.rssi_at_dbm(at.x))};
    BeaconRssi adjusted[1];
    RadioAssessment a;
    EXPECT_EQ(mon.assess(at_s(t), heard, index, at, cov, true, adjusted, &a), Status::kOk);
    EXPECT_TRUE(a.consistent);
    Real sigma_b = 0;
    EXPECT_TRUE(mon.beacon_offset(5, nullptr, &sigma_b));
    *bias_var = sigma_b * sigma_b;
    const Real s = adjusted[0].model.shadowing_sigma_db;
    return static_cast<double>(s * s);
  };
  Real pb = 0, pb_plain = 0;
  const double first = variance_at(m, 0, {5, 0}, &pb);
  EXPECT_NEAR(first, variance_at(plain, 0, {5, 0}, &pb_plain), 1e-3);
  EXPECT_NEAR(first, 16.0 + static_cast<double>(pb), 1e-3);
  // The cloud moved 1 m (a radio pull), the walker did not.
  const double again = variance_at(m, 1, {6, 0}, &pb);
  EXPECT_NEAR(again, 16.0 * 3 + static_cast<double>(pb), 1e-2);
  m.walked(Real(1.5));
  m.walked(Real(1.5));
  const auto block_info = [](double n) { return n < 1 ? n : n / (1 + (n - 1) * 0.5); };
  const double shared = 2 * std::exp(-3.0 / 2.0);  // the two readings before the steps
  const double added = block_info(shared + 1) - block_info(shared);
  const double walked = variance_at(m, 2, {8, 0}, &pb);
  EXPECT_NEAR(walked, 16.0 / added + static_cast<double>(pb), 1e-2);
  // Off (the default): the same readings keep their sigma.
  (void)variance_at(plain, 1, {5, 0}, &pb_plain);
  const double plain_walked = variance_at(plain, 2, {8, 0}, &pb_plain);
  EXPECT_NEAR(plain_walked, 16.0 + static_cast<double>(pb_plain), 1e-3);
  // A reset forgets the walked distance and the readings.
  m.reset();
  const double after_reset = variance_at(m, 3, {8, 0}, &pb);
  EXPECT_NEAR(after_reset, 16.0 + static_cast<double>(pb), 1e-3);
  cfg.shadowing_corr_m = -1;
  EXPECT_EQ(cfg.validate(), Status::kInvalidConfig);
  cfg.shadowing_corr_m = 2;
  cfg.shadowing_max_inflation = Real(0.5);
  EXPECT_EQ(cfg.validate(), Status::kInvalidConfig);
  cfg.shadowing_max_inflation = 16;
  cfg.shadowing_repeat_corr = Real(1.5);
  EXPECT_EQ(cfg.validate(), Status::kInvalidConfig);
  cfg.shadowing_repeat_corr = Real(-0.1);
  EXPECT_EQ(cfg.validate(), Status::kInvalidConfig);
}

TEST(RadioMonitor, WithoutStepsTheModelIsTakenAsCalibrated) {
  RadioMonitor m;
  const std::size_t index[1] = {0};
  BeaconRssi adjusted[1];
  for (int k = 0; k < 50; ++k) {
    const BeaconRssi heard[1] = {beacon_at({0, 0}, -80)};
    RadioAssessment a;
    ASSERT_EQ(m.assess(at_s(k), heard, index, {5, 0}, Mat2::diagonal(1, 1), false, adjusted, &a),
              Status::kOk);
    EXPECT_EQ(adjusted[0].rssi_dbm, -80);
    EXPECT_EQ(adjusted[0].model.shadowing_sigma_db, 4);
  }
  Real bias = 1;
  ASSERT_TRUE(m.beacon_offset(0, &bias, nullptr));
  EXPECT_EQ(bias, 0);
}

TEST(RadioMonitor, GateRefusesARadioThatContradictsTheCloud) {
  RadioMonitor m;
  const std::size_t index[3] = {0, 1, 2};
  // The cloud is tight at (1, 1); the three beacons read as if the device were 30 m away.
  const BeaconRssi far[3] = {beacon_at({0, 0}, -95), beacon_at({3, 0}, -95),
                             beacon_at({0, 3}, -95)};
  BeaconRssi adjusted[3];
  RadioAssessment a;
  ASSERT_EQ(m.assess(at_s(0), far, index, {1, 1}, Mat2::diagonal(Real(0.04), Real(0.04)), true,
                     adjusted, &a),
            Status::kOk);
  EXPECT_FALSE(a.consistent);
  EXPECT_GT(a.scan_nis, a.gate);
  EXPECT_EQ(a.beacons, 3u);
  EXPECT_EQ(m.diagnostics().gated_scans, 1u);
  // The same readings against a cloud that has lost its position (sd 30 m) pass.
  ASSERT_EQ(m.assess(at_s(1), far, index, {1, 1}, Mat2::diagonal(900, 900), true, adjusted, &a),
            Status::kOk);
  EXPECT_TRUE(a.consistent);
  // Off: everything passes unchanged.
  RadioMonitorConfig off;
  off.enabled = false;
  RadioMonitor m_off(off);
  ASSERT_EQ(m_off.assess(at_s(0), far, index, {1, 1}, Mat2::diagonal(Real(0.04), Real(0.04)), true,
                         adjusted, &a),
            Status::kOk);
  EXPECT_TRUE(a.consistent);
  EXPECT_EQ(adjusted[1].rssi_dbm, -95);
  // Bad input and config.
  EXPECT_EQ(m.assess(at_s(2), far, index, {static_cast<Real>(std::nan("")), 1},
                     Mat2::diagonal(1, 1), true, adjusted, &a),
            Status::kNonFiniteInput);
  RadioMonitorConfig bad;
  bad.gate_z = 0;
  EXPECT_EQ(bad.validate(), Status::kInvalidConfig);
}

TEST(RadioMonitor, WorkingSetReusesTheSlotHeardLongestAgo) {
  RadioMonitor m;
  BeaconRssi adjusted[1];
  RadioAssessment a;
  for (std::size_t b = 0; b <= kMaxHeardBeacons; ++b) {
    const std::size_t index[1] = {1000 + b};
    const BeaconRssi heard[1] = {beacon_at({0, 0}, -70)};
    ASSERT_EQ(m.assess(at_s(static_cast<double>(b)), heard, index, {5, 0}, Mat2::diagonal(1, 1),
                       true, adjusted, &a),
              Status::kOk);
  }
  EXPECT_FALSE(m.beacon_offset(1000, nullptr, nullptr));  // the oldest gave up its slot
  EXPECT_TRUE(m.beacon_offset(1001, nullptr, nullptr));
  EXPECT_TRUE(m.beacon_offset(1000 + kMaxHeardBeacons, nullptr, nullptr));
}

TEST(Localizer, BestFallsBackToDeadReckoningWhileTheRadioLiesAndRecovers) {
  // The synthetic FC-132 walk; from 20 s to 35 s every beacon reads 25 dB too strong (a jammer,
  // a wrong calibration file). best must not follow it: estimates are dead reckoning then, stay
  // in the room, and are ok again once the radio agrees.
  LocalizerConfig cfg = LocalizerConfig::preset(Mode::kBest);
  auto engine = std::make_unique<LocalizerWithStorage<5000>>(cfg, test::fc132_site());
  ASSERT_EQ(engine->engine().init_status(), Status::kOk);
  std::vector<test::WalkEvent> events = test::synthetic_walk(60, 4, 5);
  for (test::WalkEvent& e : events) {
    const double t = e.t.seconds();
    if (e.kind == test::WalkEvent::kAdvert && t > 20 && t < 35) e.rssi += 25;
  }
  int dead_reckoning = 0, ok_late = 0, n_late = 0;
  double worst_during = 0, sum_late = 0;
  const SiteInfo site = test::fc132_site();
  test::replay(engine->engine(), events, [&](Vec2 truth, const Estimate& est) {
    ASSERT_TRUE(std::isfinite(static_cast<double>(est.x_m)) &&
                std::isfinite(static_cast<double>(est.y_m)));
    const double t = est.t.seconds();
    const double err = static_cast<double>((Vec2{est.x_m, est.y_m} - truth).norm());
    if (est.status == Status::kOk) {
      EXPECT_GE(est.x_m, site.bounds_min_m.x);
      EXPECT_LE(est.x_m, site.bounds_max_m.x);
      EXPECT_GE(est.y_m, site.bounds_min_m.y);
      EXPECT_LE(est.y_m, site.bounds_max_m.y);
    }
    if (est.status == Status::kDeadReckoning) ++dead_reckoning;
    if (t > 20 && t < 35) worst_during = std::max(worst_during, err);
    if (t > 50) {
      ++n_late;
      ok_late += est.status == Status::kOk;
      sum_late += err;
    }
  });
  EXPECT_GT(dead_reckoning, 10);
  EXPECT_GT(engine->engine().diagnostics().scans_gated, 5u);
  // 15 s of dead reckoning from a good fix (the walk's heading is exact, its steps are not).
  EXPECT_LT(worst_during, 2.0);
  ASSERT_GT(n_late, 10);
  EXPECT_GT(ok_late, n_late * 9 / 10);
  // Without the fault the engine errs 0.37 m over this stretch; with it 0.46 m (offsets are not
  // learned from refused scans, so nothing of the fault is left to unlearn).
  EXPECT_LT(sum_late / n_late, 0.6);
}

TEST(Localizer, AParticleFilterThatLosesTheWalkerSaysSo) {
  // pf mode (loose fixes, sigma 2.5 m), no site bounds: for 3 s every beacon reads as if the
  // device were 40 m away. No particle explains those fixes, the cloud is re-spread, and the
  // estimates of those updates carry status degenerate, a position estimate that is scored.
  SiteInfo site = test::fc132_site();
  site.has_bounds = false;
  LocalizerConfig cfg = LocalizerConfig::preset(Mode::kPf);
  auto engine = std::make_unique<LocalizerWithStorage<5000>>(cfg, site);
  std::vector<test::WalkEvent> events = test::synthetic_walk(30, 2, 4);
  const Vec2 far{40, 30};
  for (test::WalkEvent& e : events) {
    const double t = e.t.seconds();
    if (e.kind == test::WalkEvent::kAdvert && t > 15 && t < 18) {
      e.rssi = site.beacons[e.beacon].model.rssi_at_dbm(
          (far - site.beacons[e.beacon].position_m).norm());
    }
  }
  int degenerate = 0;
  test::replay(engine->engine(), events, [&](Vec2, const Estimate& est) {
    if (est.status == Status::kDegenerate) ++degenerate;
    EXPECT_TRUE(is_position_estimate(est.status)) << to_string(est.status);
  });
  EXPECT_GT(degenerate, 0);
  EXPECT_GT(engine->engine().particle_filter().diagnostics().degeneracy_recoveries, 0u);
}

}  // namespace
}  // namespace indoorfuse::fusion
