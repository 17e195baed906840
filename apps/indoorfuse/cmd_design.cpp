// indoorfuse design butterworth: prints a Butterworth low-pass design.
#include <cmath>
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>

#include "indoorfuse/host/io/finite_output.hpp"
#include "commands.hpp"
#include "indoorfuse/imu/butterworth.hpp"

namespace indoorfuse::apps {
namespace {

struct DesignOptions {
  imu::ButterworthConfig config;
  bool json = false;
};

int run_butterworth(const DesignOptions& opt) {
  imu::ButterworthDesign d;
  if (imu::design_butterworth_lowpass(opt.config, &d) != Status::kOk) {
    std::fprintf(stderr,
                 "indoorfuse design butterworth: invalid design: need 1 <= --order <= %d and "
                 "1e-4 * --rate-hz <= --cutoff-hz < --rate-hz / 2\n",
                 imu::kMaxButterworthOrder);
    return kExitBadInput;
  }
  nlohmann::json b = nlohmann::json::array();
  nlohmann::json a = nlohmann::json::array();
  for (int i = 0; i <= d.order; ++i) {
    b.push_back(d.b[i]);
    a.push_back(d.a[i]);
  }
  nlohmann::json sos = nlohmann::json::array();
  for (std::size_t i = 0; i < d.sections; ++i) {
    const imu::Biquad& q = d.sos[i];
    sos.push_back({q.b0, q.b1, q.b2, 1.0, q.a1, q.a2});
  }
  const double gain_at_cutoff =
      imu::magnitude_response(d, opt.config.cutoff_hz, opt.config.rate_hz);
  if (opt.json) {
    nlohmann::json j;
    j["order"] = d.order;
    j["cutoff_hz"] = opt.config.cutoff_hz;
    j["rate_hz"] = opt.config.rate_hz;
    j["prewarp"] = opt.config.prewarp;
    j["b"] = b;
    j["a"] = a;
    j["sos"] = sos;
    j["gain_at_cutoff"] = gain_at_cutoff;
    std::cout << host::json_text(j) << "\n";
    return 0;
  }
  std::printf("Butterworth low-pass, order %d, cutoff %g Hz, rate %g Hz, %s\n", d.order,
              opt.config.cutoff_hz, opt.config.rate_hz,
              opt.config.prewarp ? "pre-warped bilinear" : "Tustin without pre-warping (seed)");
  std::printf("direct form b:");
  for (int i = 0; i <= d.order; ++i) std::printf(" %.12e", d.b[i]);
  std::printf("\ndirect form a:");
  for (int i = 0; i <= d.order; ++i) std::printf(" %.12e", d.a[i]);
  std::printf("\nsecond-order sections [b0 b1 b2 a0 a1 a2]:\n");
  for (std::size_t i = 0; i < d.sections; ++i) {
    const imu::Biquad& q = d.sos[i];
    std::printf("  %.12e %.12e %.12e 1 %.12e %.12e\n", q.b0, q.b1, q.b2, q.a1, q.a2);
  }
  std::printf("|H| at the cutoff: %.6f (%.3f dB)\n", gain_at_cutoff,
              20.0 * std::log10(gain_at_cutoff));
  return 0;
}

}  // namespace

void add_design_command(CLI::App& app, int& exit_code) {
  CLI::App* design = app.add_subcommand("design", "Design signal-processing filters");
  design->require_subcommand(1);
  auto opt = std::make_shared<DesignOptions>();
  CLI::App* bw = design->add_subcommand(
      "butterworth", "Butterworth low-pass by the bilinear transform, as second-order sections");
  bw->add_option("--order", opt->config.order, "Filter order (1-8)")->required();
  bw->add_option("--cutoff-hz", opt->config.cutoff_hz, "Cutoff frequency [Hz]")->required();
  bw->add_option("--rate-hz", opt->config.rate_hz, "Sample rate [Hz]")->required();
  bw->add_flag("--prewarp", opt->config.prewarp,
               "Pre-warp the cutoff (exact -3 dB at the cutoff; scipy's butter)");
  bw->add_flag("--json", opt->json, "Print JSON with keys b, a, sos");
  bw->callback([opt, &exit_code] { exit_code = run_butterworth(*opt); });
}

}  // namespace indoorfuse::apps
