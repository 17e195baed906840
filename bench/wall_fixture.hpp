// The 200-wall floor the wall benchmarks walk through (BM_ParticleFilterStepWalls and
// indoorfuse_pf_steps' `walls` mode, so the time and the instruction count see one map).
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "indoorfuse/base/span.hpp"
#include "indoorfuse/fusion/particle_filter.hpp"
#include "indoorfuse/fusion/wall_map.hpp"

namespace indoorfuse::fusion {

/// A 40 x 30 m floor of 4 x 3 m rooms in ten rows, each room's east and west walls with a 1 m
/// door in the middle, a corridor wall across and the outline: 200 segments.
inline std::vector<WallSegment> two_hundred_walls() {
  std::vector<WallSegment> w;
  for (int col = 1; col <= 9; ++col) {
    const Real x = static_cast<Real>(4 * col);
    for (int row = 0; row < 10; ++row) {
      const Real y0 = static_cast<Real>(3 * row);
      w.push_back({{x, y0}, {x, y0 + 1}});
      w.push_back({{x, y0 + 2}, {x, y0 + 3}});
    }
  }
  for (int k = 0; k < 16; ++k) {
    w.push_back(
        {{Real(2.5) * static_cast<Real>(k), 15}, {Real(2.5) * static_cast<Real>(k) + 2, 15}});
  }
  w.push_back({{0, 0}, {40, 0}});
  w.push_back({{40, 0}, {40, 30}});
  w.push_back({{40, 30}, {0, 30}});
  w.push_back({{0, 30}, {0, 0}});
  return w;
}

/// two_hundred_walls() indexed as the host builds a site's map (2 m cells, the clearance grid);
/// with `enabled` false an empty map (no walls).
struct BenchWalls {
  std::vector<WallSegment> walls = two_hundred_walls();
  std::vector<std::uint32_t> first, cells;
  std::vector<std::uint8_t> clear;
  WallMap map;

  explicit BenchWalls(bool enabled) {
    if (!enabled) return;
    WallGrid grid;
    std::size_t items = 0;
    const Span<const WallSegment> view(walls.data(), walls.size());
    (void)wall_index_size(view, 2, 1u << 20, &grid, &items);
    first.assign(grid.cells() + 1, 0);
    cells.assign(items, 0);
    (void)build_wall_index(view, grid, Span<std::uint32_t>(first.data(), first.size()),
                           Span<std::uint32_t>(cells.data(), cells.size()));
    map = WallMap(view, grid, Span<const std::uint32_t>(first.data(), first.size()),
                  Span<const std::uint32_t>(cells.data(), cells.size()));
    WallClearance c;
    c.origin_m = grid.origin_m;
    wall_clearance_size(grid, &c.cols, &c.rows);
    clear.assign(static_cast<std::size_t>(c.cols) * c.rows, 0);
    (void)map.build_clearance(Span<std::uint8_t>(clear.data(), clear.size()));
    c.clearance_cm = Span<const std::uint8_t>(clear.data(), clear.size());
    map.set_clearance(c);
  }
  BenchWalls(const BenchWalls&) = delete;
  BenchWalls& operator=(const BenchWalls&) = delete;
};

/// The walk through the doors: the filter (heading-bias and step-scale states), its start in
/// the middle of the room between x = 4 and 8 m, three beacons about that room, and the heading
/// of each 0.3 m step (east for eight updates, then west for eight).
inline ParticleFilterConfig door_walk_config(std::size_t particles) {
  ParticleFilterConfig cfg;
  cfg.particles = particles;
  cfg.estimate_heading_bias = true;
  cfg.estimate_step_scale = true;
  return cfg;
}
constexpr Vec2 kDoorWalkStart{6, Real(1.5)};
constexpr Real kDoorWalkStepM = Real(0.3);
inline std::array<BeaconRssi, 3> door_walk_beacons() {
  return {{{{4, 0}, -66, {-59, Real(1.8), 4}},
           {{8, 0}, -68, {-60, Real(1.6), 4}},
           {{6, 3}, -67, {-58, Real(1.7), 4}}}};
}
inline Real door_walk_heading(const ParticleFilter& pf) {
  return (pf.diagnostics().updates / 8) % 2 ? kPi : 0;
}

}  // namespace indoorfuse::fusion
