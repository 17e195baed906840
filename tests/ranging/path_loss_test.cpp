#include "indoorfuse/ranging/path_loss.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "indoorfuse/base/rng.hpp"
#include "indoorfuse/ranging/path_loss_fit.hpp"
#include "test_support.hpp"

namespace indoorfuse::ranging {
namespace {

using Samples = std::vector<RssiDistanceSample>;
Span<const RssiDistanceSample> span_of(const Samples& s) { return {s.data(), s.size()}; }

TEST(PathLoss, ModelAndInverseRoundTrip) {
  const PathLossModel m{Real(-62), Real(1.8), Real(4)};
  EXPECT_NEAR(m.rssi_at_dbm(1), -62, 1e-5);
  EXPECT_NEAR(m.rssi_at_dbm(10), -62 - 18, 1e-4);  // one decade costs 10 * gamma dB
  for (double d : {0.3, 1.0, 2.5, 7.0, 30.0}) {
    EXPECT_NEAR(m.range_m(m.rssi_at_dbm(static_cast<Real>(d))), d, d * test::tol(1e-5, 1e-12));
  }
}

TEST(PathLoss, RangeVarianceMatchesFiniteDifference) {
  // Delta method: sigma_d = |dd/dRSSI| * sigma, checked against a central difference of eq. 4.
  const PathLossModel m{Real(-60), Real(2.2), Real(3)};
  const double rssi = -75;
  const double h = 1e-2;
  const double derivative = (static_cast<double>(m.range_m(static_cast<Real>(rssi + h))) -
                             static_cast<double>(m.range_m(static_cast<Real>(rssi - h)))) /
                            (2 * h);
  const double expected = derivative * derivative * 9.0;
  const Real range = m.range_m(static_cast<Real>(rssi));
  EXPECT_NEAR(m.range_variance_m2(range), expected, expected * test::tol(2e-3, 1e-6));
}

TEST(PathLoss, ValidateRefusesNonPhysicalModels) {
  EXPECT_EQ((PathLossModel{-60, 0, 3}).validate(), Status::kInvalidConfig);
  EXPECT_EQ((PathLossModel{-60, 2, -1}).validate(), Status::kInvalidConfig);
  EXPECT_EQ((PathLossModel{std::numeric_limits<Real>::quiet_NaN(), 2, 3}).validate(),
            Status::kNonFiniteInput);
  EXPECT_EQ((PathLossModel{-60, 2, 3}).validate(), Status::kOk);
}

Samples noise_free_sweep(const PathLossModel& truth) {
  Samples s;
  for (int k = 0; k < 41; ++k) {
    const Real d = Real(0.25) * static_cast<Real>(k + 1);
    s.push_back({d, truth.rssi_at_dbm(d)});
  }
  return s;
}

TEST(PathLossFit, JointFitRecoversExactModel) {
  const PathLossModel truth{Real(-58.5), Real(1.47), 0};
  PathLossFit fit;
  ASSERT_EQ(fit_joint(span_of(noise_free_sweep(truth)), &fit), Status::kOk);
  EXPECT_NEAR(fit.model.exponent, 1.47, test::tol(1e-4, 1e-10));
  EXPECT_NEAR(fit.model.rssi_at_1m_dbm, -58.5, test::tol(1e-3, 1e-9));
  EXPECT_NEAR(fit.residual_rms_db, 0, test::tol(1e-3, 1e-9));
}

TEST(PathLossFit, ExponentFitRecoversGammaGivenP0) {
  const PathLossModel truth{Real(-61), Real(2.04), 0};
  PathLossFit fit;
  ASSERT_EQ(fit_exponent(span_of(noise_free_sweep(truth)), Real(-61), &fit), Status::kOk);
  EXPECT_NEAR(fit.model.exponent, 2.04, test::tol(1e-4, 1e-10));
  EXPECT_EQ(fit.model.rssi_at_1m_dbm, Real(-61));
}

TEST(PathLossFit, NoisyFitIsWithinItsStandardErrors) {
  // 20 seeded sweeps of 41 x 50 noisy readings: the estimates scatter around the truth by about
  // their reported standard error (a fit that under-reports its error fails here).
  const PathLossModel truth{Real(-60), Real(1.26), Real(4.2)};
  Rng rng(99);
  int gamma_within_3se = 0;
  int p0_within_3se = 0;
  for (int trial = 0; trial < 20; ++trial) {
    Samples s;
    for (int k = 0; k < 41; ++k) {
      const Real d = Real(0.25) * static_cast<Real>(k + 1);
      for (int r = 0; r < 50; ++r)
        s.push_back({d, truth.rssi_at_dbm(d) + rng.gaussian(0, Real(4.2))});
    }
    PathLossFit fit;
    ASSERT_EQ(fit_joint(span_of(s), &fit), Status::kOk);
    EXPECT_NEAR(fit.model.shadowing_sigma_db, 4.2, 0.2);
    if (std::fabs(fit.model.exponent - truth.exponent) < 3 * fit.exponent_stderr)
      ++gamma_within_3se;
    if (std::fabs(fit.model.rssi_at_1m_dbm - truth.rssi_at_1m_dbm) < 3 * fit.rssi_at_1m_stderr_db) {
      ++p0_within_3se;
    }
    EXPECT_GT(fit.exponent_stderr, 0);
  }
  EXPECT_GE(gamma_within_3se, 19);
  EXPECT_GE(p0_within_3se, 19);
}

TEST(PathLossFit, ResidualsAreMeasuredMinusModel) {
  const PathLossModel m{Real(-60), Real(2), 0};
  const Samples s = {{1, -63}, {10, -75}};
  std::vector<Real> r(2);
  ASSERT_EQ(compute_residuals(m, span_of(s), Span<Real>(r.data(), r.size())), Status::kOk);
  EXPECT_NEAR(r[0], -3, 1e-5);  // weaker than the curve: negative, as in seed Table 5
  EXPECT_NEAR(r[1], 5, 1e-4);
}

TEST(PathLossFit, RefusesDegenerateData) {
  PathLossFit fit;
  EXPECT_EQ(fit_joint(Span<const RssiDistanceSample>(), &fit), Status::kInsufficientData);
  const Samples one_distance = {{2, -70}, {2, -71}, {2, -69}};
  EXPECT_EQ(fit_joint(span_of(one_distance), &fit), Status::kInsufficientData);
  const Samples at_one_metre = {{1, -70}, {1, -71}};
  EXPECT_EQ(fit_exponent(span_of(at_one_metre), -70, &fit), Status::kInsufficientData);
  const Samples rising = {{1, -80}, {2, -70}, {4, -60}};
  EXPECT_EQ(fit_joint(span_of(rising), &fit), Status::kInsufficientData);
  const Samples bad_distance = {{0, -70}, {2, -71}, {3, -72}};
  EXPECT_EQ(fit_joint(span_of(bad_distance), &fit), Status::kInvalidArgument);
  const Samples nan = {{1, std::numeric_limits<Real>::quiet_NaN()}, {2, -71}, {3, -72}};
  EXPECT_EQ(fit_joint(span_of(nan), &fit), Status::kNonFiniteInput);
}

}  // namespace
}  // namespace indoorfuse::ranging
