#include "indoorfuse/trilateration/trilaterator.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <vector>

#include "indoorfuse/base/rng.hpp"
#include "test_support.hpp"

namespace indoorfuse::trilateration {
namespace {

using Obs = std::vector<RangeObservation>;
Span<const RangeObservation> span_of(const Obs& o) { return {o.data(), o.size()}; }

Obs exact_ranges(const std::vector<Vec2>& anchors, Vec2 p) {
  Obs obs;
  for (const Vec2& a : anchors) obs.push_back({a, (p - a).norm(), 0});
  return obs;
}

TEST(Trilaterate, SeedRoomExactRanges) {
  // FC-132 layout of the seed: two bottom corners and the top middle of a 3.5 x 4.6 m room.
  const std::vector<Vec2> anchors = {{0, 0}, {Real(3.5), 0}, {Real(1.75), Real(4.6)}};
  const Vec2 truth{Real(1.1), Real(2.9)};
  for (LinearReference ref : {LinearReference::kMean, LinearReference::kLastBeacon}) {
    TrilaterationConfig cfg;
    cfg.reference = ref;
    TrilaterationResult res;
    ASSERT_EQ(trilaterate(cfg, span_of(exact_ranges(anchors, truth)), &res), Status::kOk);
    EXPECT_NEAR(res.position_m.x, truth.x, test::tol(1e-4, 1e-10));
    EXPECT_NEAR(res.position_m.y, truth.y, test::tol(1e-4, 1e-10));
    EXPECT_LT(res.condition_number, 1e3);
    ASSERT_EQ(res.residuals_m.size(), 3u);
    for (Real r : res.residuals_m) EXPECT_NEAR(r, 0, test::tol(1e-4, 1e-10));
  }
}

TEST(Trilaterate, ExactRangesAnyOrderAnyN) {
  // Property: for random well-spread layouts of N = 3..32 beacons, random receiver positions and
  // random beacon orders, exact ranges give the true position (both references, with and
  // without Gauss-Newton).
  Rng rng(20241213);
  for (int trial = 0; trial < 300; ++trial) {
    const int n = 3 + trial % 30;
    std::vector<Vec2> anchors;
    // Beacons on a jittered circle of radius 5-15 m around a random site origin.
    const Vec2 centre{rng.uniform(-50, 50), rng.uniform(-50, 50)};
    const Real radius = rng.uniform(5, 15);
    for (int i = 0; i < n; ++i) {
      const Real angle =
          2 * kPi * static_cast<Real>(i) / static_cast<Real>(n) + rng.uniform(0, Real(0.3));
      anchors.push_back(centre + Vec2{std::cos(angle), std::sin(angle)} * radius);
    }
    const Vec2 truth = centre + Vec2{rng.uniform(-4, 4), rng.uniform(-4, 4)};
    Obs obs = exact_ranges(anchors, truth);
    for (std::size_t i = obs.size() - 1; i > 0; --i) {
      std::swap(obs[i], obs[rng.next_u32() % (i + 1)]);
    }
    for (bool gn : {false, true}) {
      for (LinearReference ref : {LinearReference::kMean, LinearReference::kLastBeacon}) {
        TrilaterationConfig cfg;
        cfg.reference = ref;
        cfg.gauss_newton = gn;
        TrilaterationResult res;
        ASSERT_EQ(trilaterate(cfg, span_of(obs), &res), Status::kOk)
            << "seed 20241213 trial " << trial << " n " << n << " cond " << res.condition_number;
        EXPECT_NEAR(res.position_m.x, truth.x, test::tol(2e-3, 1e-8)) << "trial " << trial;
        EXPECT_NEAR(res.position_m.y, truth.y, test::tol(2e-3, 1e-8)) << "trial " << trial;
      }
    }
  }
}

TEST(Trilaterate, CollinearAndCoincidentBeaconsAreIllConditioned) {
  TrilaterationConfig cfg;
  TrilaterationResult res;
  const Obs collinear = exact_ranges({{0, 0}, {1, 0}, {2, 0}, {5, 0}}, {1, 1});
  EXPECT_EQ(trilaterate(cfg, span_of(collinear), &res), Status::kIllConditioned);
  const Obs coincident = exact_ranges({{1, 1}, {1, 1}, {1, 1}}, {2, 2});
  EXPECT_EQ(trilaterate(cfg, span_of(coincident), &res), Status::kIllConditioned);
  // Nearly collinear: a 1 cm offset over 4 m puts cond(A^T A) far above 10^3.
  const Obs nearly = exact_ranges({{0, 0}, {2, Real(0.01)}, {4, 0}}, {1, 1});
  EXPECT_EQ(trilaterate(cfg, span_of(nearly), &res), Status::kIllConditioned);
  EXPECT_GT(res.condition_number, 1e3);
}

TEST(Trilaterate, PairwiseCircleTest) {
  TrilaterationConfig cfg;
  cfg.intersection_sigmas = 0;  // the seed's strict eq. 16
  cfg.residual_gate_z = 0;
  TrilaterationResult res;
  const std::vector<Vec2> anchors = {{0, 0}, {4, 0}, {2, 4}};
  // Circles too small to meet (seed eq. 16): 1 + 1 < 4.
  Obs apart = {{anchors[0], 1, 0}, {anchors[1], 1, 0}, {anchors[2], 3, 0}};
  EXPECT_EQ(trilaterate(cfg, span_of(apart), &res), Status::kNoIntersection);
  // One circle inside another: |9 - 1| > 4, which eq. 16 alone accepts.
  Obs nested = {{anchors[0], 9, 0}, {anchors[1], 1, 0}, {anchors[2], 6, 0}};
  EXPECT_EQ(check_pairwise_intersections(span_of(nested), 0), Status::kNoIntersection);
  EXPECT_EQ(trilaterate(cfg, span_of(nested), &res), Status::kNoIntersection);
  cfg.check_intersections = false;
  EXPECT_EQ(trilaterate(cfg, span_of(apart), &res), Status::kOk);
}

TEST(Trilaterate, GracefulChecksUseTheRangesNoise) {
  TrilaterationConfig strict;
  strict.intersection_sigmas = 0;
  strict.residual_gate_z = 0;
  const TrilaterationConfig graceful;  // defaults: 3-sigma pair slack, 99.9 % residual gate
  TrilaterationResult res;
  // The device at (2, 1.5), 2.5 m from each beacon; ranges with sigma 0.3 m that just miss
  // each other (1.9 + 1.9 < 4): the strict test refuses, the graceful one gives the fix.
  const std::vector<Vec2> a = {{0, 0}, {4, 0}, {2, 4}};
  Obs near = {{a[0], Real(1.9), Real(0.09)}, {a[1], Real(1.9), Real(0.09)}, {a[2], Real(2.6), Real(0.09)}};
  EXPECT_EQ(trilaterate(strict, span_of(near), &res), Status::kNoIntersection);
  ASSERT_EQ(trilaterate(graceful, span_of(near), &res), Status::kOk);
  EXPECT_NEAR(res.position_m.x, 2, 1e-3);
  EXPECT_NEAR(res.position_m.y, 1.5, 0.5);
  // The same miss with ranges claimed good to 1 cm is refused.
  for (RangeObservation& o : near) o.range_var_m2 = Real(1e-4);
  EXPECT_EQ(trilaterate(graceful, span_of(near), &res), Status::kNoIntersection);
  // Ranges that no point reconciles (17 m, 55 m, 0.2 m on a 40 x 35 m floor, sigma 1 m): with
  // the pair test off the linear solve lands far off; the residual gate refuses it, with the
  // rejected fix and its weighted residuals reported.
  const std::vector<Vec2> b = {{0, 0}, {40, 0}, {20, 35}};
  Obs wild = {{b[0], 17, 1}, {b[1], 55, 1}, {b[2], Real(0.2), 1}};
  TrilaterationConfig no_pairs = graceful;
  no_pairs.check_intersections = false;
  EXPECT_EQ(trilaterate(no_pairs, span_of(wild), &res), Status::kInconsistentRanges);
  EXPECT_GT(res.weighted_residual_sq, 100);
  no_pairs.residual_gate_z = 0;
  EXPECT_EQ(trilaterate(no_pairs, span_of(wild), &res), Status::kOk);  // the seed's behaviour
  EXPECT_NE(trilaterate(graceful, span_of(wild), &res), Status::kOk);
  // Exact ranges pass every check.
  EXPECT_EQ(trilaterate(graceful, span_of(exact_ranges(b, {12, 9})), &res), Status::kOk);
}

TEST(Trilaterate, OmegaBox) {
  TrilaterationConfig cfg;
  cfg.use_omega = true;
  cfg.omega_m = {6, 5};
  TrilaterationResult res;
  const std::vector<Vec2> anchors = {{0, 0}, {10, 0}, {5, 9}};
  EXPECT_EQ(trilaterate(cfg, span_of(exact_ranges(anchors, {3, 2})), &res), Status::kOk);
  EXPECT_EQ(trilaterate(cfg, span_of(exact_ranges(anchors, {7, 2})), &res), Status::kOutsideOmega);
  EXPECT_NEAR(res.position_m.x, 7, 1e-3);  // the rejected fix is still reported
  EXPECT_EQ(trilaterate(cfg, span_of(exact_ranges(anchors, {3, -5.5})), &res),
            Status::kOutsideOmega);
}

TEST(Trilaterate, RefusesBadInput) {
  TrilaterationConfig cfg;
  TrilaterationResult res;
  const std::vector<Vec2> anchors = {{0, 0}, {4, 0}, {2, 4}};
  Obs two = exact_ranges({{0, 0}, {4, 0}}, {1, 1});
  EXPECT_EQ(trilaterate(cfg, span_of(two), &res), Status::kTooFewBeacons);
  Obs nan = exact_ranges(anchors, {1, 1});
  nan[1].range_m = std::numeric_limits<Real>::quiet_NaN();
  EXPECT_EQ(trilaterate(cfg, span_of(nan), &res), Status::kNonFiniteInput);
  Obs inf = exact_ranges(anchors, {1, 1});
  inf[0].anchor_m.x = std::numeric_limits<Real>::infinity();
  EXPECT_EQ(trilaterate(cfg, span_of(inf), &res), Status::kNonFiniteInput);
  Obs negative = exact_ranges(anchors, {1, 1});
  negative[2].range_m = -1;
  EXPECT_EQ(trilaterate(cfg, span_of(negative), &res), Status::kInvalidArgument);
  Obs too_many(kMaxHeardBeacons + 1, RangeObservation{{0, 0}, 1, 0});
  for (std::size_t i = 0; i < too_many.size(); ++i) {
    too_many[i].anchor_m = {static_cast<Real>(i % 7), static_cast<Real>(i / 7)};
  }
  EXPECT_EQ(trilaterate(cfg, span_of(too_many), &res), Status::kCapacityExceeded);
  cfg.max_condition_number = 0;
  EXPECT_EQ(trilaterate(cfg, span_of(exact_ranges(anchors, {1, 1})), &res), Status::kInvalidConfig);
}

TEST(Trilaterate, CovarianceMatchesMonteCarlo) {
  // With small Gaussian range noise the spread of the estimates over many draws matches the
  // reported covariance (linear: propagated; Gauss-Newton: (J^T W J)^-1).
  const std::vector<Vec2> anchors = {{0, 0}, {8, 0}, {8, 6}, {0, 6}, {4, 9}};
  const Vec2 truth{3, 2};
  const Real sigma = Real(0.05);
  for (bool gn : {false, true}) {
    TrilaterationConfig cfg;
    cfg.gauss_newton = gn;
    cfg.check_intersections = false;  // truth lies almost on the (0,0)-(8,6) segment
    cfg.residual_gate_z = 0;          // the estimator's own statistics, ungated
    Rng rng(7);
    const int n = 4000;
    double sxx = 0, syy = 0, sxy = 0;
    Mat2 predicted{};
    for (int k = 0; k < n; ++k) {
      Obs obs = exact_ranges(anchors, truth);
      for (auto& o : obs) {
        o.range_m += rng.gaussian(0, sigma);
        o.range_var_m2 = sigma * sigma;
      }
      TrilaterationResult res;
      ASSERT_EQ(trilaterate(cfg, span_of(obs), &res), Status::kOk);
      const double dx = static_cast<double>(res.position_m.x - truth.x);
      const double dy = static_cast<double>(res.position_m.y - truth.y);
      sxx += dx * dx;
      syy += dy * dy;
      sxy += dx * dy;
      if (k == 0) predicted = res.covariance_m2;
    }
    EXPECT_NEAR(sxx / n, predicted.a, 0.12 * predicted.a) << (gn ? "gauss-newton" : "linear");
    EXPECT_NEAR(syy / n, predicted.d, 0.12 * predicted.d) << (gn ? "gauss-newton" : "linear");
    EXPECT_NEAR(sxy / n, predicted.b, 0.12 * std::sqrt(predicted.a * predicted.d));
  }
}

TEST(Trilaterate, GaussNewtonBeatsLinearUnderNoise) {
  // The weighted nonlinear solution of eq. 6-7 is the ML estimate for Gaussian range noise;
  // over many draws its mean error is lower than the linearised solution's.
  const std::vector<Vec2> anchors = {
      {0, 0}, {Real(3.5), 0}, {Real(1.75), Real(4.6)}, {0, Real(4.6)}};
  Rng rng(11);
  double err_linear = 0, err_gn = 0;
  for (int k = 0; k < 2000; ++k) {
    const Vec2 truth{rng.uniform(0, Real(3.5)), rng.uniform(0, Real(4.6))};
    Obs obs = exact_ranges(anchors, truth);
    for (auto& o : obs) {
      const Real s = Real(0.1) + Real(0.15) * o.range_m;
      o.range_m = std::max(Real(0), o.range_m + rng.gaussian(0, s));
      o.range_var_m2 = s * s;
    }
    TrilaterationConfig lin;
    lin.check_intersections = false;
    lin.residual_gate_z = 0;  // compares the estimators on every draw
    TrilaterationConfig gn = lin;
    gn.gauss_newton = true;
    TrilaterationResult a, b;
    ASSERT_EQ(trilaterate(lin, span_of(obs), &a), Status::kOk);
    ASSERT_EQ(trilaterate(gn, span_of(obs), &b), Status::kOk);
    err_linear += static_cast<double>((a.position_m - truth).norm());
    err_gn += static_cast<double>((b.position_m - truth).norm());
  }
  EXPECT_LT(err_gn, err_linear * 0.95);
}

TEST(Omega, FloorOfTheLargestUpperQuartile) {
  // Two experiments; upper quartiles (type 7) of x: 3.25 and 6.5, of y: 4.75 and 2.0.
  const std::vector<Vec2> e1 = {{1, 1}, {2, 5}, {3, 4}, {4, 2}};  // x p75 = 3.25, y p75 = 4.25
  const std::vector<Vec2> e2 = {{5, 1}, {6, 2}, {7, 2}, {8, 0}};  // x p75 = 7.25, y p75 = 2
  std::vector<Real> scratch(4);
  OmegaEstimator est;
  Vec2 omega;
  EXPECT_EQ(est.omega(&omega), Status::kNoData);
  for (const auto* e : {&e1, &e2}) {
    Vec2 p75;
    ASSERT_EQ(upper_quartiles(Span<const Vec2>(e->data(), e->size()),
                              Span<Real>(scratch.data(), scratch.size()), &p75),
              Status::kOk);
    ASSERT_EQ(est.add_experiment(p75), Status::kOk);
  }
  ASSERT_EQ(est.omega(&omega), Status::kOk);
  EXPECT_EQ(omega.x, 7);  // floor(7.25)
  EXPECT_EQ(omega.y, 4);  // floor(4.25)
}

}  // namespace
}  // namespace indoorfuse::trilateration
