// indoorfuse simulate / run / eval: the simulator, log replay through the engine, and scoring.
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "indoorfuse/host/io/json_reader.hpp"
#include "indoorfuse/host/io/finite_output.hpp"
#include "commands.hpp"
#include "indoorfuse/host/eval/html_report.hpp"
#include "indoorfuse/host/eval/report.hpp"
#include "indoorfuse/host/eval/scoring.hpp"
#include "indoorfuse/host/io/event_log.hpp"
#include "indoorfuse/host/io/input_error.hpp"
#include "indoorfuse/host/io/localizer_config.hpp"
#include "indoorfuse/host/io/output_file.hpp"
#include "indoorfuse/host/io/site.hpp"
#include "indoorfuse/host/runtime/replay.hpp"
#include "indoorfuse/host/sim/simulator.hpp"
#include "output_paths.hpp"

namespace indoorfuse::apps {

std::string scenario_dir(const std::string& flag) {
  if (!flag.empty()) return flag;
  if (const char* env = std::getenv("INDOORFUSE_SCENARIOS")) return env;
  return INDOORFUSE_SCENARIO_DIR;
}

namespace {

struct SimulateOptions {
  std::string scenario;
  std::uint64_t seed = 1;
  std::string out;
  std::string site_out;
  std::string dir;
};

/// The log's adverts for the rooms' nearest-beacon baseline (a second pass, adverts only).
std::vector<host::RoomAdvert> room_adverts(const std::string& path, const host::Site& site) {
  std::vector<host::RoomAdvert> out;
  host::EventLogReader reader(path);
  host::LogEvent e;
  while (reader.next(&e)) {
    if (e.type != host::EventType::kAdvert) continue;
    const std::size_t b = site.find(e.beacon_id);
    if (b != host::Site::npos) out.push_back({e.t_s, b, e.v[0]});
  }
  return out;
}

int run_simulate(const SimulateOptions& opt) {
  try {
    refuse_overwrite({{"--scenario", opt.scenario}},
                     {{"--out", opt.out}, {"--site-out", opt.site_out}});
    const host::sim::Scenario sc = host::sim::load_scenario(opt.scenario, scenario_dir(opt.dir));
    const host::sim::SimulationOutput sim = host::sim::simulate(sc, opt.seed);
    // Both outputs are written to part files and committed together: a failure leaves neither.
    host::OutputFile out(opt.out);
    std::optional<host::OutputFile> site_out;
    if (!opt.site_out.empty()) site_out.emplace(opt.site_out);
    if (sc.kind == "pathloss_sweep") {
      out.stream() << "beacon_id,distance_m,rssi_dbm,rssi_filtered_dbm\n";
      for (const std::string& row : sim.sweep_csv_rows) out.stream() << row << "\n";
    } else {
      host::write_event_log(out.stream(), sim.events);
    }
    if (site_out) site_out->stream() << host::site_to_json(sim.engine_site);
    out.commit();
    if (site_out) site_out->commit();
    if (sc.kind == "pathloss_sweep") {
      std::printf(
          "%s (seed %llu): %zu readings -> %s (calibrate each beacon with\n"
          "  indoorfuse calibrate pathloss --input %s --beacon ID)\n",
          sc.name.c_str(), static_cast<unsigned long long>(opt.seed), sim.sweep_csv_rows.size(),
          opt.out.c_str(), opt.out.c_str());
    } else {
      std::printf("%s (seed %llu): %.1f s, %d steps, %zu events -> %s\n", sc.name.c_str(),
                  static_cast<unsigned long long>(opt.seed), sim.duration_s, sim.true_steps,
                  sim.events.size(), opt.out.c_str());
    }
    if (site_out) std::printf("engine site -> %s\n", opt.site_out.c_str());
    return 0;
  } catch (const host::NonFiniteOutput& e) {
    std::fprintf(stderr, "indoorfuse simulate: %s: the simulation overflowed, nothing written: %s; a scenario value is too large\n",
                 opt.scenario.c_str(), e.what());
    return kExitBadInput;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "indoorfuse simulate: %s\n", e.what());
    return kExitBadInput;
  }
}

/// The error CDF as text: the error at each twentieth of the points (the JSON's `cdf`).
std::string cdf_lines(const std::vector<double>& sorted) {
  std::string out = "error CDF [m] at fractions 0, 0.05, ..., 1:\n ";
  int k = 0;
  for (const auto& point : host::cdf_json(sorted)) {
    char v[32];
    std::snprintf(v, sizeof v, " %.3f", point[0].get<double>());
    out += v;
    if (++k == 11) out += "\n ";
  }
  return out + "\n";
}

struct RunOptions {
  std::string site;
  std::string log;
  std::optional<std::string> mode;       ///< Given: the preset, over the config's `mode`.
  std::optional<std::size_t> particles;  ///< Given: over the config's pf.particles.
  std::optional<std::uint64_t> seed;     ///< Given: over the config's pf.seed.
  std::string out;
  std::string config;
  std::string report;
  std::size_t particles_every = 0;
  bool json = false;
  std::string start;  ///< truth, first-fix, unknown; empty: the default (start_policy()).
};

/// `run --start`: what it was given, else the config's own start when the config file sets
/// one, else first-fix for the modes that hear the radio and truth for dead reckoning alone
/// (which has no absolute reference: it cannot find where it is, only be told).
struct RunStart {
  std::string name;  ///< truth, first-fix, unknown, config
  std::string why;
};
RunStart start_policy(const RunOptions& opt, const fusion::LocalizerConfig& cfg, bool log_has_truth) {
  if (!opt.start.empty()) return {opt.start, "--start"};
  if (!opt.config.empty()) {
    const nlohmann::json j = host::read_json_file(opt.config);
    if (j.is_object() && (j.contains("start") || j.contains("start_m"))) return {"config", "the config file's start"};
  }
  if (fusion::back_end_of(cfg.mode) == fusion::BackEnd::kPdr) {
    if (!log_has_truth) return {"config", "pdr on a log without truth: the config's start_m"};
    return {"truth", "the default for pdr: dead reckoning cannot find a start, only be given one"};
  }
  return {"first-fix", "the default for modes with radio"};
}

int run_run(const RunOptions& opt) {
  try {
    if (opt.particles && (*opt.particles < 1 || *opt.particles > host::kMaxReplayParticles)) {
      throw std::invalid_argument("--particles must be 1.." +
                                  std::to_string(host::kMaxReplayParticles));
    }
    refuse_overwrite({{"--site", opt.site}, {"--log", opt.log}, {"--config", opt.config}},
                     {{"--out", opt.out}, {"--report", opt.report}});
    fusion::LocalizerConfig cfg = host::effective_config(opt.config, opt.mode, opt.particles,
                                                         opt.seed, host::kMaxReplayParticles);
    const host::Site site = host::load_site(opt.site);
    // The report draws the whole log, so it is read into memory; otherwise the log is read
    // twice as a stream (a scan for the truth and the accelerometer rate, then the replay), in
    // memory that does not grow with its length.
    std::optional<host::EventLog> whole;
    host::LogScan scan;
    if (!opt.report.empty()) {
      whole = host::read_event_log(opt.log);
    } else {
      scan = host::scan_event_log(opt.log);
    }
    const host::EventLog& log = whole ? *whole : scan.truth;  // every event, or the truth only
    const RunStart start = start_policy(opt, cfg, log.has_truth());
    if (start.name != "truth" && start.name != "config" && fusion::back_end_of(cfg.mode) == fusion::BackEnd::kPdr) {
      throw std::invalid_argument("--start " + start.name + ": pdr (dead reckoning alone) needs a known start: --start truth, or start_m in a config");
    }
    if (start.name == "first-fix") cfg.start = fusion::StartPolicy::kFirstFix;
    if (start.name == "unknown") cfg.start = fusion::StartPolicy::kUnknown;
    host::ReplayOptions ro;
    ro.start_from_truth = start.name == "truth";
    if (ro.start_from_truth && !log.has_truth()) {
      throw std::invalid_argument("--start truth: " + opt.log + " has no truth_pos events to start from");
    }
    const bool bar = !opt.json && isatty(STDERR_FILENO);
    if (bar) {
      ro.progress = [](double f) {
        const int w = 40, n = static_cast<int>(f * w);
        std::fprintf(stderr, "\r[%.*s%*s] %3.0f%%", n,
                     "========================================", w - n, "", f * 100);
      };
    }
    std::vector<host::report::ParticleSnapshot> particles;
    if (!opt.report.empty() && opt.particles_every > 0) {
      ro.on_update = host::report::particle_recorder(opt.particles_every, &particles);
    }
    const host::ReplayResult r =
        whole ? host::replay(*whole, site, cfg, ro) : host::replay_file(opt.log, scan, site, cfg, ro);
    if (bar) std::fprintf(stderr, "\r%60s\r", "");
    std::vector<std::string> room_names;
    for (const host::SiteRoom& room : site.rooms) room_names.push_back(room.name);
    if (!opt.out.empty()) host::write_track_csv(opt.out, r.track, &room_names);
    if (!opt.report.empty()) {
      host::report::Report page;
      page.title =
          std::string("indoorfuse run: ") + fusion::to_string(r.config.mode) + " on " + opt.log;
      page.paragraphs.push_back("Site " + opt.site + "; " + std::to_string(r.updates) +
                                " estimates" +
                                (log.has_truth() ? ", scored against the log's truth_pos events."
                                                 : "; the log has no ground truth."));
      host::report::Section s = host::report::log_section(
          "Track on the site", site, log, {{fusion::to_string(r.config.mode), r.track}});
      s.particles = std::move(particles);
      page.sections.push_back(std::move(s));
      host::report::write_html(opt.report, page);
      if (!opt.json) std::printf("report -> %s\n", opt.report.c_str());
    }
    const bool truth = log.has_truth();
    const host::TrackErrors err = truth ? host::score_track(r.track, log) : host::TrackErrors{};
    // The adverts for the rooms' and floors' strongest-beacon baselines: one more pass over the
    // log, made once and only when a baseline is scored.
    std::optional<std::vector<host::RoomAdvert>> adverts_read;
    auto adverts = [&]() -> const std::vector<host::RoomAdvert>& {
      if (!adverts_read) adverts_read = room_adverts(opt.log, site);
      return *adverts_read;
    };
    // Statistics only when there is something to score: zeros would read as a perfect track.
    const bool scored = err.stats.n > 0;
    if (opt.json) {
      nlohmann::json j = scored ? host::stats_to_json(err.stats, "m") : nlohmann::json::object();
      j["mode"] = fusion::to_string(r.config.mode);
      j["start"] = start.name;
      j["compute_us_per_update"] = r.compute_us_per_update;
      j["updates"] = r.updates;
      j["refused_events"] = r.refused_events;
      const std::optional<double> peak = host::peak_rss_mib();
      j["peak_rss_mib"] = peak ? nlohmann::json(*peak) : nlohmann::json(nullptr);
      j["cdf"] = host::cdf_json(err.sorted);
      if (scored) {
        // How well the estimates' covariances cover their errors (a calibrated Gaussian: 39.35
        // and 86.47 %).
        const host::Coverage c = host::coverage(err.mahalanobis2);
        j["coverage"] = {{"one_sigma_pct", c.one_sigma_pct}, {"two_sigma_pct", c.two_sigma_pct}};
      }
      if (scored && !site.rooms.empty()) {
        const host::RoomScore rs = host::score_rooms(r.track, log, site, &adverts());
        j["rooms"] = {{"scored", rs.n},
                      {"nearest_beacon_accuracy_pct", rs.baseline_accuracy_pct},
                      {"nearest_beacon_flaps_per_min", rs.baseline_flaps_per_min},
                      {"accuracy_pct", rs.accuracy_pct},
                      {"flaps_per_min", rs.flaps_per_min},
                      {"truth_changes_per_min", rs.truth_changes_per_min},
                      {"point_estimate_accuracy_pct", rs.raw_accuracy_pct},
                      {"point_estimate_flaps_per_min", rs.raw_flaps_per_min}};
      }
      if (scored) {
        const host::FloorScore fs =
            log.has_truth_floor() ? host::score_floors(r.track, log, site, &adverts()) : host::FloorScore{};
        if (fs.n > 0) {
          j["floors"] = {{"scored", fs.n},
                         {"accuracy_pct", fs.accuracy_pct},
                         {"changes_per_min", fs.changes_per_min},
                         {"truth_changes_per_min", fs.truth_changes_per_min},
                         {"strongest_beacon_accuracy_pct", fs.baseline_accuracy_pct}};
        }
      }
      if (r.radio_map) {
        j["radio_map"] = {{"fields", r.radio_map->fields},
                          {"readings", r.radio_map->readings},
                          {"bandwidth_m", r.radio_map->bandwidth_m},
                          {"prior_weight", r.radio_map->prior_weight},
                          {"cv_rmse_db", r.radio_map->cv_rmse_db}};
      }
      j["config"] = host::config_to_json(r.config);
      std::cout << host::json_text(j) << "\n";
      return 0;
    }
    std::printf("%s on %s: %zu estimates, %.1f us per update%s\n", fusion::to_string(r.config.mode),
                opt.log.c_str(), r.updates, r.compute_us_per_update,
                opt.out.empty() ? "" : (", track -> " + opt.out).c_str());
    std::printf("  start: %s (%s)\n", start.name.c_str(), start.why.c_str());
    if (r.refused_events) std::printf("  %zu events refused by the engine\n", r.refused_events);
    if (scored) {
      std::printf("position error [m] against the log's ground truth\n%s\n%s\n%s",
                  host::stats_table_header().c_str(),
                  host::stats_table_row(fusion::to_string(r.config.mode), err.stats).c_str(),
                  cdf_lines(err.sorted).c_str());
      const host::Coverage c = host::coverage(err.mahalanobis2);
      std::printf(
          "errors inside the estimate's 1-sigma / 2-sigma ellipse: %.1f %% / %.1f %% (calibrated: "
          "39.3 / 86.5)\n",
          c.one_sigma_pct, c.two_sigma_pct);
      if (!site.rooms.empty()) {
        const host::RoomScore rs = host::score_rooms(r.track, log, site, &adverts());
        std::printf(
            "rooms: %.1f %% of estimates in the truth's room, %.2f changes per minute (the truth: %.2f; the point "
            "estimate's room without hysteresis: %.1f %%, %.2f per minute; the strongest beacon's room: %.1f %%, "
            "%.2f per minute)\n",
            rs.accuracy_pct, rs.flaps_per_min, rs.truth_changes_per_min, rs.raw_accuracy_pct, rs.raw_flaps_per_min,
            rs.baseline_accuracy_pct, rs.baseline_flaps_per_min);
      }
      const host::FloorScore fs =
          log.has_truth_floor() ? host::score_floors(r.track, log, site, &adverts()) : host::FloorScore{};
      if (fs.n > 0) {
        std::printf(
            "floors: %.1f %% of estimates on the truth's floor, %.2f changes per minute (the truth: %.2f; the "
            "strongest beacon's floor: %.1f %%)\n",
            fs.accuracy_pct, fs.changes_per_min, fs.truth_changes_per_min, fs.baseline_accuracy_pct);
      }
    } else if (truth) {
      std::printf(
          "  (no position estimate falls within the ground truth's time span: no error "
          "statistics)\n");
    } else {
      std::printf("  (the log has no ground truth: no error statistics)\n");
    }
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "indoorfuse run: %s\n", e.what());
    return kExitBadInput;
  }
}

