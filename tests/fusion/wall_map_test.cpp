#include "indoorfuse/fusion/wall_map.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <algorithm>
#include <cstdint>
#include <memory>
#include <vector>

#include "indoorfuse/base/rng.hpp"
#include "indoorfuse/fusion/floor_tracker.hpp"
#include "indoorfuse/fusion/particle_filter.hpp"

namespace indoorfuse::fusion {
namespace {

/// A map over vectors, as a host builds one.
struct BuiltMap {
  std::vector<WallSegment> walls;
  std::vector<std::uint32_t> first, items;
  std::vector<std::uint8_t> clearance;
  WallMap map;
  explicit BuiltMap(std::vector<WallSegment> w, Real cell_m = 2, bool with_clearance = true) : walls(std::move(w)) {
    WallGrid grid;
    std::size_t n = 0;
    EXPECT_EQ(wall_index_size(Span<const WallSegment>(walls.data(), walls.size()), cell_m, 1u << 20, &grid, &n),
              Status::kOk);
    first.assign(grid.cells() + 1, 0);
    items.assign(n, 0);
    EXPECT_EQ(build_wall_index(Span<const WallSegment>(walls.data(), walls.size()), grid,
                               Span<std::uint32_t>(first.data(), first.size()),
                               Span<std::uint32_t>(items.data(), items.size())),
              Status::kOk);
    map = WallMap(Span<const WallSegment>(walls.data(), walls.size()), grid,
                  Span<const std::uint32_t>(first.data(), first.size()),
                  Span<const std::uint32_t>(items.data(), items.size()));
    if (!with_clearance) return;
    WallClearance c;
    c.origin_m = grid.origin_m;
    wall_clearance_size(grid, &c.cols, &c.rows);
    clearance.assign(static_cast<std::size_t>(c.cols) * c.rows, 0);
    EXPECT_EQ(map.build_clearance(Span<std::uint8_t>(clearance.data(), clearance.size())), Status::kOk);
    c.clearance_cm = Span<const std::uint8_t>(clearance.data(), clearance.size());
    map.set_clearance(c);
  }
};

TEST(WallMap, SegmentsCrossOnlyWhenEachSplitsTheOther) {
  EXPECT_TRUE(segments_cross({0, 0}, {2, 2}, {0, 2}, {2, 0}));
  EXPECT_FALSE(segments_cross({0, 0}, {0.9f, 0.9f}, {0, 2}, {2, 0}));  // stops short
  EXPECT_FALSE(segments_cross({0, 0}, {2, 0}, {0, 1}, {2, 1}));         // parallel
  EXPECT_FALSE(segments_cross({0, 0}, {1, 1}, {1, 1}, {2, 0}));         // touches an end
  EXPECT_FALSE(segments_cross({0, 0}, {2, 0}, {1, 0}, {3, 0}));         // collinear overlap
}

/// 200 random walls of 0.5-8 m over 60 x 40 m.
std::vector<WallSegment> random_walls(Rng& rng) {
  std::vector<WallSegment> walls;
  for (int k = 0; k < 200; ++k) {
    const Vec2 a{rng.uniform(0, 60), rng.uniform(0, 40)};
    const Real len = rng.uniform(Real(0.5), 8), ang = rng.uniform(0, Real(6.283));
    walls.push_back({a, {a.x + len * std::cos(ang), a.y + len * std::sin(ang)}});
  }
  return walls;
}

TEST(WallMap, TheGridFindsWhatEverySegmentTestedFinds) {
  // 200 random walls over 60 x 40 m, 20,000 random moves of up to 1.5 m: the index's answer
  // equals the brute-force loop over every wall, also for moves partly or wholly off the grid.
  Rng rng(11);
  const std::vector<WallSegment> walls = random_walls(rng);
  const BuiltMap m(walls), plain(walls, 2, false);
  int crossed = 0;
  for (int k = 0; k < 20000; ++k) {
    const Vec2 p{rng.uniform(-5, 65), rng.uniform(-5, 45)};
    const Real len = rng.uniform(0, Real(1.5)), ang = rng.uniform(0, Real(6.283));
    const Vec2 q{p.x + len * std::cos(ang), p.y + len * std::sin(ang)};
    bool brute = false;
    for (const WallSegment& w : walls) brute = brute || segments_cross(p, q, w.a_m, w.b_m);
    ASSERT_EQ(m.map.crosses(p, q), brute) << "move " << k;
    ASSERT_EQ(plain.map.crosses(p, q), brute) << "move " << k;
    crossed += brute ? 1 : 0;
  }
  EXPECT_GT(crossed, 500);  // the test saw crossings, not only misses
  // The clearance is a lower bound of the true distance, and not a useless one: open cells
  // are marked open.
  int open = 0;
  for (std::size_t i = 0; i < m.clearance.size(); ++i) open += m.clearance[i] >= 100 ? 1 : 0;
  EXPECT_GT(open, 0);
  for (int k = 0; k < 2000; ++k) {
    const Vec2 c{rng.uniform(0, 60), rng.uniform(0, 40)};
    const WallGrid& g = m.map.grid();
    const Real fx = (c.x - g.origin_m.x) / kClearanceCellM, fy = (c.y - g.origin_m.y) / kClearanceCellM;
    std::uint32_t cols = 0, rows = 0;
    wall_clearance_size(g, &cols, &rows);
    if (!(fx >= 0 && fy >= 0 && fx < static_cast<Real>(cols) && fy < static_cast<Real>(rows))) continue;
    const std::size_t col = static_cast<std::size_t>(fx), row = static_cast<std::size_t>(fy);
    double nearest = 1e9;
    for (const WallSegment& w : walls) {
      const double ux = w.b_m.x - w.a_m.x, uy = w.b_m.y - w.a_m.y;
      double t = ((c.x - w.a_m.x) * ux + (c.y - w.a_m.y) * uy) / (ux * ux + uy * uy);
      t = t < 0 ? 0 : (t > 1 ? 1 : t);
      nearest = std::min(nearest, std::hypot(w.a_m.x + t * ux - c.x, w.a_m.y + t * uy - c.y));
    }
    ASSERT_LE(m.clearance[row * cols + col] * 0.01, nearest + 1e-4) << "point " << k;
  }
}

TEST(WallMap, RefusesWhatItCannotIndex) {
  const std::vector<WallSegment> walls{{{0, 0}, {1, 0}}, {{5000, 0}, {5000, 1}}};
  WallGrid grid;
  std::size_t n = 0;
  const Span<const WallSegment> view(walls.data(), walls.size());
  EXPECT_EQ(wall_index_size(view, 0, 1000, &grid, &n), Status::kInvalidArgument);
  EXPECT_EQ(wall_index_size(view, Real(0.5), 1000, &grid, &n), Status::kCapacityExceeded);
  ASSERT_EQ(wall_index_size(view, 100, 1000, &grid, &n), Status::kOk);
  std::vector<std::uint32_t> first(grid.cells()), items(n);  // one entry short
  EXPECT_EQ(build_wall_index(view, grid, Span<std::uint32_t>(first.data(), first.size()),
                             Span<std::uint32_t>(items.data(), items.size())),
            Status::kCapacityExceeded);
  EXPECT_FALSE(WallMap().crosses({0, -1}, {0, 1}));
}

/// A 10 x 6 m room with a wall across at x = 5 and a 1 m door at y in [2.5, 3.5].
std::vector<WallSegment> room_with_door() {
  return {{{5, 0}, {5, Real(2.5)}}, {{5, Real(3.5)}, {5, 6}}};
}

/// A floor of 3 x 2.5 m rooms, four by three, each wall with a 0.9 m door, and the outline.
std::vector<WallSegment> grid_of_rooms() {
  std::vector<WallSegment> w;
  const Real door = Real(0.9);
  for (int c = 0; c <= 4; ++c) {
    for (int r = 0; r < 3; ++r) {
      const Real x = Real(3) * static_cast<Real>(c), y0 = Real(2.5) * static_cast<Real>(r);
      if (c == 0 || c == 4) {
        w.push_back({{x, y0}, {x, y0 + Real(2.5)}});
      } else {
        w.push_back({{x, y0}, {x, y0 + Real(0.8)}});
        w.push_back({{x, y0 + Real(0.8) + door}, {x, y0 + Real(2.5)}});
      }
    }
  }
  for (int r = 0; r <= 3; ++r) {
    for (int c = 0; c < 4; ++c) {
      const Real y = Real(2.5) * static_cast<Real>(r), x0 = Real(3) * static_cast<Real>(c);
      if (r == 0 || r == 3) {
        w.push_back({{x0, y}, {x0 + Real(3), y}});
      } else {
        w.push_back({{x0, y}, {x0 + Real(1), y}});
        w.push_back({{x0 + Real(1) + door, y}, {x0 + Real(3), y}});
      }
    }
  }
  return w;
}

TEST(WallMap, TheClearanceShortcutsNeverChangeWhichParticlesCrossed) {
  // The same cloud walked through the same steps twice, once with the clearance grid (the
  // start's clearance, then the start's and the end's discs, now a disc about each move's
  // midpoint, ParticleFilter's near_moves) and once with the index alone:
  // every particle's weight and the crossing count must come out the same. The cloud covers
  // the floor and a margin off the grids; the steps go every way, short and long.
  const BuiltMap fast(grid_of_rooms());
  const BuiltMap exact(grid_of_rooms(), 2, false);
  ASSERT_GT(fast.map.clearance().cols, 0u);
  ASSERT_EQ(exact.map.clearance().cols, 0u);
  constexpr std::size_t n = 4000;
  auto s1 = std::make_unique<ParticleStorage<n>>();
  auto s2 = std::make_unique<ParticleStorage<n>>();
  ParticleFilterConfig cfg;
  cfg.particles = n;
  cfg.estimate_heading_bias = true;
  cfg.estimate_step_scale = true;
  cfg.heading_sigma_rad = Real(0.6);
  cfg.step_length_sigma_m = Real(0.2);
  cfg.position_sigma_m = Real(0.05);
  ParticleFilter a(cfg, s1->buffers()), b(cfg, s2->buffers());
  a.set_walls(&fast.map);
  b.set_walls(&exact.map);
  ASSERT_EQ(a.reset({6, Real(3.75)}, Real(8)), Status::kOk);
  ASSERT_EQ(b.reset({6, Real(3.75)}, Real(8)), Status::kOk);
  Rng rng(5);
  for (int k = 0; k < 60; ++k) {
    const Real length = Real(0.2) + Real(1.6) * rng.uniform();
    const Real heading = Real(6.2831853) * rng.uniform();
    ASSERT_EQ(a.predict_step(length, heading), Status::kOk);
    ASSERT_EQ(b.predict_step(length, heading), Status::kOk);
    ASSERT_EQ(a.diagnostics().wall_crossings, b.diagnostics().wall_crossings) << "step " << k;
  }
  EXPECT_GT(a.diagnostics().wall_crossings, 1000u);
  for (std::size_t i = 0; i < n; ++i) {
    ASSERT_EQ(a.buffers().x_m[i], b.buffers().x_m[i]) << i;
    ASSERT_EQ(a.weight(i), b.weight(i)) << i;
  }
}

TEST(WallMap, ParticlesDoNotWalkThroughAWallButPassTheDoor) {
  const BuiltMap m(room_with_door());
  auto storage = std::make_unique<ParticleStorage<2000>>();
  ParticleFilterConfig cfg;
  cfg.particles = 2000;
  cfg.step_length_sigma_m = Real(0.05);
  cfg.heading_sigma_rad = Real(0.05);
  cfg.position_sigma_m = Real(0.02);
  // Walking east at y = 1 into the wall: without walls the cloud ends at x = 8; with them every
  // particle that got through was removed, and the cloud stays on the west side.
  for (const bool with_walls : {false, true}) {
    ParticleFilter pf(cfg, storage->buffers());
    if (with_walls) pf.set_walls(&m.map);
    ASSERT_EQ(pf.reset({2, 1}, Real(0.3)), Status::kOk);
    for (int k = 0; k < 10; ++k) ASSERT_EQ(pf.predict_step(Real(0.6), 0), Status::kOk);
    const ParticleEstimate e = pf.estimate();
    if (with_walls) {
      // Every particle crossed: the penalty leaves their relative weights, nothing is emptied.
      EXPECT_GT(pf.diagnostics().wall_crossings, 1900u);
      EXPECT_TRUE(std::isfinite(static_cast<double>(e.mean_m.x)));
    } else {
      EXPECT_NEAR(static_cast<double>(e.mean_m.x), 8.0, 0.2);
      EXPECT_EQ(pf.diagnostics().wall_crossings, 0u);
    }
  }
  // Through the door at y = 3: the particles that hit the door's edges are removed, the cloud
  // goes on, and none of it is left on the far side of the wall outside the door's rows.
  ParticleFilter pf(cfg, storage->buffers());
  pf.set_walls(&m.map);
  ASSERT_EQ(pf.reset({3, 3}, Real(0.8)), Status::kOk);
  for (int k = 0; k < 8; ++k) ASSERT_EQ(pf.predict_step(Real(0.6), 0), Status::kOk);
  ASSERT_EQ(pf.resample_now(), Status::kOk);
  const ParticleBuffers& b = pf.buffers();
  int east = 0;
  for (std::size_t i = 0; i < pf.size(); ++i) {
    if (b.x_m[i] > 5) {
      ++east;
      // East of the wall the particles came through the door (their rows stay near it: the
      // heading noise moves them a few centimetres per step).
      EXPECT_GT(static_cast<double>(b.y_m[i]), 2.3);
      EXPECT_LT(static_cast<double>(b.y_m[i]), 3.7);
    }
  }
  EXPECT_GT(east, 1500);
  EXPECT_GT(pf.diagnostics().wall_crossings, 100u);
}

}  // namespace
}  // namespace indoorfuse::fusion

