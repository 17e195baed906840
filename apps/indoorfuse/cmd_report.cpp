// indoorfuse report: one self-contained HTML page of a log, its site, its truth and tracks
// (given as CSV files, or run here in one or more modes).
#include <cstdio>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "commands.hpp"
#include "indoorfuse/host/eval/html_report.hpp"
#include "indoorfuse/host/io/event_log.hpp"
#include "indoorfuse/host/io/localizer_config.hpp"
#include "indoorfuse/host/io/site.hpp"
#include "indoorfuse/host/runtime/replay.hpp"
#include "output_paths.hpp"

namespace indoorfuse::apps {
namespace {

struct ReportOptions {
  std::string site;
  std::string log;
  std::vector<std::string> tracks;
  std::vector<std::string> labels;
  std::vector<std::string> modes;
  std::string config;
  std::size_t particles_every = 0;
  std::string out;
};

int run_report(const ReportOptions& opt) {
  try {
    if (!opt.labels.empty() && opt.labels.size() != opt.tracks.size()) {
      throw std::invalid_argument("give one --label per --track (" +
                                  std::to_string(opt.tracks.size()) + " tracks, " +
                                  std::to_string(opt.labels.size()) + " labels)");
    }
    std::vector<NamedPath> inputs{
        {"--site", opt.site}, {"--log", opt.log}, {"--config", opt.config}};
    for (const std::string& t : opt.tracks) inputs.push_back({"--track", t});
    refuse_overwrite(inputs, {{"--out", opt.out}});
    const host::Site site = host::load_site(opt.site);
    const host::EventLog log = host::read_event_log(opt.log);
    std::vector<host::report::Track> tracks;
    for (std::size_t i = 0; i < opt.tracks.size(); ++i) {
      const std::string label = opt.labels.empty()
                                    ? std::filesystem::path(opt.tracks[i]).filename().string()
                                    : opt.labels[i];
      tracks.push_back({label, host::read_track_csv(opt.tracks[i])});
    }
    // Without tracks the engine runs: the modes given, else the config's (best by default).
    std::vector<std::optional<std::string>> modes;
    for (const std::string& m : opt.modes) modes.emplace_back(m);
    if (modes.empty() && opt.tracks.empty()) modes.emplace_back(std::nullopt);
    std::vector<host::report::ParticleSnapshot> particles;
    std::string particles_of;
    for (const std::optional<std::string>& mode : modes) {
      const fusion::LocalizerConfig cfg = host::effective_config(
          opt.config, mode, std::nullopt, std::nullopt, host::kMaxReplayParticles);
      host::ReplayOptions ro;
      // The first particle-filter run's clouds (one cloud set keeps the page readable).
      const bool record = opt.particles_every > 0 && particles_of.empty() &&
                          fusion::back_end_of(cfg.mode) == fusion::BackEnd::kPf;
      if (record) ro.on_update = host::report::particle_recorder(opt.particles_every, &particles);
      const host::ReplayResult r = host::replay(log, site, cfg, ro);
      if (record) particles_of = fusion::to_string(cfg.mode);
      tracks.push_back({fusion::to_string(cfg.mode), r.track});
    }
    host::report::Report page;
    page.title = "indoorfuse report: " + std::filesystem::path(opt.log).filename().string();
    page.paragraphs.push_back("Log " + opt.log + ", site " + opt.site + " (" +
                              std::to_string(site.beacons.size()) + " beacons)" +
                              (log.has_truth()
                                   ? ", scored against the log's truth_pos events."
                                   : "; the log has no ground truth, so nothing is scored."));
    host::report::Section s =
        host::report::log_section("Track on the site", site, log, std::move(tracks));
    s.particles = std::move(particles);
    if (!particles_of.empty()) {
      s.paragraphs.push_back("Particle clouds of " + particles_of + ", every " +
                             std::to_string(opt.particles_every) + " updates.");
    } else if (opt.particles_every > 0) {
      s.paragraphs.push_back("No particle clouds: no particle-filter mode was run here.");
    }
    page.sections.push_back(std::move(s));
    host::report::write_html(opt.out, page);
    std::printf("report -> %s\n", opt.out.c_str());
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "indoorfuse report: %s\n", e.what());
    return kExitBadInput;
  }
}

}  // namespace

void add_report_command(CLI::App& app, int& exit_code) {
  auto opt = std::make_shared<ReportOptions>();
  CLI::App* r = app.add_subcommand(
      "report", "Write a self-contained HTML report of a log: site, truth, tracks, CDFs");
  r->add_option("--site", opt->site, "Site JSON")->required();
  r->add_option("--log", opt->log, "Event log (its truth_pos events are the ground truth)")
      ->required();
  r->add_option("--track", opt->tracks, "Track CSV to draw (repeatable)");
  r->add_option("--label", opt->labels,
                "Legend name of each --track, in order (default: the file name)");
  r->add_option("--mode", opt->modes,
                "Run the engine in this mode and draw its track (repeatable; default without "
                "--track: the config's mode)")
      ->check(CLI::IsMember({"lsq", "pdr", "kf", "pf", "seed-kf", "seed-pf", "best"}));
  r->add_option("--config", opt->config, "Engine config JSON for the modes run here");
  r->add_option(
      "--particles-every", opt->particles_every,
      "Draw the particle cloud every N updates of the first particle-filter mode run here");
  r->add_option("--out", opt->out, "HTML file to write")->required();
  r->callback([opt, &exit_code] { exit_code = run_report(*opt); });
}

}  // namespace indoorfuse::apps
