// indoorfuse demo: the seed's experiments in simulation (6 seeded runs per scenario), the
// seed's published figures beside ours, and indoorfuse's best configuration.
#include <unistd.h>

#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>

#include "commands.hpp"
#include "indoorfuse/host/io/finite_output.hpp"
#include "indoorfuse/host/eval/demo.hpp"
#include "indoorfuse/host/eval/html_report.hpp"
#include "indoorfuse/host/io/input_error.hpp"

namespace indoorfuse::apps {
namespace {

struct DemoCliOptions {
  bool json = false;
  std::uint64_t seed = 2001;  ///< The first scored seed: no default was chosen on 2001 and on.
  int runs = 6;
  std::vector<std::string> scenarios;
  std::string dir;
  std::string best_config;
  std::string report;
};

/// The demo's page: per scenario, the first run's tracks on the site, the CDF pooled over the
/// runs, the statistics and the seed's published range beside ours.
host::report::Report demo_page(const DemoCliOptions& opt, const nlohmann::json& j,
                               const std::vector<host::DemoFigure>& figures) {
  host::report::Report page;
  page.title = "indoorfuse demo: the seed report's experiments in simulation";
  page.paragraphs.push_back(
      std::to_string(opt.runs) + " seeded runs per scenario (seeds " + std::to_string(opt.seed) +
      ".." + std::to_string(opt.seed + static_cast<std::uint64_t>(opt.runs) - 1) +
      "). The plan shows the first run's tracks; the CDF and the table pool every run. "
      "The simulator and its realism check: docs/simulation.md.");
  for (const host::DemoFigure& f : figures) {
    host::report::Section s;
    s.title = f.scenario;
    s.site = f.site;
    s.truth = host::TruthTrack::of(f.truth);
    for (const auto& [method, track] : f.first_run) s.tracks.push_back({method, track});
    for (const auto& [method, sorted] : f.pooled_sorted_m) s.cdf.push_back({method, sorted});
    host::report::Table t;
    t.header = {"method",
                "run means [m]",
                "first 200, mean [m]",
                "seed's mean range [m]",
                "ours vs the seed's",
                "seed table"};
    const nlohmann::json& methods = j.at(f.scenario);
    for (const auto& [method, sorted] : f.pooled_sorted_m) {
      const nlohmann::json& m = methods.at(method);
      char runs[48], first[24], range[48] = "-";
      std::snprintf(runs, sizeof runs, "%.2f-%.2f", m["run_mean_min_m"].get<double>(),
                    m["run_mean_max_m"].get<double>());
      const double ours = m["seed_protocol"]["mean_m"].get<double>();
      std::snprintf(first, sizeof first, "%.2f", ours);
      std::string verdict = "-", table = "-";
      if (m.contains("seed_mean_range_m")) {
        const double lo = m["seed_mean_range_m"][0].get<double>(),
                     hi = m["seed_mean_range_m"][1].get<double>();
        std::snprintf(range, sizeof range, "%.2f-%.2f", lo, hi);
        verdict = ours < lo ? "below (better)" : ours > hi ? "above (worse)" : "inside";
        table = m["seed_table"].get<std::string>();
      }
      t.rows.push_back({method, runs, first, range, verdict, table});
    }
    s.extra_table = std::move(t);
    page.sections.push_back(std::move(s));
  }
  return page;
}

int run_demo_cli(const DemoCliOptions& opt) {
  try {
    host::DemoOptions d;
    d.first_seed = opt.seed;
    d.runs = opt.runs;
    if (!opt.scenarios.empty()) d.scenarios = opt.scenarios;
    d.scenario_dir = scenario_dir(opt.dir);
    d.best_config = opt.best_config;
    std::vector<host::DemoFigure> figures;
    if (!opt.report.empty()) d.figures = &figures;
    if (!opt.json && isatty(STDERR_FILENO)) {
      d.progress = [](const std::string& what) {
        std::fprintf(stderr, "\r  simulating %-30s", what.c_str());
      };
    }
    if (!opt.json) {
      std::printf(
          "indoorfuse demo: the seed report's experiments in simulation, %d seeded runs per\n"
          "scenario (seeds %llu..%llu); errors pooled over the runs; the seed's published mean\n"
          "error range beside ours over the seed's own protocol (each test's first 200 "
          "estimates).\n"
          "Every filter starts at the walk's true start and heading, as the seed's do (seed\n"
          "report eq. 45); `run` starts at the first radio fix instead (--start).\n"
          "Scored seeds (2001 and on): no simulator or engine default was chosen on them; seeds\n"
          "1-1000 are the tuning seeds (docs/decisions/0007-tuning-and-scored-seeds.md).\n"
          "See docs/simulation.md for the simulator, how it disagrees with the engine, and its\n"
          "realism check.\n",
          opt.runs, static_cast<unsigned long long>(opt.seed),
          static_cast<unsigned long long>(opt.seed + static_cast<std::uint64_t>(opt.runs) - 1));
    }
    const nlohmann::json j = host::run_demo(d);
    if (!opt.report.empty()) {
      host::report::write_html(opt.report, demo_page(opt, j, figures));
    }
    if (opt.json) {
      std::cout << host::json_text(j) << "\n";
      return 0;
    }
    if (d.progress) std::fprintf(stderr, "\r%60s\r", "");
    for (const auto& [scenario, methods] : j.items()) {
      std::printf("\n%s\n  %-10s %6s %7s %7s %7s %7s %7s   %-15s %9s  %-16s %s\n", scenario.c_str(),
                  "method", "n", "mean", "std", "p50", "p75", "p90", "run means", "first 200",
                  "seed mean", "us/update");
      for (const char* m : {"lsq", "lsq-omega", "pdr", "seed-kf", "seed-pf", "best"}) {
        const auto& s = methods[m];
        char seed_range[32] = "-";
        if (s.contains("seed_mean_range_m")) {
          // The realism check: our first-200 mean against the seed's range.
          const double lo = s["seed_mean_range_m"][0].get<double>(),
                       hi = s["seed_mean_range_m"][1].get<double>();
          const double ours = s["seed_protocol"]["mean_m"].get<double>();
          std::snprintf(seed_range, sizeof seed_range, "%.2f-%.2f %s", lo, hi,
                        ours < lo   ? "below"
                        : ours > hi ? "above"
                                    : "in");
        }
        char runs[32];
        std::snprintf(runs, sizeof runs, "%.2f-%.2f", s["run_mean_min_m"].get<double>(),
                      s["run_mean_max_m"].get<double>());
        std::printf("  %-10s %6d %7.2f %7.2f %7.2f %7.2f %7.2f   %-15s %9.2f  %-16s %.1f\n", m,
                    s["n"].get<int>(), s["mean_m"].get<double>(), s["std_m"].get<double>(),
                    s["p50_m"].get<double>(), s["p75_m"].get<double>(), s["p90_m"].get<double>(),
                    runs, s["seed_protocol"]["mean_m"].get<double>(), seed_range,
                    s["compute_us_per_update"].get<double>());
      }
      if (methods["best"].contains("fusion_gain")) {
        const double gain = methods["best"]["fusion_gain"].get<double>();
        std::printf("  fusion gain %.2f (best's p75 over the better of pdr and lsq; %s)\n", gain,
                    gain <= 1 ? "fusion helps" : "fusion hurts");
      }
    }
    std::printf("\nbest = %s\n", j.begin()->at("best")["config"].get<std::string>().c_str());
    if (!opt.report.empty()) std::printf("report -> %s\n", opt.report.c_str());
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "indoorfuse demo: %s\n", e.what());
    return kExitBadInput;
  }
}

}  // namespace