namespace indoorfuse::fusion {
namespace {

TEST(RoomMap, TheRasterFindsTheRoomOfAPoint) {
  const Vec2 west[4] = {{0, 0}, {6, 0}, {6, 5}, {0, 5}};
  const Vec2 east[4] = {{6, 0}, {12, 0}, {12, 5}, {6, 5}};
  const RoomPolygon rooms[2] = {{Span<const Vec2>(west, 4)}, {Span<const Vec2>(east, 4)}};
  RoomGrid g;
  ASSERT_EQ(room_grid_size(Span<const RoomPolygon>(rooms, 2), 1u << 20, &g), Status::kOk);
  std::vector<std::uint8_t> cells(static_cast<std::size_t>(g.cols) * g.rows);
  ASSERT_EQ(rasterise_rooms(Span<const RoomPolygon>(rooms, 2), Span<std::uint8_t>(cells.data(), cells.size()), &g),
            Status::kOk);
  EXPECT_EQ(g.at({1, 1}), 0);
  EXPECT_EQ(g.at({11, 4}), 1);
  EXPECT_EQ(g.at({5.8f, 2.5f}), 0);
  EXPECT_EQ(g.at({6.2f, 2.5f}), 1);
  EXPECT_EQ(g.at({-1, 2}), kNoRoom);
  EXPECT_EQ(g.at({3, 9}), kNoRoom);
  const Vec2 line[2] = {{0, 0}, {1, 1}};
  const RoomPolygon bad[1] = {{Span<const Vec2>(line, 2)}};
  EXPECT_EQ(room_grid_size(Span<const RoomPolygon>(bad, 1), 1u << 20, &g), Status::kInvalidArgument);
}

TEST(RoomMap, TheTrackerDoesNotFlapOnACloudAtTheWall) {
  RoomTracker t;
  const Real a[3] = {Real(0.9), Real(0.1), 0};
  EXPECT_EQ(t.update(a, 3), 0);
  // A cloud straddling the wall: 0.45 / 0.55, then back: the published room holds.
  const Real straddle[3] = {Real(0.45), Real(0.55), 0};
  const Real back[3] = {Real(0.55), Real(0.45), 0};
  for (int k = 0; k < 10; ++k) {
    EXPECT_EQ(t.update(k % 2 ? straddle : back, 3), 0);
  }
  EXPECT_EQ(t.changes(), 0u);
  // Through the door for real: it follows, once.
  const Real b[3] = {Real(0.1), Real(0.85), Real(0.05)};
  EXPECT_EQ(t.update(b, 3), 1);
  EXPECT_NEAR(static_cast<double>(t.probability()), 0.85, 1e-6);
  EXPECT_EQ(t.changes(), 1u);
  // Out into the corridor (most of the mass outside every room): no room.
  const Real out[3] = {Real(0.05), Real(0.1), 0};
  EXPECT_EQ(t.update(out, 3), kNoRoom);
  EXPECT_NEAR(static_cast<double>(t.probability()), 0.85, 1e-6);
  EXPECT_EQ(t.changes(), 2u);
  RoomTrackerConfig c;
  c.switch_margin = 1;
  EXPECT_EQ(c.validate(), Status::kInvalidConfig);
}

/// One 6 x 5 m room with its corner at the origin, rasterised.
struct WestRoom {
  std::vector<std::uint8_t> cells;
  RoomGrid grid;
  WestRoom() {
    const Vec2 corners[4] = {{0, 0}, {6, 0}, {6, 5}, {0, 5}};
    const RoomPolygon rooms[1] = {{Span<const Vec2>(corners, 4)}};
    EXPECT_EQ(room_grid_size(Span<const RoomPolygon>(rooms, 1), 1u << 20, &grid), Status::kOk);
    cells.resize(static_cast<std::size_t>(grid.cols) * grid.rows);
    EXPECT_EQ(rasterise_rooms(Span<const RoomPolygon>(rooms, 1), Span<std::uint8_t>(cells.data(), cells.size()), &grid),
              Status::kOk);
  }
};

TEST(RoomMap, TheParticleMassIsSplitByRoom) {
  const WestRoom west;
  const RoomGrid& g = west.grid;
  auto storage = std::make_unique<ParticleStorage<1000>>();
  ParticleFilterConfig cfg;
  cfg.particles = 1000;
  ParticleFilter pf(cfg, storage->buffers());
  // A disc of radius 1 about the room's east wall: about half inside.
  ASSERT_EQ(pf.reset({6, Real(2.5)}, 1), Status::kOk);
  Real mass[1];
  pf.room_mass(g, mass);
  EXPECT_NEAR(static_cast<double>(mass[0]), 0.5, 0.08);
  ASSERT_EQ(pf.update_fix({3, Real(2.5)}, Real(0.5)), Status::kOk);  // the weights pull west
  pf.room_mass(g, mass);
  EXPECT_GT(static_cast<double>(mass[0]), 0.95);
}

}  // namespace
}  // namespace indoorfuse::fusion

