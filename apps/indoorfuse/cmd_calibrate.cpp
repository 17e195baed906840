// indoorfuse calibrate pathloss: fits the log-distance model (seed eq. 1, 3) to a sweep.
#include <cstdio>
#include <iostream>
#include <optional>
#include <string>
#include <vector>

#include "commands.hpp"
#include "indoorfuse/host/input_error.hpp"
#include "indoorfuse/host/readers.hpp"
#include "indoorfuse/host/report.hpp"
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
      std::cout << j.dump(2) << "\n";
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
}

}  // namespace indoorfuse::apps
