#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "indoorfuse/base/rng.hpp"
#include "indoorfuse/imu/accel_calibration.hpp"
#include "indoorfuse/imu/gyro_bias.hpp"
#include "indoorfuse/imu/still_segmenter.hpp"
#include "test_support.hpp"

namespace indoorfuse::imu {
namespace {

constexpr Real kG = kStandardGravityMps2;

/// The raw reading a sensor with bias b and matrix S^-1 gives for a true specific force f:
/// raw = S^-1 f + b, so that S (raw - b) = f.
struct Sensor {
  Vec3 bias;
  Real inv[3][3];
  Vec3 raw(const Vec3& f) const {
    return Vec3{inv[0][0] * f.x + inv[0][1] * f.y + inv[0][2] * f.z,
                inv[1][0] * f.x + inv[1][1] * f.y + inv[1][2] * f.z,
                inv[2][0] * f.x + inv[2][1] * f.y + inv[2][2] * f.z} +
           bias;
  }
};

std::vector<Vec3> six_poses(const Sensor& s) {
  return {s.raw({kG, 0, 0}), s.raw({-kG, 0, 0}), s.raw({0, kG, 0}),
          s.raw({0, -kG, 0}), s.raw({0, 0, kG}), s.raw({0, 0, -kG})};
}

std::vector<Vec3> random_poses(const Sensor& s, int n, Rng& rng) {
  std::vector<Vec3> out;
  for (int i = 0; i < n; ++i) {
    Vec3 u{rng.gaussian(), rng.gaussian(), rng.gaussian()};
    out.push_back(s.raw(u * (kG / u.norm())));
  }
  return out;
}

Span<const Vec3> span_of(const std::vector<Vec3>& v) { return {v.data(), v.size()}; }

TEST(AccelCalibration, SixPoseRecoversBiasAndScale) {
  const Sensor s{{Real(0.3), Real(-0.2), Real(0.5)},
                 {{Real(1.02), 0, 0}, {0, Real(0.97), 0}, {0, 0, Real(1.05)}}};
  AccelCalibration c;
  ASSERT_EQ(fit_accel_six_pose(span_of(six_poses(s)), kG, &c), Status::kOk);
  EXPECT_NEAR(c.bias_mps2.x, 0.3, test::tol(1e-5, 1e-12));
  EXPECT_NEAR(c.bias_mps2.z, 0.5, test::tol(1e-5, 1e-12));
  EXPECT_NEAR(c.matrix[0][0], 1 / 1.02, test::tol(1e-6, 1e-12));
  EXPECT_NEAR(c.matrix[1][1], 1 / 0.97, test::tol(1e-6, 1e-12));
  for (const Vec3& raw : six_poses(s)) EXPECT_NEAR(c.apply(raw).norm(), kG, test::tol(1e-4, 1e-10));
}

TEST(AccelCalibration, DiagonalFitOnArbitraryPoses) {
  Rng rng(3);
  const Sensor s{{Real(0.42), Real(-0.22), Real(-1.1)},
                 {{Real(0.995), 0, 0}, {0, Real(1.003), 0}, {0, 0, Real(1.021)}}};
  const auto poses = random_poses(s, 20, rng);
  AccelCalibration c;
  ASSERT_EQ(fit_accel_diagonal(span_of(poses), kG, &c), Status::kOk);
  EXPECT_NEAR(c.bias_mps2.x, 0.42, test::tol(2e-4, 1e-8));
  EXPECT_NEAR(c.bias_mps2.y, -0.22, test::tol(2e-4, 1e-8));
  EXPECT_NEAR(c.bias_mps2.z, -1.1, test::tol(2e-4, 1e-8));
  EXPECT_NEAR(c.matrix[2][2], 1 / 1.021, test::tol(2e-5, 1e-9));
  // The six axis-aligned poses are not needed, and six-pose refuses these.
  EXPECT_EQ(fit_accel_six_pose(span_of(poses), kG, &c), Status::kInsufficientData);
}

TEST(AccelCalibration, EllipsoidFitRecoversAFullMatrix) {
  Rng rng(4);
  // Symmetric S^-1 with cross-axis terms (misalignment), as Magneto models.
  const Sensor s{{Real(0.1), Real(0.25), Real(-0.3)},
                 {{Real(1.01), Real(0.02), Real(-0.01)},
                  {Real(0.02), Real(0.98), Real(0.015)},
                  {Real(-0.01), Real(0.015), Real(1.03)}}};
  const auto poses = random_poses(s, 30, rng);
  AccelCalibration c;
  ASSERT_EQ(fit_accel_ellipsoid(span_of(poses), kG, &c), Status::kOk);
  EXPECT_NEAR(c.bias_mps2.x, 0.1, test::tol(2e-3, 1e-8));
  EXPECT_NEAR(c.bias_mps2.y, 0.25, test::tol(2e-3, 1e-8));
  EXPECT_NEAR(c.bias_mps2.z, -0.3, test::tol(2e-3, 1e-8));
  for (const Vec3& raw : poses) EXPECT_NEAR(c.apply(raw).norm(), kG, test::tol(2e-3, 1e-8));
  // S is the inverse of the symmetric S^-1 above.
  Real prod00 = 0;
  for (int k = 0; k < 3; ++k) prod00 += c.matrix[0][k] * s.inv[k][0];
  EXPECT_NEAR(prod00, 1.0, test::tol(1e-3, 1e-8));
}

TEST(AccelCalibration, RefusesTooFewOrDegeneratePoses) {
  AccelCalibration c;
  std::vector<Vec3> five(5, Vec3{0, 0, kG});
  EXPECT_EQ(fit_accel_diagonal(span_of(five), kG, &c), Status::kInsufficientData);
  std::vector<Vec3> same(12, Vec3{0, 0, kG});  // one pose, repeated: nothing is observable
  EXPECT_NE(fit_accel_diagonal(span_of(same), kG, &c), Status::kOk);
  EXPECT_NE(fit_accel_ellipsoid(span_of(same), kG, &c), Status::kOk);
  std::vector<Vec3> nan(9, Vec3{0, 0, std::numeric_limits<Real>::quiet_NaN()});
  EXPECT_EQ(fit_accel_ellipsoid(span_of(nan), kG, &c), Status::kNonFiniteInput);
}

TEST(StillSegmenter, FindsEachPoseAndItsMean) {
  // Six poses of 2 s at 100 Hz with 0.03 m/s^2 noise, separated by 1 s of rotation.
  Rng rng(8);
  const Vec3 poses[6] = {{kG, 0, 0}, {-kG, 0, 0}, {0, kG, 0}, {0, -kG, 0}, {0, 0, kG}, {0, 0, -kG}};
  StillSegmenterConfig cfg;
  cfg.window_samples = 50;
  cfg.min_segment_samples = 100;
  cfg.std_threshold = Real(0.1);
  StillSegmenter seg(cfg);
  std::vector<StillSegment> found;
  std::int64_t k = 0;
  for (int p = 0; p < 6; ++p) {
    for (int i = 0; i < 200; ++i, ++k) {
      const Vec3 a = poses[p] + Vec3{rng.gaussian(0, Real(0.03)), rng.gaussian(0, Real(0.03)),
                                     rng.gaussian(0, Real(0.03))};
      ASSERT_EQ(seg.update(a, Timestamp::from_us(k * 10000)), Status::kOk);
      if (seg.segment_ready()) found.push_back(seg.take_segment());
    }
    for (int i = 0; i < 100; ++i, ++k) {  // motion: a 2 Hz swing of 3 m/s^2
      const Real w = std::sin(Real(0.126) * static_cast<Real>(i)) * 3;
      ASSERT_EQ(seg.update(poses[p] + Vec3{w, -w, w}, Timestamp::from_us(k * 10000)), Status::kOk);
      if (seg.segment_ready()) found.push_back(seg.take_segment());
    }
  }
  seg.flush();
  if (seg.segment_ready()) found.push_back(seg.take_segment());
  ASSERT_EQ(found.size(), 6u);
  for (int p = 0; p < 6; ++p) {
    EXPECT_NEAR((found[p].mean - poses[p]).norm(), 0, 0.02) << "pose " << p;
    EXPECT_GE(found[p].count, 190u);
  }
  EXPECT_EQ(seg.update(Vec3{0, 0, 0}, Timestamp::from_us(0)), Status::kTimeNotMonotonic);
}

TEST(GyroBias, WeightedMeanOfStillSegments) {
  GyroBiasEstimator est;
  Vec3 b;
  EXPECT_EQ(est.bias(&b), Status::kNoData);
  StillSegment s1;
  s1.count = 100;
  s1.mean = {Real(0.01), Real(-0.02), Real(0.03)};
  StillSegment s2;
  s2.count = 300;
  s2.mean = {Real(0.05), Real(0.02), Real(-0.01)};
  ASSERT_EQ(est.add_segment(s1), Status::kOk);
  ASSERT_EQ(est.add_segment(s2), Status::kOk);
  ASSERT_EQ(est.bias(&b), Status::kOk);
  EXPECT_NEAR(b.x, 0.04, 1e-6);
  EXPECT_NEAR(b.y, 0.01, 1e-6);
  EXPECT_NEAR(b.z, 0.0, 1e-6);
}

}  // namespace
}  // namespace indoorfuse::imu
