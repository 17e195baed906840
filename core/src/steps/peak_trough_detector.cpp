#include "indoorfuse/steps/peak_trough_detector.hpp"

#include <cmath>

namespace indoorfuse::steps {

Status PeakTroughConfig::validate() const {
  if (!is_finite(min_swing_mps2) || !(min_swing_mps2 > 0)) return Status::kInvalidConfig;
  if (min_step_interval < Duration()) return Status::kInvalidConfig;
  if (!is_finite(weinberg_kappa) || !(weinberg_kappa > 0)) return Status::kInvalidConfig;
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
  last_step_ = StepEvent{};
}

Status PeakTroughDetector::update(Real a, Timestamp t, bool* step_detected) {
  *step_detected = false;
  if (!config_ok_) return Status::kInvalidConfig;
  if (!is_finite(a)) return Status::kNonFiniteInput;
  if (started_ && t < last_t_) return Status::kTimeNotMonotonic;
  last_t_ = t;
  if (!started_) {
    started_ = true;
    extreme_ = a;
    extreme_t_ = t;
    valley_ = a;
    return Status::kOk;
  }
  if (a < valley_) valley_ = a;

  if (state_ == State::kSeekPeak) {
    if (a > extreme_) {
      extreme_ = a;
      extreme_t_ = t;
    } else if (extreme_ - a > config_.min_swing_mps2) {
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
    } else if (a - extreme_ > config_.min_swing_mps2) {
      state_ = State::kSeekPeak;
      extreme_ = a;
      extreme_t_ = t;
    }
  }
  return Status::kOk;
}

}  // namespace indoorfuse::steps
