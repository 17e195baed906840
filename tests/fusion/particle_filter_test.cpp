#include "indoorfuse/fusion/particle_filter.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <vector>

#include "test_support.hpp"

namespace indoorfuse::fusion {
namespace {

constexpr std::size_t kN = 2000;

struct Fixture {
  std::unique_ptr<ParticleStorage<kN>> storage = std::make_unique<ParticleStorage<kN>>();
};

double weight_sum(const ParticleFilter& pf) {
  double s = 0;
  for (std::size_t i = 0; i < pf.size(); ++i) s += static_cast<double>(pf.weight(i));
  return s;
}

/// kN particles with no per-step heading, length or position noise.
ParticleFilterConfig noiseless_config() {
  ParticleFilterConfig cfg;
  cfg.particles = kN;
  cfg.step_length_sigma_m = 0;
  cfg.heading_sigma_rad = 0;
  cfg.position_sigma_m = 0;
  return cfg;
}

TEST(ParticleFilter, ZeroNoiseFollowsTheSteps) {
  Fixture f;
  const ParticleFilterConfig cfg = noiseless_config();
  ParticleFilter pf(cfg, f.storage->buffers());
  ASSERT_EQ(pf.reset({1, 2}, 0), Status::kOk);
  Vec2 truth{1, 2};
  for (int k = 0; k < 40; ++k) {
    const Real heading = Real(0.3) * static_cast<Real>(k);
    ASSERT_EQ(pf.predict_step(Real(0.7), heading), Status::kOk);
    truth += Vec2{std::cos(heading), std::sin(heading)} * Real(0.7);
    ASSERT_EQ(pf.update_fix(truth, 1), Status::kOk);
  }
  EXPECT_NEAR((pf.estimate().mean_m - truth).norm(), 0, test::tol(2e-3, 1e-9));
  EXPECT_NEAR(pf.estimate().covariance_m2.a, 0, 1e-6);
}

TEST(ParticleFilter, EveryParticleTurnsByItsOwnBiasWhateverTheCloud) {
  // Zero heading and length noise, no walk: each particle must move by exactly 0.7 m along
  // heading + its own bias, for a bias cloud far wider than the small-angle polynomial's range
  // (sd 1.5 rad, the reference heading wandering with the cloud's mean) and for one shifted
  // by 0.8 rad after the reset (the reference is stale for one step).
  for (const Real shift : {Real(0), Real(0.8)}) {
    Fixture f;
    ParticleFilterConfig cfg = noiseless_config();
    cfg.estimate_heading_bias = true;
    cfg.heading_bias_init_sigma_rad = Real(1.5);
    cfg.heading_bias_walk_rad = 0;
    ParticleFilter pf(cfg, f.storage->buffers());
    ASSERT_EQ(pf.reset({1, 2}, 0), Status::kOk);
    const ParticleBuffers& b = pf.buffers();
    for (std::size_t i = 0; i < kN; ++i) b.heading_bias_rad[i] += shift;
    std::vector<double> x0(kN), y0(kN);
    for (int k = 0; k < 30; ++k) {
      for (std::size_t i = 0; i < kN; ++i) {
        x0[i] = static_cast<double>(b.x_m[i]);
        y0[i] = static_cast<double>(b.y_m[i]);
      }
      const Real heading = Real(0.25) * static_cast<Real>(k) - shift;
      ASSERT_EQ(pf.predict_step(Real(0.7), heading), Status::kOk);
      double worst = 0;
      for (std::size_t i = 0; i < kN; ++i) {
        const double a = static_cast<double>(heading) + static_cast<double>(b.heading_bias_rad[i]);
        worst = std::max(worst, std::hypot(static_cast<double>(b.x_m[i]) - x0[i] - 0.7 * std::cos(a),
                                           static_cast<double>(b.y_m[i]) - y0[i] - 0.7 * std::sin(a)));
      }
      // The small-angle polynomial's 6.5e-5 rad at |d| = 0.6 on 0.7 m (4.5e-5 m), plus the
      // float round-off of positions some 20 m from the origin.
      ASSERT_LT(worst, test::tol(6e-5, 5e-5)) << "shift " << shift << " step " << k;
    }
  }
}

TEST(ParticleFilter, TheEstimateMatchesATwoPassMomentInDouble) {
  // estimate() takes the weighted moments in one pass about the first particle; against the
  // textbook two-pass mean and covariance in double, for a cloud 1 km from the origin with a
  // few centimetres of spread, weighted by a fix, and again with the first particle 30 m out.
  for (const bool outlier : {false, true}) {
    Fixture f;
    ParticleFilterConfig cfg;
    cfg.particles = kN;
    cfg.resample = ResamplePolicy::kEssBelow;
    cfg.ess_threshold = Real(1e-4);  // never, here: the weights stay as the fix made them
    ParticleFilter pf(cfg, f.storage->buffers());
    ASSERT_EQ(pf.reset({1000, -500}, Real(0.05)), Status::kOk);
    if (outlier) {
      pf.buffers().x_m[0] += 30;
      pf.buffers().y_m[0] -= 20;
    }
    ASSERT_EQ(pf.update_fix({Real(1000.01), Real(-500.02)}, Real(0.03)), Status::kOk);
    double sw = 0, mx = 0, my = 0;
    for (std::size_t i = 0; i < kN; ++i) {
      const double w = static_cast<double>(pf.weight(i));
      sw += w;
      mx += w * static_cast<double>(pf.buffers().x_m[i]);
      my += w * static_cast<double>(pf.buffers().y_m[i]);
    }
    mx /= sw;
    my /= sw;
    double cxx = 0, cxy = 0, cyy = 0;
    for (std::size_t i = 0; i < kN; ++i) {
      const double w = static_cast<double>(pf.weight(i)) / sw;
      const double dx = static_cast<double>(pf.buffers().x_m[i]) - mx, dy = static_cast<double>(pf.buffers().y_m[i]) - my;
      cxx += w * dx * dx;
      cxy += w * dx * dy;
      cyy += w * dy * dy;
    }
    const ParticleEstimate e = pf.estimate();
    EXPECT_NEAR(static_cast<double>(e.mean_m.x), mx, 1e-4) << outlier;  // a float ulp at 1 km is 6e-5
    EXPECT_NEAR(static_cast<double>(e.mean_m.y), my, 1e-4) << outlier;
    EXPECT_NEAR(static_cast<double>(e.covariance_m2.a), cxx, 0.01 * cxx) << outlier;
    EXPECT_NEAR(static_cast<double>(e.covariance_m2.d), cyy, 0.01 * cyy) << outlier;
    EXPECT_NEAR(static_cast<double>(e.covariance_m2.b), cxy, 0.01 * std::sqrt(cxx * cyy)) << outlier;
  }
}

/// The prediction as the filter computed it before its SIMD lanes: one serial xoshiro128+
/// stream, two nibble-sum variates per draw, libm's rotation. The reference for the lanes.
struct SerialPrediction {
  std::vector<double> x, y, bias, scale;
  Rng rng;
  SerialPrediction(std::size_t n, std::uint64_t seed) : x(n, 1.0), y(n, 1.0), bias(n), scale(n, 1.0), rng(seed) {}
  void pair(double* a, double* b) {
    const std::uint32_t u = rng.next_u32();
    const std::uint32_t pairs = (u & 0x0F0F0F0Fu) + ((u >> 4) & 0x0F0F0F0Fu);
    const std::uint32_t quads = (pairs & 0x00FF00FFu) + ((pairs >> 8) & 0x00FF00FFu);
    *a = (static_cast<double>(quads & 0xFFFFu) - 30) / 9.21954445729288731;
    *b = (static_cast<double>(quads >> 16) - 30) / 9.21954445729288731;
  }
  void step(double length, double heading, const ParticleFilterConfig& c) {
    for (std::size_t i = 0; i < x.size(); ++i) {
      double nh, nl, wb, ws, ex, ey;
      pair(&nh, &nl);
      pair(&wb, &ws);
      pair(&ex, &ey);
      bias[i] += wb * static_cast<double>(c.heading_bias_walk_rad);
      scale[i] += ws * static_cast<double>(c.step_scale_walk);
      const double h = heading + bias[i] + nh * static_cast<double>(c.heading_sigma_rad);
      const double l = length * scale[i] + nl * static_cast<double>(c.step_length_sigma_m);
      x[i] += l * std::cos(h) + ex * static_cast<double>(c.position_sigma_m);
      y[i] += l * std::sin(h) + ey * static_cast<double>(c.position_sigma_m);
    }
  }
};

struct CloudMoments {
  double mean[4] = {0, 0, 0, 0}, sd[4] = {0, 0, 0, 0};
};

CloudMoments moments_of(const std::vector<const std::vector<double>*>& columns) {
  CloudMoments m;
  for (std::size_t k = 0; k < 4; ++k) {
    const std::vector<double>& v = *columns[k];
    double s = 0, s2 = 0;
    for (double e : v) s += e;
    m.mean[k] = s / static_cast<double>(v.size());
    for (double e : v) s2 += (e - m.mean[k]) * (e - m.mean[k]);
    m.sd[k] = std::sqrt(s2 / static_cast<double>(v.size()));
  }
  return m;
}

TEST(ParticleFilter, TheLanePredictionHasTheSerialPredictionsStatistics) {
  // best's prediction (heading-bias and step-scale states, diffusion) for 300 steps of a
  // curving walk, no updates: the cloud's mean and spread of x, y, bias and scale match the
  // serial reference within 5 standard errors (a mean's is sd / sqrt(N), a spread's about
  // sd / sqrt(2N)), each started from the same initial states. Not bit equality: the lanes
  // draw from other streams.
  constexpr std::size_t n = 2000;
  ParticleFilterConfig cfg;
  cfg.particles = n;
  cfg.estimate_heading_bias = true;
  cfg.estimate_step_scale = true;
  cfg.position_sigma_m = Real(0.05);
  cfg.heading_bias_walk_rad = Real(0.01);
  cfg.step_scale_walk = Real(0.005);
  Fixture f;
  ParticleFilter pf(cfg, f.storage->buffers());
  ASSERT_EQ(pf.reset({1, 1}, 0), Status::kOk);
  SerialPrediction ref(n, 77);
  for (std::size_t i = 0; i < n; ++i) {
    ref.bias[i] = static_cast<double>(pf.buffers().heading_bias_rad[i]);
    ref.scale[i] = static_cast<double>(pf.buffers().step_scale[i]);
  }
  for (int k = 0; k < 300; ++k) {
    const double heading = 0.02 * k;
    ASSERT_EQ(pf.predict_step(Real(0.7), static_cast<Real>(heading)), Status::kOk);
    ref.step(0.7, heading, cfg);
  }
  std::vector<double> x(n), y(n), b(n), s(n);
  for (std::size_t i = 0; i < n; ++i) {
    x[i] = static_cast<double>(pf.buffers().x_m[i]);
    y[i] = static_cast<double>(pf.buffers().y_m[i]);
    b[i] = static_cast<double>(pf.buffers().heading_bias_rad[i]);
    s[i] = static_cast<double>(pf.buffers().step_scale[i]);
  }
  const CloudMoments lanes = moments_of({&x, &y, &b, &s});
  const CloudMoments serial = moments_of({&ref.x, &ref.y, &ref.bias, &ref.scale});
  const char* names[4] = {"x", "y", "bias", "scale"};
  for (std::size_t k = 0; k < 4; ++k) {
    const double sd = serial.sd[k];
    ASSERT_GT(sd, 0) << names[k];
    EXPECT_NEAR(lanes.mean[k], serial.mean[k], 5 * sd * std::sqrt(2.0 / n)) << names[k];
    EXPECT_NEAR(lanes.sd[k], sd, 5 * sd / std::sqrt(n)) << names[k];
  }
}

double bias_sd(const ParticleFilter& pf) {
  double m = 0, m2 = 0;
  for (std::size_t i = 0; i < pf.size(); ++i) {
    const double b = static_cast<double>(pf.buffers().heading_bias_rad[i]);
    m += b;
    m2 += b * b;
  }
  m /= static_cast<double>(pf.size());
  return std::sqrt(m2 / static_cast<double>(pf.size()) - m * m);
}

TEST(ParticleFilter, TheHeadingBiasWalksWithTheTurnsNotTheStraightSteps) {
  // No per-step walk, 0.2 rad of bias walk per radian turned: 100 straight steps leave the
  // bias spread as the reset drew it; four right-angle turns
  // add 0.2 * pi / 2 each in quadrature, sd sqrt(0.1^2 + 4 (0.2 pi / 2)^2) = 0.637 rad. The
  // headings are given on both sides of the +-pi seam: the turn is the wrapped difference.
  constexpr double kPiD = 3.14159265358979323846;
  ParticleFilterConfig cfg = noiseless_config();
  cfg.estimate_heading_bias = true;
  cfg.heading_bias_init_sigma_rad = Real(0.1);
  cfg.heading_bias_walk_rad = 0;
  cfg.heading_bias_turn_walk = Real(0.2);
  Fixture f;
  ParticleFilter pf(cfg, f.storage->buffers());
  ASSERT_EQ(pf.reset({0, 0}, 0), Status::kOk);
  const double start = bias_sd(pf);
  EXPECT_NEAR(start, 0.1, 0.01);
  for (int k = 0; k < 100; ++k) ASSERT_EQ(pf.predict_step(Real(0.7), Real(3.1)), Status::kOk);
  EXPECT_NEAR(bias_sd(pf), start, 1e-6);
  const double headings[4] = {3.1 + kPiD / 2 - 2 * kPiD, 3.1 - 2 * kPiD, 3.1 - kPiD / 2, 3.1};
  for (double h : headings) ASSERT_EQ(pf.predict_step(Real(0.7), static_cast<Real>(h)), Status::kOk);
  const double turned = 0.2 * kPiD / 2;
  const double expected = std::sqrt(start * start + 4 * turned * turned);
  EXPECT_NEAR(bias_sd(pf), expected, 5 * expected / std::sqrt(2.0 * kN));
  // A reset forgets the last heading: the first step after it adds no turn.
  ASSERT_EQ(pf.reset({0, 0}, 0), Status::kOk);
  const double again = bias_sd(pf);
  ASSERT_EQ(pf.predict_step(Real(0.7), Real(0)), Status::kOk);
  EXPECT_NEAR(bias_sd(pf), again, 1e-6);
}

TEST(ParticleFilter, WeightsSumToOneAfterEveryUpdate) {
  Fixture f;
  ParticleFilterConfig cfg;
  cfg.particles = kN;
  cfg.resample = ResamplePolicy::kEssBelow;
  ParticleFilter pf(cfg, f.storage->buffers());
  ASSERT_EQ(pf.reset({0, 0}, 3), Status::kOk);
  Rng rng(4);
  const BeaconRssi beacons[2] = {{{0, 0}, -65, {-59, 2, 4}}, {{5, 0}, -70, {-59, 2, 4}}};
  for (int k = 0; k < 200; ++k) {
    ASSERT_EQ(pf.predict_step(Real(0.7), rng.uniform(0, 6)), Status::kOk);
    if (k % 2) {
      ASSERT_EQ(pf.update_fix({rng.gaussian(0, 2), rng.gaussian(0, 2)}, 2), Status::kOk);
    } else {
      ASSERT_EQ(pf.update_rssi(Span<const BeaconRssi>(beacons, 2)), Status::kOk);
    }
    ASSERT_NEAR(weight_sum(pf), 1.0, test::tol(1e-4, 1e-9)) << "update " << k;
  }
  EXPECT_GT(pf.diagnostics().resamples, 0u);
  EXPECT_LT(pf.diagnostics().resamples, 200u);  // ESS policy: not after every update
}

TEST(ParticleFilter, SystematicResamplingCountsAreFloorOrCeilOfNw) {
  // Particles at distinct x; a fix update gives them known weights; after resampling each
  // particle has floor(N w) or ceil(N w) copies (the systematic resampler's guarantee).
  Fixture f;
  ParticleFilterConfig cfg;
  cfg.particles = kN;
  cfg.resample = ResamplePolicy::kEveryUpdate;
  ParticleFilter pf(cfg, f.storage->buffers());
  ASSERT_EQ(pf.reset({0, 0}, 0), Status::kOk);
  ParticleBuffers b = pf.buffers();
  for (std::size_t i = 0; i < kN; ++i) {
    b.x_m[i] = static_cast<Real>(i) * Real(0.001);
    b.y_m[i] = 0;
  }
  const Real sigma = Real(0.3);
  std::vector<double> expected(kN);
  double z = 0;
  for (std::size_t i = 0; i < kN; ++i) {
    const double dx = static_cast<double>(b.x_m[i]) - 1.0;
    expected[i] = std::exp(-0.5 * dx * dx / (static_cast<double>(sigma) * static_cast<double>(sigma)));
    z += expected[i];
  }
  ASSERT_EQ(pf.update_fix({1, 0}, sigma), Status::kOk);
  std::map<Real, int> copies;
  for (std::size_t i = 0; i < kN; ++i) ++copies[b.x_m[i]];
  int total = 0;
  for (std::size_t i = 0; i < kN; ++i) {
    const double nw = kN * expected[i] / z;
    const auto it = copies.find(static_cast<Real>(i) * Real(0.001));
    const int c = it == copies.end() ? 0 : it->second;
    total += c;
    EXPECT_LE(std::fabs(c - nw), 1.0 + 1e-3) << "particle " << i;
  }
  EXPECT_EQ(total, static_cast<int>(kN));
}

TEST(ParticleFilter, TheResamplerWithScratchPutsEveryCopyWhereTheSearchingOnePuts) {
  // Two filters on the same seed, one given the resampler's index scratch and one not, through
  // updates of every sharpness (a fix sd from 5 m down to 2 cm: counts from all ones to a few
  // particles taking hundreds of copies) with heading-bias and step-scale states: every
  // particle's state is the same bit for bit after each resampling, and the scratch is all
  // zeros again after each one (the invariant the pairing relies on).
  Fixture with, without;
  ParticleFilterConfig cfg;
  cfg.particles = kN;
  cfg.resample = ResamplePolicy::kEveryUpdate;
  cfg.estimate_heading_bias = true;
  cfg.estimate_step_scale = true;
  ParticleBuffers plain = without.storage->buffers();
  plain.resample_scratch = nullptr;
  ParticleBuffers scratch = with.storage->buffers();
  ASSERT_NE(scratch.resample_scratch, nullptr) << "a host's storage carries the scratch";
  for (std::size_t i = 0; i < kN; ++i) scratch.resample_scratch[i] = 0xdeadbeefu;  // the filter clears it
  ParticleFilter a(cfg, scratch);
  ParticleFilter b(cfg, plain);
  ASSERT_EQ(a.reset({0, 0}, 3), Status::kOk);
  ASSERT_EQ(b.reset({0, 0}, 3), Status::kOk);
  Rng noise(5);
  const Real sigmas[] = {Real(5), Real(1), Real(0.3), Real(0.05), Real(0.02)};
  for (int k = 0; k < 50; ++k) {
    const Real heading = Real(0.2) * static_cast<Real>(k);
    ASSERT_EQ(a.predict_step(Real(0.7), heading), Status::kOk);
    ASSERT_EQ(b.predict_step(Real(0.7), heading), Status::kOk);
    const Vec2 fix = a.estimate().mean_m + Vec2{noise.gaussian(0, 1), noise.gaussian(0, 1)};
    const Real sigma = sigmas[k % 5];
    ASSERT_EQ(a.update_fix(fix, sigma), Status::kOk);
    ASSERT_EQ(b.update_fix(fix, sigma), Status::kOk);
    for (std::size_t i = 0; i < kN; ++i) {
      ASSERT_EQ(scratch.x_m[i], plain.x_m[i]) << "step " << k << ", particle " << i;
      ASSERT_EQ(scratch.y_m[i], plain.y_m[i]) << "step " << k << ", particle " << i;
      ASSERT_EQ(scratch.heading_bias_rad[i], plain.heading_bias_rad[i]) << "step " << k << ", particle " << i;
      ASSERT_EQ(scratch.step_scale[i], plain.step_scale[i]) << "step " << k << ", particle " << i;
      ASSERT_EQ(scratch.resample_scratch[i], 0u) << "step " << k << ", index " << i;
    }
  }
  EXPECT_EQ(a.diagnostics().resamples, b.diagnostics().resamples);
  EXPECT_GE(a.diagnostics().resamples, 40u);
}

TEST(ParticleFilter, ResamplingPreservesTheWeightedMeanInExpectation) {
  // Statistical test, seeds 1000..1399: for each weighted cloud, the mean after one systematic
  // resampling minus the weighted mean before has expectation zero; the average over 400 clouds
  // lies within 4 standard errors of zero.
  Fixture f;
  const int trials = 400;
  double sum = 0, sum_sq = 0;
  for (int t = 0; t < trials; ++t) {
    ParticleFilterConfig cfg;
    cfg.particles = 500;
    cfg.seed = 1000 + static_cast<std::uint64_t>(t);
    cfg.resample = ResamplePolicy::kEssBelow;
    cfg.ess_threshold = Real(1e-6);  // never automatically
    ParticleFilter pf(cfg, f.storage->buffers());
    ASSERT_EQ(pf.reset({0, 0}, 2), Status::kOk);
    ASSERT_EQ(pf.update_fix({Real(0.8), 0}, Real(0.7)), Status::kOk);
    const double before = static_cast<double>(pf.estimate().mean_m.x);
    ASSERT_EQ(pf.resample_now(), Status::kOk);
    const double d = static_cast<double>(pf.estimate().mean_m.x) - before;
    sum += d;
    sum_sq += d * d;
  }
  const double mean = sum / trials;
  const double se = std::sqrt((sum_sq / trials - mean * mean) / trials);
  EXPECT_LT(std::fabs(mean), 4 * se + 1e-5) << "mean shift " << mean << " se " << se;
  EXPECT_GT(se, 0);
}

TEST(ParticleFilter, TightLikelihoodPeaksAtTheTruePosition) {
  Fixture f;
  ParticleFilterConfig cfg;
  cfg.particles = 41 * 41;
  cfg.resample = ResamplePolicy::kEssBelow;
  cfg.ess_threshold = Real(1e-6);
  ParticleFilter pf(cfg, f.storage->buffers());
  ASSERT_EQ(pf.reset({0, 0}, 0), Status::kOk);
  ParticleBuffers b = pf.buffers();
  for (int i = 0; i < 41; ++i) {
    for (int j = 0; j < 41; ++j) {
      b.x_m[i * 41 + j] = Real(0.1) * static_cast<Real>(i);
      b.y_m[i * 41 + j] = Real(0.1) * static_cast<Real>(j);
    }
  }
  const Vec2 truth{Real(1.3), Real(2.7)};
  const ranging::PathLossModel model{-59, Real(1.8), 4};
  const Vec2 anchors[3] = {{0, 0}, {4, 0}, {2, 4}};
  BeaconRssi beacons[3];
  for (int k = 0; k < 3; ++k) beacons[k] = {anchors[k], model.rssi_at_dbm((truth - anchors[k]).norm()), model};
  ASSERT_EQ(pf.update_rssi(Span<const BeaconRssi>(beacons, 3)), Status::kOk);
  std::size_t best = 0;
  for (std::size_t i = 1; i < pf.size(); ++i) {
    if (pf.weight(i) > pf.weight(best)) best = i;
  }
  EXPECT_NEAR(b.x_m[best], truth.x, 0.051);
  EXPECT_NEAR(b.y_m[best], truth.y, 0.051);
  // With one or two beacons it still weighs positions (no trilateration needed).
  ASSERT_EQ(pf.update_rssi(Span<const BeaconRssi>(beacons, 1)), Status::kOk);
}

TEST(ParticleFilter, HeightDifferenceMakesTheDistanceSlant) {
  // A receiver 2 m above the tag: the RSSI it measured 1.5 m away horizontally is that of a
  // 2.5 m slant distance, and the particle there must score it as an exact match.
  Fixture f;
  ParticleFilterConfig cfg;
  cfg.particles = 2;
  cfg.ess_threshold = Real(1e-6);
  ParticleFilter pf(cfg, f.storage->buffers());
  ASSERT_EQ(pf.reset({0, 0}, 0), Status::kOk);
  ParticleBuffers b = pf.buffers();
  b.x_m[0] = Real(1.5);  // slant 2.5 m
  b.x_m[1] = Real(2.5);  // slant 3.2 m
  b.y_m[0] = b.y_m[1] = 0;
  const ranging::PathLossModel model{-59, 2, 4};
  BeaconRssi beacon{{0, 0}, model.rssi_at_dbm(Real(2.5)), model, Real(2)};
  ASSERT_EQ(pf.update_rssi(Span<const BeaconRssi>(&beacon, 1)), Status::kOk);
  EXPECT_GT(pf.weight(0), pf.weight(1));
  EXPECT_NEAR(pf.diagnostics().last_max_log_likelihood, 0, 1e-3);
  beacon.height_difference_m = std::numeric_limits<Real>::quiet_NaN();
  EXPECT_EQ(pf.update_rssi(Span<const BeaconRssi>(&beacon, 1)), Status::kNonFiniteInput);
}

TEST(ParticleFilter, RandomWalkSpreadsWithTheGivenSigma) {
  Fixture f;
  ParticleFilterConfig cfg;
  cfg.particles = kN;
  ParticleFilter pf(cfg, f.storage->buffers());
  ASSERT_EQ(pf.reset({3, 4}, 0), Status::kOk);
  for (int k = 0; k < 4; ++k) ASSERT_EQ(pf.predict_random_walk(Real(0.5)), Status::kOk);  // sigma 1 m total
  const ParticleEstimate e = pf.estimate();
  EXPECT_NEAR(e.mean_m.x, 3, 0.1);
  EXPECT_NEAR(e.mean_m.y, 4, 0.1);
  EXPECT_NEAR(e.covariance_m2.a, 1, 0.1);
  EXPECT_NEAR(e.covariance_m2.d, 1, 0.1);
  EXPECT_NEAR(e.covariance_m2.b, 0, 0.1);
  EXPECT_EQ(pf.predict_random_walk(-1), Status::kInvalidArgument);
  EXPECT_EQ(pf.predict_random_walk(std::numeric_limits<Real>::infinity()), Status::kNonFiniteInput);
  EXPECT_NEAR(pf.estimate().mean_m.x, e.mean_m.x, 1e-6);
}

TEST(ParticleFilter, DegeneracyRecoveryAndBounds) {
  Fixture f;
  ParticleFilterConfig cfg;
  cfg.particles = kN;
  cfg.use_bounds = true;
  cfg.bounds_min_m = {0, 0};
  cfg.bounds_max_m = {10, 10};
  ParticleFilter pf(cfg, f.storage->buffers());
  ASSERT_EQ(pf.reset({5, 5}, 1), Status::kOk);
  ASSERT_EQ(pf.update_fix({9, 9}, Real(0.05)), Status::kOk);  // 5+ m away at 5 cm sigma
  EXPECT_EQ(pf.diagnostics().degeneracy_recoveries, 1u);
  EXPECT_NEAR((pf.estimate().mean_m - Vec2{9, 9}).norm(), 0, 0.2);
  // Walking out of the room: particles beyond x = 10 get zero weight.
  ASSERT_EQ(pf.predict_step(Real(1.5), 0), Status::kOk);
  const ParticleBuffers& b = pf.buffers();
  for (std::size_t i = 0; i < pf.size(); ++i) {
    if (b.x_m[i] > 10) EXPECT_EQ(pf.weight(i), 0) << i;
  }
  EXPECT_LE(pf.estimate().mean_m.x, 10);
}

TEST(ParticleFilter, LeaversLoseTheirShareAndTheRestKeepTheirProportions) {
  // A uniform cloud stepping across the site's east edge: the leavers weigh 0, the others
  // 1 / (particles left) each, normalised exactly. Then a weighted cloud: a second step loses
  // the new leavers' share only (the rest keep their weights, so the sum falls below 1 but
  // stays at or above 1/2), and the next update normalises again.
  Fixture f;
  ParticleFilterConfig cfg = noiseless_config();
  cfg.use_bounds = true;
  cfg.bounds_min_m = {0, 0};
  cfg.bounds_max_m = {10, 10};
  cfg.ess_threshold = Real(1e-4);  // no resampling: the weights stay comparable
  ParticleFilter pf(cfg, f.storage->buffers());
  ASSERT_EQ(pf.reset({Real(9.5), 5}, 1), Status::kOk);
  ASSERT_EQ(pf.predict_step(Real(0.2), 0), Status::kOk);
  const ParticleBuffers& b = pf.buffers();
  std::size_t inside = 0;
  for (std::size_t i = 0; i < pf.size(); ++i) inside += b.x_m[i] <= 10 ? 1 : 0;
  ASSERT_GT(inside, kN / 2);
  ASSERT_LT(inside, kN);
  for (std::size_t i = 0; i < pf.size(); ++i) {
    const double want = b.x_m[i] <= 10 ? 1.0 / static_cast<double>(inside) : 0.0;
    ASSERT_NEAR(static_cast<double>(pf.weight(i)), want, 1e-6 * want + 1e-12) << i;
  }
  EXPECT_NEAR(weight_sum(pf), 1, 1e-4);
  // Weights that differ, then a step that takes a few more out.
  ASSERT_EQ(pf.update_fix({9, 5}, Real(1)), Status::kOk);
  EXPECT_NEAR(weight_sum(pf), 1, 1e-4);
  std::vector<double> before(pf.size());
  for (std::size_t i = 0; i < pf.size(); ++i) before[i] = static_cast<double>(pf.weight(i));
  ASSERT_EQ(pf.predict_step(Real(0.1), 0), Status::kOk);
  double kept = 0;
  for (std::size_t i = 0; i < pf.size(); ++i) {
    if (b.x_m[i] > 10) {
      ASSERT_EQ(pf.weight(i), 0) << i;
    } else {
      ASSERT_NEAR(static_cast<double>(pf.weight(i)), before[i], 1e-6 * before[i] + 1e-12) << i;
      kept += before[i];
    }
  }
  ASSERT_LT(kept, 0.999);
  EXPECT_GE(weight_sum(pf), 0.5);
  EXPECT_NEAR(weight_sum(pf), kept, 1e-4);
  EXPECT_LE(pf.estimate().mean_m.x, 10);
  ASSERT_EQ(pf.update_fix({9, 5}, Real(1)), Status::kOk);
  EXPECT_NEAR(weight_sum(pf), 1, 1e-4);
}

TEST(ParticleFilter, RefusesBadInputAndLeavesTheCloud) {
  Fixture f;
  ParticleFilterConfig cfg;
  cfg.particles = 100;
  ParticleFilter pf(cfg, f.storage->buffers());
  ASSERT_EQ(pf.reset({1, 1}, 1), Status::kOk);
  const Vec2 before = pf.estimate().mean_m;
  EXPECT_EQ(pf.predict_step(std::numeric_limits<Real>::quiet_NaN(), 0), Status::kNonFiniteInput);
  EXPECT_EQ(pf.predict_step(-1, 0), Status::kInvalidArgument);
  EXPECT_EQ(pf.update_fix({std::numeric_limits<Real>::infinity(), 0}, 1), Status::kNonFiniteInput);
  EXPECT_EQ(pf.update_fix({0, 0}, 0), Status::kInvalidArgument);
  EXPECT_EQ(pf.update_rssi(Span<const BeaconRssi>()), Status::kTooFewBeacons);
  EXPECT_EQ(pf.estimate().mean_m.x, before.x);
  ParticleFilterConfig too_many;
  too_many.particles = kN + 1;
  ParticleFilter bad(too_many, f.storage->buffers());
  EXPECT_EQ(bad.reset({0, 0}), Status::kInvalidConfig);
}

}  // namespace
}  // namespace indoorfuse::fusion
