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
  have_accel_ = true;
  Status st = Status::kOk;
  bool detected = false;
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

Status InertialFrontEnd::on_orientation(const Quaternion& q) {
  const Status st = frame_.update_orientation(q);
  if (st != Status::kOk) return st;
  have_quaternion_stream_ = true;
  heading_rad_ = frame_.heading_rad();
  return Status::kOk;
}

}  // namespace indoorfuse::fusion
