#include "indoorfuse/fusion/inertial_front_end.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>

namespace indoorfuse::fusion {
namespace {

steps::StepDetectorConfig magnitude_config(const InertialFrontEndConfig& c) {
  steps::StepDetectorConfig m = c.steps;
  m.detector.min_swing_mps2 = c.magnitude_min_swing_mps2;
  return m;
}

}  // namespace

Status InertialFrontEndConfig::validate() const {
  if (frame.validate() != Status::kOk || ahrs.validate() != Status::kOk || steps.validate() != Status::kOk) {
    return Status::kInvalidConfig;
  }
  if (!(magnitude_min_swing_mps2 > 0) || !is_finite(magnitude_min_swing_mps2)) return Status::kInvalidConfig;
  if (magnitude_config(*this).validate() != Status::kOk) return Status::kInvalidConfig;  // with its own Delta a
  if (!accel_calibration.bias_mps2.finite() || !gyro_bias_rps.finite()) return Status::kInvalidConfig;
  if (!(accel_full_scale_mps2 > 0) || !(gyro_full_scale_rps > 0) || !(max_step_length_m > 0)) {
    return Status::kInvalidConfig;  // (infinity allowed: no limit)
  }
  if (!(orientation_gap_s > 0) || !is_finite(orientation_gap_s)) return Status::kInvalidConfig;
  const Real(&m)[3][3] = accel_calibration.matrix;
  const Real det = m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) -
                   m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) +
                   m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
  // A scale matrix that folds the axes together (or is not finite) is no calibration.
  if (!is_finite(det) || !(std::fabs(det) > Real(1e-6))) return Status::kInvalidConfig;
  return magnetic.validate();
}

InertialFrontEnd::InertialFrontEnd(const InertialFrontEndConfig& config)
    : config_(config),
      frame_(config.frame),
      ahrs_(config.ahrs),
      vertical_steps_(config.steps),
      magnitude_steps_(magnitude_config(config)),
      magnetic_(config.magnetic),
      heading_rad_(config.frame.initial_heading_rad),
      // (clamped: a gap of a million seconds is "never"; no conversion overflows)
      gap_us_(static_cast<std::int64_t>(std::fmin(static_cast<double>(config.orientation_gap_s), 1e6) * 1e6)) {}

namespace {
bool within(const Vec3& v, Real limit) {
  return std::fabs(v.x) <= limit && std::fabs(v.y) <= limit && std::fabs(v.z) <= limit;
}
}  // namespace

bool InertialFrontEnd::accel_in_range(const Vec3& raw) const { return within(raw, config_.accel_full_scale_mps2); }
bool InertialFrontEnd::gyro_in_range(const Vec3& raw) const { return within(raw, config_.gyro_full_scale_rps); }

Status InertialFrontEnd::on_accel(Timestamp t, const Vec3& raw_accel, bool* step_detected, Step* step) {
  *step_detected = false;
  const Vec3 accel = config_.accel_calibration.apply(raw_accel);
  Status st = Status::kOk;
  bool detected = false;
  if (have_quaternion_stream_ && have_gyro_ && have_accel_) {
    // The last orientation turned by the gyro over the time since the previous accelerometer
    // sample (body rates: q <- q * exp(w dt / 2), to first order and renormalised: a turn of
    // at most 0.35 rad per 10 ms sample, no trigonometry per sample on the MCU).
    const Real h = Real(0.5e-6) * static_cast<Real>(std::min<std::int64_t>((t - last_accel_t_).us(), 100000));
    if (h > Real(0)) {
      const Quaternion dq{Real(1), last_gyro_rps_.x * h, last_gyro_rps_.y * h, last_gyro_rps_.z * h};
      last_ref_q_ = (last_ref_q_ * dq).normalized();
    }
    ref_t_ = t;
    if ((t - last_quat_t_).us() > gap_us_) {
      // No good quaternion for a while: the gyro carries the orientation.
      bridging_ = true;
      if (frame_.update_orientation(last_ref_q_) == Status::kOk) heading_rad_ = frame_.heading_rad();
    }
  }
  have_accel_ = true;
  last_accel_t_ = t;
  if (!have_quaternion_stream_ && have_gyro_) {
    st = ahrs_.update(last_gyro_rps_, accel, t);
    if (st == Status::kOk) st = frame_.update_orientation(ahrs_.ref_q_body());
  }
  if (frame_.initialised()) {
    Vec3 linear;
    st = frame_.linear_acceleration(accel, &linear);
    if (st == Status::kOk) st = vertical_steps_.update(linear.z, t, &detected);
    if (detected) last_step_event_ = vertical_steps_.last_step();
    heading_rad_ = frame_.heading_rad();
  } else if (!have_quaternion_stream_) {
    st = magnitude_steps_.update(accel, t, &detected);
    if (detected) last_step_event_ = magnitude_steps_.last_step();
  }
  if (detected && !(last_step_event_.length_m <= config_.max_step_length_m)) {
    ++steps_dropped_;  // not a step a person takes
    detected = false;
  }
  if (detected) {
    *step_detected = true;
    *step = Step{t, last_step_event_.length_m, heading_rad()};
  }
  return st;
}

