#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "indoorfuse/base/rng.hpp"
#include "indoorfuse/pdr/dead_reckoner.hpp"
#include "indoorfuse/steps/peak_trough_detector.hpp"
#include "indoorfuse/steps/step_detector.hpp"
#include "indoorfuse/steps/weinberg_calibration.hpp"
#include "test_support.hpp"

namespace indoorfuse::steps {
namespace {

/// Vertical acceleration of a walk: amplitude A at `cadence_hz` steps per second.
Real gait(double t, double cadence_hz, double amplitude) {
  return static_cast<Real>(amplitude * std::sin(2 * M_PI * cadence_hz * t));
}

TEST(PeakTrough, CountsEveryCycleOfACleanGait) {
  PeakTroughDetector d;
  int steps = 0;
  const double rate = 125, cadence = 110.0 / 60;  // the seed's 110 steps per minute
  for (int k = 0; k < static_cast<int>(rate * 30); ++k) {
    const double t = k / rate;
    bool step = false;
    ASSERT_EQ(d.update(gait(t, cadence, 2.0), Timestamp::from_seconds(t), &step), Status::kOk);
    if (step && ++steps > 1) {  // the first step's trough is the start of the signal
      EXPECT_NEAR(d.last_step().peak_mps2 - d.last_step().trough_mps2, 4.0, 0.05);
      // Weinberg (seed eq. 35): kappa * 4^(1/4).
      EXPECT_NEAR(d.last_step().length_m, 0.5309 * std::pow(4.0, 0.25), 0.01);
    }
  }
  EXPECT_EQ(steps, 55);  // 30 s x 110/60 Hz
}

TEST(PeakTrough, IgnoresSwingsBelowDeltaAAndRipplesWithinDeltaTau) {
  PeakTroughDetector d;
  bool step = false;
  int steps = 0;
  for (int k = 0; k < 2000; ++k) {  // 0.4 m/s^2 wobble: below Delta a = 1
    const double t = k / 100.0;
    ASSERT_EQ(d.update(gait(t, 2.0, 0.4), Timestamp::from_seconds(t), &step), Status::kOk);
    steps += step;
  }
  EXPECT_EQ(steps, 0);
  // 8 Hz oscillation of 3 m/s^2: swings pass Delta a but peaks come every 125 ms, inside
  // Delta tau = 300 ms, so at most one step in three cycles is counted.
  PeakTroughDetector fast;
  steps = 0;
  for (int k = 0; k < 1000; ++k) {
    const double t = k / 200.0;
    ASSERT_EQ(fast.update(gait(t, 8.0, 3.0), Timestamp::from_seconds(t), &step), Status::kOk);
    steps += step;
  }
  EXPECT_LE(steps, 5 * 8 / 3 + 1);
  EXPECT_GE(steps, 5);
}

TEST(PeakTrough, AnAdaptiveSwingCountsASoftGaitAndKeepsAStrongOneAsBefore) {
  // A soft gait: 0.8 m/s^2 peak to trough (amplitude 0.4), under the fixed Delta a = 1.
  const double rate = 125, cadence = 110.0 / 60;
  auto count = [&](const PeakTroughConfig& c, double amplitude) {
    PeakTroughDetector d(c);
    int steps = 0;
    for (int k = 0; k < static_cast<int>(rate * 30); ++k) {
      const double t = k / rate;
      bool step = false;
      EXPECT_EQ(d.update(gait(t, cadence, amplitude), Timestamp::from_seconds(t), &step), Status::kOk);
      steps += step;
    }
    return steps;
  };
  PeakTroughConfig adaptive;
  adaptive.adaptive_fraction = Real(0.7);  // threshold 0.7 x 0.8 = 0.56 m/s^2, above the floor 0.5
  EXPECT_EQ(count(PeakTroughConfig{}, 0.4), 0);
  EXPECT_GE(count(adaptive, 0.4), 54);  // 55 steps; the first waits for the running RMS
  // A strong gait (4 m/s^2): 0.7 of it is above Delta a, so the threshold stays Delta a.
  EXPECT_EQ(count(adaptive, 2.0), count(PeakTroughConfig{}, 2.0));
  // A 0.2 m/s^2 wobble is under the floor (half of Delta a): no step, however steady.
  EXPECT_EQ(count(adaptive, 0.1), 0);
  PeakTroughConfig bad = adaptive;
  bad.adaptive_fraction = Real(1.5);
  EXPECT_EQ(bad.validate(), Status::kInvalidConfig);
  bad = adaptive;
  bad.adaptive_floor_share = 0;
  EXPECT_EQ(bad.validate(), Status::kInvalidConfig);
}

TEST(PeakTrough, RefusesBadSamples) {
  PeakTroughDetector d;
  bool step = false;
  ASSERT_EQ(d.update(0, Timestamp::from_seconds(1), &step), Status::kOk);
  EXPECT_EQ(d.update(std::numeric_limits<Real>::quiet_NaN(), Timestamp::from_seconds(2), &step),
            Status::kNonFiniteInput);
  EXPECT_EQ(d.update(0, Timestamp::from_seconds(0.5), &step), Status::kTimeNotMonotonic);
  PeakTroughConfig bad;
  bad.min_swing_mps2 = 0;
  EXPECT_EQ(bad.validate(), Status::kInvalidConfig);
}

TEST(StepDetectors, FilteredGaitWithNoiseIsCountedExactly) {
  Rng rng(21);
  StepDetectorConfig cfg;
  cfg.filter.rate_hz = 125;
  VerticalStepDetector vertical(cfg);
  MagnitudeStepDetector magnitude(cfg);
  const double cadence = 1.8;
  int v_steps = 0, m_steps = 0;
  for (int k = 0; k < 125 * 40; ++k) {
    const double t = k / 125.0;
    const Real a = gait(t, cadence, 2.5) + rng.gaussian(0, Real(0.5));
    bool step = false;
    ASSERT_EQ(vertical.update(a, Timestamp::from_seconds(t), &step), Status::kOk);
    v_steps += step;
    // A phone lying flat: gravity on z plus the gait.
    ASSERT_EQ(magnitude.update(Vec3{rng.gaussian(0, Real(0.3)), rng.gaussian(0, Real(0.3)),
                                    Real(9.80665) + a},
                               Timestamp::from_seconds(t), &step),
              Status::kOk);
    m_steps += step;
  }
  EXPECT_NEAR(v_steps, 72, 1);  // 40 s x 1.8 Hz
  EXPECT_NEAR(m_steps, 72, 1);
}

TEST(Weinberg, LadKappaMatchesABruteForceMinimum) {
  // Oracle: evaluate the eq. 36 objective on a fine grid of kappa.
  Rng rng(5);
  std::vector<WeinbergSample> samples;
  for (int w = 0; w < 3; ++w) {
    const Real length = Real(0.6) + Real(0.1) * static_cast<Real>(w);
    for (int i = 0; i < 15; ++i) samples.push_back({length, rng.uniform(Real(1.5), Real(6))});
  }
  std::vector<KappaCandidate> scratch(samples.size());
  Real kappa = 0;
  ASSERT_EQ(fit_weinberg_kappa(Span<const WeinbergSample>(samples.data(), samples.size()),
                               Span<KappaCandidate>(scratch.data(), scratch.size()), &kappa),
            Status::kOk);
  auto objective = [&](double k) {
    double sum = 0;
    for (const auto& s : samples) {
      sum += std::fabs(static_cast<double>(s.step_length_m) - k * std::pow(static_cast<double>(s.swing_mps2), 0.25));
    }
    return sum;
  };
  double best_k = 0, best = 1e300;
  for (double k = 0.3; k < 0.8; k += 1e-5) {
    if (objective(k) < best) {
      best = objective(k);
      best_k = k;
    }
  }
  EXPECT_NEAR(objective(static_cast<double>(kappa)), best, 1e-4);
  EXPECT_NEAR(kappa, best_k, 2e-3);
  EXPECT_EQ(fit_weinberg_kappa(Span<const WeinbergSample>(), Span<KappaCandidate>(), &kappa),
            Status::kInsufficientData);
}

TEST(Weinberg, TheScaleSpreadPoolsTheWalksDisagreementWithThePrior) {
  Real spread = 0;
  // Two walks that agree exactly: no evidence of spread, but one degree of freedom less than
  // needed to silence the prior: 0.15 / sqrt(2).
  const Real agree[] = {Real(0.4), Real(0.4)};
  ASSERT_EQ(kappa_scale_spread(Span<const Real>(agree, 2), Real(0.15), &spread), Status::kOk);
  EXPECT_NEAR(spread, 0.15 / std::sqrt(2.0), 1e-6);
  // Many walks outweigh the prior: 200 kappas with a relative sd of 10 % give about 10 %.
  Rng rng(11);
  std::vector<Real> many;
  for (int i = 0; i < 200; ++i) many.push_back(Real(0.4) * (Real(1) + Real(0.1) * rng.gaussian()));
  ASSERT_EQ(kappa_scale_spread(Span<const Real>(many.data(), many.size()), Real(0.15), &spread), Status::kOk);
  EXPECT_NEAR(spread, 0.1, 0.012);
  // The formula on five walks, by hand: relative deviations from the mean.
  const Real five[] = {Real(0.387), Real(0.410), Real(0.335), Real(0.319), Real(0.375)};
  double mean = 0, ss = 0;
  for (Real k : five) mean += static_cast<double>(k) / 5;
  for (Real k : five) ss += (static_cast<double>(k) - mean) * (static_cast<double>(k) - mean) / (mean * mean);
  ASSERT_EQ(kappa_scale_spread(Span<const Real>(five, 5), Real(0.15), &spread), Status::kOk);
  EXPECT_NEAR(spread, std::sqrt((0.0225 + ss) / 5), 1e-5);
  // Refused: one walk, a kappa that is not positive, a NaN, a negative prior.
  EXPECT_EQ(kappa_scale_spread(Span<const Real>(five, 1), Real(0.15), &spread), Status::kInsufficientData);
  const Real zero[] = {Real(0.4), Real(0)};
  EXPECT_EQ(kappa_scale_spread(Span<const Real>(zero, 2), Real(0.15), &spread), Status::kInvalidArgument);
  const Real nan[] = {Real(0.4), std::numeric_limits<Real>::quiet_NaN()};
  EXPECT_EQ(kappa_scale_spread(Span<const Real>(nan, 2), Real(0.15), &spread), Status::kNonFiniteInput);
  EXPECT_EQ(kappa_scale_spread(Span<const Real>(agree, 2), Real(-0.1), &spread), Status::kInvalidArgument);
}

}  // namespace
}  // namespace indoorfuse::steps

