#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "indoorfuse/base/error_stats.hpp"
#include "indoorfuse/base/fast_math.hpp"
#include "indoorfuse/base/fixed_vector.hpp"
#include "indoorfuse/base/matrix.hpp"
#include "indoorfuse/base/rng.hpp"
#include "indoorfuse/base/status.hpp"
#include "indoorfuse/base/time.hpp"
#include "test_support.hpp"

namespace indoorfuse {
namespace {

TEST(Time, ArithmeticAndConversions) {
  const Timestamp t0 = Timestamp::from_seconds(1.5);
  EXPECT_EQ(t0.us(), 1500000);
  const Timestamp t1 = t0 + Duration::from_ms(250);
  EXPECT_EQ((t1 - t0).us(), 250000);
  EXPECT_DOUBLE_EQ((t1 - t0).seconds(), 0.25);
  EXPECT_TRUE(t0 < t1);
  EXPECT_EQ(Duration::from_seconds(-0.0000015).us(), -2);  // rounds half away from zero
}

TEST(FixedVector, RefusesPastCapacity) {
  FixedVector<int, 3> v;
  EXPECT_TRUE(v.push_back(1));
  EXPECT_TRUE(v.push_back(2));
  EXPECT_TRUE(v.push_back(3));
  EXPECT_FALSE(v.push_back(4));
  EXPECT_EQ(v.size(), 3u);
  EXPECT_EQ(v.back(), 3);
  v.truncate(1);
  EXPECT_EQ(v.size(), 1u);
}

TEST(Status, WordsAreLowercaseSnakeCase) {
  EXPECT_STREQ(to_string(Status::kOk), "ok");
  EXPECT_STREQ(to_string(Status::kIllConditioned), "ill_conditioned");
  EXPECT_STREQ(to_string(Status::kNoIntersection), "no_intersection");
  EXPECT_STREQ(to_string(Status::kTooFewBeacons), "too_few_beacons");
  EXPECT_STREQ(to_string(Status::kOutsideOmega), "outside_omega");
}

TEST(Matrix, InverseAndConditionOfKnownMatrix) {
  const Mat2 m{4, 1, 1, 3};
  const Mat2 prod = m * m.inverse();
  EXPECT_NEAR(prod.a, 1, 1e-6);
  EXPECT_NEAR(prod.b, 0, 1e-6);
  EXPECT_NEAR(prod.d, 1, 1e-6);
  // Eigenvalues (7 +- sqrt(5)) / 2.
  Real lo = 0, hi = 0;
  symmetric_eigenvalues(m, &lo, &hi);
  EXPECT_NEAR(lo, (7 - std::sqrt(5.0)) / 2, 1e-5);
  EXPECT_NEAR(hi, (7 + std::sqrt(5.0)) / 2, 1e-5);
  EXPECT_TRUE(std::isinf(spd_condition_number(Mat2{1, 1, 1, 1})));
}

TEST(Rng, DeterministicAndWellDistributed) {
  Rng a(42), b(42), c(43);
  for (int i = 0; i < 100; ++i) EXPECT_EQ(a.next_u32(), b.next_u32());
  EXPECT_NE(a.next_u32(), c.next_u32());

  Rng rng(2024);
  const int n = 200000;
  double sum = 0, sum_sq = 0, usum = 0;
  for (int i = 0; i < n; ++i) {
    const double g = static_cast<double>(rng.gaussian());
    sum += g;
    sum_sq += g * g;
    const double u = static_cast<double>(rng.uniform());
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
    usum += u;
  }
  // 5-sigma bounds of the sample moments.
  EXPECT_NEAR(sum / n, 0.0, 5.0 / std::sqrt(n));
  EXPECT_NEAR(sum_sq / n, 1.0, 5.0 * std::sqrt(2.0 / n));
  EXPECT_NEAR(usum / n, 0.5, 5.0 * std::sqrt(1.0 / 12 / n));
}

TEST(FastMath, SinCosOfAnyAngleAgainstLibm) {
  // The particle filter's fallback rotation: whole turns, both signs, the quadrant edges.
  double worst = 0;
  for (int i = -200000; i <= 200000; ++i) {
    const Real x = static_cast<Real>(i * 1e-3);  // [-200, 200] rad
    Real s = 0, c = 0;
    fast_sincos(x, &s, &c);
    const double xd = static_cast<double>(x);  // the same argument libm sees
    worst = std::max({worst, std::fabs(static_cast<double>(s) - std::sin(xd)),
                      std::fabs(static_cast<double>(c) - std::cos(xd))});
  }
  const double pi = static_cast<double>(kPi);
  for (double x : {0.0, pi / 4, pi / 2, pi, -pi, 1.5 * pi, 2 * pi, 1e4, -3e5}) {
    Real s = 0, c = 0;
    fast_sincos(static_cast<Real>(x), &s, &c);
    const double xd = static_cast<double>(static_cast<Real>(x));
    worst = std::max({worst, std::fabs(static_cast<double>(s) - std::sin(xd)),
                      std::fabs(static_cast<double>(c) - std::cos(xd))});
  }
  EXPECT_LT(worst, test::tol(1e-6, 1e-15));
}

TEST(FastMath, ExpAndLog2AgainstLibm) {
  // Relative errors of the particle filter's exp / exp2 / log2 over their working ranges
  // (float build: polynomial fits; double build: <cmath> itself).
  double worst_exp = 0, worst_exp_np = 0, worst_exp2 = 0, worst_log2 = 0, worst_log2_coarse = 0;
  for (int i = 0; i <= 20000; ++i) {
    const double x = -80.0 + 160.0 * i / 20000.0;  // [-80, 80]
    const double e = std::exp(x);
    worst_exp = std::max(worst_exp, std::fabs(static_cast<double>(fast_exp(static_cast<Real>(x))) - e) / e);
    if (x <= 0) {
      worst_exp_np = std::max(worst_exp_np, std::fabs(static_cast<double>(fast_exp_nonpositive(static_cast<Real>(x))) - e) / e);
      const double t = x * 1.4426950408889634;  // [-115, 0] in powers of two
      const double p = std::exp2(t);
      worst_exp2 = std::max(worst_exp2, std::fabs(static_cast<double>(fast_exp2_nonpositive(static_cast<Real>(t))) - p) / p);
    }
    const double y = std::exp2(-20.0 + 60.0 * i / 20000.0);  // 1e-6 .. 1e12
    worst_log2 = std::max(worst_log2, std::fabs(static_cast<double>(fast_log2(static_cast<Real>(y))) - std::log2(y)));
    worst_log2_coarse =
        std::max(worst_log2_coarse, std::fabs(static_cast<double>(fast_log2_coarse(static_cast<Real>(y))) - std::log2(y)));
  }
  // Float: the documented fit errors plus float round-off of the argument (|x| up to 80 and
  // a float ulp of 8e-6 there give up to 5e-6 relative in exp).
  EXPECT_LT(worst_exp, test::tol(2e-5, 1e-15));
  EXPECT_LT(worst_exp_np, test::tol(2e-5, 1e-15));
  EXPECT_LT(worst_exp2, test::tol(1e-5, 1e-15));
  EXPECT_LT(worst_log2, test::tol(1e-5, 1e-12));
  EXPECT_LT(worst_log2_coarse, test::tol(1.5e-4, 1e-12));
  if (sizeof(Real) == 4) {  // below the float range: exactly 0, not a wrapped exponent
    EXPECT_EQ(fast_exp_nonpositive(Real(-200)), Real(0));
    EXPECT_EQ(fast_exp2_nonpositive(Real(-300)), Real(0));
  }
}

TEST(ErrorStats, MatchesHandComputedValues) {
  // numpy: np.percentile([1,2,3,4,10], [25,50,75,90]) = [2, 3, 4, 7.6]; std(ddof=1) = 3.5355...
  std::vector<Real> v = {10, 3, 1, 4, 2};
  ErrorStats s;
  ASSERT_EQ(summarize_in_place(Span<Real>(v.data(), v.size()), &s), Status::kOk);
  EXPECT_EQ(s.n, 5u);
  EXPECT_NEAR(s.mean, 4.0, 1e-6);
  EXPECT_NEAR(s.std, 3.5355339, 1e-5);
  EXPECT_NEAR(s.min, 1, 0);
  EXPECT_NEAR(s.max, 10, 0);
  EXPECT_NEAR(s.range, 9, 0);
  EXPECT_NEAR(s.p25, 2, 1e-6);
  EXPECT_NEAR(s.p50, 3, 1e-6);
  EXPECT_NEAR(s.p75, 4, 1e-6);
  EXPECT_NEAR(s.p90, 7.6, 1e-5);
  EXPECT_NEAR(s.iqr, 2, 1e-6);
  EXPECT_NEAR(s.rmse, std::sqrt(130.0 / 5), 1e-5);
}

TEST(ErrorStats, RefusesEmptyAndNonFinite) {
  ErrorStats s;
  s.n = 77;
  EXPECT_EQ(summarize_in_place(Span<Real>(), &s), Status::kNoData);
  std::vector<Real> v = {1, std::numeric_limits<Real>::quiet_NaN()};
  EXPECT_EQ(summarize_in_place(Span<Real>(v.data(), v.size()), &s), Status::kNonFiniteInput);
  EXPECT_EQ(s.n, 77u);  // untouched
}

}  // namespace
}  // namespace indoorfuse