Real InertialFrontEnd::heading_rad() const {
  return magnetic_.drift_rad() == Real(0) ? heading_rad_ : wrap_two_pi(heading_rad_ - magnetic_.drift_rad());
}

Status InertialFrontEnd::on_magnetometer(Timestamp t, const Vec3& field_body_ut) {
  if (!config_.magnetic.enabled || !frame_.initialised()) return Status::kOk;
  return magnetic_.update(t, frame_.to_enu(field_body_ut));
}

void InertialFrontEnd::on_gyro(const Vec3& raw_gyro) {
  last_gyro_rps_ = raw_gyro - config_.gyro_bias_rps;
  have_gyro_ = true;
}

namespace {
/// Whether the rotation between two unit quaternions, 2 acos |<a, b>|, is larger than
/// `angle`: |<a, b>| < cos(angle / 2), the cosine by its Taylor series to x^4 (above the true
/// cosine by at most 0.02 on [0, pi/2], so the test errs towards "larger"; no libm).
bool rotation_exceeds(const Quaternion& a, const Quaternion& b, Real angle) {
  const Real x = Real(0.5) * angle;
  if (!(x < Real(1.5707963))) return false;  // any rotation is within pi
  const Real x2 = x * x;
  const Real cos_x = Real(1) - x2 * Real(0.5) + x2 * x2 * Real(1.0 / 24);
  return std::fabs(a.w * b.w + a.x * b.x + a.y * b.y + a.z * b.z) < cos_x;
}
}  // namespace

bool InertialFrontEnd::turns_too_fast(const Quaternion& from, Timestamp from_t, const Quaternion& to, Timestamp t) const {
  // Beyond what the gyro's full scale turns in the time between them, plus 0.25 rad of noise
  // (and 0.05 rad/s of gyro drift since the last accepted quaternion when `from` was carried
  // by the gyro), a change of orientation is no motion.
  const Real dt = Real(1e-6) * static_cast<Real>((t - from_t).us());
  const Real drift = have_gyro_ ? Real(0.05e-6) * static_cast<Real>((t - last_quat_t_).us()) : Real(0);
  return rotation_exceeds(from, to, config_.gyro_full_scale_rps * dt + Real(0.25) + drift);
}

Status InertialFrontEnd::on_orientation(Timestamp t, const Quaternion& q) {
  if (have_quaternion_stream_ && q.finite() && q.norm() > Real(0)) {
    const Quaternion n = q.normalized();
    // The reference: the last accepted quaternion, turned by the gyro up to the last
    // accelerometer sample when there is a gyro; without one, the last quaternion's time (the
    // full scale bounds the turn since).
    const Timestamp ref_t = have_gyro_ ? ref_t_ : previous_quat_t_;
    previous_quat_t_ = t;
    if (turns_too_fast(last_ref_q_, ref_t, n, t)) {
      // Garbage is not consistent with itself; a real stream that disagrees with the gyro's
      // bridge is. Half a second of quaternions consistent with one another is believed.
      if (!have_candidate_ || turns_too_fast(candidate_q_, candidate_t_, n, t)) consistent_since_ = t;
      have_candidate_ = true;
      candidate_q_ = n;
      candidate_t_ = t;
      if ((t - consistent_since_).us() < 500000) {
        ++orientation_jumps_;
        return Status::kInvalidArgument;
      }
    }
  }
  const Status st = frame_.update_orientation(q);
  if (st != Status::kOk) return st;
  have_quaternion_stream_ = true;
  bridging_ = false;
  have_candidate_ = false;
  last_ref_q_ = q.normalized();
  last_quat_t_ = t;
  ref_t_ = t;
  previous_quat_t_ = t;
  heading_rad_ = frame_.heading_rad();
  return Status::kOk;
}

}  // namespace indoorfuse::fusion