namespace indoorfuse::pdr {
namespace {

TEST(DeadReckoner, SquareWalkReturnsToStart) {
  StepRecord history[8];
  DeadReckoner pdr({Real(1), Real(2)}, Span<StepRecord>(history, 8));
  for (int side = 0; side < 4; ++side) {
    for (int i = 0; i < 5; ++i) {
      ASSERT_EQ(pdr.add_step(Timestamp::from_seconds(side * 5 + i), Real(0.7), side * kPi / 2),
                Status::kOk);
    }
  }
  EXPECT_NEAR(pdr.position_m().x, 1, 1e-5);
  EXPECT_NEAR(pdr.position_m().y, 2, 1e-5);
  EXPECT_NEAR(pdr.distance_m(), 14, 1e-4);
  EXPECT_EQ(pdr.steps(), 20u);
  ASSERT_EQ(pdr.history_size(), 8u);
  EXPECT_EQ(pdr.history(7).t, Timestamp::from_seconds(19));  // newest last
  EXPECT_EQ(pdr.history(0).t, Timestamp::from_seconds(12));
  StepRecord last;
  ASSERT_EQ(pdr.last_step(&last), Status::kOk);
  EXPECT_NEAR(last.heading_rad, 3 * kPi / 2, 1e-6);
  // East after the first step (seed MobileUser: x += L cos psi).
  DeadReckoner east;
  ASSERT_EQ(east.add_step(Timestamp::from_seconds(0), 1, 0), Status::kOk);
  EXPECT_NEAR(east.position_m().x, 1, 1e-6);
  EXPECT_EQ(east.add_step(Timestamp::from_seconds(-1), 1, 0), Status::kTimeNotMonotonic);
  EXPECT_EQ(east.add_step(Timestamp::from_seconds(1), -1, 0), Status::kInvalidArgument);
  EXPECT_EQ(east.add_step(Timestamp::from_seconds(1), 1, std::numeric_limits<Real>::infinity()),
            Status::kNonFiniteInput);
  EXPECT_NEAR(east.position_m().x, 1, 1e-6);
}

}  // namespace
}  // namespace indoorfuse::pdr
