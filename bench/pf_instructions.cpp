// The particle filter's steps for counting instructions (scripts/pf-instructions.sh runs it
// under callgrind with two step counts and takes the difference, so set-up cancels):
//
//   indoorfuse_pf_steps loose|best|tight|walls STEPS [BEACONS]
//
// loose: the seed preset (predict, fix weight, systematic resampling every update); best:
// best's filter (predict with heading-bias and step-scale states and diffusion, the tight
// likelihood on BEACONS beacons, ESS resampling, the estimate after each update), 5000
// particles walking a gentle curve, as the device report's harness does. tight and walls:
// BM_ParticleFilterStepWalls' filter and walk (bias and scale states, three beacons, 0.3 m
// steps east then west through a room's doors), without a map and with the 200 walls of
// bench/wall_fixture.hpp.
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <vector>

#include "indoorfuse/base/rng.hpp"
#include "indoorfuse/fusion/localizer.hpp"
#include "indoorfuse/fusion/particle_filter.hpp"
#include "wall_fixture.hpp"

namespace {

/// BM_ParticleFilterStepWalls' loop, `steps` times.
double walk_through_doors(int steps, bool with_walls) {
  using namespace indoorfuse;
  using namespace indoorfuse::fusion;
  auto storage = std::make_unique<ParticleStorage<5000>>();
  const BenchWalls walls(with_walls);
  ParticleFilter pf(door_walk_config(5000), storage->buffers());
  pf.set_walls(&walls.map);
  (void)pf.reset(kDoorWalkStart);
  const std::array<BeaconRssi, 3> beacons = door_walk_beacons();
  double checksum = 0;
  for (int k = 0; k < steps; ++k) {
    (void)pf.predict_step(kDoorWalkStepM, door_walk_heading(pf));
    (void)pf.update_rssi(Span<const BeaconRssi>(beacons.data(), beacons.size()));
    checksum += static_cast<double>(pf.estimate().mean_m.x);
  }
  return checksum;
}

bool is_mode(const char* arg) {
  for (const char* m : {"loose", "best", "tight", "walls"}) {
    if (std::strcmp(arg, m) == 0) return true;
  }
  return false;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace indoorfuse;
  using namespace indoorfuse::fusion;
  if (argc < 3 || !is_mode(argv[1])) {
    std::fprintf(stderr, "usage: indoorfuse_pf_steps loose|best|tight|walls STEPS [BEACONS]\n");
    return 2;
  }
  const bool loose = std::strcmp(argv[1], "loose") == 0;
  const int steps = std::atoi(argv[2]);
  const int beacons = argc > 3 ? std::atoi(argv[3]) : 3;
  if (steps < 0 || beacons < 3 || beacons > static_cast<int>(kMaxHeardBeacons)) {
    std::fprintf(stderr, "indoorfuse_pf_steps: STEPS >= 0, 3 <= BEACONS <= %zu\n",
                 kMaxHeardBeacons);
    return 2;
  }
  if (std::strcmp(argv[1], "tight") == 0 || std::strcmp(argv[1], "walls") == 0) {
    std::printf("%.6f\n", walk_through_doors(steps, std::strcmp(argv[1], "walls") == 0));
    return 0;
  }
  auto storage = std::make_unique<ParticleStorage<5000>>();
  ParticleFilterConfig cfg =
      loose ? ParticleFilterConfig::seed_preset() : LocalizerConfig::preset(Mode::kBest).pf.filter;
  cfg.particles = 5000;
  ParticleFilter pf(cfg, storage->buffers());
  (void)pf.reset({1, 1});
  const ranging::PathLossModel model{-59, Real(1.6), 4};
  std::vector<Vec2> anchors = {{0, 0}, {Real(3.5), 0}, {Real(1.75), Real(4.6)}};
  for (int b = 3; b < beacons; ++b) {
    const Real a = Real(2) * kPi * static_cast<Real>(b) / static_cast<Real>(beacons);
    anchors.push_back({Real(1.75) + Real(6) * std::cos(a), Real(2.3) + Real(6) * std::sin(a)});
  }
  std::vector<BeaconRssi> heard(static_cast<std::size_t>(beacons));
  Rng noise(9);
  Real heading = 0;
  Vec2 truth{1, 1};
  double checksum = 0;
  for (int k = 0; k < steps; ++k) {
    heading += Real(0.05);
    truth += Vec2{std::cos(heading), std::sin(heading)} * Real(0.7);
    (void)pf.predict_step(Real(0.7), heading);
    if (loose) {
      (void)pf.update_fix(truth + Vec2{noise.gaussian(0, 1), noise.gaussian(0, 1)}, Real(2));
    } else {
      for (std::size_t b = 0; b < heard.size(); ++b) {
        heard[b] = {anchors[b], model.rssi_at_dbm((truth - anchors[b]).norm() + Real(0.3)), model,
                    0};
      }
      (void)pf.update_rssi(Span<const BeaconRssi>(heard.data(), heard.size()));
    }
    checksum += static_cast<double>(pf.estimate().mean_m.x);
  }
  std::printf("%.6f\n", checksum);  // keeps the work observable
  return 0;
}
