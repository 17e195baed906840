// indoorfuse trilaterate: one LSQ fix per distinct time in a ranges file.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "indoorfuse/host/io/finite_output.hpp"
#include "commands.hpp"
#include "indoorfuse/host/io/input_error.hpp"
#include "indoorfuse/host/io/readers.hpp"
#include "indoorfuse/host/io/site.hpp"
#include "indoorfuse/ranging/path_loss.hpp"
#include "indoorfuse/ranging/slant_range.hpp"
#include "indoorfuse/trilateration/trilaterator.hpp"

namespace indoorfuse::apps {
namespace {

struct TrilaterateOptions {
  std::string site;
  std::string ranges;
  bool json = false;
  std::vector<double> omega;
  std::string reference = "mean";
  bool gauss_newton = false;
  double max_condition = 1e3;
  bool no_intersection_check = false;
  bool strict = false;
  bool rssi = false;
  double range_sd_m = 1;
  std::optional<double> receiver_z_m;
};

int run_trilaterate(const TrilaterateOptions& opt) {
  try {
    const host::Site site = host::load_site(opt.site);
    const std::vector<host::RangeFix> fixes = host::read_ranges_csv(
        opt.ranges, site, opt.rssi ? host::ReadingKind::kRssi : host::ReadingKind::kRange);
    if (opt.rssi) {
      for (const host::SiteBeacon& b : site.beacons) {
        if (!b.rssi_at_1m_dbm || !b.path_loss_exponent) {
          throw host::InputError(site.path, 0,
                                 "--rssi needs rssi_at_1m_dbm and path_loss_exponent for every beacon ('" + b.id +
                                     "' has none; `indoorfuse calibrate pathloss` fits them)");
        }
      }
    }

    trilateration::TrilaterationConfig config;
    config.max_condition_number = static_cast<Real>(opt.max_condition);
    config.check_intersections = !opt.no_intersection_check;
    // With --rssi the engine's solve: Gauss-Newton weighted by each range's variance.
    config.gauss_newton = opt.gauss_newton || opt.rssi;
    config.default_range_var_m2 = static_cast<Real>(opt.range_sd_m * opt.range_sd_m);
    if (opt.strict) {
      config.intersection_sigmas = 0;
      config.residual_gate_z = 0;
    }
    config.reference = opt.reference == "last" ? trilateration::LinearReference::kLastBeacon
                                               : trilateration::LinearReference::kMean;
    if (!opt.omega.empty()) {
      config.use_omega = true;
      config.omega_m = {static_cast<Real>(opt.omega[0]), static_cast<Real>(opt.omega[1])};
    }
    if (config.validate() != Status::kOk) {
      std::fprintf(stderr,
                   "indoorfuse trilaterate: invalid options (--omega needs two values > 0, "
                   "--max-cond >= 1, --range-sd-m > 0)\n");
      return kExitBadInput;
    }

    nlohmann::json out = nlohmann::json::array();
    if (!opt.json) {
      std::printf("%10s %10s %10s %-16s %4s %10s %10s\n", "t_s", "x_m", "y_m", "status", "n",
                  "cond", "rms_res_m");
    }
    for (const host::RangeFix& fix : fixes) {
      std::vector<trilateration::RangeObservation> obs;
      for (const host::RangeReading& r : fix.readings) {
        const host::SiteBeacon& b = site.beacons[r.beacon_index];
        double range = r.range_m;
        double var = r.range_sd_m * r.range_sd_m;  // 0: --range-sd-m
        if (opt.rssi) {
          // The site's path-loss model both ways (seed eq. 4 and its delta-method variance), as
          // the engine does; shadowing 4 dB where the site gives none (the engine's default).
          const ranging::PathLossModel model{static_cast<Real>(*b.rssi_at_1m_dbm),
                                             static_cast<Real>(*b.path_loss_exponent),
                                             static_cast<Real>(b.shadowing_sigma_db.value_or(4))};
          const Real slant = model.range_m(static_cast<Real>(r.range_m));
          range = static_cast<double>(slant);
          var = static_cast<double>(model.range_variance_m2(slant));
        }
        if (opt.receiver_z_m && b.z_m) {
          // Slant range to horizontal range, the engine's own (ranging/slant_range.hpp): the
          // variance follows d(horizontal) / d(slant), a slant range shorter than the height
          // difference gives 0.1 m (the receiver about below the beacon).
          const ranging::HorizontalRange h = ranging::horizontal_range(
              static_cast<Real>(range), static_cast<Real>(var), static_cast<Real>(*b.z_m - *opt.receiver_z_m));
          range = static_cast<double>(h.range_m);
          var = static_cast<double>(h.range_var_m2);
        }
        obs.push_back({{static_cast<Real>(b.x_m), static_cast<Real>(b.y_m)}, static_cast<Real>(range),
                       static_cast<Real>(var)});
      }
      trilateration::TrilaterationResult res;
      const Status st = trilateration::trilaterate(
          config, Span<const trilateration::RangeObservation>(obs.data(), obs.size()), &res);
      const bool has_position =
          st == Status::kOk || st == Status::kOutsideOmega || st == Status::kInconsistentRanges;
      if (opt.json) {
        nlohmann::json j;
        j["t_s"] = fix.t_s;
        j["x_m"] = has_position ? nlohmann::json(res.position_m.x) : nlohmann::json(nullptr);
        j["y_m"] = has_position ? nlohmann::json(res.position_m.y) : nlohmann::json(nullptr);
        j["status"] = to_string(st);
        j["beacons"] = obs.size();
        if (st != Status::kTooFewBeacons && std::isfinite(res.condition_number)) {
          j["condition_number"] = res.condition_number;
        }
        if (has_position) {
          j["rms_residual_m"] = res.rms_residual_m;
          j["weighted_residual_sq"] = res.weighted_residual_sq;
          j["covariance_m2"] = {res.covariance_m2.a, res.covariance_m2.b, res.covariance_m2.d};
        }
        out.push_back(j);
      } else if (has_position) {
        std::printf("%10.3f %10.3f %10.3f %-16s %4zu %10.2f %10.3f\n", fix.t_s,
                    static_cast<double>(res.position_m.x), static_cast<double>(res.position_m.y),
                    to_string(st), obs.size(), static_cast<double>(res.condition_number),
                    static_cast<double>(res.rms_residual_m));
      } else {
        std::printf("%10.3f %10s %10s %-16s %4zu\n", fix.t_s, "-", "-", to_string(st), obs.size());
      }
    }
    if (opt.json) std::cout << host::json_text(out) << "\n";
    return 0;
  } catch (const host::InputError& e) {
    std::fprintf(stderr, "indoorfuse trilaterate: %s\n", e.what());
    return kExitBadInput;
  }
}

}  // namespace

void add_trilaterate_command(CLI::App& app, int& exit_code) {
  auto opt = std::make_shared<TrilaterateOptions>();
  CLI::App* cmd = app.add_subcommand(
      "trilaterate",
      "Least-squares position fixes from beacon ranges.\n"
      "Site JSON: {\"beacons\": [{\"id\", \"x_m\", \"y_m\", optional \"z_m\"}, ...]}.\n"
      "Ranges CSV: t_s,beacon_id,range_m[,range_sd_m]; one fix per distinct t_s.\n"
      "Checks: seed eq. 15-16 with each pair's slack at 3 standard deviations of its two ranges,\n"
      "and a 99.9 % chi-square gate on the weighted residuals (--strict: eq. 16 as written, no gate).\n"
      "Status words: ok, ill_conditioned, no_intersection, too_few_beacons, outside_omega,\n"
      "inconsistent_ranges.");
  cmd->add_option("--site", opt->site, "Site JSON file")->required();
  cmd->add_option("--ranges", opt->ranges, "Ranges CSV file")->required();
  cmd->add_flag("--json", opt->json, "Print a JSON array instead of a table");
  cmd->add_option("--omega", opt->omega,
                  "Reject fixes outside |x| < OX and |y| < OY (seed eq. 18); two values in m")
      ->expected(2);
  cmd->add_option("--reference", opt->reference,
                  "Linearisation reference: 'mean' (order-independent) or 'last' (seed eq. 12)")
      ->check(CLI::IsMember({"mean", "last"}));
  cmd->add_flag("--gauss-newton", opt->gauss_newton,
                "Refine each fix by Gauss-Newton on the range residuals (seed eq. 6-7)");
  cmd->add_option("--max-cond", opt->max_condition,
                  "Largest accepted condition number of A^T A (seed eq. 15)")
      ->capture_default_str();
  cmd->add_flag("--no-intersection-check", opt->no_intersection_check,
                "Skip the pairwise circle test (seed eq. 16)");
  cmd->add_flag("--rssi", opt->rssi,
                "The readings CSV is t_s,beacon_id,rssi_dbm: ranges and variances from the site's "
                "path-loss parameters, Gauss-Newton weighted by them (the engine's solve)");
  cmd->add_flag("--strict", opt->strict,
                "The seed's checks as written: eq. 16 without slack, no residual gate");
  cmd->add_option("--range-sd-m", opt->range_sd_m,
                  "Standard deviation of ranges without a range_sd_m column, m")
      ->capture_default_str();
  cmd->add_option("--receiver-z-m", opt->receiver_z_m,
                  "Receiver height: turns slant ranges to beacons with z_m into horizontal ones");
  cmd->callback([opt, &exit_code] { exit_code = run_trilaterate(*opt); });
}

}  // namespace indoorfuse::apps
