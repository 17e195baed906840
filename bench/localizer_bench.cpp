// The engine on a large site: one scan window (a step, the adverts of the beacons in range, the
// scan end) with a site of 16 to 10,000 mapped beacons. The working set (RssiSmoother slots)
// makes the cost follow the beacons heard, not the beacons mapped.
#include <benchmark/benchmark.h>

#include <cmath>
#include <memory>
#include <vector>

#include "indoorfuse/fusion/localizer.hpp"

namespace {

using namespace indoorfuse;
using namespace indoorfuse::fusion;

constexpr std::size_t kParticles = 5000;

/// Beacons on a 10 m grid, a walker going round a 40 m square in the middle of it; each scan
/// hears the beacons within 16 m (8 to 12 of them) with RSSI from the log-distance model.
void BM_LocalizerScanLargeSite(benchmark::State& state) {
  const std::size_t mapped = static_cast<std::size_t>(state.range(0));
  const std::size_t side = static_cast<std::size_t>(std::ceil(std::sqrt(static_cast<double>(mapped))));
  std::vector<BeaconInfo> beacons(mapped);
  for (std::size_t i = 0; i < mapped; ++i) {
    beacons[i].position_m = {Real(10) * static_cast<Real>(i % side), Real(10) * static_cast<Real>(i / side)};
    beacons[i].model = {Real(-59), Real(2), Real(4)};
  }
  const Real centre = Real(5) * static_cast<Real>(side - 1);
  SiteInfo site;
  site.beacons = Span<const BeaconInfo>(beacons.data(), beacons.size());
  LocalizerConfig cfg = LocalizerConfig::preset(Mode::kBest);
  cfg.start_m = {centre - 20, centre - 20};
  cfg.pf.filter.particles = kParticles;
  auto engine = std::make_unique<LocalizerWithStorage<kParticles>>(cfg, site);
  Localizer& e = engine->engine();
  if (e.init_status() != Status::kOk) state.SkipWithError("engine refused the site");
  // Orientation stream with the walking heading; steps come from a synthetic vertical swing.
  double t = 0;
  Vec2 p = cfg.start_m;
  std::size_t leg = 0, steps_in_leg = 0;
  std::size_t heard_total = 0, scans = 0;
  for (auto _ : state) {
    const Real heading = kPi / 2 * static_cast<Real>(leg % 4);
    const Real yaw = heading;
    const Quaternion q{std::cos(yaw / 2), 0, 0, std::sin(yaw / 2)};
    // One step: 0.5 s of accelerometer samples at 100 Hz, a sine of 2.5 m/s^2 swing.
    for (int k = 0; k < 50; ++k) {
      t += 0.01;
      (void)e.on_orientation(Timestamp::from_seconds(t), q);
      const Real az = Real(9.81) + Real(2.5) * std::sin(Real(2 * kPi) * static_cast<Real>(k) / 50);
      (void)e.on_accel(Timestamp::from_seconds(t), {0, 0, az});
    }
    p += Vec2{std::cos(heading), std::sin(heading)} * Real(0.7);
    if (++steps_in_leg == 57) {
      steps_in_leg = 0;
      ++leg;
    }
    for (std::size_t i = 0; i < mapped; ++i) {
      const Real d = (beacons[i].position_m - p).norm();
      if (d > Real(16)) continue;
      (void)e.on_advert(Timestamp::from_seconds(t), i, beacons[i].model.rssi_at_dbm(d < Real(0.5) ? Real(0.5) : d));
      ++heard_total;
    }
    (void)e.on_scan_end(Timestamp::from_seconds(t));
    ++scans;
  }
  state.counters["mapped"] = static_cast<double>(mapped);
  state.counters["heard_per_scan"] = static_cast<double>(heard_total) / static_cast<double>(scans);
  state.counters["steps"] = e.diagnostics().steps;
}

BENCHMARK(BM_LocalizerScanLargeSite)->Arg(16)->Arg(100)->Arg(1000)->Arg(10000)->Unit(benchmark::kMicrosecond);

}  // namespace
