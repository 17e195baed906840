// The simulator (docs/simulation.md): a scenario's walk observed by an IMU and a radio of its
// own models (models.hpp: walker.cpp, imu_model.cpp, radio_model.cpp), not the engine's.
#include "indoorfuse/host/sim/simulator.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "indoorfuse/host/io/finite_output.hpp"
#include "indoorfuse/rssi/rssi_smoother.hpp"
#include "models.hpp"

namespace indoorfuse::host::sim {
namespace {

using model::Random;

Site engine_site_of(const Scenario& sc, Random& r) {
  Site s = sc.site;
  for (SiteBeacon& b : s.beacons) {
    if (sc.engine_exponent != "true") b.path_loss_exponent = sc.engine_exponent_value;
    if (sc.engine_p0_error_db > 0)
      b.rssi_at_1m_dbm = *b.rssi_at_1m_dbm + r.gaussian(sc.engine_p0_error_db);
    b.shadowing_sigma_db = std::nullopt;
    // Surveyed with a tape: the engine's beacon positions are off by a few centimetres (a
    // beacon the scenario names: by its own sd; the draws are the same either way).
    const auto own = sc.engine_position_error_by_beacon_m.find(b.id);
    const double sd = own != sc.engine_position_error_by_beacon_m.end()
                          ? own->second
                          : sc.engine_position_error_m;
    b.x_m += r.gaussian(sd);
    b.y_m += r.gaussian(sd);
  }
  return s;
}

SimulationOutput simulate_sweep(const Scenario& sc, std::uint64_t seed) {
  Random r(seed);
  SimulationOutput out;
  out.engine_site = engine_site_of(sc, r);
  // The sweep's receiver has its own gain offset; the room it is taken in has its own exponent
  // per beacon (sc.calibration); it is line of sight (no obstructed patches).
  const double receiver_offset = r.gaussian(sc.radio.receiver_offset_db);
  for (const SiteBeacon& b : sc.site.beacons) {
    const double p0 = b.rssi_at_1m_dbm.value_or(-59);
    const double n =
        std::max(0.5, b.path_loss_exponent.value_or(2) + r.gaussian(sc.calibration.exponent_sd));
    for (double d : sc.sweep_distances_m) {
      // One spot per distance: its shadowing is fixed while the readings are taken there, and
      // so is whether the surveyor's body is between the receiver and the beacon.
      const double spot = r.gaussian(sc.radio.shadowing_sigma_db);
      const double body =
          r.uniform() < sc.calibration.body_loss_share ? sc.radio.body_loss_db : 0.0;
      rssi::RssiSmoother smoother;
      for (int k = 0; k < sc.sweep_readings; ++k) {
        // Drawn in a fixed order, not in an expression's unspecified one.
        const double channel = r.gaussian(sc.radio.channel_sigma_db);
        const double fade = model::rician_fade_db(sc.radio, r);
        const double noise = r.gaussian(sc.radio.fading_sigma_db);
        double rssi = model::two_slope_rssi(sc.radio, p0, n, d) + receiver_offset + spot - body +
                      channel + fade + noise;
        rssi = std::round(rssi);
        (void)smoother.update(0, static_cast<Real>(rssi), Timestamp::from_us(k * 1000000LL));
        rssi::SmoothedRssi s;
        (void)smoother.smoothed(0, Timestamp::from_us(k * 1000000LL), &s);
        require_finite(rssi, "a simulated RSSI of beacon '" + b.id + "'");
        require_finite(static_cast<double>(s.rssi_dbm), "a smoothed RSSI of beacon '" + b.id + "'");
        char row[160];
        std::snprintf(row, sizeof row, "%s,%.3f,%.0f,%.4f", b.id.c_str(), d, rssi,
                      static_cast<double>(s.rssi_dbm));
        out.sweep_csv_rows.push_back(row);
      }
    }
  }
  return out;
}

}  // namespace

SimulationOutput simulate(const Scenario& sc, std::uint64_t seed) {
  if (sc.kind == "pathloss_sweep") return simulate_sweep(sc, seed);
  // The draws come in a fixed order (the engine site, the gait, the IMU's errors and noise,
  // the radio), so a seed gives the same log on every compiler.
  Random r(seed);
  SimulationOutput out;
  out.engine_site = engine_site_of(sc, r);
  model::Walker walker(sc, r);
  out.duration_s = walker.duration_s();
  out.true_steps = static_cast<int>(walker.steps().size());
  double start_x = 0, start_y = 0, start_heading = 0;
  walker.route().at(0, &start_x, &start_y, &start_heading, sc.walker.turn_blend_m);
  out.initial_heading_rad = start_heading;

  model::simulate_imu(sc, walker, r, start_heading, &out.events);
  // Ground truth: position at 10 Hz, each step at its end.
  walker.rewind();
  for (int k = 0; k <= static_cast<int>(walker.duration_s() * 10); ++k) {
    const double tt = k / 10.0;
    const model::Pose p = walker.pose_at(tt);
    out.events.push_back(make_event(tt, EventType::kTruthPos, p.x, p.y, 0, 0));
  }
  if (walker.route().multi_floor() || sc.site.multi_floor()) {
    // The true floor (the nearest one on stairs), at the start and at each change.
    walker.rewind();
    long floor = 0;
    for (int k = 0; k <= static_cast<int>(walker.duration_s() * 10); ++k) {
      const double tt = k / 10.0;
      const long f = std::lround(walker.pose_at(tt).level);
      if (k == 0 || f != floor)
        out.events.push_back(
            make_event(tt, EventType::kTruthFloor, static_cast<double>(f), 0, 0, 0));
      floor = f;
    }
  }
  for (const model::Step& st : walker.steps())
    out.events.push_back(make_event(st.t1, EventType::kTruthStep, st.length, 0, 0, 0));
  model::simulate_radio(sc, walker, r, &out.events);
  std::stable_sort(out.events.begin(), out.events.end(),
                   [](const LogEvent& a, const LogEvent& b) { return a.t_s < b.t_s; });
  return out;
}

}  // namespace indoorfuse::host::sim
