// From a device orientation quaternion to ENU acceleration and heading (seed report section
// 4.2, Algorithm 4, eq. 29-32).
//
// The input is the device's rotation from body to its own reference frame, `ref_q_body`: the
// BNO085 game rotation vector, or the output of MahonyAhrs. That frame has z up but an
// arbitrary yaw, so the ENU frame of a walk is defined from the first quaternion:
//  * FrameAlignment::kYawOnly (default): ENU is the reference frame turned about z so that the
//    device's initial heading equals `initial_heading_rad`. Tilt comes from the quaternion, so
//    gravity removal stays right when the device starts tilted.
//  * FrameAlignment::kInitialAttitude: the seed's choice (Algorithm 4 line 3): the whole initial
//    attitude defines ENU; exact only when the device starts level.
// Heading psi is the yaw of the body x axis in ENU, anticlockwise from east, in [0, 2 pi).
// Gravity removal: a_enu = enu_q_body a_body enu_q_body*, linear = a_enu - (0, 0, g): the
// accelerometer measures the reaction to gravity, +g upward at rest.
#pragma once

#include "indoorfuse/base/quaternion.hpp"
#include "indoorfuse/base/real.hpp"
#include "indoorfuse/base/status.hpp"
#include "indoorfuse/base/vec3.hpp"

namespace indoorfuse::orientation {

enum class FrameAlignment : unsigned char {
  kYawOnly,          ///< ENU = the reference turned so the initial heading is initial_heading_rad.
  kInitialAttitude,  ///< The seed's: the whole initial attitude is ENU.
  kReferenceIsEnu,   ///< The quaternion's reference already is ENU (Android's rotation vector).
};

struct EnuFrameConfig {
  FrameAlignment alignment = FrameAlignment::kYawOnly;
  Real initial_heading_rad = 0;  ///< Heading the device's x axis has at the first quaternion.
  /// Walking direction relative to the body x axis, anticlockwise: 0 when x points forward,
  /// pi/2 for a phone held flat with its top forward (+y).
  Real forward_yaw_offset_rad = 0;
  Real gravity_mps2 = Real(9.80665);
  Real max_norm_error = Real(0.1);  ///< Quaternions whose norm is off by more are refused.

  [[nodiscard]] Status validate() const;
};

class EnuFrame {
 public:
  explicit EnuFrame(const EnuFrameConfig& config = {});

  /// Feeds the device quaternion ref_q_body (normalised here). The first call defines ENU.
  /// kNonFiniteInput / kInvalidArgument (norm far from 1) refuse it, state unchanged.
  [[nodiscard]] Status update_orientation(const Quaternion& ref_q_body);

  bool initialised() const { return initialised_; }
  /// enu_q_body of the latest orientation.
  const Quaternion& enu_q_body() const { return enu_q_body_; }
  /// Heading psi in [0, 2 pi) (seed eq. 32) of the walking direction (body x plus the
  /// configured forward offset).
  Real heading_rad() const;
  /// Body acceleration rotated into ENU (seed eq. 30), gravity included.
  Vec3 to_enu(const Vec3& accel_body_mps2) const { return enu_q_body_.rotate(accel_body_mps2); }
  /// Gravity-free ENU acceleration (seed eq. 31). kNoData before the first orientation.
  [[nodiscard]] Status linear_acceleration(const Vec3& accel_body_mps2, Vec3* accel_enu_mps2) const;

 private:
  EnuFrameConfig config_;
  bool config_ok_;
  bool initialised_ = false;
  Quaternion enu_q_ref_;
  Quaternion enu_q_body_;
};

}  // namespace indoorfuse::orientation
