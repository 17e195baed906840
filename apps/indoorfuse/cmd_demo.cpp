// indoorfuse demo: the BLE chain end to end on built-in synthetic numbers.
//
// Two of the seed's experiments, generated here with the core's seeded RNG:
//  1. a TP-B08-like path-loss sweep (3 beacons with the true exponents of seed Table 5,
//     41 distances, 50 readings each) fitted back by the calibration tools;
//  2. a walk around the FC-132 rectangle (3.5 x 4.6 m, 3 beacons, 110 steps/min of 0.7 m),
//     one BLE scan window per second, RSSI smoothed by the EWMA of seed eq. 2, ranges by
//     seed eq. 4 and LSQ trilateration with and without the Omega box (seed eq. 18).
// The radio here is a simple stand-in (log-distance + position-correlated shadowing + per-packet
// fading); the full simulator with its documented realism check is a later stage.
#include <cmath>
#include <cstdio>
#include <iostream>
#include <string>
#include <vector>

#include "commands.hpp"
#include "indoorfuse/base/rng.hpp"
#include "indoorfuse/host/report.hpp"
#include "indoorfuse/ranging/path_loss_fit.hpp"
#include "indoorfuse/rssi/rssi_smoother.hpp"
#include "indoorfuse/trilateration/trilaterator.hpp"

namespace indoorfuse::apps {
namespace {

struct DemoOptions {
  bool json = false;
  unsigned long long seed = 1;
};

/// Truth of one demo beacon: position and radio.
struct DemoBeacon {
  Vec2 position_m;
  ranging::PathLossModel truth;
};

/// Position-correlated shadowing: a Gaussian field sampled on a 1 m grid and interpolated
/// bilinearly, so that nearby positions see nearly the same offset (as real shadowing does).
class ShadowField {
 public:
  ShadowField(Rng& rng, Real sigma_db) {
    for (auto& row : grid_) {
      for (Real& v : row) v = rng.gaussian(0, sigma_db);
    }
  }
  Real at(Vec2 p) const {
    const Real gx = clamp(p.x + Real(2)), gy = clamp(p.y + Real(2));
    const auto ix = static_cast<int>(gx), iy = static_cast<int>(gy);
    const Real fx = gx - static_cast<Real>(ix), fy = gy - static_cast<Real>(iy);
    const Real top = grid_[iy][ix] * (1 - fx) + grid_[iy][ix + 1] * fx;
    const Real bottom = grid_[iy + 1][ix] * (1 - fx) + grid_[iy + 1][ix + 1] * fx;
    return top * (1 - fy) + bottom * fy;
  }