namespace indoorfuse::fusion {
namespace {

/// Pressure at altitude h above a reference of p0 (the inverse of the barometric formula).
Real pressure_at(Real h, Real p0 = Real(1000)) {
  return p0 * static_cast<Real>(std::pow(1.0 - static_cast<double>(h) / 44330.8, 1.0 / 0.190263));
}

TEST(FloorTracker, ClimbsAStoreyAndHoldsThroughNoise) {
  FloorTrackerConfig cfg;
  cfg.start_floor = -2;
  FloorTracker f(cfg);
  Rng rng(5);
  double t = 0;
  // 60 s on the floor with 0.1 hPa of noise (about a metre): the floor holds.
  for (; t < 60; t += 0.1) {
    ASSERT_EQ(f.on_pressure(Timestamp::from_seconds(t), pressure_at(0) + rng.gaussian(0, Real(0.1))), Status::kOk);
  }
  EXPECT_EQ(f.floor(), -2);
  EXPECT_EQ(f.changes(), 0u);
  // Stairs: 4 m up in 10 s, then 60 s there.
  for (double s = 0; s < 70; s += 0.1) {
    const Real h = static_cast<Real>(s < 10 ? 0.4 * s : 4.0);
    ASSERT_EQ(f.on_pressure(Timestamp::from_seconds(t + s), pressure_at(h) + rng.gaussian(0, Real(0.1))), Status::kOk);
  }
  t += 70;
  EXPECT_EQ(f.floor(), -1);
  EXPECT_EQ(f.changes(), 1u);
  EXPECT_NEAR(static_cast<double>(f.altitude_m()), 4.0, 0.8);
  // A lift two storeys down.
  for (double s = 0; s < 60; s += 0.1) {
    const Real h = static_cast<Real>(s < 8 ? 4.0 - s : -4.0);
    ASSERT_EQ(f.on_pressure(Timestamp::from_seconds(t + s), pressure_at(h)), Status::kOk);
  }
  EXPECT_EQ(f.floor(), -3);
  EXPECT_EQ(f.on_pressure(Timestamp::from_seconds(1), pressure_at(0)), Status::kTimeNotMonotonic);
  EXPECT_EQ(f.on_pressure(Timestamp::from_seconds(1e6), Real(5)), Status::kInvalidArgument);
  EXPECT_EQ(f.on_pressure(Timestamp::from_seconds(1e6), std::nan("")), Status::kNonFiniteInput);
  EXPECT_EQ(f.floor(), -3);
  cfg.switch_fraction = Real(0.4);
  EXPECT_EQ(cfg.validate(), Status::kInvalidConfig);
}

}  // namespace
}  // namespace indoorfuse::fusion