struct EvalOptions {
  std::string track;
  std::string truth;
  bool json = false;
};

int run_eval(const EvalOptions& opt) {
  try {
    const std::vector<host::TrackPoint> track = host::read_track_csv(opt.track);
    const host::EventLog log = host::read_event_log(opt.truth);
    if (!log.has_truth()) throw host::InputError(opt.truth, 0, "the log has no truth_pos events");
    const host::TrackErrors err = host::score_track(track, log);
    if (err.stats.n == 0) {
      throw host::InputError(
          opt.track, 0,
          "no position estimate falls within the truth's time span: nothing to score");
    }
    if (opt.json) {
      nlohmann::json j = host::stats_to_json(err.stats, "m");
      j["cdf"] = host::cdf_json(err.sorted);
      std::cout << host::json_text(j) << "\n";
      return 0;
    }
    std::printf("%s against %s\n%s\n%s\n%s", opt.track.c_str(), opt.truth.c_str(),
                host::stats_table_header().c_str(),
                host::stats_table_row("error [m]", err.stats).c_str(),
                cdf_lines(err.sorted).c_str());
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "indoorfuse eval: %s\n", e.what());
    return kExitBadInput;
  }
}

}  // namespace

void add_replay_commands(CLI::App& app, int& exit_code) {
  auto sim = std::make_shared<SimulateOptions>();
  CLI::App* s =
      app.add_subcommand("simulate", "Simulate a scenario into an event log and a site file");
  s->add_option("--scenario", sim->scenario, "Scenario name (scenarios/NAME.json) or file")
      ->required();
  s->add_option("--seed", sim->seed, "Random seed")->capture_default_str()->check(unsigned_64());
  s->add_option("--out", sim->out,
                "Event log to write (sweeps: CSV beacon_id,distance_m,rssi_dbm,...)")
      ->required();
  s->add_option("--site-out", sim->site_out, "Site file the engine is given");
  s->add_option("--scenario-dir", sim->dir, "Where scenario names are looked up");
  s->callback([sim, &exit_code] { exit_code = run_simulate(*sim); });

  auto run = std::make_shared<RunOptions>();
  CLI::App* r = app.add_subcommand("run", "Replay an event log through the engine and score it");
  r->add_option("--site", run->site, "Site JSON")->required();
  r->add_option("--log", run->log, "Event log")->required();
  r->add_option(
       "--mode", run->mode,
       "lsq, pdr, kf, pf, seed-kf, seed-pf or best (default: the config's mode, else best)")
      ->check(CLI::IsMember({"lsq", "pdr", "kf", "pf", "seed-kf", "seed-pf", "best"}));
  r->add_option("--particles", run->particles,
                "Particles (pf modes; default: the config's pf.particles, 5000 in the presets; up to 1,000,000)");
  r->add_option("--seed", run->seed, "Particle filter seed (default: the config's pf.seed)")->check(unsigned_64());
  r->add_option("--out", run->out, "Track CSV to write");
  r->add_option("--config", run->config, "Engine config JSON (overrides the mode's preset)");
  r->add_option("--report", run->report,
                "Also write a self-contained HTML report (docs/report.md)");
  r->add_option("--particles-every", run->particles_every,
                "With --report: the particle cloud every N updates (pf modes)");
  r->add_flag("--json", run->json, "Print JSON: statistics, compute_us_per_update, cdf");
  r->add_option("--start", run->start,
                "truth (the log's first truth position and heading), first-fix (the radio's first accepted fix; the "
                "default for modes with radio), unknown (particles over the site's bounds). Default: the config's "
                "start when the config file sets one; truth for pdr")
      ->check(CLI::IsMember({"truth", "first-fix", "unknown"}));
  r->callback([run, &exit_code] { exit_code = run_run(*run); });

  auto ev = std::make_shared<EvalOptions>();
  CLI::App* e =
      app.add_subcommand("eval", "Score a track CSV (t_s,x_m,y_m[,status]) against a log's truth");
  e->add_option("--track", ev->track, "Track CSV")->required();
  e->add_option("--truth", ev->truth, "Event log with truth_pos events")->required();
  e->add_flag("--json", ev->json, "Print JSON");
  e->callback([ev, &exit_code] { exit_code = run_eval(*ev); });
}

}  // namespace indoorfuse::apps