 private:
  static constexpr int kCells = 16;
  static Real clamp(Real v) { return v < 0 ? 0 : (v > kCells - 2 ? Real(kCells - 2) : v); }
  Real grid_[kCells][kCells]{};
};

/// Point on the FC-132 rectangle perimeter after walking `s` metres anticlockwise from (0, 0).
Vec2 rectangle_point(Real s, Real w, Real h) {
  const Real perimeter = 2 * (w + h);
  s = std::fmod(s, perimeter);
  if (s < w) return {s, 0};
  if (s < w + h) return {w, s - w};
  if (s < 2 * w + h) return {w - (s - w - h), h};
  return {0, h - (s - 2 * w - h)};
}

nlohmann::json run_sweep(Rng& rng, bool print) {
  const Real true_gamma[3] = {Real(2.04), Real(1.26), Real(1.47)};  // seed Table 5
  const Real true_p0[3] = {Real(-59.0), Real(-61.5), Real(-57.5)};
  nlohmann::json out = nlohmann::json::array();
  if (print) {
    std::printf("1. Path-loss calibration, TP-B08-like sweep: 41 distances x 50 readings\n");
    std::printf("   %-6s %10s %10s %12s %12s %10s\n", "beacon", "true gamma", "fit gamma",
                "true P0 dBm", "fit P0 dBm", "sigma dB");
  }
  for (int b = 0; b < 3; ++b) {
    ranging::PathLossModel truth{true_p0[b], true_gamma[b], Real(4)};
    std::vector<ranging::RssiDistanceSample> samples;
    for (int k = 0; k < 41; ++k) {
      const Real d = Real(0.5) + Real(0.25) * static_cast<Real>(k);
      const Real location_offset_db = rng.gaussian(0, Real(3));  // shadowing at this spot
      rssi::RssiSmoother smoother;
      for (int r = 0; r < 50; ++r) {
        const Real rssi =
            std::round(truth.rssi_at_dbm(d) + location_offset_db + rng.gaussian(0, Real(2.5)));
        (void)smoother.update(0, rssi, Timestamp::from_us(r * 100000LL));
        rssi::SmoothedRssi s;
        (void)smoother.smoothed(0, Timestamp::from_us(r * 100000LL), &s);
        samples.push_back({d, s.rssi_dbm});
      }
    }
    ranging::PathLossFit fit;
    (void)ranging::fit_joint(
        Span<const ranging::RssiDistanceSample>(samples.data(), samples.size()), &fit);
    std::vector<Real> residuals(samples.size());
    (void)ranging::compute_residuals(
        fit.model, Span<const ranging::RssiDistanceSample>(samples.data(), samples.size()),
        Span<Real>(residuals.data(), residuals.size()));
    const ErrorStats stats = host::summarize(residuals);
    if (print) {
      std::printf("   %-6d %10.2f %10.2f %12.1f %12.1f %10.2f\n", b + 1,
                  static_cast<double>(true_gamma[b]), static_cast<double>(fit.model.exponent),
                  static_cast<double>(true_p0[b]), static_cast<double>(fit.model.rssi_at_1m_dbm),
                  static_cast<double>(fit.model.shadowing_sigma_db));
    }
    nlohmann::json j;
    j["beacon"] = b + 1;
    j["true_gamma"] = true_gamma[b];
    j["gamma"] = fit.model.exponent;
    j["true_rssi_at_1m_dbm"] = true_p0[b];
    j["rssi_at_1m_dbm"] = fit.model.rssi_at_1m_dbm;
    j["residual"] = host::stats_to_json(stats, "db");
    out.push_back(j);
  }
  return out;
}

nlohmann::json run_fc132(Rng& rng, bool print) {
  const Real w = Real(3.5), h = Real(4.6);
  DemoBeacon beacons[3] = {{{0, 0}, {Real(-59.0), Real(2.04), 0}},
                           {{w, 0}, {Real(-61.5), Real(1.26), 0}},
                           {{w / 2, h}, {Real(-57.5), Real(1.47), 0}}};
  ShadowField shadow[3] = {ShadowField(rng, Real(3)), ShadowField(rng, Real(3)),
                           ShadowField(rng, Real(3))};
  const Real speed_mps = Real(0.7) * Real(110) / Real(60);  // 0.7 m steps at 110 steps/min

  struct Method {
    const char* key;
    const char* label;
    bool calibrated;  // per-beacon gamma (else gamma = 1.6 for all, as the seed had to assume)
    bool omega;
    bool gauss_newton;
  };
  const Method methods[3] = {{"lsq", "LSQ, gamma 1.6", false, false, false},
                             {"lsq-omega", "LSQ + Omega (6, 5)", false, true, false},
                             {"lsq-gn-calibrated", "GN, calibrated gamma", true, false, true}};
  std::vector<Real> errors[3];
  std::size_t refused[3] = {0, 0, 0};

  rssi::RssiSmoother smoother;
  for (int scan = 0; scan < 200; ++scan) {
    // Adverts every ~100 ms (+ the BLE random delay of 0-10 ms), half caught by the
    // 20 ms / 40 ms scan duty cycle.
    for (int b = 0; b < 3; ++b) {
      for (Real t = rng.uniform(0, Real(0.1)); t < 1; t += Real(0.1) + rng.uniform(0, Real(0.01))) {
        if (rng.uniform() > Real(0.5)) continue;
        const Real ts = static_cast<Real>(scan) + t;
        const Vec2 p = rectangle_point(ts * speed_mps, w, h);
        const Real d = (p - beacons[b].position_m).norm() + Real(0.05);
        const Real rssi = std::round(beacons[b].truth.rssi_at_dbm(d) + shadow[b].at(p) +
                                     rng.gaussian(0, Real(2.5)));
        (void)smoother.update(static_cast<std::size_t>(b), rssi,
                              Timestamp::from_seconds(static_cast<double>(ts)));
      }
    }
    const Timestamp now = Timestamp::from_seconds(scan + 1.0);
    const Vec2 truth = rectangle_point(static_cast<Real>(scan + 1) * speed_mps, w, h);
    for (int m = 0; m < 3; ++m) {
      trilateration::RangeObservation obs[3];
      std::size_t n = 0;
      for (int b = 0; b < 3; ++b) {
        rssi::SmoothedRssi s;
        if (smoother.smoothed(static_cast<std::size_t>(b), now, &s) != Status::kOk) continue;
        ranging::PathLossModel model = beacons[b].truth;
        model.shadowing_sigma_db = Real(4);
        if (!methods[m].calibrated) model.exponent = Real(1.6);
        const Real range = model.range_m(s.rssi_dbm);
        obs[n++] = {beacons[b].position_m, range, model.range_variance_m2(range)};
      }
      trilateration::TrilaterationConfig config;
      config.use_omega = methods[m].omega;
      config.gauss_newton = methods[m].gauss_newton;
      // The seed computes a fix from every scan; the pairwise test would refuse most of them
      // with gamma = 1.6, so like the seed's LSQ tables the demo reports every solvable fix.
      config.check_intersections = false;
      trilateration::TrilaterationResult res;
      const Status st =
          trilaterate(config, Span<const trilateration::RangeObservation>(obs, n), &res);
      if (st == Status::kOk) {
        errors[m].push_back((res.position_m - truth).norm());
      } else {
        ++refused[m];
      }
    }
  }

  nlohmann::json out;
  if (print) {
    std::printf("\n2. Trilateration in an FC-132-like room (3.5 x 4.6 m, 3 beacons), 200 scans\n");
    std::printf("   position error [m]\n   %s\n", host::stats_table_header().c_str());
  }
  for (int m = 0; m < 3; ++m) {
    const ErrorStats stats = host::summarize(errors[m]);
    nlohmann::json j = host::stats_to_json(stats, "m");
    j["refused"] = refused[m];
    out[methods[m].key] = j;
    if (print) {
      std::printf("   %s   refused %zu\n", host::stats_table_row(methods[m].label, stats).c_str(),
                  refused[m]);
    }
  }
  if (print) {
    std::printf(
        "\n   For context, seed Table 6 (real room): LSQ mean 4.60-6.64 m without Omega,\n"
        "   3.36-4.48 m with it. Numbers above come from a simple built-in radio model.\n");
  }
  return out;
}

int run_demo(const DemoOptions& opt) {
  Rng rng(opt.seed);
  if (!opt.json) {
    std::printf(
        "indoorfuse demo (seed %llu): the BLE chain of the seed report on synthetic data\n\n",
        opt.seed);
  }
  nlohmann::json out;
  out["tp-b08-sweep"] = run_sweep(rng, !opt.json);
  out["fc132"] = run_fc132(rng, !opt.json);
  if (opt.json) std::cout << out.dump(2) << "\n";
  return 0;
}

}  // namespace

void add_demo_command(CLI::App& app, int& exit_code) {
  auto opt = std::make_shared<DemoOptions>();
  CLI::App* cmd = app.add_subcommand(
      "demo", "Run the seed report's BLE experiments on built-in synthetic data and print results");
  cmd->add_flag("--json", opt->json, "Print JSON instead of text");
  cmd->add_option("--seed", opt->seed, "Random seed")->capture_default_str();
  cmd->callback([opt, &exit_code] { exit_code = run_demo(*opt); });
}

}  // namespace indoorfuse::apps
