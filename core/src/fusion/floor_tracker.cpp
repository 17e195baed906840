#include "indoorfuse/fusion/floor_tracker.hpp"

#include <cmath>

namespace indoorfuse::fusion {

Status FloorTrackerConfig::validate() const {
  if (!is_finite(floor_height_m) || !(floor_height_m > Real(0.5)) || !(floor_height_m < 50)) return Status::kInvalidConfig;
  if (!is_finite(smoothing_s) || !(smoothing_s >= 0)) return Status::kInvalidConfig;
  if (!is_finite(switch_fraction) || !(switch_fraction > Real(0.5)) || !(switch_fraction < 1)) return Status::kInvalidConfig;
  if (!is_finite(level_tracking_s) || !(level_tracking_s > 0)) return Status::kInvalidConfig;
  if (!is_finite(beacon_loss_db) || !(beacon_loss_db >= 0) || !is_finite(beacon_loss_extra_db) ||
      !(beacon_loss_extra_db >= 0)) {
    return Status::kInvalidConfig;
  }
  return Status::kOk;
}

FloorTracker::FloorTracker(const FloorTrackerConfig& config) : config_(config), floor_(config.start_floor) {}

Status FloorTracker::on_pressure(Timestamp t, Real pressure_hpa) {
  if (!is_finite(pressure_hpa)) return Status::kNonFiniteInput;
  if (!(pressure_hpa > 100) || !(pressure_hpa < 1200)) return Status::kInvalidArgument;
  if (started_ && t < last_t_) return Status::kTimeNotMonotonic;
  if (!started_) {
    started_ = true;
    last_t_ = t;
    p0_hpa_ = pressure_hpa;
    altitude_m_ = 0;
    level_m_ = 0;
    floor_ = config_.start_floor;
    return Status::kOk;
  }
  const Real dt = static_cast<Real>((t - last_t_).seconds());
  last_t_ = t;
  const Real h = Real(44330.8) * (Real(1) - std::pow(pressure_hpa / p0_hpa_, Real(0.190263)));
  const Real a = config_.smoothing_s > 0 ? dt / (config_.smoothing_s + dt) : Real(1);
  altitude_m_ += a * (h - altitude_m_);
  const Real storey = config_.floor_height_m;
  const Real limit = config_.switch_fraction * storey;
  bool changed = false;
  while (altitude_m_ - level_m_ > limit) {
    ++floor_;
    level_m_ += storey;
    changed = true;
  }
  while (level_m_ - altitude_m_ > limit) {
    --floor_;
    level_m_ -= storey;
    changed = true;
  }
  if (changed) {
    ++changes_;
  } else {
    level_m_ += (dt / (config_.level_tracking_s + dt)) * (altitude_m_ - level_m_);
  }
  return Status::kOk;
}

}  // namespace indoorfuse::fusion
