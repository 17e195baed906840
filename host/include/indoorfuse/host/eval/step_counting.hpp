// Runs the core's step detectors over a whole accelerometer log.
#pragma once

#include <optional>
#include <vector>

#include "indoorfuse/host/io/imu_logs.hpp"
#include "indoorfuse/steps/step_detector.hpp"

namespace indoorfuse::host {

enum class StepSignal { kAuto, kVertical, kMagnitude };

/// Delta a for the vertical ENU signal: the seed's 1 m/s^2 (section 4.4).
constexpr Real kVerticalMinSwingMps2 = Real(1.0);
/// Delta a for the |a| signal of orientation-free phone logs. |a| carries the horizontal
/// accelerations of the gait too, so its swings are larger; 2 m/s^2 is the middle of the range
/// (1.75-3.0 m/s^2) over which the step-count error on the Navigine and Oxford logs stays
/// within 3 steps per dataset (docs/benchmarks.md has the sweep).
constexpr Real kMagnitudeMinSwingMps2 = Real(2.0);

struct StepCountOptions {
  StepSignal signal = StepSignal::kAuto;  ///< Auto: vertical ENU if the log has orientation.
  steps::StepDetectorConfig detector;     ///< filter.rate_hz is replaced by the log's rate.
  /// Delta a; when unset, kVerticalMinSwingMps2 or kMagnitudeMinSwingMps2 by signal.
  std::optional<Real> min_swing_mps2;
};

/// Default options for counting steps in logs: the seed's detector (4th-order Butterworth at
/// 3 Hz, Delta tau = 300 ms) with the filter pre-warped, Delta a by signal.
StepCountOptions default_step_count_options();

struct StepCountResult {
  std::vector<steps::StepEvent> steps;
  StepSignal signal_used = StepSignal::kMagnitude;
  double rate_hz = 0;
};

/// Throws InputError for a log the detector refuses (bad config for its rate, bad sample).
StepCountResult count_steps(const ImuLog& log, const StepCountOptions& options);

/// `best`'s step-scale prior for a walk whose kappa came from calibration walks with these own
/// kappas: steps::kappa_scale_spread with best's preset spread as the prior (decision 0018).
/// nullopt below two walks or on a kappa the pooling refuses.
std::optional<Real> calibrated_step_scale_sigma(const std::vector<Real>& per_walk_kappa);

}  // namespace indoorfuse::host
