#include "indoorfuse/host/eval/speed_bench.hpp"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <chrono>
#include <cmath>
#include <memory>
#include <vector>

#include "indoorfuse/base/rng.hpp"
#include "indoorfuse/fusion/localizer.hpp"
#include "indoorfuse/fusion/particle_filter.hpp"
#include "indoorfuse/ranging/path_loss.hpp"
#include "indoorfuse/host/io/event_log.hpp"
#include "indoorfuse/host/io/site.hpp"
#include "indoorfuse/host/runtime/replay.hpp"
#include "indoorfuse/host/sim/simulator.hpp"

namespace indoorfuse::host {
namespace {

constexpr std::size_t kMaxBenchParticles = 20000;
constexpr std::size_t kExtraBeacons = 8;  ///< Beacons over three for the per-beacon cost.

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

/// `best`'s particle filter (its preset: heading-bias and step-scale states, diffusion, the
/// tight RSSI likelihood, resampling by ESS) walking a gentle curve among `beacons` beacons
/// that all hear every step (the first three as in the device report's harness, the rest on a
/// 6 m circle): ns per particle per step, median of `repetitions` runs.
double tight_ns_per_particle(fusion::ParticleStorage<kMaxBenchParticles>* storage, std::size_t particles,
                             std::size_t steps, int repetitions, std::size_t beacons) {
  const ranging::PathLossModel model{-59, Real(1.6), 4};
  std::vector<Vec2> anchors = {{0, 0}, {Real(3.5), 0}, {Real(1.75), Real(4.6)}};
  for (std::size_t b = 3; b < beacons; ++b) {
    const Real a = Real(2) * kPi * static_cast<Real>(b) / static_cast<Real>(beacons);
    anchors.push_back({Real(1.75) + Real(6) * std::cos(a), Real(2.3) + Real(6) * std::sin(a)});
  }
  std::vector<fusion::BeaconRssi> heard(beacons);
  std::vector<double> runs;
  for (int rep = 0; rep < repetitions; ++rep) {
    fusion::ParticleFilterConfig cfg = fusion::LocalizerConfig::preset(fusion::Mode::kBest).pf.filter;
    cfg.particles = particles;
    fusion::ParticleFilter pf(cfg, storage->buffers());
    (void)pf.reset({1, 1});
    Real heading = 0;
    Vec2 truth{1, 1};
    double ns = 0;
    for (std::size_t k = 0; k < steps; ++k) {
      heading += Real(0.05);
      truth += Vec2{std::cos(heading), std::sin(heading)} * Real(0.7);
      for (std::size_t b = 0; b < beacons; ++b) {
        heard[b] = {anchors[b], model.rssi_at_dbm((truth - anchors[b]).norm() + Real(0.3)), model, 0};
      }
      const auto t0 = std::chrono::steady_clock::now();
      (void)pf.predict_step(Real(0.7), heading);
      (void)pf.update_rssi(Span<const fusion::BeaconRssi>(heard.data(), heard.size()));
      ns += std::chrono::duration<double, std::nano>(std::chrono::steady_clock::now() - t0).count();
    }
    runs.push_back(ns / static_cast<double>(steps * particles));
  }
  return median(runs);
}

}  // namespace

SpeedReport run_speed_bench(std::size_t particles, std::size_t steps, int repetitions) {
  SpeedReport r;
  r.particles = std::min(particles, kMaxBenchParticles);
  r.steps = steps;
  r.pf_bytes_per_particle = fusion::kParticleStorageBytes;
  r.localizer_bytes = sizeof(fusion::LocalizerWithStorage<5000>);
  auto storage = std::make_unique<fusion::ParticleStorage<kMaxBenchParticles>>();
  std::vector<double> runs;
  for (int rep = 0; rep < repetitions; ++rep) {
    fusion::ParticleFilterConfig cfg = fusion::ParticleFilterConfig::seed_preset();
    cfg.particles = r.particles;
    fusion::ParticleFilter pf(cfg, storage->buffers());
    (void)pf.reset({1, 1});
    Rng noise(9);
    Real heading = 0;
    Vec2 truth{1, 1};
    const auto t0 = std::chrono::steady_clock::now();
    for (std::size_t k = 0; k < steps; ++k) {
      heading += Real(0.05);
      (void)pf.predict_step(Real(0.7), heading);
      truth += Vec2{std::cos(heading), std::sin(heading)} * Real(0.7);
      (void)pf.update_fix(truth + Vec2{noise.gaussian(0, 1), noise.gaussian(0, 1)}, Real(2));
    }
    const auto t1 = std::chrono::steady_clock::now();
    runs.push_back(std::chrono::duration<double, std::nano>(t1 - t0).count() /
                   static_cast<double>(steps * r.particles));
  }
  r.pf_ns_per_particle = median(runs);
  r.best_ns_per_particle = tight_ns_per_particle(storage.get(), r.particles, steps, repetitions, 3);
  const double wide = tight_ns_per_particle(storage.get(), r.particles, steps, repetitions, 3 + kExtraBeacons);
  r.best_ns_per_particle_per_beacon = (wide - r.best_ns_per_particle) / kExtraBeacons;
  r.mrpt_ns_per_particle = mrpt_ns_per_particle(r.particles, steps, repetitions);
  r.mrpt_same_numerics_ns_per_particle = mrpt_same_numerics_ns_per_particle(r.particles, steps, repetitions);
  return r;
}

namespace {

/// A temporary folder removed with everything in it when this goes out of scope.
struct TempDir {
  std::string path;
  TempDir() {
    std::string templ = (std::filesystem::temp_directory_path() / "indoorfuse-bench-XXXXXX").string();
    if (!mkdtemp(templ.data())) throw std::runtime_error("cannot create a temporary folder");
    path = templ;
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
};

double replay_x_realtime(const std::string& log, const Site& site, fusion::Mode mode, double duration_s,
                         int repetitions) {
  std::vector<double> runs;
  for (int rep = 0; rep < repetitions; ++rep) {
    const auto t0 = std::chrono::steady_clock::now();
    const LogScan scan = scan_event_log(log);
    ReplayOptions ro;
    ro.start_from_truth = false;  // first-fix, as `run` starts a mode with radio
    fusion::LocalizerConfig cfg = fusion::LocalizerConfig::preset(mode);
    cfg.start = fusion::StartPolicy::kFirstFix;
    const ReplayResult r = replay_file(log, scan, site, cfg, ro);
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (r.updates == 0) throw std::runtime_error("the replay benchmark's walk gave no estimate");
    runs.push_back(duration_s / wall);
  }
  return median(runs);
}

}  // namespace

ReplaySpeedReport run_replay_bench(const std::string& scenario_dir, std::uint64_t seed, int repetitions,
                                   const std::string& cli, double long_minutes) {
  ReplaySpeedReport r;
  const TempDir dir;
  sim::Scenario scenario = sim::load_scenario("fc132", scenario_dir);
  const std::string log = dir.path + "/fc132.log", site_path = dir.path + "/fc132.site.json";
  double loop_s = 0;
  Site site;
  {
    const sim::SimulationOutput walk = sim::simulate(scenario, seed);
    write_event_log_file(log, walk.events);
    site = walk.engine_site;
    r.log_duration_s = walk.duration_s;
    loop_s = walk.duration_s / scenario.loops;
  }
  save_site(site_path, site);
  r.best_x_realtime = replay_x_realtime(log, site, fusion::Mode::kBest, r.log_duration_s, repetitions);
  r.seed_pf_x_realtime = replay_x_realtime(log, site, fusion::Mode::kSeedPf, r.log_duration_s, repetitions);
  if (cli.empty() || !(long_minutes > 0)) return r;

  // The same walk for long_minutes (an hour by default), replayed by `run` in a process of its
  // own, which reports its peak memory (this process holds the simulation; its own peak says
  // nothing of `run`'s).
  r.long_minutes = long_minutes;
  scenario.loops = std::max(1, static_cast<int>(std::lround(long_minutes * 60.0 / loop_s)));
  const std::string hour = dir.path + "/fc132-long.log";
  {
    const sim::SimulationOutput walk = sim::simulate(scenario, seed);
    write_event_log_file(hour, walk.events);
  }
  r.long_log_mib = static_cast<double>(std::filesystem::file_size(hour)) / (1024.0 * 1024.0);
  const std::string command = "'" + cli + "' run --mode best --site '" + site_path + "' --log '" + hour + "' --json";
  FILE* child = popen(command.c_str(), "r");
  if (!child) return r;
  std::string out;
  char buf[4096];
  while (std::size_t n = std::fread(buf, 1, sizeof buf, child)) out.append(buf, n);
  if (pclose(child) != 0) return r;
  const nlohmann::json j = nlohmann::json::parse(out, nullptr, /*allow_exceptions=*/false);
  if (j.is_object() && j.contains("peak_rss_mib") && j["peak_rss_mib"].is_number()) {
    r.long_peak_rss_mib = j["peak_rss_mib"].get<double>();
  }
  return r;
}

}  // namespace indoorfuse::host
