// Step detection by alternating peak and trough search on a filtered acceleration signal
// (seed report section 4.4, Algorithm 5), with Weinberg step length (eq. 35).
//
// The seed's pseudo-code mixes two names for each threshold (Delta tau / tau_min, Delta a /
// delta_a) and resets its running extrema inconsistently between the two branches. This is one
// state machine with two states:
//
//   kSeekPeak:   track the running maximum. When the signal has fallen more than
//                `min_swing_mps2` below it, the maximum is a peak. A peak at least
//                `min_step_interval` after the previous counted peak is a step, with amplitude
//                (peak - lowest value since that previous peak); a peak sooner than that is a
//                ripple of the same step and is not counted. Either way -> kSeekTrough.
//   kSeekTrough: track the running minimum. When the signal has risen more than
//                `min_swing_mps2` above it, the minimum is a trough -> kSeekPeak.
//
// Adaptive swing (`adaptive_fraction` > 0): the swing a peak or trough must clear follows the
// signal. The detector keeps the signal's running RMS about its running mean over
// `adaptive_window_s` (EWMAs of a and a^2);
// a gait of peak-to-trough swing S has an RMS of about S / (2 sqrt 2), so the threshold is
//   clamp(adaptive_fraction * 2 sqrt(2) * RMS, adaptive_floor_share * Delta a, Delta a):
// never above the fixed Delta a (a strong gait is detected as before), down to the floor for a
// soft one (another phone, another carry, a slow walker) that never swings by Delta a.
//
// Defaults are the seed's: Delta a = 1 m/s^2, Delta tau = 300 ms. Step length (eq. 35):
//   L = kappa * (a_peak - a_trough)^(1/4), kappa = 0.5309 (seed section 4.4).
// A step is reported at the time of its peak.
#pragma once

#include <cstdint>

#include "indoorfuse/base/real.hpp"
#include "indoorfuse/base/status.hpp"
#include "indoorfuse/base/time.hpp"

namespace indoorfuse::steps {

struct PeakTroughConfig {
  Real min_swing_mps2 = Real(1.0);                      ///< Delta a.
  Duration min_step_interval = Duration::from_ms(300);  ///< Delta tau.
  Real weinberg_kappa = Real(0.5309);
  /// Share of the running swing a step must clear (0: the fixed Delta a alone).
  Real adaptive_fraction = Real(0);
  Real adaptive_floor_share = Real(0.5);  ///< ... and never below this share of Delta a.
  Real adaptive_window_s = Real(2.0);    ///< Time constant of the running RMS.

  [[nodiscard]] Status validate() const;
};

struct StepEvent {
  Timestamp t;               ///< Time of the peak.
  Real peak_mps2 = 0;
  Real trough_mps2 = 0;      ///< Lowest value between the previous step's peak and this one.
  Real length_m = 0;         ///< Weinberg estimate.
  std::uint32_t index = 0;   ///< 0 for the first step.
};

/// Weinberg step length of seed eq. 35; 0 for a non-positive swing.
Real weinberg_length_m(Real swing_mps2, Real kappa);

class PeakTroughDetector {
 public:
  explicit PeakTroughDetector(const PeakTroughConfig& config = {});

  /// Feeds one filtered sample. Returns kOk and sets *step_detected. Refuses non-finite input
  /// and time going backwards (kNonFiniteInput, kTimeNotMonotonic), state unchanged.
  [[nodiscard]] Status update(Real accel_mps2, Timestamp t, bool* step_detected);

  /// The step reported by the last update() that set *step_detected.
  const StepEvent& last_step() const { return last_step_; }
  std::uint32_t step_count() const { return steps_; }
  /// The swing a peak or trough must clear now: Delta a, or the adaptive threshold.
  Real threshold_mps2() const;
  void reset();

 private:
  enum class State : unsigned char { kSeekPeak, kSeekTrough };

  PeakTroughConfig config_;
  bool config_ok_;
  State state_ = State::kSeekPeak;
  bool started_ = false;
  bool have_step_ = false;
  Real extreme_ = 0;       // running max (kSeekPeak) or min (kSeekTrough)
  Timestamp extreme_t_;
  Real valley_ = 0;        // lowest value since the last counted peak
  Timestamp last_step_t_;
  Timestamp last_t_;
  std::uint32_t steps_ = 0;
  Real mean_ = 0;          // running mean of a (adaptive threshold)
  Real mean_square_ = 0;   // running mean of a^2
  StepEvent last_step_;
};

}  // namespace indoorfuse::steps
