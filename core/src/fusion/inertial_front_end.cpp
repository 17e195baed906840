#include "indoorfuse/fusion/inertial_front_end.hpp"

#include <cmath>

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
  return Status::kOk;
}

InertialFrontEnd::InertialFrontEnd(const InertialFrontEndConfig& config)
    : config_(config),
      frame_(config.frame),
      ahrs_(config.ahrs),
      vertical_steps_(config.steps),
      magnitude_steps_(magnitude_config(config)),
      heading_rad_(config.frame.initial_heading_rad) {}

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
    // sample (body rates: q <- q * exp(w dt / 2)): what the next quaternion should be near.
    const Real dt = std::fmin(static_cast<Real>((t - last_accel_t_).seconds()), Real(0.1));
    const Real rate = last_gyro_rps_.norm();
    if (rate > Real(0) && dt > Real(0)) {
      last_ref_q_ = (last_ref_q_ * Quaternion::from_axis_angle(last_gyro_rps_ * (Real(1) / rate), rate * dt)).normalized();
    }
    ref_t_ = t;
    if ((t - last_quat_t_).seconds() > static_cast<double>(config_.orientation_gap_s)) {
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
    *step = Step{t, last_step_event_.length_m, heading_rad_};
  }
  return st;
}

void InertialFrontEnd::on_gyro(const Vec3& raw_gyro) {
  last_gyro_rps_ = raw_gyro - config_.gyro_bias_rps;
  have_gyro_ = true;
}

namespace {
/// The angle of the rotation between two unit quaternions: 2 acos |<a, b>|.
Real angle_between(const Quaternion& a, const Quaternion& b) {
  const Real dot = std::fabs(a.w * b.w + a.x * b.x + a.y * b.y + a.z * b.z);
  return Real(2) * std::acos(std::fmin(dot, Real(1)));
}
}  // namespace

bool InertialFrontEnd::turns_too_fast(const Quaternion& from, Timestamp from_t, const Quaternion& to, Timestamp t) const {
  // Beyond what the gyro's full scale turns in the time between them, plus 0.25 rad of noise
  // (and 0.05 rad/s of gyro drift since the last accepted quaternion when `from` was carried
  // by the gyro), a change of orientation is no motion.
  const Real dt = static_cast<Real>((t - from_t).seconds());
  const Real drift = have_gyro_ ? Real(0.05) * static_cast<Real>((t - last_quat_t_).seconds()) : Real(0);
  return angle_between(from, to) > config_.gyro_full_scale_rps * dt + Real(0.25) + drift;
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
      if ((t - consistent_since_).seconds() < 0.5) {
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
