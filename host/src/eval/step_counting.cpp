#include "indoorfuse/host/eval/step_counting.hpp"

#include "indoorfuse/base/status.hpp"
#include "indoorfuse/fusion/localizer.hpp"
#include "indoorfuse/steps/weinberg_calibration.hpp"
#include "indoorfuse/host/io/input_error.hpp"
#include "indoorfuse/fusion/inertial_front_end.hpp"

namespace indoorfuse::host {

StepCountOptions default_step_count_options() {
  StepCountOptions o;
  o.detector.filter.order = 4;
  o.detector.filter.cutoff_hz = 3.0;
  o.detector.filter.prewarp = true;
  return o;
}

StepCountResult count_steps(const ImuLog& log, const StepCountOptions& options) {
  if (!log.has_accel) throw InputError(log.path, 0, "step counting needs accelerometer columns");
  StepCountResult result;
  result.rate_hz = log.rate_hz();
  steps::StepDetectorConfig cfg = options.detector;
  cfg.filter.rate_hz = result.rate_hz;
  const bool vertical = options.signal == StepSignal::kVertical ||
                        (options.signal == StepSignal::kAuto && log.has_orientation);
  if (vertical && !log.has_orientation) {
    throw InputError(log.path, 0, "vertical step detection needs an orientation (qw,qx,qy,qz)");
  }
  result.signal_used = vertical ? StepSignal::kVertical : StepSignal::kMagnitude;
  cfg.detector.min_swing_mps2 = options.min_swing_mps2
                                    ? *options.min_swing_mps2
                                    : (vertical ? kVerticalMinSwingMps2 : kMagnitudeMinSwingMps2);

  if (cfg.validate() != Status::kOk) {
    throw InputError(log.path, 0,
                     "step detector settings are invalid for this log (sample rate " +
                         std::to_string(result.rate_hz) + " Hz): need 0 < cutoff < rate / 2, "
                         "order 1-8, swing > 0, interval >= 0");
  }
  // The engine's own inertial front end: with the log's quaternions the vertical ENU signal,
  // without them (none fed) the |a| detector.
  fusion::InertialFrontEndConfig front;
  front.steps = cfg;
  front.magnitude_min_swing_mps2 = cfg.detector.min_swing_mps2;
  fusion::InertialFrontEnd inertial(front);
  for (std::size_t i = 0; i < log.samples.size(); ++i) {
    const ImuSample& s = log.samples[i];
    const Timestamp t = Timestamp::from_seconds(s.t_s);
    Status st = vertical ? inertial.on_orientation(t, *s.ref_q_body) : Status::kOk;
    bool step = false;
    fusion::Step unused;
    if (st == Status::kOk) st = inertial.on_accel(t, s.accel_mps2, &step, &unused);
    if (step) result.steps.push_back(inertial.last_step_event());
    if (st != Status::kOk) {
      throw InputError(log.path, 0,
                       std::string("sample ") + std::to_string(i + 1) + " refused: " + to_string(st));
    }
  }
  return result;
}

std::optional<Real> calibrated_step_scale_sigma(const std::vector<Real>& per_walk_kappa) {
  const Real prior = fusion::LocalizerConfig::preset(fusion::Mode::kBest).pf.filter.step_scale_init_sigma;
  Real spread = 0;
  if (steps::kappa_scale_spread(Span<const Real>(per_walk_kappa.data(), per_walk_kappa.size()), prior, &spread) !=
      Status::kOk) {
    return std::nullopt;
  }
  return spread;
}

}  // namespace indoorfuse::host
