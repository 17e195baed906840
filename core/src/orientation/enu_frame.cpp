#include "indoorfuse/orientation/enu_frame.hpp"

#include <cmath>

namespace indoorfuse::orientation {

Status EnuFrameConfig::validate() const {
  if (!is_finite(initial_heading_rad) || !is_finite(forward_yaw_offset_rad) || !is_finite(gravity_mps2) ||
      !(gravity_mps2 > 0)) {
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
    } else if (config_.alignment == FrameAlignment::kReferenceIsEnu) {
      enu_q_ref_ = Quaternion::identity();
    } else {
      enu_q_ref_ = Quaternion::from_yaw(config_.initial_heading_rad) * q.conjugate();
    }
    initialised_ = true;
  }
  enu_q_body_ = (enu_q_ref_ * q).normalized();
  return Status::kOk;
}

Real EnuFrame::heading_rad() const {
  if (config_.forward_yaw_offset_rad == Real(0)) return wrap_two_pi(enu_q_body_.yaw_rad());
  // The walking direction is a body axis other than x: its horizontal bearing in ENU.
  const Real c = std::cos(config_.forward_yaw_offset_rad), s = std::sin(config_.forward_yaw_offset_rad);
  const Vec3 forward = enu_q_body_.rotate({c, s, 0});
  return wrap_two_pi(std::atan2(forward.y, forward.x));
}

Status EnuFrame::linear_acceleration(const Vec3& accel_body_mps2, Vec3* accel_enu_mps2) const {
  if (!initialised_) return Status::kNoData;
  if (!accel_body_mps2.finite()) return Status::kNonFiniteInput;
  *accel_enu_mps2 = to_enu(accel_body_mps2) - Vec3{0, 0, config_.gravity_mps2};
  return Status::kOk;
}

}  // namespace indoorfuse::orientation
