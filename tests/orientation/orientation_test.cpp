#include <gtest/gtest.h>

#include <cmath>

#include "indoorfuse/base/quaternion.hpp"
#include "indoorfuse/base/rng.hpp"
#include "indoorfuse/orientation/enu_frame.hpp"
#include "indoorfuse/orientation/mahony_ahrs.hpp"
#include "test_support.hpp"

namespace indoorfuse::orientation {
namespace {

const Quaternion kI{0, 1, 0, 0}, kJ{0, 0, 1, 0}, kK{0, 0, 0, 1}, kOne{1, 0, 0, 0};

void expect_quat(const Quaternion& a, const Quaternion& b, double tol = 1e-6) {
  EXPECT_NEAR(a.w, b.w, tol);
  EXPECT_NEAR(a.x, b.x, tol);
  EXPECT_NEAR(a.y, b.y, tol);
  EXPECT_NEAR(a.z, b.z, tol);
}

TEST(Quaternion, HamiltonProductTable) {
  expect_quat(kI * kJ, kK);
  expect_quat(kJ * kK, kI);
  expect_quat(kK * kI, kJ);
  expect_quat(kJ * kI, Quaternion{0, 0, 0, -1});  // ji = -k
  expect_quat(kI * kI, Quaternion{-1, 0, 0, 0});
  expect_quat(kJ * kJ, Quaternion{-1, 0, 0, 0});
  expect_quat(kK * kK, Quaternion{-1, 0, 0, 0});
  expect_quat(kI * kJ * kK, Quaternion{-1, 0, 0, 0});
  expect_quat(kOne * kI, kI);
}

TEST(Quaternion, RotatesAxesByTheRightHandRule) {
  const Quaternion z90 = Quaternion::from_axis_angle({0, 0, 1}, kPi / 2);
  const Vec3 x_rot = z90.rotate({1, 0, 0});
  EXPECT_NEAR(x_rot.x, 0, 1e-6);
  EXPECT_NEAR(x_rot.y, 1, 1e-6);  // x -> y
  const Quaternion x90 = Quaternion::from_axis_angle({1, 0, 0}, kPi / 2);
  const Vec3 y_rot = x90.rotate({0, 1, 0});
  EXPECT_NEAR(y_rot.z, 1, 1e-6);  // y -> z
  // Same as the sandwich product q (0, v) q* of seed eq. 29.
  const Vec3 v{Real(0.3), Real(-1.2), Real(2.0)};
  const Quaternion q = Quaternion{Real(0.4), Real(-0.2), Real(0.7), Real(0.1)}.normalized();
  const Quaternion sandwich = q * Quaternion{0, v.x, v.y, v.z} * q.conjugate();
  const Vec3 r = q.rotate(v);
  EXPECT_NEAR(r.x, sandwich.x, 1e-5);
  EXPECT_NEAR(r.y, sandwich.y, 1e-5);
  EXPECT_NEAR(r.z, sandwich.z, 1e-5);
  EXPECT_NEAR(sandwich.w, 0, 1e-5);
}

TEST(Quaternion, YawOfKnownRotations) {
  for (double deg : {0.0, 30.0, 90.0, 179.0, -45.0, -120.0}) {
    const Real yaw = static_cast<Real>(deg * M_PI / 180);
    EXPECT_NEAR(Quaternion::from_yaw(yaw).yaw_rad(), yaw, 1e-5) << deg;
    // Pitch and roll do not change the heading of the x axis's ground projection when small.
    const Quaternion tilted = Quaternion::from_yaw(yaw) * Quaternion::from_axis_angle({1, 0, 0}, Real(0.3));
    EXPECT_NEAR(wrap_pi(tilted.yaw_rad() - yaw), 0, 1e-5) << deg;
  }
  EXPECT_NEAR(wrap_two_pi(-kPi / 2), 3 * kPi / 2, 1e-6);
  EXPECT_GE(wrap_two_pi(Real(-1e-9)), 0);
  EXPECT_LT(wrap_two_pi(Real(-1e-9)), 2 * kPi);
}

TEST(EnuFrame, DefinesEnuFromTheInitialHeadingAndRemovesGravity) {
  EnuFrameConfig cfg;
  cfg.initial_heading_rad = kPi / 2;  // the device starts pointing north
  EnuFrame frame(cfg);
  // Device yawed 0.7 rad in its own reference and tilted 0.4 rad about its x axis.
  const Quaternion tilt = Quaternion::from_axis_angle({1, 0, 0}, Real(0.4));
  ASSERT_EQ(frame.update_orientation(Quaternion::from_yaw(Real(0.7)) * tilt), Status::kOk);
  EXPECT_NEAR(frame.heading_rad(), kPi / 2, 1e-5);
  // At rest it measures the reaction to gravity along its body "up": a_body = R^T (0, 0, g).
  const Vec3 a_body = frame.enu_q_body().conjugate().rotate({0, 0, Real(9.80665)});
  Vec3 linear;
  ASSERT_EQ(frame.linear_acceleration(a_body, &linear), Status::kOk);
  EXPECT_NEAR(linear.norm(), 0, 1e-4);
  // Turning 90 degrees left in the reference frame turns the heading to west (pi).
  ASSERT_EQ(frame.update_orientation(Quaternion::from_yaw(Real(0.7) + kPi / 2) * tilt), Status::kOk);
  EXPECT_NEAR(frame.heading_rad(), kPi, 1e-5);
  EXPECT_EQ(frame.update_orientation(Quaternion{2, 0, 0, 0}), Status::kInvalidArgument);
  EXPECT_EQ(frame.update_orientation(Quaternion{std::numeric_limits<Real>::quiet_NaN(), 0, 0, 0}),
            Status::kNonFiniteInput);
}

TEST(EnuFrame, SeedAlignmentTreatsTheInitialAttitudeAsLevel) {
  EnuFrameConfig cfg;
  cfg.alignment = FrameAlignment::kInitialAttitude;
  EnuFrame frame(cfg);
  const Quaternion q0 = Quaternion::from_yaw(Real(0.7)) * Quaternion::from_axis_angle({1, 0, 0}, Real(0.4));
  ASSERT_EQ(frame.update_orientation(q0), Status::kOk);
  expect_quat(frame.enu_q_body(), Quaternion::identity(), 1e-5);
}

TEST(Mahony, StaysUnitAndConvergesToTheTrueTilt) {
  MahonyAhrs ahrs;
  Rng rng(12);
  // True attitude: constant tilt; start the filter from a wrong (level) estimate by feeding
  // a level accelerometer reading first.
  const Quaternion truth = Quaternion::from_axis_angle({0, 1, 0}, Real(0.5)) *
                           Quaternion::from_axis_angle({1, 0, 0}, Real(-0.3));
  ASSERT_EQ(ahrs.update({0, 0, 0}, {0, 0, Real(9.80665)}, Timestamp::from_us(0)), Status::kOk);
  const Vec3 a_body = truth.conjugate().rotate({0, 0, Real(9.80665)});
  for (int k = 1; k <= 100000; ++k) {
    const Vec3 gyro{rng.gaussian(0, Real(0.01)), rng.gaussian(0, Real(0.01)), rng.gaussian(0, Real(0.01))};
    const Vec3 accel = a_body + Vec3{rng.gaussian(0, Real(0.05)), rng.gaussian(0, Real(0.05)),
                                     rng.gaussian(0, Real(0.05))};
    ASSERT_EQ(ahrs.update(gyro, accel, Timestamp::from_us(k * 10000)), Status::kOk);
    ASSERT_NEAR(ahrs.ref_q_body().norm(), 1.0, 1e-5) << "step " << k;
  }
  // Estimated "up" in the body equals the true one.
  const Vec3 up_est = ahrs.ref_q_body().conjugate().rotate({0, 0, 1});
  const Vec3 up_true = truth.conjugate().rotate({0, 0, 1});
  EXPECT_NEAR((up_est - up_true).norm(), 0, 0.01);
}

TEST(Mahony, YawFollowsTheIntegratedGyro) {
  MahonyAhrs ahrs;
  ASSERT_EQ(ahrs.update({0, 0, 0}, {0, 0, Real(9.80665)}, Timestamp::from_us(0)), Status::kOk);
  // 0.5 rad/s about z for 2 s = 1 rad of yaw; gravity says nothing about yaw.
  for (int k = 1; k <= 200; ++k) {
    ASSERT_EQ(ahrs.update({0, 0, Real(0.5)}, {0, 0, Real(9.80665)}, Timestamp::from_us(k * 10000)),
              Status::kOk);
  }
  EXPECT_NEAR(ahrs.ref_q_body().yaw_rad(), 1.0, 1e-3);
  EXPECT_EQ(ahrs.update({0, 0, 0}, {0, 0, 9}, Timestamp::from_us(0)), Status::kTimeNotMonotonic);
}

}  // namespace
}  // namespace indoorfuse::orientation
