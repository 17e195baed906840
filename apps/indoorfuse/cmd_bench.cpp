// indoorfuse bench speed: the particle filter's cost per particle, its memory, and MRPT's.
#include <cstdio>
#include <filesystem>
#include <optional>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>

#include "accuracy/accuracy.hpp"
#include "commands.hpp"
#include "indoorfuse/host/io/finite_output.hpp"
#include "indoorfuse/host/io/localizer_config.hpp"
#include "indoorfuse/host/eval/html_report.hpp"
#include "indoorfuse/host/eval/speed_bench.hpp"
#include "indoorfuse/host/io/output_file.hpp"

namespace indoorfuse::apps {
namespace {

struct SpeedOptions {
  std::size_t particles = 5000;
  std::size_t steps = 400;
  int repetitions = 5;
  bool json = false;
  double replay_minutes = 60;  ///< The long replay for peak memory; 0 skips it.
  std::uint64_t seed = 2001;   ///< The simulated walk's (a scored seed, decision 0007).
  std::string scenario_dir;
};

/// This binary, for the long replay's child process.
std::string self_path() {
  std::error_code ec;
  const std::filesystem::path p = std::filesystem::read_symlink("/proc/self/exe", ec);
  return ec ? std::string() : p.string();
}

nlohmann::json number_or_null(const std::optional<double>& v) { return v ? nlohmann::json(*v) : nlohmann::json(nullptr); }

int run_speed(const SpeedOptions& opt) {
  if (opt.particles < 1 || opt.particles > 20000 || opt.steps < 1 || opt.repetitions < 1 ||
      !(opt.replay_minutes >= 0 && opt.replay_minutes <= 24 * 60)) {
    std::fprintf(stderr, "indoorfuse bench speed: need 1 <= --particles <= 20000, --steps >= 1, "
                         "--repetitions >= 1, 0 <= --replay-minutes <= 1440\n");
    return kExitBadInput;
  }
  const host::SpeedReport r = host::run_speed_bench(opt.particles, opt.steps, opt.repetitions);
  host::ReplaySpeedReport replay;
  try {
    replay = host::run_replay_bench(scenario_dir(opt.scenario_dir), opt.seed, opt.repetitions, self_path(),
                                    opt.replay_minutes);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "indoorfuse bench speed: the replay benchmark: %s\n", e.what());
    return kExitBadInput;
  }
  if (opt.json) {
    nlohmann::json j;
    j["particles"] = r.particles;
    j["steps"] = r.steps;
    j["pf_ns_per_particle"] = r.pf_ns_per_particle;
    j["best_ns_per_particle"] = r.best_ns_per_particle;
    j["best_ns_per_particle_per_beacon"] = r.best_ns_per_particle_per_beacon;
    // End to end from the file (reading, parsing, the engine) on a simulated fc132 walk.
    j["replay_x_realtime"] = {{"best", replay.best_x_realtime}, {"seed-pf", replay.seed_pf_x_realtime}};
    j["replay_log_s"] = replay.log_duration_s;
    j["replay_peak_rss_mib"] = number_or_null(replay.long_peak_rss_mib);
    j["replay_peak_rss_log_minutes"] = replay.long_minutes;
    j["replay_peak_rss_log_mib"] = replay.long_log_mib;
    j["pf_bytes_per_particle"] = r.pf_bytes_per_particle;
    j["localizer_bytes"] = r.localizer_bytes;
    // Both ways: MRPT as shipped (its double state, exact Gaussians, libm per particle) and
    // MRPT's framework with indoorfuse's numerics; null when the build has no MRPT.
    const auto ratio = [&r](const std::optional<double>& ns) {
      return ns ? std::optional<double>(*ns / r.pf_ns_per_particle) : std::nullopt;
    };
    j["mrpt_ns_per_particle"] = number_or_null(r.mrpt_ns_per_particle);
    j["mrpt_ratio"] = number_or_null(ratio(r.mrpt_ns_per_particle));
    j["mrpt_same_numerics_ns_per_particle"] = number_or_null(r.mrpt_same_numerics_ns_per_particle);
    j["mrpt_same_numerics_ratio"] = number_or_null(ratio(r.mrpt_same_numerics_ns_per_particle));
    std::cout << host::json_text(j) << "\n";
    return 0;
  }
  std::printf("Particle filter step (predict + fix weight + systematic resampling), one core\n");
  std::printf("  particles                 %zu\n", r.particles);
  std::printf("  indoorfuse                %.2f ns per particle (median of %d runs of %zu steps)\n",
              r.pf_ns_per_particle, opt.repetitions, r.steps);
  if (r.mrpt_ns_per_particle && r.mrpt_same_numerics_ns_per_particle) {
    std::printf("  MRPT CParticleFilter      %.2f ns per particle (%.1fx slower), as shipped: double,\n"
                "                            exact Gaussians, libm cos/sin per particle\n",
                *r.mrpt_ns_per_particle, *r.mrpt_ns_per_particle / r.pf_ns_per_particle);
    std::printf("  MRPT, same numerics       %.2f ns per particle (%.1fx slower): float, indoorfuse's\n"
                "                            quantised noise and tabulated rotation; only the framework differs\n",
                *r.mrpt_same_numerics_ns_per_particle, *r.mrpt_same_numerics_ns_per_particle / r.pf_ns_per_particle);
  } else {
    std::printf("  MRPT CParticleFilter      not built (make bench-deps installs libmrpt-dev; then rebuild)\n");
  }
  std::printf("  best's tight step         %.2f ns per particle (3 beacons), +%.2f ns per extra beacon\n",
              r.best_ns_per_particle, r.best_ns_per_particle_per_beacon);
  std::printf("Replay from the file, end to end (read, parse, engine), simulated fc132 walk of %.0f s\n",
              replay.log_duration_s);
  std::printf("  best                      %.0fx real time\n", replay.best_x_realtime);
  std::printf("  seed-pf                   %.0fx real time\n", replay.seed_pf_x_realtime);
  if (replay.long_peak_rss_mib) {
    std::printf("  peak memory, %.0f-minute log (%.0f MiB file), run --mode best: %.1f MiB\n", replay.long_minutes,
                replay.long_log_mib, *replay.long_peak_rss_mib);
  } else if (replay.long_minutes > 0) {
    std::printf("  peak memory of the long replay: not measured (the child run failed or did not say)\n");
  }
  std::printf("  state per particle        %zu bytes\n", r.pf_bytes_per_particle);
  std::printf("  Localizer, 5000 particles %zu bytes\n", r.localizer_bytes);
  return 0;
}

struct AccuracyOptions {
  std::string data;
  bool json = false;
  std::string out;
  std::string report;
  std::string best_config;  ///< An engine config run in place of the `best` preset (an ablation).
};

/// The accuracy page: each dataset's figures as bars beside the peer's, and what was missing.
host::report::Report accuracy_page(const AccuracyOptions& opt,
                                   const std::vector<host::AccuracyRow>& rows,
                                   const std::vector<std::string>& missing,
                                   const std::vector<std::string>& failures) {
  host::report::Report page;
  page.title = "indoorfuse bench accuracy";
  std::size_t ahead = 0, with_peer = 0;
  for (const host::AccuracyRow& r : rows) {
    if (!r.peer) continue;
    ++with_peer;
    ahead += r.better == "higher" ? r.value >= *r.peer : r.value <= *r.peer;
  }
  page.paragraphs.push_back(
      "The fixed protocols on every public dataset found under " + opt.data + ": " +
      std::to_string(rows.size()) + " figures, " + std::to_string(with_peer) +
      " with a peer's figure beside them, of which indoorfuse equals or beats " +
      std::to_string(ahead) +
      " (green; orange: behind; blue: no peer figure). Peers and protocols: "
      "docs/accuracy-notes.md; the same rows as `bench accuracy --json`.");
  for (const std::string& m : missing)
    page.paragraphs.push_back("DATA MISSING: " + opt.data + "/" + m + " (skipped).");
  for (const std::string& f : failures) page.paragraphs.push_back("Not scored: " + f);
  host::report::Section s;
  s.title = "Each dataset against the peer";
  for (const host::AccuracyRow& r : rows) {
    if (s.bars.empty() || s.bars.back().title != r.dataset) s.bars.push_back({r.dataset, {}});
    s.bars.back().bars.push_back(
        {r.metric, r.unit, r.value, r.peer, r.better == "higher", r.protocol});
  }
  page.sections.push_back(std::move(s));
  return page;
}

int run_accuracy_cli(const AccuracyOptions& opt) {
  try {
    std::vector<std::string> missing, failures, skipped;
    std::optional<fusion::LocalizerConfig> best;
    if (!opt.best_config.empty()) {
      best = host::load_localizer_config(opt.best_config, fusion::Mode::kBest);
      std::fprintf(stderr,
                   "indoorfuse bench accuracy: %s runs where the protocols run `best`: these rows are an "
                   "ablation, not the project's figures (each protocol says so)\n",
                   opt.best_config.c_str());
    }
    const auto rows =
        host::run_accuracy(opt.data, &missing, &failures, &skipped, best ? &*best : nullptr, opt.best_config);
    for (const std::string& s : skipped) std::fprintf(stderr, "indoorfuse bench accuracy: skipped %s\n", s.c_str());
    for (const std::string& m : missing) {
      std::fprintf(stderr, "indoorfuse bench accuracy: DATA MISSING: %s/%s (skipped)\n",
                   opt.data.c_str(), m.c_str());
    }
    for (const std::string& f : failures)
      std::fprintf(stderr, "indoorfuse bench accuracy: %s (skipped)\n", f.c_str());
    for (const std::string& u : host::unscored_folders(opt.data))
      std::fprintf(stderr, "indoorfuse bench accuracy: %s/%s\n", opt.data.c_str(), u.c_str());
    if (rows.empty()) {
      // Nothing measured: say so, and leave --out as it was rather than write an empty table.
      std::fprintf(stderr, "indoorfuse bench accuracy: no dataset could be run under %s%s\n",
                   opt.data.c_str(),
                   opt.out.empty() ? "" : (" (" + opt.out + " not written)").c_str());
      return kExitBadInput;
    }
    if (!opt.out.empty()) {
      host::OutputFile out(opt.out);
      out.stream()
          << "# Accuracy on the public datasets\n\nGenerated by `indoorfuse bench accuracy --data "
             "../shared/data --out "
          << opt.out << (opt.best_config.empty() ? "" : " --best-config " + opt.best_config)
          << "`; the JSON twin is `docs/accuracy.json` (`--json`), against which `make test` fails "
             "on any metric more than 5 % worse (a percentage: half a point) and on a row that no "
             "longer "
             "comes out; a row made worse is named in `docs/accuracy-changes.md`. How to read it, "
             "and what is missed: "
             "`docs/accuracy-notes.md`.\n\n"
          << host::rows_to_markdown(rows);
      out.commit();
    }
    if (!opt.report.empty()) {
      host::report::write_html(opt.report, accuracy_page(opt, rows, missing, failures));
      std::fprintf(stderr, "indoorfuse bench accuracy: report -> %s\n", opt.report.c_str());
    }
    if (opt.json) {
      std::cout << host::json_text(host::rows_to_json(rows)) << "\n";
    } else {
      std::cout << host::rows_to_markdown(rows);
    }
    return failures.empty() ? 0 : kExitBadInput;  // the other datasets' rows are still printed
  } catch (const std::exception& e) {
    std::fprintf(stderr, "indoorfuse bench accuracy: %s\n", e.what());
    return kExitBadInput;
  }
}

}  // namespace

