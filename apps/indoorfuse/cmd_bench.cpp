// indoorfuse bench speed: the particle filter's cost per particle, its memory, and MRPT's.
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "indoorfuse/host/speed_bench.hpp"

namespace indoorfuse::apps {
namespace {

struct SpeedOptions {
  std::size_t particles = 5000;
  std::size_t steps = 400;
  int repetitions = 5;
  bool json = false;
};

int run_speed(const SpeedOptions& opt) {
  if (opt.particles < 1 || opt.particles > 20000 || opt.steps < 1 || opt.repetitions < 1) {
    std::fprintf(stderr, "indoorfuse bench speed: need 1 <= --particles <= 20000, --steps >= 1\n");
    return kExitBadInput;
  }
  const host::SpeedReport r = host::run_speed_bench(opt.particles, opt.steps, opt.repetitions);
  if (opt.json) {
    nlohmann::json j;
    j["particles"] = r.particles;
    j["steps"] = r.steps;
    j["pf_ns_per_particle"] = r.pf_ns_per_particle;
    j["pf_bytes_per_particle"] = r.pf_bytes_per_particle;
    j["localizer_bytes"] = r.localizer_bytes;
    if (r.mrpt_ns_per_particle) {
      j["mrpt_ns_per_particle"] = *r.mrpt_ns_per_particle;
      j["mrpt_ratio"] = *r.mrpt_ns_per_particle / r.pf_ns_per_particle;
    } else {
      j["mrpt_ns_per_particle"] = nullptr;
    }
    std::cout << j.dump(2) << "\n";
    return 0;
  }
  std::printf("Particle filter step (predict + fix weight + systematic resampling), one core\n");
  std::printf("  particles                 %zu\n", r.particles);
  std::printf("  indoorfuse                %.2f ns per particle (median of %d runs of %zu steps)\n",
              r.pf_ns_per_particle, opt.repetitions, r.steps);
  if (r.mrpt_ns_per_particle) {
    std::printf("  MRPT CParticleFilter      %.2f ns per particle (%.1fx slower)\n",
                *r.mrpt_ns_per_particle, *r.mrpt_ns_per_particle / r.pf_ns_per_particle);
  } else {
    std::printf("  MRPT CParticleFilter      not built (apt-get install libmrpt-dev, rebuild)\n");
  }
  std::printf("  state per particle        %zu bytes\n", r.pf_bytes_per_particle);
  std::printf("  Localizer, 5000 particles %zu bytes\n", r.localizer_bytes);
  return 0;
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
  speed->callback([opt, &exit_code] { exit_code = run_speed(*opt); });
}

}  // namespace indoorfuse::apps
