// indoorfuse steps: counts steps in an accelerometer log.
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>

#include "indoorfuse/host/io/finite_output.hpp"
#include "commands.hpp"
#include "indoorfuse/host/io/imu_logs.hpp"
#include "indoorfuse/host/io/input_error.hpp"
#include "indoorfuse/host/eval/step_counting.hpp"
#include "step_options.hpp"

namespace indoorfuse::apps {
namespace {

struct StepsOptions {
  std::string input;
  std::string format = "csv";
  bool json = false;
  StepDetectorFlags flags;
};

int run_steps(const StepsOptions& opt) {
  try {
    const host::ImuLog log = host::read_imu_log(opt.input, host::parse_imu_log_format(opt.format));
    const host::StepCountOptions options = opt.flags.to_options();
    const host::StepCountResult result = host::count_steps(log, options);
    const char* signal = result.signal_used == host::StepSignal::kVertical ? "vertical" : "magnitude";
    if (opt.json) {
      nlohmann::json j;
      j["steps"] = result.steps.size();
      nlohmann::json times = nlohmann::json::array();
      nlohmann::json lengths = nlohmann::json::array();
      for (const auto& s : result.steps) {
        times.push_back(s.t.seconds());
        lengths.push_back(s.length_m);
      }
      j["step_times_s"] = times;
      j["step_lengths_m"] = lengths;
      j["signal"] = signal;
      j["rate_hz"] = result.rate_hz;
      if (log.true_steps) {
        j["true_steps"] = *log.true_steps;
        j["error_steps"] = static_cast<long>(result.steps.size()) - *log.true_steps;
      }
      std::cout << host::json_text(j) << "\n";
    } else {
      double distance = 0;
      for (const auto& s : result.steps) distance += static_cast<double>(s.length_m);
      std::printf("%s: %zu steps (%s acceleration, %.1f Hz, Weinberg distance %.2f m)\n",
                  opt.input.c_str(), result.steps.size(), signal, result.rate_hz, distance);
      if (log.true_steps) {
        std::printf("  ground truth in the log: %d steps, error %+ld\n", *log.true_steps,
                    static_cast<long>(result.steps.size()) - *log.true_steps);
      }
    }
    return 0;
  } catch (const host::InputError& e) {
    std::fprintf(stderr, "indoorfuse steps: %s\n", e.what());
    return kExitBadInput;
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "indoorfuse steps: %s\n", e.what());
    return kExitBadInput;
  }
}

}  // namespace

void add_steps_command(CLI::App& app, int& exit_code) {
  auto opt = std::make_shared<StepsOptions>();
  CLI::App* cmd = app.add_subcommand(
      "steps",
      "Count steps in an accelerometer log.\n"
      "Formats: csv (t_s,ax_mps2,ay_mps2,az_mps2[,qw,qx,qy,qz]), navigine (Navigine pedometer "
      "logs), oxford (Oxford Step Counter validation files).");
  cmd->add_option("--input", opt->input, "Log file")->required();
  cmd->add_option("--format", opt->format, "csv, navigine or oxford")
      ->check(CLI::IsMember({"csv", "navigine", "oxford"}))
      ->capture_default_str();
  cmd->add_flag("--json", opt->json, "Print JSON (keys steps, step_times_s, ...)");
  opt->flags.add_to(*cmd);
  cmd->callback([opt, &exit_code] { exit_code = run_steps(*opt); });
}

}  // namespace indoorfuse::apps
