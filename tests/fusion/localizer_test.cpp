#include "indoorfuse/fusion/localizer.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <type_traits>
#include <utility>
#include <vector>

#include "support/synthetic_walk.hpp"
#include "test_support.hpp"

namespace indoorfuse::fusion {
namespace {

using Engine = LocalizerWithStorage<5000>;

std::unique_ptr<Engine> make(Mode mode, Vec2 start = {0, 0}) {
  LocalizerConfig cfg = LocalizerConfig::preset(mode);
  cfg.start_m = start;
  return std::make_unique<Engine>(cfg, test::fc132_site());
}

struct Errors {
  double mean = 0;
  double max = 0;
  int n = 0;
};

/// The errors of the position estimates a walk's replay publishes from skip_s on; the first
/// estimate published (of any status) in *first when given.
Errors score_walk(Localizer& engine, const std::vector<test::WalkEvent>& walk, double skip_s = 0,
                  Estimate* first = nullptr) {
  Errors e;
  double sum = 0;
  bool any = false;
  test::replay(engine, walk, [&](Vec2 truth, const Estimate& est) {
    if (first && !any) *first = est;
    any = true;
    if (!is_position_estimate(est.status) || est.t.seconds() < skip_s) return;
    const double err = static_cast<double>((Vec2{est.x_m, est.y_m} - truth).norm());
    sum += err;
    e.max = std::max(e.max, err);
    ++e.n;
  });
  e.mean = e.n ? sum / e.n : 0;
  return e;
}

Errors run(Mode mode, Real rssi_sigma, double seconds = 60, std::uint64_t seed = 3) {
  auto engine = make(mode);
  EXPECT_EQ(engine->engine().init_status(), Status::kOk) << to_string(mode);
  return score_walk(engine->engine(), test::synthetic_walk(seconds, rssi_sigma, seed));
}

TEST(Localizer, ModeNamesRoundTrip) {
  for (const char* name : {"lsq", "pdr", "kf", "pf", "seed-kf", "seed-pf", "best"}) {
    Mode m;
    ASSERT_EQ(parse_mode(name, &m), Status::kOk);
    EXPECT_STREQ(to_string(m), name);
  }
  Mode m;
  EXPECT_EQ(parse_mode("nope", &m), Status::kInvalidArgument);
}

TEST(Localizer, AMagneticallyReferencedHeadingRunsTheFilterWithItsOwnTurnWalk) {
  LocalizerConfig cfg = LocalizerConfig::preset(Mode::kBest);
  cfg.pf.filter.heading_bias_turn_walk = Real(0.075);
  cfg.pf.absolute_heading_turn_walk = Real(0.02);
  // A gyro-integrated heading (the yaw alignment of a game rotation vector) keeps its own.
  cfg.inertial.frame.alignment = orientation::FrameAlignment::kYawOnly;
  EXPECT_EQ(cfg.effective_pf().filter.heading_bias_turn_walk, Real(0.075));
  // An east-north-up reference is magnetic north: the absolute one, nothing else changed.
  cfg.inertial.frame.alignment = orientation::FrameAlignment::kReferenceIsEnu;
  const PfBackEndConfig p = cfg.effective_pf();
  EXPECT_EQ(p.filter.heading_bias_turn_walk, Real(0.02));
  EXPECT_EQ(p.filter.heading_bias_walk_rad, cfg.pf.filter.heading_bias_walk_rad);
  EXPECT_EQ(p.filter.heading_bias_init_sigma_rad, cfg.pf.filter.heading_bias_init_sigma_rad);
  // A negative or non-finite one is refused like every other parameter.
  cfg.pf.absolute_heading_turn_walk = Real(-0.01);
  EXPECT_EQ(cfg.validate(5000), Status::kInvalidConfig);
  cfg.pf.absolute_heading_turn_walk = std::numeric_limits<Real>::quiet_NaN();
  EXPECT_EQ(cfg.validate(5000), Status::kInvalidConfig);
}

TEST(StartPolicy, NamesRoundTripAndDeadReckoningNeedsAKnownStart) {
  for (const char* name : {"known", "first_fix", "unknown"}) {
    StartPolicy p;
    ASSERT_EQ(parse_start(name, &p), Status::kOk);
    EXPECT_STREQ(to_string(p), name);
  }
  StartPolicy p;
  EXPECT_EQ(parse_start("first-fix", &p), Status::kInvalidArgument);  // the CLI's spelling is its own
  LocalizerConfig cfg = LocalizerConfig::preset(Mode::kPdr);
  cfg.start = StartPolicy::kFirstFix;
  EXPECT_EQ(Engine(cfg, test::fc132_site()).engine().init_status(), Status::kInvalidConfig);
  cfg.start = static_cast<StartPolicy>(7);  // a byte from an image or a cast
  cfg.mode = Mode::kKf;
  EXPECT_EQ(Engine(cfg, test::fc132_site()).engine().init_status(), Status::kInvalidConfig);
}

/// Mean error of a walk whose engine was given a start 50 m off, under `start`; the first
/// published estimate in *first.
Errors run_from_wrong_start(Mode mode, StartPolicy start, Estimate* first, double skip_s = 0) {
  LocalizerConfig cfg = LocalizerConfig::preset(mode);
  cfg.start = start;
  cfg.start_m = {50, 50};
  auto engine = std::make_unique<Engine>(cfg, test::fc132_site());
  EXPECT_EQ(engine->engine().init_status(), Status::kOk);
  return score_walk(engine->engine(), test::synthetic_walk(60, 4, 3), skip_s, first);
}

TEST(StartPolicy, AFirstFixStartIgnoresAWrongStartAndPublishesNothingBeforeTheFix) {
  // Bounds 25 % above what each reaches here (kf 0.66, best 0.46, seed-pf 1.57 m).
  const std::pair<Mode, double> cases[] = {{Mode::kKf, 0.83}, {Mode::kBest, 0.58}, {Mode::kSeedPf, 1.96}};
  for (const auto& [mode, bound] : cases) {
    Estimate first;
    const Errors told = run_from_wrong_start(mode, StartPolicy::kKnown, &first);
    const Errors fix = run_from_wrong_start(mode, StartPolicy::kFirstFix, &first);
    std::printf("%-8s start 50 m off: known %.2f m, first_fix %.2f m mean\n", to_string(mode), told.mean, fix.mean);
    EXPECT_GT(fix.n, 100) << to_string(mode);
    EXPECT_LT(fix.mean, bound) << to_string(mode);  // a walk that starts where the radio says
    EXPECT_GT(told.mean, 2 * fix.mean) << to_string(mode);  // and the wrong start did matter
    // The first estimate is a position from the first fix, not the configured start.
    EXPECT_TRUE(is_position_estimate(first.status)) << to_string(mode);
    EXPECT_LT(std::hypot(static_cast<double>(first.x_m), static_cast<double>(first.y_m)), 10.0) << to_string(mode);
  }
}

TEST(StartPolicy, AnUnknownStartSpreadsTheCloudOverTheSiteAndSaysSo) {
  Estimate first;
  const Errors e = run_from_wrong_start(Mode::kBest, StartPolicy::kUnknown, &first, 20);
  std::printf("best from an unknown start: %.2f m mean after 20 s\n", e.mean);
  EXPECT_GT(e.n, 50);
  EXPECT_LT(e.mean, 0.57);  // 25 % above the 0.45 m it reaches
  // Its first estimate admits it does not know: the spread of the site (4.5 x 5.6 m), not of
  // a known start (0.01 m^2).
  EXPECT_GT(static_cast<double>(first.covariance_m2.a + first.covariance_m2.d), 1.0);
}

TEST(Event, OnlyTheLivePayloadIsReadable) {
  const Timestamp t = Timestamp::from_us(1234);
  const Event a = Event::accel(t, {1, 2, 3});
  ASSERT_NE(a.as_accel(), nullptr);
  EXPECT_EQ(a.as_accel()->accel_body_mps2.z, Real(3));
  EXPECT_EQ(a.as_gyro(), nullptr);
  EXPECT_EQ(a.as_orientation(), nullptr);
  EXPECT_EQ(a.as_advert(), nullptr);
  EXPECT_EQ(a.t().us(), 1234);
  const Event ad = Event::advert(t, 7, Real(-70.5));
  ASSERT_NE(ad.as_advert(), nullptr);
  EXPECT_EQ(ad.as_advert()->beacon_index, 7u);
  EXPECT_EQ(ad.as_advert()->rssi_dbm, Real(-70.5));
  EXPECT_EQ(ad.as_accel(), nullptr);
  const Event s = Event::scan_end(t).at(Timestamp::from_us(99));
  EXPECT_EQ(s.kind(), EventKind::kScanEnd);
  EXPECT_EQ(s.t().us(), 99);
  EXPECT_EQ(s.as_accel(), nullptr);
  EXPECT_STREQ(to_string(EventKind::kOrientation), "orientation");
  static_assert(std::is_trivially_copyable<Event>::value, "events are copied into queues");
}

TEST(Localizer, AnAdvertIndexBeyond32BitsNamesNoBeacon) {
  // The typed event carries a 32-bit index: a larger one must be refused, not wrap onto beacon 0.
  if (sizeof(std::size_t) <= 4) GTEST_SKIP() << "size_t is 32 bits here";
  auto e = make(Mode::kLsq);
  const auto wraps_to_zero = static_cast<std::size_t>(std::uint64_t{1} << 32);
  EXPECT_EQ(e->engine().on_advert(Timestamp::from_us(1), wraps_to_zero, Real(-60)), Status::kUnknownBeacon);
  EXPECT_EQ(e->engine().on_advert(Timestamp::from_us(2), 0, Real(-60)), Status::kOk);
}

TEST(Localizer, ExactRssiGivesExactLsqFixes) {
  // No RSSI noise: the smoothed RSSI lags the walker, so the fix error is the lag (under a
  // metre at 1.3 m/s with eta = 0.2 and 10 adverts/s), never the solver.
  const Errors e = run(Mode::kLsq, 0);
  EXPECT_GT(e.n, 40);  // of 59 scans; the rest fail the circle test while the RSSI lags
  EXPECT_LT(e.mean, 0.70);  // 25 % above the 0.56 m of lag it reaches (float and double)
}

TEST(Localizer, PdrFollowsTheWalkFromTheStart) {
  // Step length: Weinberg with kappa 0.5309 on a 5 m/s^2 swing is 0.79 m against 0.7 m walked,
  // so PDR drifts ahead; the shape is right but the scale is not (calibrate kappa).
  const Errors e = run(Mode::kPdr, 0);
  EXPECT_GT(e.n, 80);
  EXPECT_LT(e.max, 10);
}

TEST(Localizer, FiltersTrackANoisyWalk) {
  // Bounds 25 % above what each mode reaches on this walk (float and double builds agree to
  // 0.01 m): kf 0.65, pf 0.58, seed-kf 1.14, seed-pf 1.13, best 0.51 m mean.
  const std::pair<Mode, double> cases[] = {
      {Mode::kKf, 0.82}, {Mode::kPf, 0.73}, {Mode::kSeedKf, 1.43}, {Mode::kSeedPf, 1.42}, {Mode::kBest, 0.64}};
  for (const auto& [mode, bound] : cases) {
    const Errors e = run(mode, 4);
    std::printf("%-8s mean %.2f m max %.2f m over %d estimates\n", to_string(mode), e.mean, e.max,
                e.n);
    EXPECT_GT(e.n, 100) << to_string(mode);
    EXPECT_LT(e.mean, bound) << to_string(mode);
  }
}

TEST(Localizer, DeterministicReplay) {
  const auto events = test::synthetic_walk(20, 4, 9);
  for (Mode mode : {Mode::kBest, Mode::kSeedPf, Mode::kKf}) {
    std::vector<Real> a, b;
    auto e1 = make(mode);
    auto e2 = make(mode);
    test::replay(e1->engine(), events, [&](Vec2, const Estimate& est) { a.push_back(est.x_m); });
    test::replay(e2->engine(), events, [&](Vec2, const Estimate& est) { b.push_back(est.x_m); });
    ASSERT_FALSE(a.empty());
    EXPECT_EQ(a, b) << to_string(mode);
  }
}

TEST(Localizer, BadEventsAreRefusedAndLeaveTheState) {
  auto engine = make(Mode::kBest);
  Localizer& l = engine->engine();
  ASSERT_EQ(l.on_orientation(Timestamp::from_seconds(1), Quaternion::identity()), Status::kOk);
  ASSERT_EQ(l.on_advert(Timestamp::from_seconds(1.1), 0, -60), Status::kOk);
  const Estimate before = l.estimate();
  const std::uint32_t refused = l.diagnostics().refused_events;
  const Real nan = std::numeric_limits<Real>::quiet_NaN();
  EXPECT_EQ(l.on_accel(Timestamp::from_seconds(1.2), {nan, 0, 9.8f}), Status::kNonFiniteInput);
  EXPECT_EQ(l.on_gyro(Timestamp::from_seconds(1.2), {0, nan, 0}), Status::kNonFiniteInput);
  EXPECT_EQ(l.on_advert(Timestamp::from_seconds(1.2), 7, -60), Status::kUnknownBeacon);
  EXPECT_EQ(l.on_advert(Timestamp::from_seconds(1.2), 0, nan), Status::kNonFiniteInput);
  EXPECT_EQ(l.on_advert(Timestamp::from_seconds(0.5), 0, -60), Status::kTimeNotMonotonic);
  EXPECT_EQ(l.on_scan_end(Timestamp::from_seconds(0.9)), Status::kTimeNotMonotonic);
  EXPECT_EQ(l.on_orientation(Timestamp::from_seconds(1.3), Quaternion{nan, 0, 0, 0}),
            Status::kNonFiniteInput);
  EXPECT_EQ(l.diagnostics().refused_events, refused + 7);
  EXPECT_EQ(l.estimate().x_m, before.x_m);
  EXPECT_EQ(l.estimate().t, before.t);
  EXPECT_FALSE(l.updated());
}

TEST(Localizer, TightLikelihoodCountsEachReadingOnce) {
  // One advert, then scan ends with no new adverts: the smoother still holds the beacon (for
  // stale_after = 5 s), but the particle filter weighs the reading at the first scan end only.
  auto engine = make(Mode::kBest, {1, 1});
  Localizer& e = engine->engine();
  ASSERT_EQ(e.on_advert(Timestamp::from_seconds(0.5), 0, Real(-65)), Status::kOk);
  ASSERT_EQ(e.on_scan_end(Timestamp::from_seconds(1)), Status::kOk);
  EXPECT_TRUE(e.updated());
  EXPECT_EQ(e.particle_filter().diagnostics().updates, 1u);
  for (int k = 2; k <= 4; ++k) {
    ASSERT_EQ(e.on_scan_end(Timestamp::from_seconds(k)), Status::kOk);
    EXPECT_FALSE(e.updated()) << k;
  }
  EXPECT_EQ(e.particle_filter().diagnostics().updates, 1u);
  ASSERT_EQ(e.on_advert(Timestamp::from_seconds(4.5), 0, Real(-66)), Status::kOk);
  ASSERT_EQ(e.on_scan_end(Timestamp::from_seconds(5)), Status::kOk);
  EXPECT_EQ(e.particle_filter().diagnostics().updates, 2u);
}

TEST(Localizer, TheImuCalibrationIsAppliedToEverySample) {
  // An accelerometer that reads a fifth of the true specific force plus a bias, with the
  // calibration that undoes it, walks the same steps as a perfect one; without the calibration
  // its swings are a fifth of the truth's and the walk falls apart.
  const std::vector<test::WalkEvent> walk = test::synthetic_walk(30, Real(3), 9);
  const Vec3 bias{Real(0.3), Real(-0.2), Real(0.5)};
  auto steps_of = [&](bool distort, bool calibrate) {
    LocalizerConfig cfg = LocalizerConfig::preset(Mode::kPdr);
    if (calibrate) {
      cfg.inertial.accel_calibration.bias_mps2 = bias;
      for (int i = 0; i < 3; ++i) cfg.inertial.accel_calibration.matrix[i][i] = 5;
    }
    Engine engine(cfg, test::fc132_site());
    for (test::WalkEvent w : walk) {
      if (distort && w.kind == test::WalkEvent::kAccel) w.accel = w.accel * Real(0.2) + bias;
      (void)engine.engine().on_event(test::to_event(w));
    }
    return engine.engine().diagnostics().steps;
  };
  const std::uint32_t truth = steps_of(false, false);
  ASSERT_GT(truth, 30u);
  EXPECT_EQ(steps_of(true, true), truth);
  EXPECT_LT(steps_of(true, false), truth / 2);
}

TEST(Localizer, AnImpossibleAccelerometerSampleIsRefusedAndChangesNothing) {
  // One sample of 1e6 m/s^2 (a bit error) used to make steps of 3-9 m and throw `best` 13 m
  // outside the site for good. Beyond the sensor's full scale it is refused, counted, and the
  // track is the clean one.
  const std::vector<test::WalkEvent> walk = test::synthetic_walk(40, Real(3), 4);
  auto run_walk = [&](Real spike) {
    auto engine = make(Mode::kBest);
    std::vector<Estimate> track;
    bool injected = false;
    for (const test::WalkEvent& w : walk) {
      if (!injected && spike > 0 && w.kind == test::WalkEvent::kAccel && w.t.seconds() > 15) {
        injected = true;
        const Status st = engine->engine().on_event(Event::accel(w.t, {0, 0, spike}));
        EXPECT_EQ(st, Status::kInvalidArgument);
        EXPECT_EQ(engine->engine().diagnostics().imu_out_of_range, 1u);
        continue;  // the spike replaces this sample
      }
      if (engine->engine().on_event(test::to_event(w)) == Status::kOk && engine->engine().updated()) {
        track.push_back(engine->engine().estimate());
      }
    }
    return track;
  };
  const std::vector<Estimate> clean = run_walk(0);
  const std::vector<Estimate> spiked = run_walk(Real(1e6));
  // The replaced sample is the only difference: the same steps, close estimates.
  ASSERT_NEAR(static_cast<double>(spiked.size()), static_cast<double>(clean.size()), 2);
  for (std::size_t i = 0; i < std::min(clean.size(), spiked.size()); ++i) {
    EXPECT_LT(std::hypot(static_cast<double>(clean[i].x_m - spiked[i].x_m), static_cast<double>(clean[i].y_m - spiked[i].y_m)), 0.5) << i;
  }
}

TEST(Localizer, AStepLongerThanAPersonTakesIsDropped) {
  // Within the full scale but no step a person takes: with max_length_m at 0.1 m every step of
  // the walk is dropped and counted, and PDR stays at the start.
  LocalizerConfig cfg = LocalizerConfig::preset(Mode::kPdr);
  cfg.inertial.max_step_length_m = Real(0.1);
  Engine engine(cfg, test::fc132_site());
  for (const test::WalkEvent& w : test::synthetic_walk(20, Real(3), 2)) (void)engine.engine().on_event(test::to_event(w));
  EXPECT_GT(engine.engine().diagnostics().steps_dropped, 10u);
  EXPECT_EQ(engine.engine().diagnostics().steps, 0u);
  EXPECT_EQ(engine.engine().estimate().x_m, Real(0));
  EXPECT_EQ(engine.engine().estimate().y_m, Real(0));
}

TEST(Localizer, TheGyroBiasIsSubtracted) {
  // A still device with a gyro that reads its bias: the AHRS heading drifts by bias x time,
  // unless the configured bias removes it.
  const Vec3 bias{0, 0, Real(0.02)};  // rad/s about the vertical
  auto heading_after_20_s = [&](bool configured) {
    LocalizerConfig cfg = LocalizerConfig::preset(Mode::kPdr);
    if (configured) cfg.inertial.gyro_bias_rps = bias;
    Engine engine(cfg, test::fc132_site());
    for (int k = 0; k <= 2000; ++k) {
      const Timestamp t = Timestamp::from_us(k * 10000);
      EXPECT_EQ(engine.engine().on_event(Event::gyro(t, bias)), Status::kOk);
      EXPECT_EQ(engine.engine().on_event(Event::accel(t, {0, 0, Real(9.80665)})), Status::kOk);
    }
    return static_cast<double>(engine.engine().diagnostics().heading_rad);
  };
  EXPECT_NEAR(heading_after_20_s(true), 0, 1e-3);
  EXPECT_NEAR(std::fabs(heading_after_20_s(false)), 0.4, 0.05);
}

/// A BLE tag with no accelerometer walking slowly (0.25 m/s) round the FC-132 room; the engine
/// only hears RSSI. The mean error after the first 20 s.
double no_imu_tag_error(const LocalizerConfig& cfg) {
  auto engine = std::make_unique<Engine>(cfg, test::fc132_site());
  Localizer& e = engine->engine();
  const ranging::PathLossModel model{-59, 2, 4};
  double sum = 0;
  int n = 0;
  for (int k = 1; k <= 60; ++k) {
    Real heading = 0;
    const Vec2 p = test::rect_point(Real(0.25) * static_cast<Real>(k), &heading);
    for (std::size_t b = 0; b < 3; ++b) {
      const Real d = (p - test::fc132_site().beacons[b].position_m).norm();
      EXPECT_EQ(e.on_advert(Timestamp::from_seconds(k - 0.5), b, model.rssi_at_dbm(d < Real(0.2) ? Real(0.2) : d)),
                Status::kOk);
    }
    EXPECT_EQ(e.on_scan_end(Timestamp::from_seconds(k)), Status::kOk);
    if (k > 20) {
      sum += static_cast<double>((Vec2{e.estimate().x_m, e.estimate().y_m} - p).norm());
      ++n;
    }
  }
  return sum / n;
}

TEST(Localizer, TheMagnetometerTakesAGameRotationVectorsDriftOutOfTheHeading) {
  // A device standing still and level, facing east, whose fused quaternion's yaw drifts at
  // 0.002 rad/s (a game rotation vector); the calibrated magnetometer sees the Earth's field
  // (20 uT north, 40 uT down) in the true body frame. The engine's heading must stay east.
  for (const bool enabled : {false, true}) {
    LocalizerConfig cfg = LocalizerConfig::preset(Mode::kPdr);
    cfg.inertial.magnetic.enabled = enabled;
    Engine e(cfg, test::fc132_site());
    Localizer& l = e.engine();
    const double rate = 0.002;
    for (int k = 0; k <= 50 * 900; ++k) {
      const double t = k / 50.0;
      const Timestamp ts = Timestamp::from_seconds(t);
      const Real half = static_cast<Real>(rate * t / 2);
      ASSERT_EQ(l.on_orientation(ts, Quaternion{std::cos(half), 0, 0, std::sin(half)}), Status::kOk);
      ASSERT_EQ(l.on_accel(ts, Vec3{0, 0, Real(9.80665)}), Status::kOk);
      ASSERT_EQ(l.on_event(Event::magnetometer(ts, Vec3{0, 20, -40})), Status::kOk);
    }
    const Real drift_seen = static_cast<Real>(wrap_pi(l.diagnostics().heading_rad));
    if (enabled) {
      EXPECT_NEAR(drift_seen, 0.0, 0.03) << "the aid anchors 6 s in; the 120 s loop settles within 900 s";
      EXPECT_NEAR(l.diagnostics().magnetic_drift_rad, rate * 900, 0.03);
      EXPECT_GT(l.diagnostics().magnetic_accepted, 44000u);
    } else {
      EXPECT_NEAR(drift_seen, rate * 900, 0.01) << "without the aid the heading drifts with the quaternion";
      EXPECT_EQ(l.diagnostics().magnetic_accepted, 0u);
    }
  }
  // A non-finite field is refused like any other bad sample.
  Engine e(LocalizerConfig::preset(Mode::kPdr), test::fc132_site());
  EXPECT_EQ(e.engine().on_event(Event::magnetometer(Timestamp::from_seconds(1), Vec3{Real(NAN), 0, 0})),
            Status::kNonFiniteInput);
  EXPECT_EQ(e.engine().diagnostics().refused_events, 1u);
}

TEST(Localizer, WithoutAnImuThePfFollowsARandomWalk) {
  // With the no-IMU random walk the cloud follows the tag; without, it never predicts and stays.
  auto track = [](Real walk) {
    LocalizerConfig cfg = LocalizerConfig::preset(Mode::kBest);
    cfg.pf.no_imu_walk_m_per_sqrt_s = walk;
    return no_imu_tag_error(cfg);
  };
  EXPECT_LT(track(Real(0.7)), 1.0);  // the EWMA lag and the 4 dB likelihood: not exact
  EXPECT_GT(track(0), 1.5);
}

TEST(Localizer, WithoutAnImuTheKfFollowsARandomWalk) {
  // The kf back end's motion model for the same tag: with the random walk its covariance grows
  // between scans and the fixes move it; without, it converges on the start and stays there.
  auto track = [](Real walk) {
    LocalizerConfig cfg = LocalizerConfig::preset(Mode::kKf);
    cfg.kf.no_imu_walk_m_per_sqrt_s = walk;
    return no_imu_tag_error(cfg);
  };
  const double walking = track(Real(0.7)), frozen = track(0);
  EXPECT_LT(walking, 1.2);  // the EWMA lag: not exact
  EXPECT_GT(frozen, 2 * walking);
}

TEST(Localizer, CeilingBeaconsNeedHeights) {
  // Beacons 2.2-3 m up, the device at 1.2 m: RSSI follows the slant distance. With heights the
  // LSQ fix and the tight PF land on the device; a planar site reads every range too long (the
  // linear LSQ cancels a height common to all beacons, not different ones).
  SiteInfo site = test::fc132_site();
  const Real beacon_z[3] = {Real(2.2), Real(3.0), Real(2.6)};
  BeaconInfo raised[3];
  for (std::size_t b = 0; b < 3; ++b) {
    raised[b] = site.beacons[b];
    raised[b].height_m = beacon_z[b];
  }
  site.beacons = raised;
  const Vec2 device{Real(1.4), Real(2.1)};
  auto fix_error = [&](Mode mode, bool heights) {
    LocalizerConfig cfg = LocalizerConfig::preset(mode);
    cfg.start_m = device;
    cfg.radio.use_heights = heights;
    cfg.radio.device_height_m = Real(1.2);
    cfg.trilateration.check_intersections = false;
    auto engine = std::make_unique<Engine>(cfg, site);
    Localizer& e = engine->engine();
    for (int k = 1; k <= 5; ++k) {
      for (std::size_t b = 0; b < 3; ++b) {
        const Real dh = (device - site.beacons[b].position_m).norm();
        const Real dz = beacon_z[b] - Real(1.2);
        const Real slant = std::sqrt(dh * dh + dz * dz);
        EXPECT_EQ(e.on_advert(Timestamp::from_seconds(k - 0.5), b, site.beacons[b].model.rssi_at_dbm(slant)), Status::kOk);
      }
      EXPECT_EQ(e.on_scan_end(Timestamp::from_seconds(k)), Status::kOk);
    }
    return static_cast<double>((Vec2{e.estimate().x_m, e.estimate().y_m} - device).norm());
  };
  EXPECT_LT(fix_error(Mode::kLsq, true), test::tol(2e-3, 1e-6));
  EXPECT_GT(fix_error(Mode::kLsq, false), 0.2);
  EXPECT_LT(fix_error(Mode::kBest, true), 0.1);  // 0.077 m; 0.1 leaves 25 % over it
}

TEST(Localizer, SeedPresetsAreTheSeedsNumbers) {
  const LocalizerConfig kf = LocalizerConfig::preset(Mode::kSeedKf);
  EXPECT_EQ(kf.kf.filter.process_noise_m2.a, Real(0.01));
  EXPECT_EQ(kf.kf.filter.measurement_noise_m2.d, Real(200));
  EXPECT_EQ(kf.kf.filter.initial_variance_m2, Real(0.01));
  EXPECT_TRUE(kf.trilateration.use_omega);
  EXPECT_EQ(kf.trilateration.omega_m.x, 6);
  EXPECT_EQ(kf.trilateration.omega_m.y, 5);
  EXPECT_EQ(kf.trilateration.reference, trilateration::LinearReference::kLastBeacon);
  EXPECT_EQ(kf.trilateration.max_condition_number, Real(1e3));
  EXPECT_EQ(kf.radio.rssi.eta, Real(0.2));
  EXPECT_FALSE(kf.inertial.steps.filter.prewarp);
  EXPECT_EQ(kf.inertial.steps.detector.min_swing_mps2, 1);
  EXPECT_EQ(kf.inertial.steps.detector.min_step_interval, Duration::from_ms(300));
  EXPECT_EQ(kf.inertial.steps.detector.weinberg_kappa, Real(0.5309));
  const LocalizerConfig pf = LocalizerConfig::preset(Mode::kSeedPf);
  EXPECT_EQ(pf.pf.filter.particles, 5000u);
  EXPECT_EQ(pf.pf.fix_sigma_m, 20);
  EXPECT_EQ(pf.pf.filter.resample, ResamplePolicy::kEveryUpdate);
  EXPECT_FALSE(pf.pf.tight);
  EXPECT_FALSE(pf.pf.filter.estimate_heading_bias);
  // The seed presets are configurations of the kf and pf back ends, not code paths.
  EXPECT_EQ(back_end_of(Mode::kSeedKf), BackEnd::kKf);
  EXPECT_FALSE(kf.kf.noise_from_fix);
  EXPECT_TRUE(LocalizerConfig::preset(Mode::kKf).kf.noise_from_fix);
  EXPECT_EQ(back_end_of(Mode::kSeedPf), BackEnd::kPf);
}

TEST(Localizer, SeedKfFollowsEquations38And39TermByTerm) {
  // A step then a scan end through the engine equal the seed's KF equations by hand.
  LocalizerConfig cfg = LocalizerConfig::preset(Mode::kSeedKf);
  cfg.start_m = {1, 1};
  cfg.trilateration.use_omega = false;
  Engine engine(cfg, test::fc132_site());
  Localizer& l = engine.engine();
  // Exact RSSI for a receiver at (1.5, 1.0): three adverts, then the scan end.
  const test::WalkEvent none{};
  (void)none;
  const Vec2 at{Real(1.5), 1};
  const SiteInfo site = test::fc132_site();
  for (std::size_t b = 0; b < 3; ++b) {
    ASSERT_EQ(
        l.on_advert(Timestamp::from_seconds(0.1 * static_cast<double>(b + 1)), b,
                    site.beacons[b].model.rssi_at_dbm((at - site.beacons[b].position_m).norm())),
        Status::kOk);
  }
  ASSERT_EQ(l.on_scan_end(Timestamp::from_seconds(1)), Status::kOk);
  ASSERT_TRUE(l.updated());
  // x = x0 + K (z - x0), K = P0 / (P0 + R) with P0 = 0.01, R = 200 (no step yet).
  const double k = 0.01 / 200.01;
  EXPECT_NEAR(l.estimate().x_m, 1 + k * 0.5, 1e-6);
  EXPECT_NEAR(l.estimate().y_m, 1, 1e-6);
  EXPECT_NEAR(l.estimate().covariance_m2.a, (1 - k) * 0.01, 1e-8);
}

}  // namespace
}  // namespace indoorfuse::fusion