void add_demo_command(CLI::App& app, int& exit_code) {
  auto opt = std::make_shared<DemoCliOptions>();
  CLI::App* cmd = app.add_subcommand(
      "demo", "Run the seed's experiments in simulation and print the seed's figures beside ours");
  cmd->add_flag("--json", opt->json, "Print JSON keyed by scenario, then method");
  cmd->add_option("--seed", opt->seed, "First seed")->capture_default_str()->check(unsigned_64());
  cmd->add_option("--runs", opt->runs, "Seeded runs per scenario")
      ->capture_default_str()
      ->check(CLI::Range(1, 100000));
  std::string defaults;  // the list run_demo takes when none is given, named once (demo.hpp)
  for (const std::string& name : host::DemoOptions{}.scenarios) defaults += (defaults.empty() ? "" : " ") + name;
  cmd->add_option("--scenario", opt->scenarios, "Scenarios to run (default: " + defaults + ")");
  cmd->add_option("--scenario-dir", opt->dir, "Where scenario names are looked up");
  cmd->add_option("--best-config", opt->best_config, "Engine config JSON to run as `best`");
  cmd->add_option("--report", opt->report,
                  "Also write a self-contained HTML report (docs/report.md)");
  cmd->callback([opt, &exit_code] { exit_code = run_demo_cli(*opt); });
}

}  // namespace indoorfuse::apps
