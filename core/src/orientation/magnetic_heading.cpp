#include "indoorfuse/orientation/magnetic_heading.hpp"

#include <cmath>

#include "indoorfuse/base/quaternion.hpp"

namespace indoorfuse::orientation {

Status MagneticHeadingConfig::validate() const {
  auto positive = [](Real v) { return is_finite(v) && v > 0; };
  if (!positive(time_constant_s) || !positive(field_tolerance) || !positive(dip_tolerance_rad) ||
      !positive(innovation_gate_rad) || !positive(reference_s) || !positive(relearn_s) || !positive(anchor_s) ||
      !(max_drift_rate_rps >= 0) || !is_finite(max_drift_rate_rps)) {
    return Status::kInvalidConfig;
  }
  if (!is_finite(field_ut) || field_ut < 0) return Status::kInvalidConfig;
  if (!is_finite(dip_rad) || std::fabs(dip_rad) > kPi / 2) return Status::kInvalidConfig;
  return Status::kOk;
}

MagneticHeadingAid::MagneticHeadingAid(const MagneticHeadingConfig& config)
    : config_(config),
      reference_ready_(config.field_ut > 0),
      ref_field_ut_(config.field_ut),
      ref_dip_rad_(config.dip_rad) {}

Status MagneticHeadingAid::update(Timestamp t, const Vec3& b) {
  if (!b.finite()) return Status::kNonFiniteInput;
  if (started_ && t < last_t_) return Status::kTimeNotMonotonic;
  if (!started_) {
    started_ = true;
    first_t_ = t;
    last_t_ = t;
    last_accepted_t_ = t;
  }
  const Real dt = static_cast<Real>((t - last_t_).seconds());
  last_t_ = t;
  if (config_.field_ut == 0 && reference_ready_ &&
      (t - last_accepted_t_).seconds() > static_cast<double>(config_.relearn_s)) {
    // A learned reference that accepts nothing was learned next to a disturbance: start over
    // (the drift estimated so far is kept; the next anchor is taken relative to it).
    reference_ready_ = false;
    first_t_ = t;
    ref_field_ut_ = 0;
    anchored_ = anchoring_ = false;
    anchor_c_ = anchor_s_ = 0;
    ++relearned_;
  }
  // The rate (0 until the loop has run) carries the drift on, through refused samples too (but
  // not across a gap in the samples longer than the loop's time constant).
  drift_rad_ = wrap_pi(drift_rad_ + drift_rate_rps_ * std::fmin(dt, config_.time_constant_s));
  const Real horizontal = std::sqrt(b.x * b.x + b.y * b.y);
  const Real field = std::sqrt(horizontal * horizontal + b.z * b.z);
  if (!(field > Real(1))) {  // no field at all: a dead sensor, not the Earth's (25-65 uT)
    ++refused_;
    return Status::kOk;
  }
  const Real dip = std::atan2(-b.z, horizontal);
  if (!reference_ready_) {
    // Learning: every sample, as an exponential average, for reference_s.
    if (ref_field_ut_ == 0) {
      ref_field_ut_ = field;
      ref_dip_rad_ = dip;
    } else {
      const Real a = dt / (config_.reference_s + dt);
      ref_field_ut_ += a * (field - ref_field_ut_);
      ref_dip_rad_ += a * (dip - ref_dip_rad_);
    }
    if ((t - first_t_).seconds() >= static_cast<double>(config_.reference_s)) {
      reference_ready_ = true;
      last_accepted_t_ = t;  // the relearning clock starts now
    }
    return Status::kOk;
  }
  if (!(std::fabs(field - ref_field_ut_) <= config_.field_tolerance * ref_field_ut_) ||
      !(std::fabs(dip - ref_dip_rad_) <= config_.dip_tolerance_rad) || !(horizontal > Real(0.5))) {
    ++refused_;
    return Status::kOk;
  }
  const Real theta = std::atan2(b.y, b.x);
  if (!anchored_) {
    if (!anchoring_) {
      anchoring_ = true;
      anchor_start_ = t;
    }
    anchor_c_ += std::cos(theta - drift_rad_);
    anchor_s_ += std::sin(theta - drift_rad_);
    ++accepted_;
    last_accepted_t_ = t;
    if ((t - anchor_start_).seconds() >= static_cast<double>(config_.anchor_s)) {
      anchored_ = true;
      anchor_rad_ = std::atan2(anchor_s_, anchor_c_);
    }
    return Status::kOk;
  }
  const Real innovation = wrap_pi(theta - anchor_rad_ - drift_rad_);
  if (!(std::fabs(innovation) <= config_.innovation_gate_rad)) {
    ++refused_;
    return Status::kOk;
  }
  // A critically damped second-order loop of natural period time_constant_s: the drift and its
  // rate (a gyro bias drifts the heading at a constant rate, which a first-order average would
  // follow a time constant late). Gains by the time since the last accepted sample, capped so
  // that after a long disturbance the first good sample does not jump the heading.
  const Real gap = std::fmin(static_cast<Real>((t - last_accepted_t_).seconds()), config_.time_constant_s);
  const Real w = Real(1) / config_.time_constant_s;
  drift_rad_ = wrap_pi(drift_rad_ + std::fmin(Real(2) * w * gap, Real(0.5)) * innovation);
  const Real limit = config_.max_drift_rate_rps;
  drift_rate_rps_ = std::fmax(-limit, std::fmin(limit, drift_rate_rps_ + w * w * gap * innovation));
  last_accepted_t_ = t;
  ++accepted_;
  if (config_.field_ut == 0) {
    // The learned reference keeps following the undisturbed field, slowly (over relearn_s).
    const Real a = gap / (config_.relearn_s + gap);
    ref_field_ut_ += a * (field - ref_field_ut_);
    ref_dip_rad_ += a * (dip - ref_dip_rad_);
  }
  return Status::kOk;
}

}  // namespace indoorfuse::orientation
