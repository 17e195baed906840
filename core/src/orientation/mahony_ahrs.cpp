#include "indoorfuse/orientation/mahony_ahrs.hpp"

#include <cmath>

namespace indoorfuse::orientation {

Status MahonyConfig::validate() const {
  if (!is_finite(kp) || !is_finite(ki) || kp < 0 || ki < 0) return Status::kInvalidConfig;
  if (!(accel_rejection_mps2 > 0) || !(gravity_mps2 > 0)) return Status::kInvalidConfig;
  if (max_dt <= Duration()) return Status::kInvalidConfig;
  return Status::kOk;
}

MahonyAhrs::MahonyAhrs(const MahonyConfig& config)
    : config_(config), config_ok_(config.validate() == Status::kOk) {}

void MahonyAhrs::initialise(const Vec3& a) {
  // Roll and pitch that align body "up" (the measured specific force) with ENU z, yaw zero.
  const Real roll = std::atan2(a.y, a.z);
  const Real pitch = std::atan2(-a.x, std::sqrt(a.y * a.y + a.z * a.z));
  q_ = Quaternion::from_axis_angle({0, 1, 0}, pitch) * Quaternion::from_axis_angle({1, 0, 0}, roll);
  integral_ = Vec3{};
  initialised_ = true;
}

Status MahonyAhrs::update(const Vec3& gyro_rps, const Vec3& accel_mps2, Timestamp t) {
  if (!config_ok_) return Status::kInvalidConfig;
  if (!gyro_rps.finite() || !accel_mps2.finite()) return Status::kNonFiniteInput;
  if (initialised_ && t < last_t_) return Status::kTimeNotMonotonic;
  const Real a_norm = accel_mps2.norm();
  if (!initialised_ || (t - last_t_) > config_.max_dt) {
    if (!(a_norm > 0)) return Status::kInvalidArgument;
    initialise(accel_mps2);
    last_t_ = t;
    return Status::kOk;
  }
  const Real dt = static_cast<Real>((t - last_t_).seconds());
  last_t_ = t;
  if (dt == Real(0)) return Status::kOk;

  Vec3 omega = gyro_rps;
  if (a_norm > 0 && std::fabs(a_norm - config_.gravity_mps2) < config_.accel_rejection_mps2) {
    // Error between the measured and the estimated "up" direction, both in the body frame.
    const Vec3 measured = accel_mps2 * (Real(1) / a_norm);
    const Vec3 estimated = q_.conjugate().rotate({0, 0, 1});
    const Vec3 error = measured.cross(estimated);
    integral_ += error * (config_.ki * dt);
    omega = omega + error * config_.kp + integral_;
  }
  // Exact integration of a constant rate over dt: q <- q (x) exp(omega dt / 2).
  const Real rate = omega.norm();
  if (rate > Real(0)) {
    const Quaternion dq = Quaternion::from_axis_angle(omega * (Real(1) / rate), rate * dt);
    q_ = (q_ * dq).normalized();
  }
  return Status::kOk;
}

}  // namespace indoorfuse::orientation
