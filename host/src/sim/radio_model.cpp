// The radio: beacons advertising on three channels, a receiver scanning them in turn, a
// two-slope path loss with position-correlated shadowing per beacon and channel, obstructed
// (NLOS) patches, Rician multipath fading, receiver noise and gain offset, body loss and walls.
#include <algorithm>
#include <array>
#include <cmath>

#include "models.hpp"

namespace indoorfuse::host::sim::model {
namespace {

bool segments_cross(double ax, double ay, double bx, double by, const SiteWall& w) {
  auto orient = [](double px, double py, double qx, double qy, double rx, double ry) {
    return (qx - px) * (ry - py) - (qy - py) * (rx - px);
  };
  const double d1 = orient(w.x1_m, w.y1_m, w.x2_m, w.y2_m, ax, ay);
  const double d2 = orient(w.x1_m, w.y1_m, w.x2_m, w.y2_m, bx, by);
  const double d3 = orient(ax, ay, bx, by, w.x1_m, w.y1_m);
  const double d4 = orient(ax, ay, bx, by, w.x2_m, w.y2_m);
  return ((d1 > 0) != (d2 > 0)) && ((d3 > 0) != (d4 > 0));
}


}  // namespace

double two_slope_rssi(const RadioParams& rad, double p0_dbm, double n, double d_m) {
  if (d_m <= rad.breakpoint_m) return p0_dbm - 10 * n * std::log10(d_m);
  return p0_dbm - 10 * n * std::log10(rad.breakpoint_m) - 10 * (n + rad.far_exponent_extra) * std::log10(d_m / rad.breakpoint_m);
}

double rician_fade_db(const RadioParams& rad, Random& r) {
  // Unit mean power: a line-of-sight part of power K/(K+1) and a scattered complex Gaussian
  // part of power 1/(K+1).
  const double k = std::pow(10.0, rad.rician_k_db / 10);
  const double los = std::sqrt(k / (k + 1)), scatter = std::sqrt(1 / (2 * (k + 1)));
  const double re = los + scatter * r.gaussian(), im = scatter * r.gaussian();
  return 10 * std::log10(std::max(re * re + im * im, 1e-6));
}

double normal_upper_quantile(double share) {
  if (share <= 0) return 1e9;
  if (share >= 1) return -1e9;
  double lo = -10, hi = 10;
  for (int k = 0; k < 100; ++k) {
    const double mid = (lo + hi) / 2;
    (0.5 * std::erfc(mid / std::sqrt(2.0)) > share ? lo : hi) = mid;
  }
  return (lo + hi) / 2;
}

void simulate_radio(const Scenario& sc, Walker& walker, Random& r, std::vector<LogEvent>* events) {
  const RadioParams& rad = sc.radio;
  const double duration = walker.duration_s();
  std::vector<LogEvent>& ev = *events;
  auto push = [&](double tt, EventType type, double a, double b, double c, double d) {
    ev.push_back(make_event(tt, type, a, b, c, d));
  };
  // Radio: each beacon advertises on 37, 38, 39 every interval + random delay; the receiver
  // scans one channel per scan interval (rotating), listening for the first scan_window of it.
  std::vector<ShadowField> shadow, obstruction;
  std::vector<std::array<ShadowField, 3>> channel;
  for (std::size_t b = 0; b < sc.site.beacons.size(); ++b) {
    shadow.emplace_back(r, rad.shadowing_sigma_db, rad.shadowing_corr_m);
    channel.push_back({ShadowField(r, rad.channel_sigma_db, rad.channel_corr_m),
                       ShadowField(r, rad.channel_sigma_db, rad.channel_corr_m),
                       ShadowField(r, rad.channel_sigma_db, rad.channel_corr_m)});
    obstruction.emplace_back(r, 1.0, rad.nlos_corr_m);
  }
  // A beacon is obstructed where its unit field is above the share's quantile; the excess loss
  // ramps in over a tenth of a standard deviation (some 20 cm at a patch's edge), not a cliff.
  const double nlos_threshold = normal_upper_quantile(rad.nlos_fraction);
  const double receiver_offset = r.gaussian(rad.receiver_offset_db);
  // A multi-floor building (drawn only then, so a one-floor scenario simulates what it did):
  // each beacon's slabs lose floor_loss_db each, plus an offset of its own.
  std::vector<double> slab_offset(sc.site.beacons.size(), 0.0);
  const bool floors = sc.site.multi_floor() || walker.route().multi_floor();
  if (floors) {
    for (double& o : slab_offset) o = r.gaussian(rad.floor_loss_sd_db);
  }
  struct Rx {
    double t;
    std::size_t beacon;
    double rssi;
  };
  std::vector<Rx> received;
  for (std::size_t b = 0; b < sc.site.beacons.size(); ++b) {
    const SiteBeacon& beacon = sc.site.beacons[b];
    const double p0 = beacon.rssi_at_1m_dbm.value_or(-59), n = beacon.path_loss_exponent.value_or(2);
    walker.rewind();
    for (double ta = r.uniform() * rad.adv_interval_s; ta < duration;
         ta += rad.adv_interval_s + r.uniform() * rad.adv_delay_max_s) {
      for (int ch = 0; ch < 3; ++ch) {
        const double tp = ta + 0.0005 * ch;
        const auto interval = static_cast<long>(std::floor(tp / rad.scan_interval_s));
        const bool in_window = tp - static_cast<double>(interval) * rad.scan_interval_s < rad.scan_window_s;
        if (!in_window || interval % 3 != ch) continue;
        if (r.uniform() < rad.miss_probability) continue;
        const Pose p = walker.pose_at(tp);
        const double x = p.x, y = p.y, heading = p.heading;
        const double dx = beacon.x_m - x, dy = beacon.y_m - y;
        // The walker's nearest floor's slabs lie between it and a beacon on another floor.
        const double dz = rad.height_difference_m + (beacon.floor - p.level) * rad.storey_m;
        const double d = std::max(0.1, std::sqrt(dx * dx + dy * dy + dz * dz));
        const int slabs = std::abs(beacon.floor - static_cast<int>(std::lround(p.level)));
        const double nlos = rad.nlos_excess_db * std::clamp((obstruction[b].at(x, y) - nlos_threshold) / 0.1, 0.0, 1.0);
        double rssi = two_slope_rssi(rad, p0, n, d) + receiver_offset + shadow[b].at(x, y) +
                      channel[b][static_cast<std::size_t>(ch)].at(x, y) - nlos + rician_fade_db(rad, r) +
                      r.gaussian(rad.fading_sigma_db);
        const double facing = std::cos(std::atan2(dy, dx) - heading);
        if (facing < 0) rssi += rad.body_loss_db * facing;  // body between walker and beacon
        for (const SiteWall& wall : sc.site.walls) {
          if (wall.floor && *wall.floor != std::lround(p.level)) continue;  // another floor's wall
          if (segments_cross(x, y, beacon.x_m, beacon.y_m, wall)) rssi -= wall.attenuation_db;
        }
        if (slabs > 0) rssi -= slabs * rad.floor_loss_db + slab_offset[b];
        rssi = std::round(rssi);
        if (rssi < rad.sensitivity_dbm) continue;
        received.push_back({tp, b, rssi});
      }
    }
  }
  if (rad.duplicate_filter) {
    // One report per beacon per scan: the first packet of each (beacon, scan) pair. Each
    // beacon's packets are in time order here.
    std::vector<Rx> kept;
    long last_scan = -1;
    std::size_t last_beacon = static_cast<std::size_t>(-1);
    for (const Rx& rx : received) {
      const auto scan = static_cast<long>(std::floor(rx.t / rad.scan_duration_s));
      if (rx.beacon == last_beacon && scan == last_scan) continue;
      last_beacon = rx.beacon;
      last_scan = scan;
      kept.push_back(rx);
    }
    received.swap(kept);
  }
  for (const Rx& rx : received) ev.push_back(make_advert(rx.t, sc.site.beacons[rx.beacon].id, rx.rssi));
  for (double ts = rad.scan_duration_s; ts < duration; ts += rad.scan_duration_s) {
    push(ts, EventType::kScanEnd, 0, 0, 0, 0);
  }
}

}  // namespace indoorfuse::host::sim::model