namespace indoorfuse::fusion {
namespace {

// Two floors, 4 m apart, a beacon on each at the same x, y. Expected RSSI follows the filter's
// own FloorModel: the test checks that the particles' floors decide which model they use.
FloorModel two_floors() {
  FloorModel m;
  m.min_floor = 0;
  m.max_floor = 1;
  return m;
}

BeaconRssi beacon(Real rssi) {
  BeaconRssi b;
  b.anchor_m = {5, 5};
  b.rssi_dbm = rssi;
  b.model = {Real(-59), Real(2), Real(4)};
  return b;
}

TEST(ParticleFloors, TheRadioFindsTheFloorOfACloudSpreadOverBoth) {
  auto storage = std::make_unique<ParticleStorage<2000>>();
  ParticleFilterConfig cfg;
  cfg.particles = 2000;
  ParticleFilter pf(cfg, storage->buffers());
  ASSERT_EQ(pf.set_floors(two_floors(), 0), Status::kOk);
  ASSERT_EQ(pf.reset_uniform({0, 0}, {10, 10}), Status::kOk);
  Real p = 0;
  (void)pf.floor_estimate(&p);
  EXPECT_NEAR(static_cast<double>(p), 0.5, 0.01) << "a start nobody knows is on either floor";
  // The walker is at (5, 5) on floor 1: the floor-1 beacon strong (-59 dB at ~1 m), the floor-0
  // one 4 m below and through the floor (-59 - 20 log10 4 - 15 = -86 dB).
  const BeaconRssi heard[2] = {beacon(Real(-59)), beacon(Real(-86))};
  const std::int8_t floors[2] = {1, 0};
  for (int k = 0; k < 3; ++k) ASSERT_EQ(pf.update_rssi(Span<const BeaconRssi>(heard, 2), nullptr, floors), Status::kOk);
  EXPECT_EQ(pf.floor_estimate(&p), 1);
  EXPECT_GT(static_cast<double>(p), 0.95);
  // The same readings with the beacons' floors swapped: floor 0.
  ASSERT_EQ(pf.reset_uniform({0, 0}, {10, 10}), Status::kOk);
  const std::int8_t swapped[2] = {0, 1};
  for (int k = 0; k < 3; ++k) ASSERT_EQ(pf.update_rssi(Span<const BeaconRssi>(heard, 2), nullptr, swapped), Status::kOk);
  EXPECT_EQ(pf.floor_estimate(&p), 0);
  EXPECT_GT(static_cast<double>(p), 0.95);
}

TEST(ParticleFloors, OneFloorsShortcutWeighsAsEachParticlesOwnFloor) {
  // Two filters with the same seed and cloud, all on floor 1; in the second one particle is
  // moved to floor 0, which sends the update through the per-particle kernel. Every other
  // particle must get the same weight from both.
  auto sa = std::make_unique<ParticleStorage<1000>>();
  auto sb = std::make_unique<ParticleStorage<1000>>();
  ParticleFilterConfig cfg;
  cfg.particles = 1000;
  cfg.ess_threshold = Real(1e-4);  // no resampling here: the weights stay comparable
  ParticleFilter a(cfg, sa->buffers()), b(cfg, sb->buffers());
  ASSERT_EQ(a.set_floors(two_floors(), 1), Status::kOk);
  ASSERT_EQ(b.set_floors(two_floors(), 1), Status::kOk);
  ASSERT_EQ(a.reset({4, 4}, 3), Status::kOk);
  ASSERT_EQ(b.reset({4, 4}, 3), Status::kOk);
  ASSERT_EQ(b.reset_uniform({0, 0}, {0, 0}), Status::kOk);  // marks b's floors mixed; set below
  for (std::size_t i = 0; i < 1000; ++i) {
    sb->x_m[i] = sa->x_m[i];
    sb->y_m[i] = sa->y_m[i];
    sb->floor[i] = 1;
  }
  sb->floor[0] = 0;
  // reset_uniform marked b mixed (its floors alternate); with floor[0] alone on floor 0 it is
  // still mixed, so b's update takes the per-particle path.
  const BeaconRssi heard[3] = {beacon(Real(-65)), beacon(Real(-88)), beacon(Real(-70))};
  const std::int8_t floors[3] = {1, 0, 1};
  ASSERT_EQ(a.update_rssi(Span<const BeaconRssi>(heard, 3), nullptr, floors), Status::kOk);
  ASSERT_EQ(b.update_rssi(Span<const BeaconRssi>(heard, 3), nullptr, floors), Status::kOk);
  // Normalised weights differ by particle 0's share; compare log-weight differences.
  for (std::size_t i = 2; i < 1000; ++i) {
    const double da = static_cast<double>(sa->log_weight[i] - sa->log_weight[1]);
    const double db = static_cast<double>(sb->log_weight[i] - sb->log_weight[1]);
    ASSERT_NEAR(da, db, 1e-3 * (1 + std::fabs(da))) << i;
  }
  EXPECT_NE(sa->log_weight[0] - sa->log_weight[1], sb->log_weight[0] - sb->log_weight[1]);
}

TEST(ParticleFloors, TheBarometerMovesEveryParticleAndTheSitesFloorsBoundThem) {
  auto storage = std::make_unique<ParticleStorage<1000>>();
  ParticleFilterConfig cfg;
  cfg.particles = 1000;
  ParticleFilter pf(cfg, storage->buffers());
  FloorModel m = two_floors();
  m.max_floor = 2;
  ASSERT_EQ(pf.set_floors(m, 0), Status::kOk);
  ASSERT_EQ(pf.reset({1, 1}, 1), Status::kOk);
  pf.shift_floors(1);
  Real p = 0;
  EXPECT_EQ(pf.floor_estimate(&p), 1);
  EXPECT_EQ(static_cast<double>(p), 1.0);
  // Spread over floors 0-2, then up by one: the cloud on floor 2 has nowhere to go and loses
  // its share; floors 1 and 2 now hold the old 0 and 1.
  ASSERT_EQ(pf.reset_uniform({0, 0}, {2, 2}), Status::kOk);
  pf.shift_floors(1);
  int on[3] = {0, 0, 0};
  for (std::size_t i = 0; i < pf.size(); ++i) ++on[storage->floor[i]];
  EXPECT_EQ(on[0], 0);
  (void)pf.floor_estimate(&p);
  EXPECT_NEAR(static_cast<double>(p), 0.5, 0.05) << "two live floors of three";
  // Every particle at the top and the barometer says up: nothing is emptied.
  ASSERT_EQ(pf.reset({1, 1}, 1), Status::kOk);
  pf.shift_floors(5);
  EXPECT_EQ(pf.floor_estimate(&p), 2);
  EXPECT_NEAR(static_cast<double>(p), 1.0, 1e-6);
  for (std::size_t i = 0; i < pf.size(); ++i) ASSERT_TRUE(std::isfinite(static_cast<double>(pf.weight(i))));
  // No floor buffer: refused.
  ParticleBuffers no_floor = storage->buffers();
  no_floor.floor = nullptr;
  ParticleFilter plain(cfg, no_floor);
  EXPECT_EQ(plain.set_floors(m, 0), Status::kInvalidArgument);
  m.max_floor = 40;
  EXPECT_EQ(pf.set_floors(m, 0), Status::kInvalidConfig);
}

}  // namespace
}  // namespace indoorfuse::fusion

