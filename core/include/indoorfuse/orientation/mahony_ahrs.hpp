// 6-DOF attitude from accelerometer + gyroscope, for IMUs without an on-chip fusion processor:
// the explicit complementary filter of Mahony, Hamel & Pflimlin, "Nonlinear complementary
// filters on the special orthogonal group", IEEE TAC 53(5), 2008 (section V, with the
// proportional-integral correction from the measured gravity direction).
//
// Output is ref_q_body like the BNO085 game rotation vector: z up, yaw relative to the start,
// drifting with the gyro bias that the integral term cannot observe about the vertical.
#pragma once

#include "indoorfuse/base/quaternion.hpp"
#include "indoorfuse/base/real.hpp"
#include "indoorfuse/base/status.hpp"
#include "indoorfuse/base/time.hpp"
#include "indoorfuse/base/vec3.hpp"

namespace indoorfuse::orientation {

struct MahonyConfig {
  Real kp = Real(1.0);   ///< Proportional gain on the gravity-direction error [rad/s].
  Real ki = Real(0.02);  ///< Integral gain (gyro bias about the horizontal axes) [rad/s^2].
  /// Accelerometer corrections are skipped when | |a| - g | exceeds this (walking peaks).
  Real accel_rejection_mps2 = Real(3.0);
  Real gravity_mps2 = Real(9.80665);
  Duration max_dt = Duration::from_ms(200);  ///< Longer gaps re-initialise from gravity.

  [[nodiscard]] Status validate() const;
};

class MahonyAhrs {
 public:
  explicit MahonyAhrs(const MahonyConfig& config = {});

  /// One IMU sample. The first sample (or one after a gap) initialises roll and pitch from
  /// gravity with zero yaw. Refuses non-finite input and time going backwards.
  [[nodiscard]] Status update(const Vec3& gyro_rps, const Vec3& accel_mps2, Timestamp t);

  bool initialised() const { return initialised_; }
  const Quaternion& ref_q_body() const { return q_; }
  const Vec3& integral_correction_rps() const { return integral_; }

 private:
  void initialise(const Vec3& accel_mps2);

  MahonyConfig config_;
  bool config_ok_;
  bool initialised_ = false;
  Quaternion q_;
  Vec3 integral_;
  Timestamp last_t_;
};

}  // namespace indoorfuse::orientation
