#include "indoorfuse/steps/step_detector.hpp"

#include <cmath>

namespace indoorfuse::steps {
namespace {

imu::SosFilter make_filter(const StepDetectorConfig& config, Status* status) {
  imu::ButterworthDesign design;
  *status = imu::design_butterworth_lowpass(config.filter, &design);
  if (*status != Status::kOk) return imu::SosFilter();
  *status = config.validate();
  return imu::SosFilter(design);
}

}  // namespace

Status StepDetectorConfig::validate() const {
  if (filter.validate() != Status::kOk || detector.validate() != Status::kOk) {
    return Status::kInvalidConfig;
  }
  if (!is_finite(gravity_tracking_s) || !(gravity_tracking_s > 0)) return Status::kInvalidConfig;
  return Status::kOk;
}

VerticalStepDetector::VerticalStepDetector(const StepDetectorConfig& config)
    : config_status_(Status::kOk), detector_(config.detector) {
  filter_ = make_filter(config, &config_status_);
}

Status VerticalStepDetector::update(Real a, Timestamp t, bool* step_detected) {
  *step_detected = false;
  if (config_status_ != Status::kOk) return Status::kInvalidConfig;
  if (!is_finite(a)) return Status::kNonFiniteInput;
  if (!started_) {
    filter_.reset_to(a);
    started_ = true;
  }
  const Real y = filter_.process(a);
  const Status st = detector_.update(y, t, step_detected);
  if (st == Status::kOk) filtered_ = y;
  return st;
}

MagnitudeStepDetector::MagnitudeStepDetector(const StepDetectorConfig& config)
    : config_status_(Status::kOk), detector_(config.detector) {
  filter_ = make_filter(config, &config_status_);
  if (config_status_ == Status::kOk) {
    // First-order mean tracker with time constant tau at the configured rate.
    const double dt = 1.0 / config.filter.rate_hz;
    mean_alpha_ = static_cast<Real>(1.0 - std::exp(-dt / static_cast<double>(config.gravity_tracking_s)));
  }
}

Status MagnitudeStepDetector::update(const Vec3& accel, Timestamp t, bool* step_detected) {
  *step_detected = false;
  if (config_status_ != Status::kOk) return Status::kInvalidConfig;
  if (!accel.finite()) return Status::kNonFiniteInput;
  const Real norm = accel.norm();
  if (!started_) {
    mean_norm_ = norm;
    filter_.reset_to(0);
    started_ = true;
  }
  mean_norm_ += mean_alpha_ * (norm - mean_norm_);
  const Real y = filter_.process(norm - mean_norm_);
  const Status st = detector_.update(y, t, step_detected);
  if (st == Status::kOk) filtered_ = y;
  return st;
}

}  // namespace indoorfuse::steps
