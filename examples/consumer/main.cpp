// The smallest program built on an installed indoorfuse: three beacons, a device standing
// still at (2, 1) m, ten scan windows of adverts, then the engine's estimate. Exit status 0 when
// the estimate is within a metre of the truth.
#include <cmath>
#include <cstdio>

#include "indoorfuse/fusion/localizer.hpp"

namespace fusion = indoorfuse::fusion;
using indoorfuse::Real;
using indoorfuse::Status;
using indoorfuse::Timestamp;
using indoorfuse::Vec2;

int main() {
  // Constant site data: the engine points at it, it never copies the table.
  static const fusion::BeaconInfo beacons[] = {
      {{0, 0}, {-59, 2, 0}}, {{6, 0}, {-59, 2, 0}}, {{0, 5}, {-59, 2, 0}}};
  fusion::SiteInfo site;
  site.beacons = indoorfuse::Span<const fusion::BeaconInfo>(beacons, 3);

  fusion::LocalizerConfig config = fusion::LocalizerConfig::preset(fusion::Mode::kLsq);
  static fusion::LocalizerWithStorage<1> storage(config, site);  // lsq needs no particles
  fusion::Localizer& engine = storage.engine();
  if (engine.init_status() != Status::kOk) {
    std::printf("engine refused its configuration: %s\n", indoorfuse::to_string(engine.init_status()));
    return 1;
  }

  const Vec2 truth{2, 1};
  for (int scan = 0; scan < 10; ++scan) {
    for (std::uint32_t b = 0; b < 3; ++b) {
      const Real d = (truth - beacons[b].position_m).norm();
      const Timestamp t = Timestamp::from_us(scan * 1000000 + 1000 * static_cast<int>(b));
      if (engine.on_event(fusion::Event::advert(t, b, beacons[b].model.rssi_at_dbm(d))) != Status::kOk) return 1;
    }
    if (engine.on_event(fusion::Event::scan_end(Timestamp::from_us(scan * 1000000 + 500000))) != Status::kOk) return 1;
  }
  const fusion::Estimate& e = engine.estimate();
  const double err = std::hypot(static_cast<double>(e.x_m - truth.x), static_cast<double>(e.y_m - truth.y));
  std::printf("estimate (%.2f, %.2f) m, status %s, error %.3f m\n", static_cast<double>(e.x_m),
              static_cast<double>(e.y_m), indoorfuse::to_string(e.status), err);
  return err < 1.0 ? 0 : 1;
}
