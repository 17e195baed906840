// The magnetometer's heading aid: it follows a drifting frame's yaw through an undisturbed
// field, and leaves it alone while the field is bent.
#include <gtest/gtest.h>

#include <cmath>

#include "indoorfuse/base/quaternion.hpp"
#include "indoorfuse/base/rng.hpp"
#include "indoorfuse/orientation/magnetic_heading.hpp"

namespace indoorfuse::orientation {
namespace {

// The Earth's field at a mid-latitude site in ENU: 20 uT north, 40 uT down (48 uT, dip 63 deg).
constexpr double kNorthUt = 20, kDownUt = 40;

/// The site's field as a frame turned by `drift_rad` about z sees it, plus a bend (a field
/// added in the world frame) and noise.
Vec3 seen(double drift_rad, Rng& rng, double bend_east = 0, double bend_north = 0, double bend_up = 0) {
  const double e = bend_east, n = kNorthUt + bend_north, u = -kDownUt + bend_up;
  const double c = std::cos(drift_rad), s = std::sin(drift_rad);
  const Real noise = Real(0.3);
  return Vec3{static_cast<Real>(c * e - s * n) + noise * rng.gaussian(),
              static_cast<Real>(s * e + c * n) + noise * rng.gaussian(), static_cast<Real>(u) + noise * rng.gaussian()};
}

Timestamp at(double s) { return Timestamp::from_seconds(s); }

/// A fast loop (20 s) so that the mechanics show in a few minutes of samples.
MagneticHeadingConfig fast() {
  MagneticHeadingConfig c;
  c.time_constant_s = 20;
  return c;
}

TEST(MagneticHeadingAid, FollowsAConstantDriftWithoutLag) {
  MagneticHeadingAid aid(fast());
  Rng rng(7);
  const double rate = 0.01;  // rad/s: a poorly calibrated gyro's yaw
  double worst_late = 0;
  for (int k = 0; k <= 50 * 300; ++k) {
    const double t = k / 50.0;
    ASSERT_EQ(aid.update(at(t), seen(rate * t, rng)), Status::kOk);
    // The anchor is taken about reference_s + anchor_s (6 s) in: d is measured from there.
    if (t > 120) worst_late = std::fmax(worst_late, std::fabs(wrap_pi(static_cast<Real>(rate * (t - 6) - aid.drift_rad()))));
  }
  EXPECT_TRUE(aid.anchored());
  EXPECT_LT(worst_late, 0.03) << "a critically damped loop tracks a ramp with no steady error";
  EXPECT_NEAR(aid.drift_rate_rps(), rate, 0.002);
  EXPECT_EQ(aid.refused(), 0u);
  EXPECT_NEAR(aid.reference_field_ut(), std::hypot(kNorthUt, kDownUt), 0.5);
}

TEST(MagneticHeadingAid, RefusesABentFieldAndCarriesTheDriftOn) {
  for (int kind = 0; kind < 3; ++kind) {
    MagneticHeadingAid aid(fast());
    Rng rng(11);
    const double rate = 0.005;
    double worst = 0;
    for (int k = 0; k <= 50 * 200; ++k) {
      const double t = k / 50.0;
      const bool bent = t > 100 && t < 140;
      // 0: a steel door (magnitude +50 %); 1: a field tipped down (dip +15 deg, same magnitude);
      // 2: the same magnitude and dip but turned by 45 degrees (only the drift gate sees it).
      Vec3 b = seen(rate * t, rng);
      if (bent && kind == 0) b = seen(rate * t, rng, 10, 10, -20);
      if (bent && kind == 1) b = seen(rate * t, rng, 0, -8.6, -4.5);
      if (bent && kind == 2) b = seen(rate * t + 0.785, rng);
      ASSERT_EQ(aid.update(at(t), b), Status::kOk);
      if (t > 60) worst = std::fmax(worst, std::fabs(wrap_pi(static_cast<Real>(rate * (t - 6) - aid.drift_rad()))));
    }
    EXPECT_LT(worst, 0.04) << "kind " << kind;
    EXPECT_GE(aid.refused(), 40u * 50u - 50u) << "kind " << kind << ": the 40 s of bent field are refused";
  }
}

TEST(MagneticHeadingAid, TheDefaultLoopSettlesOnAPoorGyrosDrift) {
  // 0.002 rad/s (7 degrees a minute) and the default 120 s loop: settled within ten minutes.
  MagneticHeadingAid aid;
  Rng rng(9);
  double worst_late = 0;
  for (int k = 0; k <= 25 * 900; ++k) {
    const double t = k / 25.0;
    ASSERT_EQ(aid.update(at(t), seen(0.002 * t, rng)), Status::kOk);
    if (t > 600) worst_late = std::fmax(worst_late, std::fabs(wrap_pi(static_cast<Real>(0.002 * (t - 6) - aid.drift_rad()))));
  }
  EXPECT_LT(worst_late, 0.02);
  EXPECT_EQ(aid.refused(), 0u) << "the lag never reached the innovation gate";
}

TEST(MagneticHeadingAid, AReferenceLearnedInADisturbanceIsLearnedAnew) {
  MagneticHeadingAid aid;
  Rng rng(3);
  for (int k = 0; k <= 50 * 200; ++k) {
    const double t = k / 50.0;
    // The walk starts beside a radiator: the first 10 s see half the field again.
    const Vec3 b = t < 10 ? seen(0, rng, 0, 10, -20) : seen(0.002 * t, rng);
    ASSERT_EQ(aid.update(at(t), b), Status::kOk);
  }
  EXPECT_EQ(aid.relearned(), 1u);
  EXPECT_TRUE(aid.anchored());
  EXPECT_NEAR(aid.reference_field_ut(), std::hypot(kNorthUt, kDownUt), 1.0);
}

TEST(MagneticHeadingAid, ASiteReferenceNeedsNoLearningAndRefusesBadInput) {
  MagneticHeadingConfig c;
  c.field_ut = static_cast<Real>(std::hypot(kNorthUt, kDownUt));
  c.dip_rad = static_cast<Real>(std::atan2(kDownUt, kNorthUt));
  ASSERT_EQ(c.validate(), Status::kOk);
  MagneticHeadingAid aid(c);
  Rng rng(5);
  for (int k = 0; k <= 100; ++k) ASSERT_EQ(aid.update(at(k / 50.0), seen(0, rng)), Status::kOk);
  EXPECT_TRUE(aid.anchored()) << "anchored after anchor_s, with no reference to learn";
  const Real before = aid.drift_rad();
  EXPECT_EQ(aid.update(at(3), Vec3{Real(NAN), 0, 0}), Status::kNonFiniteInput);
  EXPECT_EQ(aid.update(at(1), seen(0, rng)), Status::kTimeNotMonotonic);
  EXPECT_EQ(aid.drift_rad(), before);
  // A dead sensor's zeros are refused, not taken as a field pointing nowhere.
  const std::uint32_t refused = aid.refused();
  ASSERT_EQ(aid.update(at(4), Vec3{0, 0, 0}), Status::kOk);
  EXPECT_EQ(aid.refused(), refused + 1);
  c.time_constant_s = 0;
  EXPECT_EQ(c.validate(), Status::kInvalidConfig);
  c = MagneticHeadingConfig{};
  c.dip_rad = 2;
  EXPECT_EQ(c.validate(), Status::kInvalidConfig);
}

}  // namespace
}  // namespace indoorfuse::orientation