void add_bench_command(CLI::App& app, int& exit_code) {
  CLI::App* bench = app.add_subcommand("bench", "Measure the engine");
  bench->require_subcommand(1);
  auto opt = std::make_shared<SpeedOptions>();
  CLI::App* speed = bench->add_subcommand(
      "speed", "Particle-filter step time per particle and memory (and MRPT's, if built)");
  speed->add_option("--particles", opt->particles, "Particles")->capture_default_str();
  speed->add_option("--steps", opt->steps, "Steps per timed run")->capture_default_str();
  speed->add_option("--repetitions", opt->repetitions, "Timed runs (median reported)")
      ->capture_default_str();
  speed->add_flag("--json", opt->json, "Print JSON");
  speed->add_option("--replay-minutes", opt->replay_minutes,
                    "Length of the simulated walk replayed for peak memory (0: skip)")
      ->capture_default_str();
  speed->add_option("--seed", opt->seed, "Seed of the simulated walks")->capture_default_str();
  speed->add_option("--scenario-dir", opt->scenario_dir, "Where the fc132 scenario is looked up");
  speed->callback([opt, &exit_code] { exit_code = run_speed(*opt); });

  auto acc = std::make_shared<AccuracyOptions>();
  CLI::App* accuracy = bench->add_subcommand(
      "accuracy", "Run the fixed accuracy protocols on every public dataset found under --data");
  accuracy->add_option("--data", acc->data, "Folder of the datasets (../shared/data)")->required();
  accuracy->add_flag("--json", acc->json, "Print a JSON array of rows");
  accuracy->add_option("--out", acc->out, "Also write the table as Markdown to this file");
  accuracy->add_option("--report", acc->report,
                       "Also write a self-contained HTML report (docs/report.md)");
  accuracy->add_option("--best-config", acc->best_config,
                       "Engine config JSON run wherever a protocol runs `best` (an ablation: every row says so)");
  accuracy->callback([acc, &exit_code] { exit_code = run_accuracy_cli(*acc); });
}

}  // namespace indoorfuse::apps
