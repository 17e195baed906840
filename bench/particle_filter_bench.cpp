// Particle filter step (predict + weight + resample) per particle, one core.
#include <benchmark/benchmark.h>

#include <cmath>
#include <memory>

#include "indoorfuse/fusion/particle_filter.hpp"

namespace {

using namespace indoorfuse;
using namespace indoorfuse::fusion;

constexpr std::size_t kCapacity = 20000;

/// One step of the seed's loop: a step prediction, a fix update and resampling after it.
void BM_ParticleFilterStepLoose(benchmark::State& state) {
  auto storage = std::make_unique<ParticleStorage<kCapacity>>();
  ParticleFilterConfig cfg = ParticleFilterConfig::seed_preset();
  cfg.particles = static_cast<std::size_t>(state.range(0));
  ParticleFilter pf(cfg, storage->buffers());
  (void)pf.reset({1, 1});
  Real heading = 0;
  Vec2 truth{1, 1};
  Rng noise(9);
  for (auto _ : state) {
    heading += Real(0.05);
    (void)pf.predict_step(Real(0.7), heading);
    truth += Vec2{std::cos(heading), std::sin(heading)} * Real(0.7);
    // sigma 2 m (not the seed's 20) keeps the weights informative, so resampling has work.
    (void)pf.update_fix(truth + Vec2{noise.gaussian(0, 1), noise.gaussian(0, 1)}, Real(2));
  }
  state.counters["ns_per_particle"] = benchmark::Counter(
      static_cast<double>(state.iterations()) * static_cast<double>(cfg.particles),
      benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.counters["resamples"] = pf.diagnostics().resamples;
  state.counters["recoveries"] = pf.diagnostics().degeneracy_recoveries;
}

/// Tight coupling: predict with heading-bias and step-scale states, RSSI likelihood on three
/// beacons, resampling by ESS.
void BM_ParticleFilterStepTight(benchmark::State& state) {
  auto storage = std::make_unique<ParticleStorage<kCapacity>>();
  ParticleFilterConfig cfg;
  cfg.particles = static_cast<std::size_t>(state.range(0));
  cfg.estimate_heading_bias = true;
  cfg.estimate_step_scale = true;
  ParticleFilter pf(cfg, storage->buffers());
  (void)pf.reset({1, 1});
  const BeaconRssi beacons[3] = {{{0, 0}, -66, {-59, Real(1.8), 4}},
                                 {{Real(3.5), 0}, -68, {-60, Real(1.6), 4}},
                                 {{Real(1.75), Real(4.6)}, -67, {-58, Real(1.7), 4}}};
  for (auto _ : state) {
    // Walking back and forth across the room keeps the cloud where the beacons are.
    (void)pf.predict_step(Real(0.3), (pf.diagnostics().updates / 8) % 2 ? kPi : 0);
    (void)pf.update_rssi(Span<const BeaconRssi>(beacons, 3));
  }
  state.counters["ns_per_particle"] = benchmark::Counter(
      static_cast<double>(state.iterations()) * static_cast<double>(cfg.particles),
      benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.counters["resamples"] = pf.diagnostics().resamples;
  state.counters["recoveries"] = pf.diagnostics().degeneracy_recoveries;
}

BENCHMARK(BM_ParticleFilterStepLoose)->Arg(500)->Arg(1000)->Arg(2000)->Arg(5000)->Arg(20000);
BENCHMARK(BM_ParticleFilterStepTight)->Arg(500)->Arg(1000)->Arg(2000)->Arg(5000)->Arg(20000);

}  // namespace
