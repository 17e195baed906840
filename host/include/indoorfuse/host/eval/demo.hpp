// The demo: the seed's experiments in simulation, the seed's figures beside ours.
#pragma once

#include <cstdint>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "indoorfuse/host/io/site.hpp"
#include "indoorfuse/host/io/track.hpp"
#include "indoorfuse/host/sim/simulator.hpp"

namespace indoorfuse::host {

/// What the demo's HTML report draws of one scenario.
struct DemoFigure {
  std::string scenario;
  Site site;                    ///< The engine's site of the first run.
  std::vector<LogEvent> truth;  ///< The first run's truth_pos events.
  /// Each method's track of the first run, in the demo's method order.
  std::vector<std::pair<std::string, std::vector<TrackPoint>>> first_run;
  /// Each method's errors pooled over every run, ascending, in the same order.
  std::vector<std::pair<std::string, std::vector<double>>> pooled_sorted_m;
};

struct DemoOptions {
  std::vector<std::string> scenarios = {"fc132",       "fc132-nimble",          "fc112",       "hall-12x12",
                                        "multi-room",  "museum-hall",           "museum-hall-misplaced",
                                        "museum-visit"};
  int runs = 6;  ///< Seeded runs per scenario (seeds first_seed .. + runs - 1).
  std::uint64_t first_seed = 2001;  ///< Scored seeds start here (docs/decisions/).
  std::string scenario_dir;
  std::string best_config;  ///< Engine config JSON for `best` (default: the best preset).
  std::function<void(const std::string&)> progress;
  std::vector<DemoFigure>* figures = nullptr;  ///< When set: one per scenario.
};

/// Per-beacon calibration as a user would do it: simulate the TP-B08 sweep procedure for the
/// scenario's own beacons and fit (RSSI(1 m), gamma, sigma) jointly per beacon.
Site calibrate_site_by_sweep(const sim::Scenario& scenario, const Site& engine_site,
                             std::uint64_t seed);

/// {scenario: {method: {n, mean_m, ..., compute_us_per_update, run_mean_min_m, run_mean_max_m,
/// seed_table, seed_mean_range_m}}}; `best` also has "config".
nlohmann::json run_demo(const DemoOptions& options);

}  // namespace indoorfuse::host
