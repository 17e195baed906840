// Step counting on the Navigine pedometer logs and the Oxford Step Counter files.
#include "accuracy_protocols.hpp"
#include "indoorfuse/fusion/inertial_front_end.hpp"
#include "indoorfuse/host/eval/beacon_fits.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "indoorfuse/fusion/localizer.hpp"
#include "indoorfuse/host/io/csv.hpp"
#include "indoorfuse/host/import/importers.hpp"
#include "indoorfuse/host/eval/imu_calibration.hpp"
#include "indoorfuse/host/io/imu_logs.hpp"
#include "indoorfuse/host/io/input_error.hpp"
#include "indoorfuse/host/runtime/replay.hpp"
#include "indoorfuse/host/eval/report.hpp"
#include "indoorfuse/host/eval/step_counting.hpp"
#include "indoorfuse/orientation/mahony_ahrs.hpp"
#include "indoorfuse/ranging/path_loss_fit.hpp"
#include "indoorfuse/steps/step_detector.hpp"
#include "indoorfuse/steps/weinberg_calibration.hpp"
#include "indoorfuse/trilateration/trilaterator.hpp"

namespace indoorfuse::host::detail {

/// The |a| detector's Delta a chosen leave-one-log-out: for each log, the grid value with the
/// least summed error over the other logs (ties to the value nearest the shipped default), and
/// that log's error with it. `error[log][g]`: lower is better. Returns the held-out errors.
std::vector<double> leave_one_log_out(const std::vector<std::vector<double>>& error, const std::vector<double>& grid,
                                      double default_value) {
  std::vector<double> out;
  for (std::size_t i = 0; i < error.size(); ++i) {
    std::size_t best = 0;
    double best_sum = 0;
    for (std::size_t g = 0; g < grid.size(); ++g) {
      double sum = 0;
      for (std::size_t j = 0; j < error.size(); ++j) sum += j == i ? 0 : error[j][g];
      const bool better = g == 0 || sum < best_sum - 1e-12 ||
                          (std::fabs(sum - best_sum) <= 1e-12 &&
                           std::fabs(grid[g] - default_value) < std::fabs(grid[best] - default_value));
      if (better) {
        best = g;
        best_sum = sum;
      }
    }
    out.push_back(error[i][best]);
  }
  return out;
}

/// Delta a values the leave-one-log-out rows choose from, m/s^2.
const std::vector<double> kSwingGrid = {1.0, 1.25, 1.5, 1.75, 2.0, 2.25, 2.5, 2.75, 3.0, 3.5};

/// Steps detected in `log` with the default options and the |a| detector's Delta a = swing.
double steps_with_swing(const ImuLog& log, double swing) {
  StepCountOptions o = default_step_count_options();
  o.min_swing_mps2 = static_cast<Real>(swing);
  return static_cast<double>(count_steps(log, o).steps.size());
}

/// Adaptive-swing fractions the leave-one-log-out rows choose from (0: the fixed Delta a);
/// docs/decisions/0008-adaptive-steps.md.
const std::vector<double> kAdaptiveGrid = {0.0, 0.3, 0.5, 0.7, 0.9, 1.0};

/// Steps detected in `log` with the default Delta a and the adaptive swing at `fraction`.
double steps_with_adaptive(const ImuLog& log, double fraction) {
  StepCountOptions o = default_step_count_options();
  o.detector.detector.adaptive_fraction = static_cast<Real>(fraction);
  return static_cast<double>(count_steps(log, o).steps.size());
}

const char* const kAdaptiveProtocol =
    "magnitude detector with the default Delta a and an adaptive swing (a share of the running "
    "swing, floor half of Delta a) chosen leave-one-log-out (grid 0-1, 0 = fixed)";

void navigine_protocol(const std::string& dir, std::vector<AccuracyRow>* rows) {
  int summed = 0, n = 0;
  std::vector<std::vector<double>> grid_error, adaptive_error;
  for (const ImportedRecording& r : import_dataset("navigine-steps", dir)) {
    const ImuLog& log = *r.imu;  // read once, by the importer
    const int detected =
        static_cast<int>(count_steps(log, default_step_count_options()).steps.size());
    summed += std::abs(detected - *log.true_steps);
    ++n;
    std::vector<double> e;
    for (double g : kSwingGrid) e.push_back(std::fabs(steps_with_swing(log, g) - *log.true_steps));
    grid_error.push_back(e);
    std::vector<double> a;
    for (double f : kAdaptiveGrid) a.push_back(std::fabs(steps_with_adaptive(log, f) - *log.true_steps));
    adaptive_error.push_back(a);
  }
  rows->push_back(
      {"navigine-pedometer-logs", "steps per log vs line-1 truth, default magnitude detector",
       "summed absolute step error", "steps", static_cast<double>(summed), 2.0, "lower", n});
  double lolo = 0;
  for (double e : leave_one_log_out(grid_error, kSwingGrid, static_cast<double>(kMagnitudeMinSwingMps2))) lolo += e;
  rows->push_back({"navigine-pedometer-logs",
                   "steps per log vs line-1 truth, magnitude detector with Delta a chosen leave-one-log-out "
                   "(grid 1-3.5 m/s^2)",
                   "summed absolute step error, leave-one-log-out", "steps", lolo, 2.0, "lower", n});
  double adaptive = 0;
  for (double e : leave_one_log_out(adaptive_error, kAdaptiveGrid, 0.0)) adaptive += e;
  rows->push_back({"navigine-pedometer-logs", std::string("steps per log vs line-1 truth, ") + kAdaptiveProtocol,
                   "summed absolute step error, adaptive swing leave-one-log-out", "steps", adaptive, 2.0,
                   "lower", n});
}

void oxford_protocol(const std::string& dir, std::vector<AccuracyRow>* rows) {
  // Validation files (the peer's figure) and, when present, the optimisation trials apart.
  double acc[2] = {0, 0};
  int n[2] = {0, 0};
  std::vector<std::vector<double>> grid_error, adaptive_error;
  for (const ImportedRecording& r : import_dataset("oxford-steps", dir)) {
    const ImuLog& log = *r.imu;  // read once, by the importer
    if (!log.true_steps || *log.true_steps <= 0) continue;
    const int set = log.layout == "optimisation" ? 1 : 0;
    const double detected =
        static_cast<double>(count_steps(log, default_step_count_options()).steps.size());
    acc[set] += 100.0 * (1.0 - std::fabs(detected - *log.true_steps) / *log.true_steps);
    ++n[set];
    if (set == 0) {
      std::vector<double> e;  // relative count error, %: lower is better
      for (double g : kSwingGrid) e.push_back(100.0 * std::fabs(steps_with_swing(log, g) - *log.true_steps) / *log.true_steps);
      grid_error.push_back(e);
      std::vector<double> a;
      for (double f : kAdaptiveGrid) {
        a.push_back(100.0 * std::fabs(steps_with_adaptive(log, f) - *log.true_steps) / *log.true_steps);
      }
      adaptive_error.push_back(a);
    }
  }
  if (n[0] > 0 || n[1] == 0) {
    rows->push_back({"oxford-step-counter", "step count per file vs foot-sensor truth",
                     "mean step-count accuracy", "%", n[0] ? acc[0] / n[0] : 0, 95.0, "higher",
                     n[0]});
  }
  if (grid_error.size() >= 2) {
    double mean_acc = 0;
    for (double e : leave_one_log_out(grid_error, kSwingGrid, static_cast<double>(kMagnitudeMinSwingMps2))) {
      mean_acc += (100.0 - e) / static_cast<double>(grid_error.size());
    }
    rows->push_back({"oxford-step-counter",
                     "step count per file vs foot-sensor truth, magnitude detector with Delta a chosen "
                     "leave-one-log-out (grid 1-3.5 m/s^2)",
                     "mean step-count accuracy, leave-one-log-out", "%", mean_acc, 95.0, "higher",
                     static_cast<int>(grid_error.size())});
    double adaptive_acc = 0;
    for (double e : leave_one_log_out(adaptive_error, kAdaptiveGrid, 0.0)) {
      adaptive_acc += (100.0 - e) / static_cast<double>(adaptive_error.size());
    }
    rows->push_back({"oxford-step-counter", std::string("step count per file vs foot-sensor truth, ") + kAdaptiveProtocol,
                     "mean step-count accuracy, adaptive swing leave-one-log-out", "%", adaptive_acc, 95.0, "higher",
                     static_cast<int>(adaptive_error.size())});
  }
  if (n[1] > 0) {
    rows->push_back({"oxford-step-counter", "step count per optimisation trial vs its foot sensors",
                     "mean step-count accuracy, optimisation set", "%", acc[1] / n[1], std::nullopt,
                     "higher", n[1]});
  }
}

}  // namespace indoorfuse::host::detail
