// Step-detector flags shared by `steps` and `calibrate weinberg`.
#pragma once

#include <CLI/CLI.hpp>
#include <optional>
#include <stdexcept>
#include <string>

#include "indoorfuse/host/eval/step_counting.hpp"

namespace indoorfuse::apps {

struct StepDetectorFlags {
  std::string signal = "auto";
  double cutoff_hz = 3.0;
  int order = 4;
  std::optional<double> min_swing_mps2;
  double min_interval_ms = 300.0;
  double kappa = 0.5309;
  bool seed_filter = false;
  double adaptive = 0.0;
  double adaptive_floor = 0.5;

  void add_to(CLI::App& cmd) {
    cmd.add_option("--signal", signal,
                   "auto (vertical ENU when the log has qw..qz, else |a|), vertical, magnitude")
        ->check(CLI::IsMember({"auto", "vertical", "magnitude"}))
        ->capture_default_str();
    cmd.add_option("--cutoff-hz", cutoff_hz, "Butterworth low-pass cutoff")->capture_default_str();
    cmd.add_option("--order", order, "Butterworth order")->capture_default_str();
    cmd.add_option("--min-swing", min_swing_mps2,
                   "Delta a: peak/trough swing [m/s^2] (default 1 for vertical, 2 for |a|)");
    cmd.add_option("--min-interval-ms", min_interval_ms, "Delta tau: minimum time between steps")
        ->capture_default_str();
    cmd.add_option("--kappa", kappa, "Weinberg coefficient")->capture_default_str();
    cmd.add_option("--adaptive", adaptive,
                   "Adaptive swing: a step clears this share of the running swing, at most Delta a "
                   "(0 = the fixed Delta a; docs/decisions/0008-adaptive-steps.md)")
        ->check(CLI::Range(0.0, 1.0))
        ->capture_default_str();
    cmd.add_option("--adaptive-floor", adaptive_floor, "The adaptive threshold's lower limit, a share of Delta a")
        ->check(CLI::Range(0.01, 1.0))
        ->capture_default_str();
    cmd.add_flag("--seed-filter", seed_filter,
                 "Use the seed's Tustin design without pre-warping (appendix A)");
  }

  host::StepCountOptions to_options() const {
    host::StepCountOptions o = host::default_step_count_options();
    o.signal = signal == "vertical"    ? host::StepSignal::kVertical
               : signal == "magnitude" ? host::StepSignal::kMagnitude
                                       : host::StepSignal::kAuto;
    o.detector.filter.cutoff_hz = cutoff_hz;
    o.detector.filter.order = order;
    o.detector.filter.prewarp = !seed_filter;
    if (min_swing_mps2) o.min_swing_mps2 = static_cast<Real>(*min_swing_mps2);
    // Checked before the conversion: a NaN or huge value has no microsecond count.
    if (!(min_interval_ms >= 0 && min_interval_ms <= 3.6e6)) {
      throw std::invalid_argument("--min-interval-ms must be a number of milliseconds in [0, 3600000]");
    }
    o.detector.detector.min_step_interval =
        Duration::from_us(static_cast<std::int64_t>(min_interval_ms * 1000.0));
    o.detector.detector.weinberg_kappa = static_cast<Real>(kappa);
    o.detector.detector.adaptive_fraction = static_cast<Real>(adaptive);
    o.detector.detector.adaptive_floor_share = static_cast<Real>(adaptive_floor);
    return o;
  }
};

}  // namespace indoorfuse::apps
