#include "indoorfuse/fusion/kalman_filter.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "indoorfuse/base/rng.hpp"
#include "test_support.hpp"

namespace indoorfuse::fusion {
namespace {

TEST(KalmanFilter, HandComputedTwoSteps) {
  // Seed tuning: Q = 0.01 I, R = 200 I, P0 = 0.01 I at (0, 0) (eq. 45).
  KalmanFilter kf;
  kf.reset({0, 0});
  // Step 1: u = (0.7, 0): x = (0.7, 0), P = 0.02 I.
  ASSERT_EQ(kf.predict({Real(0.7), 0}), Status::kOk);
  EXPECT_NEAR(kf.state_m().x, 0.7, 1e-6);
  EXPECT_NEAR(kf.covariance_m2().a, 0.02, 1e-7);
  // Fix z = (2, 1): K = 0.02 / 200.02 = 9.99900e-5 per axis.
  ASSERT_EQ(kf.update({2, 1}), Status::kOk);
  const double k1 = 0.02 / 200.02;
  EXPECT_NEAR(kf.state_m().x, 0.7 + k1 * 1.3, 1e-6);
  EXPECT_NEAR(kf.state_m().y, k1 * 1.0, 1e-7);
  const double p1 = (1 - k1) * (1 - k1) * 0.02 + k1 * k1 * 200;  // Joseph = (1 - k) P here
  EXPECT_NEAR(kf.covariance_m2().a, p1, 1e-8);
  EXPECT_NEAR(p1, (1 - k1) * 0.02, 1e-12);
  // Step 2: u = (0, 0.7), then z = (1, 2).
  ASSERT_EQ(kf.predict({0, Real(0.7)}), Status::kOk);
  const double p2 = p1 + 0.01;
  const double k2 = p2 / (p2 + 200);
  const double x_before = 0.7 + k1 * 1.3, y_before = k1 + 0.7;
  ASSERT_EQ(kf.update({1, 2}), Status::kOk);
  EXPECT_NEAR(kf.state_m().x, x_before + k2 * (1 - x_before), 1e-6);
  EXPECT_NEAR(kf.state_m().y, y_before + k2 * (2 - y_before), 1e-6);
  EXPECT_NEAR(kf.covariance_m2().d, (1 - k2) * p2, 1e-8);
  EXPECT_EQ(kf.covariance_m2().b, kf.covariance_m2().c);
}

TEST(KalmanFilter, ZeroNoiseReturnsTheTruth) {
  KalmanConfig cfg;
  cfg.process_noise_m2 = Mat2{};
  KalmanFilter kf(cfg);
  kf.reset({1, 1});
  Vec2 truth{1, 1};
  for (int k = 0; k < 100; ++k) {
    const Vec2 u{std::cos(Real(0.1) * k) * Real(0.7), std::sin(Real(0.1) * k) * Real(0.7)};
    truth += u;
    ASSERT_EQ(kf.predict(u), Status::kOk);
    ASSERT_EQ(kf.update(truth), Status::kOk);
  }
  EXPECT_NEAR((kf.state_m() - truth).norm(), 0, test::tol(1e-4, 1e-10));
}

TEST(KalmanFilter, CovarianceStaysSymmetricPositiveDefinite) {
  KalmanConfig cfg;
  cfg.process_noise_m2 = Mat2{Real(0.05), Real(0.01), Real(0.01), Real(0.02)};
  cfg.measurement_noise_m2 = Mat2{Real(4), Real(1.5), Real(1.5), Real(2)};
  KalmanFilter kf(cfg);
  kf.reset({0, 0});
  Rng rng(31);
  for (int k = 0; k < 20000; ++k) {
    ASSERT_EQ(kf.predict({rng.gaussian(0, 1), rng.gaussian(0, 1)}), Status::kOk);
    if (k % 3 == 0) ASSERT_EQ(kf.update({rng.gaussian(0, 5), rng.gaussian(0, 5)}), Status::kOk);
    const Mat2& p = kf.covariance_m2();
    ASSERT_EQ(p.b, p.c);
    ASSERT_GT(p.a, 0);
    ASSERT_GT(p.determinant(), 0) << "step " << k;
  }
}

TEST(KalmanFilter, RefusesBadInputAndGates) {
  KalmanConfig cfg;
  cfg.measurement_noise_m2 = Mat2::diagonal(1, 1);
  cfg.innovation_gate = Real(9.21);  // chi-square 2 dof, 99 %
  KalmanFilter kf(cfg);
  kf.reset({0, 0});
  EXPECT_EQ(kf.predict({std::numeric_limits<Real>::quiet_NaN(), 0}), Status::kNonFiniteInput);
  EXPECT_EQ(kf.update({std::numeric_limits<Real>::infinity(), 0}), Status::kNonFiniteInput);
  EXPECT_EQ(kf.update({1, 1}, Mat2{1, 2, 2, 1}), Status::kInvalidArgument);  // not SPD
  EXPECT_EQ(kf.update({10, 0}), Status::kRejectedByGate);
  EXPECT_TRUE(kf.diagnostics().rejected);
  EXPECT_EQ(kf.state_m().x, 0);  // untouched
  EXPECT_NEAR(kf.covariance_m2().a, 0.01, 1e-7);
  KalmanConfig bad;
  bad.measurement_noise_m2 = Mat2{};
  EXPECT_EQ(bad.validate(), Status::kInvalidConfig);
}

}  // namespace
}  // namespace indoorfuse::fusion
