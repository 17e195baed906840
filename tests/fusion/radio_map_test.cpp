// The radio map (fingerprint likelihood): its lookup, and the particle filter and radio monitor
// weighing mapped beacons against it.
#include "indoorfuse/fusion/radio_map.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <memory>
#include <vector>

#include "indoorfuse/fusion/particle_filter.hpp"
#include "indoorfuse/fusion/radio_monitor.hpp"
#include "test_support.hpp"

namespace indoorfuse::fusion {
namespace {

/// A map of `fields` fields on cols x rows nodes 0.5 m apart from (1, 2), each field the plane
/// value(f, x, y) at the nodes.
struct PlaneMap {
  std::vector<Real> nodes;
  RadioMap map;
  template <typename F>
  PlaneMap(std::size_t fields, std::uint32_t cols, std::uint32_t rows, F value) {
    map.origin_m = {1, 2};
    map.cell_m = Real(0.5);
    map.cols = cols;
    map.rows = rows;
    map.fields = fields;
    for (std::size_t f = 0; f < fields; ++f) {
      for (std::uint32_t r = 0; r < rows; ++r) {
        for (std::uint32_t c = 0; c < cols; ++c) {
          nodes.push_back(value(f, Real(1) + Real(0.5) * static_cast<Real>(c),
                                Real(2) + Real(0.5) * static_cast<Real>(r)));
        }
      }
    }
    map.mean_dbm = Span<const Real>(nodes.data(), nodes.size());
  }
};

Real plane(std::size_t f, Real x, Real y) {
  return Real(-60) - Real(2) * x + (f == 0 ? Real(1.5) : Real(-3)) * y;
}

TEST(RadioMap, ABilinearMapReproducesAPlaneAndItsSlopeAndHoldsItsEdgesOutside) {
  const PlaneMap pm(2, 9, 7, plane);  // x in [1, 5], y in [2, 5]
  ASSERT_EQ(pm.map.validate(), Status::kOk);
  for (const Vec2 p : {Vec2{1.3f, 2.1f}, Vec2{4.99f, 4.2f}, Vec2{2.75f, 3.5f}, Vec2{1, 2}}) {
    for (std::size_t f = 0; f < 2; ++f) {
      Vec2 g;
      EXPECT_NEAR(pm.map.expected_dbm(f, p, &g), plane(f, p.x, p.y), 1e-4) << p.x << ", " << p.y;
      if (p.x > 1 && p.y > 2) {
        EXPECT_NEAR(g.x, -2, 1e-3);
        EXPECT_NEAR(g.y, f == 0 ? 1.5 : -3, 1e-3);
      }
    }
  }
  // Beyond the survey the edge holds, and the slope across that axis is zero.
  Vec2 g;
  EXPECT_NEAR(pm.map.expected_dbm(0, {-7, 3}, &g), plane(0, 1, 3), 1e-4);
  EXPECT_EQ(g.x, 0);
  EXPECT_NEAR(g.y, 1.5, 1e-3);
  EXPECT_NEAR(pm.map.expected_dbm(1, {3, 40}), plane(1, 3, 5), 1e-4);
  EXPECT_NEAR(pm.map.expected_dbm(1, {std::numeric_limits<Real>::quiet_NaN(), 40}), plane(1, 1, 5),
              1e-4);
}

TEST(RadioMap, ValidateRefusesAGridItsArrayDoesNotFill) {
  PlaneMap pm(2, 9, 7, plane);
  RadioMap m = pm.map;
  m.fields = 3;
  EXPECT_EQ(m.validate(), Status::kInvalidArgument);
  m = pm.map;
  m.cols = 1;
  EXPECT_EQ(m.validate(), Status::kInvalidArgument);
  m = pm.map;
  m.cell_m = 0;
  EXPECT_EQ(m.validate(), Status::kInvalidArgument);
  pm.nodes[5] = std::numeric_limits<Real>::infinity();
  EXPECT_EQ(pm.map.validate(), Status::kNonFiniteInput);
}

constexpr std::size_t kN = 400;

/// kN particles on a 20 x 20 lattice 0.25 m apart from (1, 2), weights uniform.
struct Lattice {
  std::unique_ptr<ParticleStorage<kN>> storage = std::make_unique<ParticleStorage<kN>>();
  ParticleFilter pf;
  explicit Lattice(const RadioMap* map) : pf(config(), storage->buffers()) {
    EXPECT_EQ(pf.set_radio_map(map), Status::kOk);
    EXPECT_EQ(pf.reset({0, 0}, 0), Status::kOk);
    ParticleBuffers b = pf.buffers();
    for (std::size_t i = 0; i < kN; ++i) {
      b.x_m[i] = Real(1) + Real(0.25) * static_cast<Real>(i % 20);
      b.y_m[i] = Real(2) + Real(0.25) * static_cast<Real>(i / 20);
    }
  }
  static ParticleFilterConfig config() {
    ParticleFilterConfig cfg;
    cfg.particles = kN;
    cfg.resample = ResamplePolicy::kEssBelow;
    cfg.ess_threshold = Real(1e-6);  // keep the lattice: no resampling
    cfg.rssi_outlier_cap_sigma = 0;  // the plain Gaussian, for the formula below
    return cfg;
  }
};

TEST(RadioMap, AMappedBeaconIsWeighedAgainstTheMapAndTheOthersAgainstTheirModel) {
  const PlaneMap pm(2, 13, 13, plane);  // covers the lattice
  const ranging::PathLossModel model{-59, 2, 4};
  // Beacon 0 on the map (field 1), beacon 1 on its model, beacon 2 names a field but the
  // second filter has no map: there it is a path-loss beacon like any other.
  const BeaconRssi heard[3] = {{{0, 0}, Real(-75), {-50, 2, 3}, 0},
                               {{6, 1}, Real(-68), model, 0},
                               {{2, 6}, Real(-63), model, 0}};
  const std::int16_t fields[3] = {1, -1, -1};
  Lattice with_map(&pm.map);
  ASSERT_EQ(with_map.pf.update_rssi(Span<const BeaconRssi>(heard, 3), nullptr, nullptr, fields),
            Status::kOk);
  Lattice without(nullptr);
  const std::int16_t ignored[3] = {0, -1, -1};  // without a map
  ASSERT_EQ(without.pf.update_rssi(Span<const BeaconRssi>(heard, 3), nullptr, nullptr, ignored),
            Status::kOk);
  const ParticleBuffers a = with_map.pf.buffers(), b = without.pf.buffers();
  // Log-weights before normalisation differ by the map's term minus the model's term for beacon
  // 0; after normalisation by a constant as well. Compare differences between particles.
  auto map_term = [&](std::size_t i) {
    const double r = -75 - static_cast<double>(plane(1, a.x_m[i], a.y_m[i]));
    return -0.5 * r * r / 9;
  };
  auto model_term = [&](std::size_t i) {
    const double d = std::max(0.1, std::hypot(double(b.x_m[i]), double(b.y_m[i])));
    const double r = -75 - (-50 - 20 * std::log10(d));
    return -0.5 * r * r / 9;
  };
  double worst = 0;
  for (std::size_t i = 1; i < kN; ++i) {
    const double da = double(a.log_weight[i] - a.log_weight[0]);
    const double db = double(b.log_weight[i] - b.log_weight[0]);
    const double expected = db - (model_term(i) - model_term(0)) + (map_term(i) - map_term(0));
    worst = std::max(worst, std::fabs(da - expected) / (1 + std::fabs(expected)));
  }
  EXPECT_LT(worst, 2e-3);  // fast_log2's error on the model beacons' terms
  // The best particle explains beacon 0 as the map does: on the line -60 - 2x - 3y = -75.
  std::size_t best = 0;
  Lattice alone(&pm.map);
  ASSERT_EQ(alone.pf.update_rssi(Span<const BeaconRssi>(heard, 1), nullptr, nullptr, fields),
            Status::kOk);
  const ParticleBuffers c = alone.pf.buffers();
  for (std::size_t i = 1; i < kN; ++i) {
    if (c.log_weight[i] > c.log_weight[best]) best = i;
  }
  EXPECT_NEAR(-60 - 2 * c.x_m[best] - 3 * c.y_m[best], -75, 0.25 * 5);
}

TEST(RadioMap, AFieldBeyondTheMapIsRefusedAndABadMapIsNotTaken) {
  const PlaneMap pm(2, 13, 13, plane);
  Lattice l(&pm.map);
  const BeaconRssi heard[1] = {{{0, 0}, Real(-75), {-50, 2, 3}, 0}};
  const std::int16_t beyond[1] = {2};
  EXPECT_EQ(l.pf.update_rssi(Span<const BeaconRssi>(heard, 1), nullptr, nullptr, beyond),
            Status::kInvalidArgument);
  RadioMap bad = pm.map;
  bad.fields = 5;
  EXPECT_EQ(l.pf.set_radio_map(&bad), Status::kInvalidArgument);
  EXPECT_EQ(l.pf.radio_map(), &pm.map);  // the one it had
  ASSERT_EQ(l.pf.set_radio_map(nullptr), Status::kOk);
  EXPECT_EQ(l.pf.update_rssi(Span<const BeaconRssi>(heard, 1), nullptr, nullptr, beyond),
            Status::kOk);  // the model now
}

TEST(RadioMap, TheMonitorPredictsAMappedReadingFromTheMapAtTheCloud) {
  // A reading the map explains exactly at the cloud but the model puts 19 dB off: with the map
  // the scan is consistent, without it the gate refuses it (no offsets learned: the model is
  // taken as calibrated).
  const PlaneMap pm(1, 13, 13, plane);
  const Vec2 at{2.5f, 3};
  const BeaconRssi heard[1] = {{{0, 0}, plane(0, at.x, at.y), {-30, 2, 3}, 0}};
  const std::int16_t fields[1] = {0};
  const std::size_t index[1] = {0};
  BeaconRssi adjusted[1];
  RadioAssessment with_map, without;
  RadioMonitor m;
  m.set_radio_map(&pm.map);
  ASSERT_EQ(
      m.assess(Timestamp::from_seconds(1), heard, index, at, Mat2::diagonal(Real(0.01), Real(0.01)),
               false, adjusted, &with_map, nullptr, 0, nullptr, fields),
      Status::kOk);
  RadioMonitor plain;
  ASSERT_EQ(plain.assess(Timestamp::from_seconds(1), heard, index, at,
                         Mat2::diagonal(Real(0.01), Real(0.01)), false, adjusted, &without, nullptr,
                         0, nullptr, fields),
            Status::kOk);
  EXPECT_LT(with_map.scan_nis, 0.01);
  EXPECT_TRUE(with_map.consistent);
  EXPECT_FALSE(without.consistent);
}

}  // namespace
}  // namespace indoorfuse::fusion