namespace indoorfuse::fusion {
namespace {

TEST(WallMap, TheFirstCrossingAndAConstrainedMoveKeepToTheirSide) {
  // 200 random walls, 5,000 random moves of up to 3 m: the first crossing is the brute-force
  // nearest one, and a constrained move never ends across a wall from where it began.
  Rng rng(23);
  const std::vector<WallSegment> walls = random_walls(rng);
  const BuiltMap m(walls);
  int crossed = 0, slid = 0;
  for (int k = 0; k < 5000; ++k) {
    const Vec2 p{rng.uniform(0, 60), rng.uniform(0, 40)};
    const Real len = rng.uniform(0, Real(3)), ang = rng.uniform(0, Real(6.283));
    const Vec2 q{p.x + len * std::cos(ang), p.y + len * std::sin(ang)};
    double brute = 2;
    for (const WallSegment& w : walls) {
      if (!segments_cross(p, q, w.a_m, w.b_m)) continue;
      const double d1 = (w.b_m.x - w.a_m.x) * (p.y - w.a_m.y) - (w.b_m.y - w.a_m.y) * (p.x - w.a_m.x);
      const double d2 = (w.b_m.x - w.a_m.x) * (q.y - w.a_m.y) - (w.b_m.y - w.a_m.y) * (q.x - w.a_m.x);
      brute = std::min(brute, d1 / (d1 - d2));
    }
    Real f = 0;
    Vec2 along;
    const bool any = m.map.first_crossing(p, q, &f, &along);
    ASSERT_EQ(any, brute < 2) << k;
    if (any) {
      ++crossed;
      ASSERT_NEAR(static_cast<double>(f), brute, 1e-3) << k;
      ASSERT_NEAR(static_cast<double>(along.x * along.x + along.y * along.y), 1.0, 1e-4);
    }
    Vec2 corners[2];
    int n = 0;
    const Vec2 c = m.map.constrain(p, q, Real(0.1), corners, &n);
    Vec2 at = p;
    for (int i = 0; i < n; ++i) {
      ASSERT_FALSE(m.map.crosses(at, corners[i])) << "move " << k << ": a leg of its path crosses a wall";
      at = corners[i];
    }
    ASSERT_FALSE(m.map.crosses(at, c)) << "move " << k << ": its last leg crosses a wall";
    if (!any) ASSERT_TRUE(c.x == q.x && c.y == q.y) << "a free move is left alone";
    slid += any && std::hypot(c.x - p.x, c.y - p.y) > 0.2 ? 1 : 0;
  }
  EXPECT_GT(crossed, 300);
  EXPECT_GT(slid, 100) << "moves into a wall slide along it, not only stop";
  // Straight into a wall at 45 degrees: it stops 0.1 m short and slides the rest along it.
  const std::vector<WallSegment> one = {{{5, -10}, {5, 10}}};
  const BuiltMap w1(one);
  const Vec2 c = w1.map.constrain({4, 0}, {6, 2}, Real(0.1));
  EXPECT_NEAR(static_cast<double>(c.x), 4.9, 1e-4);
  EXPECT_NEAR(static_cast<double>(c.y), 2.0, 1e-4);
}

TEST(RoomMap, APointOutsideEveryRoomSnapsToTheNearestRoomWithinReach) {
  const WestRoom west;
  const RoomGrid& g = west.grid;
  Vec2 q;
  ASSERT_TRUE(nearest_room_point(g, {3, 2}, 2, &q));
  EXPECT_EQ(q.x, 3);  // inside: itself
  // The raster covers the rooms' box only: a point beside it is off the grid, and still snaps.
  ASSERT_TRUE(nearest_room_point(g, {7, Real(2.6)}, 2, &q));
  EXPECT_EQ(g.at(q), 0);
  EXPECT_NEAR(static_cast<double>(q.x), 5.875, 1e-4);
  EXPECT_NEAR(static_cast<double>(q.y), 2.625, 1e-4);
  EXPECT_FALSE(nearest_room_point(g, {9, Real(2.5)}, 2, &q)) << "3 m out, 2 m of reach";
  EXPECT_FALSE(nearest_room_point(g, {Real(NAN), 0}, 2, &q));
}

}  // namespace
}  // namespace indoorfuse::fusion

