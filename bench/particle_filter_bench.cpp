// Particle filter step (predict + weight + resample) per particle, one core.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <memory>
#include <vector>

#include "indoorfuse/fusion/particle_filter.hpp"
#include "wall_fixture.hpp"

namespace {

using namespace indoorfuse;
using namespace indoorfuse::fusion;

constexpr std::size_t kCapacity = 20000;

void per_particle_counter(benchmark::State& state, std::size_t particles) {
  state.counters["ns_per_particle"] =
      benchmark::Counter(static_cast<double>(state.iterations()) * static_cast<double>(particles),
                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

/// The tight loop: steps of 0.3 m east, then west, eight at a time (the cloud stays where the
/// beacons are), an RSSI update after each.
void walk_back_and_forth(benchmark::State& state, ParticleFilter* pf,
                         const BeaconRssi (&beacons)[3]) {
  for (auto _ : state) {
    (void)pf->predict_step(kDoorWalkStepM, door_walk_heading(*pf));
    (void)pf->update_rssi(Span<const BeaconRssi>(beacons, 3));
  }
}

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
  per_particle_counter(state, cfg.particles);
  state.counters["resamples"] = pf.diagnostics().resamples;
  state.counters["recoveries"] = pf.diagnostics().degeneracy_recoveries;
}

/// The tight benchmarks' filter: heading-bias and step-scale states, resampling by ESS.
ParticleFilterConfig tight_config(std::size_t particles) {
  ParticleFilterConfig cfg;
  cfg.particles = particles;
  cfg.estimate_heading_bias = true;
  cfg.estimate_step_scale = true;
  return cfg;
}

/// The tight benchmarks' three beacons and readings.
const BeaconRssi kTightBeacons[3] = {{{0, 0}, -66, {-59, Real(1.8), 4}},
                                     {{Real(3.5), 0}, -68, {-60, Real(1.6), 4}},
                                     {{Real(1.75), Real(4.6)}, -67, {-58, Real(1.7), 4}}};

/// Tight coupling: predict with heading-bias and step-scale states, RSSI likelihood on three
/// beacons, resampling by ESS.
void BM_ParticleFilterStepTight(benchmark::State& state) {
  auto storage = std::make_unique<ParticleStorage<kCapacity>>();
  const ParticleFilterConfig cfg = tight_config(static_cast<std::size_t>(state.range(0)));
  ParticleFilter pf(cfg, storage->buffers());
  (void)pf.reset({1, 1});
  walk_back_and_forth(state, &pf, kTightBeacons);
  per_particle_counter(state, cfg.particles);
  state.counters["resamples"] = pf.diagnostics().resamples;
  state.counters["recoveries"] = pf.diagnostics().degeneracy_recoveries;
}

/// The tight step of BM_ParticleFilterStepTight walking through doors: with range(1) = 0 no
/// map, with 200 the map of two_hundred_walls() (2 m cells, as the host builds it). The walk goes
/// east and west through a room's doors (y = 1.5), so particles at the cloud's edge meet walls.
void BM_ParticleFilterStepWalls(benchmark::State& state) {
  auto storage = std::make_unique<ParticleStorage<kCapacity>>();
  const ParticleFilterConfig cfg = door_walk_config(static_cast<std::size_t>(state.range(0)));
  const BenchWalls walls(state.range(1) > 0);
  ParticleFilter pf(cfg, storage->buffers());
  pf.set_walls(&walls.map);
  (void)pf.reset(kDoorWalkStart);
  const std::array<BeaconRssi, 3> b = door_walk_beacons();
  const BeaconRssi beacons[3] = {b[0], b[1], b[2]};
  walk_back_and_forth(state, &pf, beacons);
  per_particle_counter(state, cfg.particles);
  state.counters["walls"] = static_cast<double>(walls.map.size());
  state.counters["crossings_per_step"] = static_cast<double>(pf.diagnostics().wall_crossings) /
                                         static_cast<double>(state.iterations());
}

/// The tight step of BM_ParticleFilterStepTight with range(1) of its three beacons weighed
/// against a radio map (each mapped beacon's model tabulated every 0.5 m over [-2, 6] m, 17 x 17
/// nodes) instead of their path-loss models: what a fingerprint likelihood costs per particle.
void BM_ParticleFilterStepTightRadioMap(benchmark::State& state) {
  auto storage = std::make_unique<ParticleStorage<kCapacity>>();
  const ParticleFilterConfig cfg = tight_config(static_cast<std::size_t>(state.range(0)));
  ParticleFilter pf(cfg, storage->buffers());
  const BeaconRssi(&beacons)[3] = kTightBeacons;
  constexpr std::uint32_t kSide = 17;
  std::vector<Real> nodes;
  for (const BeaconRssi& b : beacons) {
    for (std::uint32_t r = 0; r < kSide; ++r) {
      for (std::uint32_t c = 0; c < kSide; ++c) {
        const Vec2 at{Real(-2) + Real(0.5) * static_cast<Real>(c), Real(-2) + Real(0.5) * static_cast<Real>(r)};
        nodes.push_back(b.model.rssi_at_dbm(std::max(Real(0.1), (at - b.anchor_m).norm())));
      }
    }
  }
  RadioMap map;
  map.origin_m = {-2, -2};
  map.cell_m = Real(0.5);
  map.cols = map.rows = kSide;
  map.fields = 3;
  map.mean_dbm = Span<const Real>(nodes.data(), nodes.size());
  if (pf.set_radio_map(&map) != Status::kOk) state.SkipWithError("the map does not validate");
  (void)pf.reset({1, 1});
  std::int16_t fields[3];
  for (std::int16_t k = 0; k < 3; ++k) fields[k] = k < state.range(1) ? k : std::int16_t{-1};
  for (auto _ : state) {
    (void)pf.predict_step(kDoorWalkStepM, door_walk_heading(pf));
    (void)pf.update_rssi(Span<const BeaconRssi>(beacons, 3), nullptr, nullptr, fields);
  }
  per_particle_counter(state, cfg.particles);
  state.counters["mapped_beacons"] = static_cast<double>(state.range(1));
}

BENCHMARK(BM_ParticleFilterStepLoose)->Arg(500)->Arg(1000)->Arg(2000)->Arg(5000)->Arg(20000);
BENCHMARK(BM_ParticleFilterStepTight)->Arg(500)->Arg(1000)->Arg(2000)->Arg(5000)->Arg(20000);
BENCHMARK(BM_ParticleFilterStepWalls)->Args({5000, 0})->Args({5000, 200});
BENCHMARK(BM_ParticleFilterStepTightRadioMap)->Args({5000, 0})->Args({5000, 1})->Args({5000, 3});

}  // namespace
