#include "indoorfuse/host/eval/demo.hpp"

#include <algorithm>
#include <map>
#include <stdexcept>

#include "indoorfuse/host/eval/beacon_fits.hpp"
#include "indoorfuse/host/eval/report.hpp"
#include "indoorfuse/host/eval/scoring.hpp"
#include "indoorfuse/host/io/localizer_config.hpp"
#include "indoorfuse/host/runtime/replay.hpp"
#include "indoorfuse/ranging/path_loss_fit.hpp"
#include "indoorfuse/trilateration/trilaterator.hpp"

namespace indoorfuse::host {
namespace {

struct Method {
  const char* key;
  fusion::Mode mode;
  bool calibrated_site;
};

/// The seed's published mean-error ranges (Tables 6, 9, 10, 11) for the scenario and method.
nlohmann::json seed_reference(const std::string& scenario, const std::string& method) {
  struct Ref {
    const char* scenario;
    const char* method;
    const char* table;
    double lo, hi;
  };
  static const Ref refs[] = {
      {"fc132", "lsq", "Table 6, tests 1-3 (no rejection)", 4.5968, 6.6397},
      {"fc132", "lsq-omega", "Table 6, tests 4-6 (Omega)", 3.3628, 4.4774},
      {"fc132", "seed-kf", "Table 10 (Q = 0.01, R = 200 and others)", 1.3602, 2.1347},
      {"fc132", "seed-pf", "Table 11 (N = 500 .. 5000; N = 5000: 0.9952)", 0.9952, 2.0852},
      {"fc112", "pdr", "Table 9", 4.5395, 5.6951},
  };
  for (const Ref& r : refs) {
    if (scenario == r.scenario && method == r.method) {
      return {{"seed_table", r.table}, {"seed_mean_range_m", {r.lo, r.hi}}};
    }
  }
  return nlohmann::json::object();
}

/// Each of the seed's error tables is computed over one test's first 200 paired measurements:
/// LSQ fixes (section 3.3.1), PDR steps (section 4.5), filter estimates, predictions included
/// (section 5.2). The demo scores every run that way too, beside the whole walk.
constexpr std::size_t kSeedMeasurementsPerTest = 200;

EventLog as_log(const sim::SimulationOutput& sim, const std::string& name) {
  EventLog log;
  log.path = name;
  log.events = sim.events;
  return log;
}

/// What the scenario's device needs every engine to know (its engine_config), laid over `cfg`.
void with_scenario_engine_config(const sim::Scenario& sc, fusion::LocalizerConfig* cfg) {
  if (sc.engine_config_json.empty()) return;
  apply_config_json(nlohmann::json::parse(sc.engine_config_json), sc.name + " (engine_config)", cfg);
}

}  // namespace

Site calibrate_site_by_sweep(const sim::Scenario& scenario, const Site& engine_site,
                             std::uint64_t seed) {
  sim::Scenario sweep = scenario;
  sweep.kind = "pathloss_sweep";
  sweep.sweep_distances_m.clear();
  for (int k = 0; k < 31; ++k) sweep.sweep_distances_m.push_back(0.5 + 0.25 * k);
  sweep.sweep_readings = 30;
  const sim::SimulationOutput out = sim::simulate(sweep, seed);
  std::map<std::string, std::size_t> index;
  for (std::size_t b = 0; b < engine_site.beacons.size(); ++b) index[engine_site.beacons[b].id] = b;
  std::vector<BeaconSample> samples;
  for (const std::string& row : out.sweep_csv_rows) {
    const auto c1 = row.find(','), c2 = row.find(',', c1 + 1), c3 = row.find(',', c2 + 1);
    const auto b = index.find(row.substr(0, c1));
    if (b == index.end()) continue;
    samples.push_back({b->second,
                       {static_cast<Real>(std::stod(row.substr(c1 + 1, c2 - c1 - 1))),
                        static_cast<Real>(std::stod(row.substr(c2 + 1, c3 - c2 - 1)))}});
  }
  const BeaconFits fits = fit_beacons(samples, engine_site.beacons.size(), BeaconFitRule{});
  Site site = engine_site;
  for (std::size_t b = 0; b < site.beacons.size(); ++b) {
    if (!fits.own[b] && !fits.pooled_ok) continue;  // nothing fitted: the site's values stay
    site.beacons[b].rssi_at_1m_dbm = static_cast<double>(fits.models[b].rssi_at_1m_dbm);
    site.beacons[b].path_loss_exponent = static_cast<double>(fits.models[b].exponent);
    site.beacons[b].shadowing_sigma_db = static_cast<double>(fits.models[b].shadowing_sigma_db);
  }
  return site;
}

nlohmann::json run_demo(const DemoOptions& opt) {
  if (opt.runs < 1) throw std::invalid_argument("demo: runs must be at least 1");
  const Method methods[] = {
      {"lsq", fusion::Mode::kLsq, false},        {"lsq-omega", fusion::Mode::kLsq, false},
      {"pdr", fusion::Mode::kPdr, false},        {"seed-kf", fusion::Mode::kSeedKf, false},
      {"seed-pf", fusion::Mode::kSeedPf, false}, {"best", fusion::Mode::kBest, true}};
  nlohmann::json out = nlohmann::json::object();
  for (const std::string& name : opt.scenarios) {
    const sim::Scenario sc = sim::load_scenario(name, opt.scenario_dir);
    std::map<std::string, std::vector<Real>> pooled;
    std::map<std::string, std::vector<double>> run_means;
    std::map<std::string, std::vector<Real>> seed_protocol;
    std::map<std::string, std::vector<double>> seed_protocol_run_means;
    std::map<std::string, double> compute;
    std::string best_config;
    DemoFigure figure;
    figure.scenario = name;
    // Seed eq. 17: Omega from the experiments without rejection, the floor of the largest upper
    // quartile of x and of y over the runs. First pass: those experiments.
    trilateration::OmegaEstimator omega_estimator;
    for (int run = 0; run < opt.runs; ++run) {
      const std::uint64_t seed = opt.first_seed + static_cast<std::uint64_t>(run);
      const sim::SimulationOutput simulated = sim::simulate(sc, seed);
      fusion::LocalizerConfig cfg = fusion::LocalizerConfig::preset(fusion::Mode::kLsq);
      cfg.trilateration.reference = trilateration::LinearReference::kLastBeacon;
      cfg.trilateration.check_intersections = false;
      cfg.trilateration.residual_gate_z = 0;  // the seed's LSQ: no residual gate
      with_scenario_engine_config(sc, &cfg);
      ReplayOptions ro;
      const ReplayResult r = replay(as_log(simulated, name), simulated.engine_site, cfg, ro);
      std::vector<Vec2> fixes;
      for (const TrackPoint& p : r.track) {
        if (is_position_estimate(p.status))
          fixes.push_back({static_cast<Real>(p.x_m), static_cast<Real>(p.y_m)});
      }
      std::vector<Real> scratch(fixes.size());
      Vec2 p75;
      if (trilateration::upper_quartiles(Span<const Vec2>(fixes.data(), fixes.size()),
                                         Span<Real>(scratch.data(), scratch.size()),
                                         &p75) == Status::kOk) {
        (void)omega_estimator.add_experiment(p75);
      }
    }
    Vec2 omega{6, 5};
    (void)omega_estimator.omega(&omega);
    for (int run = 0; run < opt.runs; ++run) {
      const std::uint64_t seed = opt.first_seed + static_cast<std::uint64_t>(run);
      if (opt.progress)
        opt.progress(name + " run " + std::to_string(run + 1) + "/" + std::to_string(opt.runs));
      const sim::SimulationOutput simulated = sim::simulate(sc, seed);
      const EventLog log = as_log(simulated, name);
      const Site calibrated = calibrate_site_by_sweep(sc, simulated.engine_site, seed + 1000);
      for (const Method& m : methods) {
        const std::string key = m.key;
        fusion::LocalizerConfig cfg = key == "best" && !opt.best_config.empty()
                                          ? load_localizer_config(opt.best_config, m.mode)
                                          : fusion::LocalizerConfig::preset(m.mode);
        if (key == "lsq" || key == "lsq-omega") {
          // The seed's LSQ tables: eq. 12 (last node as reference), every fix kept, with or
          // without the Omega box of eq. 18.
          cfg.trilateration.reference = trilateration::LinearReference::kLastBeacon;
          cfg.trilateration.check_intersections = false;
          cfg.trilateration.residual_gate_z = 0;  // the seed's LSQ (Table 6): no residual gate
          cfg.trilateration.use_omega = key == "lsq-omega";
          cfg.trilateration.omega_m = omega;
        }
        with_scenario_engine_config(sc, &cfg);
        ReplayOptions ro;
        ro.seed = seed;
        const ReplayResult r =
            replay(log, m.calibrated_site ? calibrated : simulated.engine_site, cfg, ro);
        const TrackErrors e = score_track(r.track, log);
        for (double v : e.sorted) pooled[key].push_back(static_cast<Real>(v));
        if (opt.figures && run == 0) {
          if (figure.first_run.empty()) {
            figure.site = simulated.engine_site;
            for (const LogEvent& ev : log.events) {
              if (ev.type == EventType::kTruthPos) figure.truth.push_back(ev);
            }
          }
          figure.first_run.emplace_back(key, r.track);
        }
        run_means[key].push_back(static_cast<double>(e.stats.mean));
        const TrackErrors first = score_track(r.track, log, kSeedMeasurementsPerTest);
        for (double v : first.sorted) seed_protocol[key].push_back(static_cast<Real>(v));
        seed_protocol_run_means[key].push_back(static_cast<double>(first.stats.mean));
        compute[key] += r.compute_us_per_update / opt.runs;
        if (key == "best")
          best_config =
              "tight-coupled PF on per-beacon RSSI, heading-bias and step-scale states, site "
              "bounds, ESS resampling; beacons calibrated by a simulated sweep";
      }
    }
    nlohmann::json scen = nlohmann::json::object();
    for (const Method& m : methods) {
      const std::string key = m.key;
      nlohmann::json j = stats_to_json(summarize(pooled[key]), "m");
      j["compute_us_per_update"] = compute[key];
      j["runs"] = opt.runs;
      j["run_mean_min_m"] = *std::min_element(run_means[key].begin(), run_means[key].end());
      j["run_mean_max_m"] = *std::max_element(run_means[key].begin(), run_means[key].end());
      nlohmann::json first = stats_to_json(summarize(seed_protocol[key]), "m");
      first["measurements_per_run"] = kSeedMeasurementsPerTest;
      const auto& fm = seed_protocol_run_means[key];
      first["run_mean_min_m"] = *std::min_element(fm.begin(), fm.end());
      first["run_mean_max_m"] = *std::max_element(fm.begin(), fm.end());
      j["seed_protocol"] = first;
      j.update(seed_reference(name, key));
      if (key == "best") j["config"] = best_config;
      if (key == "lsq-omega") j["omega_m"] = {omega.x, omega.y};
      scen[key] = j;
    }
    if (scen.contains("best") && scen.contains("pdr") && scen.contains("lsq")) {
      // Issue 13's figure: best's p75 over the better single source's (dead reckoning alone,
      // the radio alone as the seed's LSQ); below 1 the fusion gains.
      const double single = std::min(scen["pdr"]["p75_m"].get<double>(), scen["lsq"]["p75_m"].get<double>());
      if (single > 0) scen["best"]["fusion_gain"] = scen["best"]["p75_m"].get<double>() / single;
    }
    out[name] = scen;
    if (opt.figures) {
      for (const Method& m : methods) {
        std::vector<double> v(pooled[m.key].begin(), pooled[m.key].end());
        std::sort(v.begin(), v.end());
        figure.pooled_sorted_m.emplace_back(m.key, std::move(v));
      }
      opt.figures->push_back(std::move(figure));
    }
  }
  return out;
}

}  // namespace indoorfuse::host
