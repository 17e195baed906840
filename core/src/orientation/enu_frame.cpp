#include "indoorfuse/orientation/enu_frame.hpp"

#include <cmath>

namespace indoorfuse::orientation {

Status EnuFrameConfig::validate() const {
  if (!is_finite(initial_heading_rad) || !is_finite(gravity_mps2) || !(gravity_mps2 > 0)) {
    return Status::kInvalidConfig;
  }
  if (!(max_norm_error > 0) || !(max_norm_error < 1)) return Status::kInvalidConfig;
  return Status::kOk;
}

EnuFrame::EnuFrame(const EnuFrameConfig& config)
    : config_(config), config_ok_(config.validate() == Status::kOk) {}

Status EnuFrame::update_orientation(const Quaternion& ref_q_body) {
  if (!config_ok_) return Status::kInvalidConfig;
  if (!ref_q_body.finite()) return Status::kNonFiniteInput;
  const Real n = ref_q_body.norm();
  if (!(std::fabs(n - Real(1)) <= config_.max_norm_error)) return Status::kInvalidArgument;
  const Quaternion q = ref_q_body.normalized();
  if (!initialised_) {
    if (config_.alignment == FrameAlignment::kYawOnly) {
      enu_q_ref_ = Quaternion::from_yaw(config_.initial_heading_rad - q.yaw_rad());
    } else {
      enu_q_ref_ = Quaternion::from_yaw(config_.initial_heading_rad) * q.conjugate();
    }
    initialised_ = true;
  }
  enu_q_body_ = (enu_q_ref_ * q).normalized();
  return Status::kOk;
}

Real EnuFrame::heading_rad() const { return wrap_two_pi(enu_q_body_.yaw_rad()); }

Status EnuFrame::linear_acceleration(const Vec3& accel_body_mps2, Vec3* accel_enu_mps2) const {
  if (!initialised_) return Status::kNoData;
  if (!accel_body_mps2.finite()) return Status::kNonFiniteInput;
  *accel_enu_mps2 = to_enu(accel_body_mps2) - Vec3{0, 0, config_.gravity_mps2};
  return Status::kOk;
}

}  // namespace indoorfuse::orientation
