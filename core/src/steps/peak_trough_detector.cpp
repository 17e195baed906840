#include "indoorfuse/steps/peak_trough_detector.hpp"

#include <algorithm>
#include <cmath>

namespace indoorfuse::steps {

Status PeakTroughConfig::validate() const {
  if (!is_finite(min_swing_mps2) || !(min_swing_mps2 > 0)) return Status::kInvalidConfig;
  if (min_step_interval < Duration()) return Status::kInvalidConfig;
  if (!is_finite(weinberg_kappa) || !(weinberg_kappa > 0)) return Status::kInvalidConfig;
  if (!(adaptive_fraction >= 0 && adaptive_fraction <= 1)) return Status::kInvalidConfig;
  if (!(adaptive_floor_share > 0 && adaptive_floor_share <= 1)) return Status::kInvalidConfig;
  if (!is_finite(adaptive_window_s) || !(adaptive_window_s > 0)) return Status::kInvalidConfig;
  return Status::kOk;
}

Real weinberg_length_m(Real swing_mps2, Real kappa) {
  if (!(swing_mps2 > 0)) return 0;
  return kappa * std::sqrt(std::sqrt(swing_mps2));
}

PeakTroughDetector::PeakTroughDetector(const PeakTroughConfig& config)
    : config_(config), config_ok_(config.validate() == Status::kOk) {}

void PeakTroughDetector::reset() {
  state_ = State::kSeekPeak;
  started_ = false;
  have_step_ = false;
  steps_ = 0;
  mean_ = 0;
  mean_square_ = 0;
  last_step_ = StepEvent{};
}

Real PeakTroughDetector::threshold_mps2() const {
  if (!(config_.adaptive_fraction > 0)) return config_.min_swing_mps2;
  // A sinusoidal gait of peak-to-trough swing S has an RMS of S / (2 sqrt 2).
  // About its running mean: an offset (a tilt error leaking gravity) is no swing.
  const Real variance = std::max(Real(0), mean_square_ - mean_ * mean_);
  const Real swing = Real(2.8284271247461903) * std::sqrt(variance);
  return std::clamp(config_.adaptive_fraction * swing, config_.adaptive_floor_share * config_.min_swing_mps2,
                    config_.min_swing_mps2);
}

Status PeakTroughDetector::update(Real a, Timestamp t, bool* step_detected) {
  *step_detected = false;
  if (!config_ok_) return Status::kInvalidConfig;
  if (!is_finite(a)) return Status::kNonFiniteInput;
  if (started_ && t < last_t_) return Status::kTimeNotMonotonic;
  if (started_ && config_.adaptive_fraction > 0) {
    // EWMAs of a and a^2 with the sample's own weight (irregular rates are fine; a gap of more than a
    // window forgets the past).
    const Real w = std::min(Real(1), static_cast<Real>((t - last_t_).us()) * Real(1e-6) / config_.adaptive_window_s);
    mean_ += w * (a - mean_);
    mean_square_ += w * (a * a - mean_square_);
  }
  last_t_ = t;
  if (!started_) {
    started_ = true;
    extreme_ = a;
    extreme_t_ = t;
    valley_ = a;
    mean_ = a;
    mean_square_ = a * a;
    return Status::kOk;
  }
  if (a < valley_) valley_ = a;
  const Real swing_needed = threshold_mps2();

  if (state_ == State::kSeekPeak) {
    if (a > extreme_) {
      extreme_ = a;
      extreme_t_ = t;
    } else if (extreme_ - a > swing_needed) {
      const bool far_enough = !have_step_ || (extreme_t_ - last_step_t_) >= config_.min_step_interval;
      if (far_enough) {
        last_step_.t = extreme_t_;
        last_step_.peak_mps2 = extreme_;
        last_step_.trough_mps2 = valley_;
        last_step_.length_m = weinberg_length_m(extreme_ - valley_, config_.weinberg_kappa);
        last_step_.index = steps_++;
        last_step_t_ = extreme_t_;
        have_step_ = true;
        valley_ = a;
        *step_detected = true;
      }
      state_ = State::kSeekTrough;
      extreme_ = a;
      extreme_t_ = t;
    }
  } else {
    if (a < extreme_) {
      extreme_ = a;
      extreme_t_ = t;
    } else if (a - extreme_ > swing_needed) {
      state_ = State::kSeekPeak;
      extreme_ = a;
      extreme_t_ = t;
    }
  }
  return Status::kOk;
}

}  // namespace indoorfuse::steps
