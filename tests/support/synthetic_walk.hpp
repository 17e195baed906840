// A small synthetic walk for engine tests: a walker circling the FC-132 rectangle at 110
// steps/min, a level device whose quaternion follows the heading, a vertical bounce at the
// cadence, and three beacons whose RSSI follows the log-distance model plus optional noise.
#pragma once

#include <cmath>
#include <functional>
#include <vector>

#include "indoorfuse/base/rng.hpp"
#include "indoorfuse/fusion/localizer.hpp"

namespace indoorfuse::test {

struct WalkEvent {
  enum Kind { kAccel, kOrientation, kAdvert, kScanEnd } kind;
  Timestamp t;
  Vec3 accel;
  Quaternion q;
  std::size_t beacon = 0;
  Real rssi = 0;
  Vec2 truth;
};

/// The three FC-132 beacons (constant data: SiteInfo points at its table).
inline const fusion::BeaconInfo* fc132_beacons() {
  static const fusion::BeaconInfo beacons[3] = {{{0, 0}, {Real(-59), Real(2), Real(4)}},
                                                {{Real(3.5), 0}, {Real(-59), Real(2), Real(4)}},
                                                {{Real(1.75), Real(4.6)}, {Real(-59), Real(2), Real(4)}}};
  return beacons;
}

inline fusion::SiteInfo fc132_site() {
  fusion::SiteInfo site;
  site.beacons = Span<const fusion::BeaconInfo>(fc132_beacons(), 3);
  site.has_bounds = true;
  site.bounds_min_m = {-1, -1};
  site.bounds_max_m = {Real(4.5), Real(5.6)};
  return site;
}

/// Point after `s` metres anticlockwise round the 3.5 x 4.6 m rectangle from (0, 0), and the
/// heading there.
inline Vec2 rect_point(Real s, Real* heading) {
  const Real w = Real(3.5), h = Real(4.6), per = 2 * (w + h);
  s = std::fmod(s, per);
  if (s < w) { *heading = 0; return {s, 0}; }
  if (s < w + h) { *heading = kPi / 2; return {w, s - w}; }
  if (s < 2 * w + h) { *heading = kPi; return {w - (s - w - h), h}; }
  *heading = 3 * kPi / 2;
  return {0, h - (s - 2 * w - h)};
}

/// seconds of walking; rssi_sigma_db = 0 gives exact model RSSI.
inline std::vector<WalkEvent> synthetic_walk(double seconds, Real rssi_sigma_db, std::uint64_t seed) {
  Rng rng(seed);
  const fusion::SiteInfo site = fc132_site();
  std::vector<WalkEvent> events;
  const double cadence_hz = 110.0 / 60.0;
  const Real speed = Real(0.7 * cadence_hz);
  const int accel_n = static_cast<int>(seconds * 125);
  int next_scan = 1;
  double next_advert[3] = {0.01, 0.04, 0.07};
  for (int k = 0; k < accel_n; ++k) {
    const double t = k / 125.0;
    Real heading = 0;
    const Vec2 p = rect_point(speed * static_cast<Real>(t), &heading);
    const Quaternion q = Quaternion::from_yaw(heading);
    WalkEvent o{WalkEvent::kOrientation, Timestamp::from_seconds(t), {}, q, 0, 0, p};
    events.push_back(o);
    const Real bounce = Real(2.5) * static_cast<Real>(std::sin(2 * M_PI * cadence_hz * t));
    WalkEvent a{WalkEvent::kAccel, Timestamp::from_seconds(t + 1e-5), q.conjugate().rotate({0, 0, Real(9.80665) + bounce}), q, 0, 0, p};
    events.push_back(a);
    for (int b = 0; b < 3; ++b) {
      if (next_advert[b] <= t) {
        const Real d = (p - site.beacons[b].position_m).norm() + Real(0.05);
        const Real rssi = site.beacons[b].model.rssi_at_dbm(d) + (rssi_sigma_db > 0 ? rng.gaussian(0, rssi_sigma_db) : 0);
        events.push_back({WalkEvent::kAdvert, Timestamp::from_seconds(t + 2e-5), {}, q, static_cast<std::size_t>(b), rssi, p});
        next_advert[b] += 0.1;
      }
    }
    if (t >= next_scan) {
      events.push_back({WalkEvent::kScanEnd, Timestamp::from_seconds(t + 3e-5), {}, q, 0, 0, p});
      ++next_scan;
    }
  }
  return events;
}

inline fusion::Event to_event(const WalkEvent& e) {
  switch (e.kind) {
    case WalkEvent::kAccel: return fusion::Event::accel(e.t, e.accel);
    case WalkEvent::kOrientation: return fusion::Event::orientation(e.t, e.q);
    case WalkEvent::kAdvert: return fusion::Event::advert(e.t, static_cast<std::uint32_t>(e.beacon), e.rssi);
    case WalkEvent::kScanEnd: break;
  }
  return fusion::Event::scan_end(e.t);
}

/// Feeds the events; calls on_estimate(truth, estimate) after every update.
inline void replay(fusion::Localizer& engine, const std::vector<WalkEvent>& events,
                   const std::function<void(Vec2, const fusion::Estimate&)>& on_estimate) {
  for (const WalkEvent& e : events) {
    const Status st = engine.on_event(to_event(e));
    if (st == Status::kOk && engine.updated()) on_estimate(e.truth, engine.estimate());
  }
}

}  // namespace indoorfuse::test