namespace indoorfuse::fusion {
namespace {

TEST(WallStorage, BuildsInFixedArraysAndRefusesWhatDoesNotFit) {
  auto s = std::make_unique<WallStorage<8, 64, 64, 1024>>();
  s->walls[0] = {{5, 0}, {5, Real(2.5)}};
  s->walls[1] = {{5, Real(3.5)}, {5, 6}};
  ASSERT_EQ(s->build(2), Status::kOk);
  EXPECT_TRUE(s->has_clearance);
  EXPECT_TRUE(s->map.crosses({4, 1}, {6, 1}));
  EXPECT_FALSE(s->map.crosses({4, 3}, {6, 3}));
  ASSERT_EQ(s->build(0), Status::kOk);
  EXPECT_TRUE(s->map.empty());
  EXPECT_EQ(s->build(9), Status::kCapacityExceeded);
  // A wall 300 m long needs more than 64 cells of 2 m: refused, the map left empty.
  s->walls[0] = {{0, 0}, {300, 0}};
  EXPECT_EQ(s->build(1), Status::kCapacityExceeded);
  EXPECT_TRUE(s->map.empty());
  // The index fits and the clearance does not: exact without it.
  auto small = std::make_unique<WallStorage<2, 64, 64, 16>>();
  small->walls[0] = {{5, 0}, {5, Real(2.5)}};
  small->walls[1] = {{5, Real(3.5)}, {5, 6}};
  ASSERT_EQ(small->build(2), Status::kOk);
  EXPECT_FALSE(small->has_clearance);
  EXPECT_TRUE(small->map.crosses({4, 1}, {6, 1}));
  EXPECT_FALSE(small->map.crosses({4, 3}, {6, 3}));
}

}  // namespace
}  // namespace indoorfuse::fusion

