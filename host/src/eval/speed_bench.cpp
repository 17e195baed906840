#include "indoorfuse/host/eval/speed_bench.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <vector>

#include "indoorfuse/base/rng.hpp"
#include "indoorfuse/fusion/localizer.hpp"
#include "indoorfuse/fusion/particle_filter.hpp"

namespace indoorfuse::host {
namespace {

constexpr std::size_t kMaxBenchParticles = 20000;

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

}  // namespace

SpeedReport run_speed_bench(std::size_t particles, std::size_t steps, int repetitions) {
  SpeedReport r;
  r.particles = std::min(particles, kMaxBenchParticles);
  r.steps = steps;
  r.pf_bytes_per_particle = fusion::kParticleBytes;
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
  r.mrpt_ns_per_particle = mrpt_ns_per_particle(r.particles, steps, repetitions);
  r.mrpt_same_numerics_ns_per_particle = mrpt_same_numerics_ns_per_particle(r.particles, steps, repetitions);
  return r;
}

}  // namespace indoorfuse::host
