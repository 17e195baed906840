// indoorfuse calibrate pathloss: fits the log-distance model (seed eq. 1, 3) to a sweep.
#include <cstdio>
#include <iostream>
#include <optional>
#include <string>
#include <vector>

#include "commands.hpp"
#include "indoorfuse/host/io/finite_output.hpp"
#include "indoorfuse/host/eval/imu_calibration.hpp"
#include "indoorfuse/host/io/imu_logs.hpp"
#include "indoorfuse/host/eval/step_counting.hpp"
#include "indoorfuse/steps/weinberg_calibration.hpp"
#include "step_options.hpp"
#include "indoorfuse/host/io/input_error.hpp"
#include "indoorfuse/host/io/readers.hpp"
#include "indoorfuse/host/eval/report.hpp"
#include "indoorfuse/ranging/path_loss_fit.hpp"

namespace indoorfuse::apps {
namespace {

struct PathlossOptions {
  std::string input;
  std::optional<double> rssi_at_1m_dbm;
  bool json = false;
};

int run_pathloss(const PathlossOptions& opt) {
  try {
    const auto samples = host::read_pathloss_csv(opt.input);
    const Span<const ranging::RssiDistanceSample> span(samples.data(), samples.size());
    ranging::PathLossFit fit;
    Status st;
    if (opt.rssi_at_1m_dbm) {
      st = ranging::fit_exponent(span, static_cast<Real>(*opt.rssi_at_1m_dbm), &fit);
    } else {
      st = ranging::fit_joint(span, &fit);
    }
    if (st != Status::kOk) {
      throw host::InputError(opt.input, 0,
                             std::string("cannot fit the path-loss model (") + to_string(st) +
                                 "): need samples at two or more distances with RSSI falling "
                                 "with distance");
    }
    std::vector<Real> residuals(samples.size());
    (void)ranging::compute_residuals(fit.model, span,
                                     Span<Real>(residuals.data(), residuals.size()));
    const ErrorStats stats = host::summarize(residuals);
    const char* method = opt.rssi_at_1m_dbm ? "exponent_only" : "joint";

    if (opt.json) {
      nlohmann::json j;
      j["gamma"] = fit.model.exponent;
      j["rssi_at_1m_dbm"] = fit.model.rssi_at_1m_dbm;
      j["gamma_stderr"] = fit.exponent_stderr;
      j["rssi_at_1m_stderr_db"] = fit.rssi_at_1m_stderr_db;
      j["shadowing_sigma_db"] = fit.model.shadowing_sigma_db;
      j["method"] = method;
      j["n"] = fit.n;
      j["residual"] = host::stats_to_json(stats, "db", /*include_rmse=*/true);
      std::cout << host::json_text(j) << "\n";
    } else {
      std::printf("Path-loss fit (%s least squares) of %s, %zu samples\n",
                  opt.rssi_at_1m_dbm ? "exponent-only, seed eq. 3" : "joint", opt.input.c_str(),
                  fit.n);
      std::printf("  gamma (path-loss exponent)  %8.4f  +- %.4f\n",
                  static_cast<double>(fit.model.exponent),
                  static_cast<double>(fit.exponent_stderr));
      std::printf("  RSSI at 1 m                 %8.3f dBm%s",
                  static_cast<double>(fit.model.rssi_at_1m_dbm),
                  opt.rssi_at_1m_dbm ? " (given)\n" : "");
      if (!opt.rssi_at_1m_dbm) {
        std::printf("  +- %.3f\n", static_cast<double>(fit.rssi_at_1m_stderr_db));
      }
      std::printf("  shadowing sigma             %8.3f dB\n",
                  static_cast<double>(fit.model.shadowing_sigma_db));
      std::printf("Residuals, measured - model [dB] (the shape of seed Table 5)\n%s\n%s\n",
                  host::stats_table_header().c_str(),
                  host::stats_table_row("residual", stats).c_str());
    }
    return 0;
  } catch (const host::InputError& e) {
    std::fprintf(stderr, "indoorfuse calibrate pathloss: %s\n", e.what());
    return kExitBadInput;
  }
}

struct ImuCalibrateOptions {
  std::string input;
  std::string format = "csv";
  std::string method = "auto";
  bool json = false;
  host::StillOptions still;
};

nlohmann::json axis_stats_json(const host::AxisStats& s) {
  return {{"mean_rps", {s.mean[0], s.mean[1], s.mean[2]}},
          {"std_rps", {s.std[0], s.std[1], s.std[2]}},
          {"rmse_rps", {s.rmse[0], s.rmse[1], s.rmse[2]}}};
}

int report_error(const char* cmd, const std::exception& e) {
  std::fprintf(stderr, "indoorfuse calibrate %s: %s\n", cmd, e.what());
  return kExitBadInput;
}

int run_accel(const ImuCalibrateOptions& opt) {
  try {
    const host::ImuLog log = host::read_imu_log(opt.input, host::parse_imu_log_format(opt.format));
    const host::AccelCalibrationReport r = host::calibrate_accelerometer(
        log, host::parse_accel_fit_method(opt.method), opt.still);
    const imu::AccelCalibration& c = r.calibration;
    if (opt.json) {
      nlohmann::json j;
      j["bias_mps2"] = {c.bias_mps2.x, c.bias_mps2.y, c.bias_mps2.z};
      j["scale"] = {c.matrix[0][0], c.matrix[1][1], c.matrix[2][2]};
      j["matrix"] = nlohmann::json::array();
      for (const auto& row : c.matrix) j["matrix"].push_back({row[0], row[1], row[2]});
      j["method"] = host::to_string(r.method);
      j["poses"] = r.poses;
      j["before"] = host::stats_to_json(r.before, "mps2", true);
      j["after"] = host::stats_to_json(r.after, "mps2", true);
      std::cout << host::json_text(j) << "\n";
      return 0;
    }
    std::printf("Accelerometer calibration of %s: %s fit over %zu still poses\n", opt.input.c_str(),
                host::to_string(r.method), r.poses);
    std::printf("  bias [m/s^2]   %10.5f %10.5f %10.5f\n", static_cast<double>(c.bias_mps2.x),
                static_cast<double>(c.bias_mps2.y), static_cast<double>(c.bias_mps2.z));
    std::printf("  scale matrix S %10.5f %10.5f %10.5f\n", static_cast<double>(c.matrix[0][0]),
                static_cast<double>(c.matrix[0][1]), static_cast<double>(c.matrix[0][2]));
    for (int i = 1; i < 3; ++i) {
      std::printf("                 %10.5f %10.5f %10.5f\n", static_cast<double>(c.matrix[i][0]),
                  static_cast<double>(c.matrix[i][1]), static_cast<double>(c.matrix[i][2]));
    }
    std::printf("|a| - g over the still samples [m/s^2] (seed Table 7 shape; RMSE %.4f -> %.4f)\n%s\n%s\n%s\n",
                static_cast<double>(r.before.rmse), static_cast<double>(r.after.rmse),
                host::stats_table_header().c_str(), host::stats_table_row("raw", r.before).c_str(),
                host::stats_table_row("calibrated", r.after).c_str());
    return 0;
  } catch (const std::exception& e) {
    return report_error("accel", e);
  }
}

int run_gyro(const ImuCalibrateOptions& opt) {
  try {
    const host::ImuLog log = host::read_imu_log(opt.input, host::parse_imu_log_format(opt.format));
    const host::GyroCalibrationReport r = host::calibrate_gyroscope(log, opt.still);
    if (opt.json) {
      nlohmann::json j;
      j["bias_rps"] = {r.bias_rps.x, r.bias_rps.y, r.bias_rps.z};
      j["segments"] = r.segments;
      j["samples"] = r.samples;
      j["before"] = axis_stats_json(r.before);
      j["after"] = axis_stats_json(r.after);
      std::cout << host::json_text(j) << "\n";
      return 0;
    }
    std::printf("Gyroscope bias of %s from %zu still periods (%zu samples)\n", opt.input.c_str(),
                r.segments, r.samples);
    std::printf("  bias [rad/s] %12.6f %12.6f %12.6f\n", static_cast<double>(r.bias_rps.x),
                static_cast<double>(r.bias_rps.y), static_cast<double>(r.bias_rps.z));
    std::printf("  %-10s %12s %12s %12s | %10s %10s %10s\n", "", "mean x", "mean y", "mean z",
                "rmse x", "rmse y", "rmse z");
    for (const auto* s : {&r.before, &r.after}) {
      std::printf("  %-10s %12.6f %12.6f %12.6f | %10.6f %10.6f %10.6f\n",
                  s == &r.before ? "raw" : "calibrated", s->mean[0], s->mean[1], s->mean[2],
                  s->rmse[0], s->rmse[1], s->rmse[2]);
    }
    return 0;
  } catch (const std::exception& e) {
    return report_error("gyro", e);
  }
}

struct WeinbergOptions {
  std::vector<std::string> inputs;
  std::vector<double> distances_m;
  std::string format = "csv";
  bool json = false;
  StepDetectorFlags flags;
};

int run_weinberg(const WeinbergOptions& opt) {
  try {
    if (opt.inputs.size() != opt.distances_m.size()) {
      throw std::invalid_argument("give one --distance-m per --input (" +
                                  std::to_string(opt.inputs.size()) + " inputs, " +
                                  std::to_string(opt.distances_m.size()) + " distances)");
    }
    std::vector<steps::WeinbergSample> samples;
    std::vector<Real> walk_kappas;
    nlohmann::json walks = nlohmann::json::array();
    for (std::size_t w = 0; w < opt.inputs.size(); ++w) {
      if (!(opt.distances_m[w] > 0)) throw std::invalid_argument("--distance-m must be > 0");
      const host::ImuLog log =
          host::read_imu_log(opt.inputs[w], host::parse_imu_log_format(opt.format));
      const host::StepCountResult steps = host::count_steps(log, opt.flags.to_options());
      if (steps.steps.empty()) {
        throw host::InputError(opt.inputs[w], 0, "no steps detected: cannot calibrate kappa");
      }
      const double length = opt.distances_m[w] / static_cast<double>(steps.steps.size());
      const std::size_t first = samples.size();
      for (const auto& s : steps.steps) {
        samples.push_back({static_cast<Real>(length), s.peak_mps2 - s.trough_mps2});
      }
      // This walk's own kappa: how much the walks disagree is the step-scale prior's spread.
      std::vector<steps::KappaCandidate> own(samples.size() - first);
      Real walk_kappa = 0;
      if (steps::fit_weinberg_kappa(Span<const steps::WeinbergSample>(samples.data() + first, own.size()),
                                    Span<steps::KappaCandidate>(own.data(), own.size()), &walk_kappa) != Status::kOk) {
        throw host::InputError(opt.inputs[w], 0, "no step with a positive swing: cannot calibrate kappa");
      }
      walk_kappas.push_back(walk_kappa);
      walks.push_back({{"input", opt.inputs[w]}, {"distance_m", opt.distances_m[w]},
                       {"steps", steps.steps.size()}, {"step_length_m", length}, {"kappa", walk_kappa}});
    }
    std::vector<steps::KappaCandidate> scratch(samples.size());
    Real kappa = 0;
    const Status st = steps::fit_weinberg_kappa(
        Span<const steps::WeinbergSample>(samples.data(), samples.size()),
        Span<steps::KappaCandidate>(scratch.data(), scratch.size()), &kappa);
    if (st != Status::kOk) {
      throw std::invalid_argument(std::string("cannot fit kappa: ") + to_string(st));
    }
    // With two walks or more: the spread a step-scale state should start with (decision 0018),
    // the walks' disagreement pooled with best's preset as one walk's worth of prior.
    const std::optional<Real> scale_spread = host::calibrated_step_scale_sigma(walk_kappas);
    if (opt.json) {
      nlohmann::json j;
      j["kappa"] = kappa;
      j["steps"] = samples.size();
      j["walks"] = walks;
      if (scale_spread) j["step_scale_init_sigma"] = *scale_spread;
      std::cout << host::json_text(j) << "\n";
    } else {
      std::printf("Weinberg kappa (least absolute deviations, seed eq. 36): %.4f from %zu steps "
                  "in %zu walk(s)\n",
                  static_cast<double>(kappa), samples.size(), walks.size());
      if (scale_spread) {
        std::printf("The walks' own kappas differ: start a step-scale state with "
                    "{\"steps\": {\"kappa\": %.4f}, \"pf\": {\"step_scale_init_sigma\": %.4f}}\n",
                    static_cast<double>(kappa), static_cast<double>(*scale_spread));
      }
    }
    return 0;
  } catch (const std::exception& e) {
    return report_error("weinberg", e);
  }
}

void add_still_flags(CLI::App* cmd, ImuCalibrateOptions* opt, const char* unit) {
  cmd->add_option("--format", opt->format, "csv or mpu6050 (raw MPU-6050 calibration logs)")
      ->check(CLI::IsMember({"csv", "mpu6050"}))
      ->capture_default_str();
  cmd->add_option("--still-window-s", opt->still.window_s, "Still-detection window")
      ->capture_default_str();
  cmd->add_option("--still-min-s", opt->still.min_segment_s, "Shortest still period used")
      ->capture_default_str();
  cmd->add_option("--still-std", opt->still.std_threshold,
                  std::string("Per-axis standard deviation below which a window is still [") +
                      unit + "]")
      ->capture_default_str();
  cmd->add_flag("--json", opt->json, "Print JSON instead of text");
}

}  // namespace

void add_calibrate_command(CLI::App& app, int& exit_code) {
  CLI::App* calibrate = app.add_subcommand("calibrate", "Calibrate sensor and radio models");
  calibrate->require_subcommand(1);

  auto opt = std::make_shared<PathlossOptions>();
  CLI::App* pathloss = calibrate->add_subcommand(
      "pathloss",
      "Fit the log-distance path-loss model to an RSSI-vs-distance sweep.\n"
      "Input CSV columns: distance_m,rssi_dbm. Prints gamma, RSSI at 1 m and the residual "
      "statistics.");
  pathloss->add_option("--input", opt->input, "CSV file with distance_m,rssi_dbm")->required();
  pathloss->add_option("--rssi-at-1m", opt->rssi_at_1m_dbm,
                       "Known RSSI at 1 m [dBm]: fit gamma alone (seed eq. 3)");
  pathloss->add_flag("--json", opt->json, "Print JSON instead of text");
  pathloss->callback([opt, &exit_code] { exit_code = run_pathloss(*opt); });

  auto acc = std::make_shared<ImuCalibrateOptions>();
  CLI::App* accel = calibrate->add_subcommand(
      "accel",
      "Accelerometer bias and scale from static poses separated by motion (seed eq. 19-21).\n"
      "Input CSV columns: t_s,ax_mps2,ay_mps2,az_mps2. The still poses are found in the log.");
  accel->add_option("--input", acc->input, "Accelerometer log")->required();
  accel->add_option("--method", acc->method, "auto, six-pose, diagonal or ellipsoid")
      ->check(CLI::IsMember({"auto", "six-pose", "diagonal", "ellipsoid"}))
      ->capture_default_str();
  add_still_flags(accel, acc.get(), "m/s^2");
  accel->callback([acc, &exit_code] { exit_code = run_accel(*acc); });

  auto gyr = std::make_shared<ImuCalibrateOptions>();
  gyr->still.std_threshold = 0.01;
  CLI::App* gyro = calibrate->add_subcommand(
      "gyro", "Gyroscope bias from still periods (seed eq. 22).\n"
              "Input CSV columns: t_s,gx_rps,gy_rps,gz_rps.");
  gyro->add_option("--input", gyr->input, "Gyroscope log")->required();
  add_still_flags(gyro, gyr.get(), "rad/s");
  gyro->callback([gyr, &exit_code] { exit_code = run_gyro(*gyr); });

  auto wb = std::make_shared<WeinbergOptions>();
  CLI::App* weinberg = calibrate->add_subcommand(
      "weinberg",
      "Weinberg step-length coefficient kappa from walks of known length (seed eq. 36).\n"
      "Repeat --input/--distance-m pairs to pool several walks.");
  weinberg->add_option("--input", wb->inputs, "Accelerometer log of one walk")->required();
  weinberg->add_option("--distance-m", wb->distances_m, "Length of that walk [m]")->required();
  weinberg->add_option("--format", wb->format, "csv, navigine or oxford")
      ->check(CLI::IsMember({"csv", "navigine", "oxford"}))
      ->capture_default_str();
  weinberg->add_flag("--json", wb->json,
                     "Print JSON (keys kappa, steps, walks[] with each walk's own kappa; with two walks or more "
                     "step_scale_init_sigma)");
  wb->flags.add_to(*weinberg);
  weinberg->callback([wb, &exit_code] { exit_code = run_weinberg(*wb); });
}

}  // namespace indoorfuse::apps