namespace indoorfuse::fusion {
namespace {

TEST(ParticleFloors, EachParticleKeepsToItsOwnFloorsWalls) {
  // Floor 1 has a wall at x = 5 where floor 0 has none: a cloud on both floors stepping east
  // across x = 5 keeps only its floor-0 particles beyond the wall.
  const std::vector<WallSegment> none = {{{50, 50}, {51, 50}}};  // far away: floor 0 is open here
  const std::vector<WallSegment> wall = {{{5, -10}, {5, 10}}};
  const BuiltMap floor0(none), floor1(wall);
  const WallMap maps[2] = {floor0.map, floor1.map};
  auto storage = std::make_unique<ParticleStorage<2000>>();
  ParticleFilterConfig cfg;
  cfg.particles = 2000;
  cfg.step_length_sigma_m = Real(0.01);
  cfg.heading_sigma_rad = Real(0.01);
  ParticleFilter pf(cfg, storage->buffers());
  ASSERT_EQ(pf.set_floors(two_floors(), 0), Status::kOk);
  pf.set_walls(maps, 2);
  ASSERT_EQ(pf.reset_uniform({Real(4.2), -1}, {Real(4.6), 1}), Status::kOk);  // both floors, mixed
  ASSERT_EQ(pf.predict_step(Real(1.5), 0), Status::kOk);
  ASSERT_EQ(pf.resample_now(), Status::kOk);
  std::size_t east_floor0 = 0, east_floor1 = 0;
  for (std::size_t i = 0; i < pf.size(); ++i) {
    if (storage->x_m[i] <= 5) continue;
    (storage->floor[i] == 0 ? east_floor0 : east_floor1) += 1;
  }
  EXPECT_GT(east_floor0, 1500u);
  EXPECT_EQ(east_floor1, 0u) << "floor 1's particles do not walk through floor 1's wall";
  // All on floor 1 (one floor: the shortcut path): none gets through.
  ASSERT_EQ(pf.set_floors(two_floors(), 1), Status::kOk);
  ASSERT_EQ(pf.reset({Real(4.4), 0}, Real(0.2)), Status::kOk);
  const std::uint32_t before = pf.diagnostics().wall_crossings;
  ASSERT_EQ(pf.predict_step(Real(1.5), 0), Status::kOk);
  EXPECT_EQ(pf.diagnostics().wall_crossings - before, 2000u);
}

}  // namespace
}  // namespace indoorfuse::fusion
