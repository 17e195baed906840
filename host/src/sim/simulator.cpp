#include "indoorfuse/host/sim/simulator.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>

#include "indoorfuse/base/quaternion.hpp"
#include "indoorfuse/base/rng.hpp"
#include "indoorfuse/rssi/rssi_smoother.hpp"

namespace indoorfuse::host::sim {
namespace {

constexpr double kG = 9.80665;
constexpr double kPiD = 3.14159265358979323846;

/// Deterministic normal variates in double (the core Rng draws in Real).
class Random {
 public:
  explicit Random(std::uint64_t seed) : rng_(seed) {}
  double uniform() {
    const std::uint64_t hi = rng_.next_u32(), lo = rng_.next_u32();
    return static_cast<double>((hi << 21) ^ lo) / 9007199254740992.0;  // 2^53
  }
  double gaussian() {
    double u = 0, v = 0, s = 0;
    do {
      u = 2 * uniform() - 1;
      v = 2 * uniform() - 1;
      s = u * u + v * v;
    } while (s >= 1 || s == 0);
    return u * std::sqrt(-2 * std::log(s) / s);
  }
  double gaussian(double sd) { return sd * gaussian(); }

 private:
  Rng rng_;
};

/// A stationary Gaussian random field over the plane with squared-exponential correlation of
/// length `corr_m`: the spectral (random-cosine) method with 64 components. Position-correlated
/// like real shadowing, so revisiting a spot sees the same value.
class ShadowField {
 public:
  ShadowField(Random& r, double sigma, double corr_m) : sigma_(sigma) {
    for (auto& c : comps_) {
      c.kx = r.gaussian() / corr_m;
      c.ky = r.gaussian() / corr_m;
      c.phase = 2 * kPiD * r.uniform();
    }
  }
  double at(double x, double y) const {
    double s = 0;
    for (const auto& c : comps_) s += std::cos(c.kx * x + c.ky * y + c.phase);
    return sigma_ * std::sqrt(2.0 / static_cast<double>(comps_.size())) * s;
  }

 private:
  struct Comp {
    double kx, ky, phase;
  };
  double sigma_;
  std::array<Comp, 64> comps_{};
};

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

/// The walked route as a polyline with cumulative lengths.
struct Route {
  std::vector<double> x, y, s;  // vertices and arc length at each
  std::vector<double> pause;    // pause at each vertex
  double length() const { return s.back(); }
  void at(double arc, double* px, double* py, double* heading, double blend) const {
    arc = std::clamp(arc, 0.0, length());
    std::size_t i = 1;
    while (i + 1 < s.size() && s[i] < arc) ++i;
    const double seg = s[i] - s[i - 1];
    const double f = seg > 0 ? (arc - s[i - 1]) / seg : 0;
    *px = x[i - 1] + f * (x[i] - x[i - 1]);
    *py = y[i - 1] + f * (y[i] - y[i - 1]);
    const double h = std::atan2(y[i] - y[i - 1], x[i] - x[i - 1]);
    *heading = h;
    // Smooth the turn: blend towards the next segment's heading near its start vertex.
    if (i + 1 < s.size() && s[i] - arc < blend / 2) {
      const double hn = std::atan2(y[i + 1] - y[i], x[i + 1] - x[i]);
      double dh = std::remainder(hn - h, 2 * kPiD);
      const double w = (blend / 2 - (s[i] - arc)) / blend;  // 0 .. 0.5
      *heading = h + dh * w;
    } else if (i > 1 && arc - s[i - 1] < blend / 2) {
      const double hp = std::atan2(y[i - 1] - y[i - 2], x[i - 1] - x[i - 2]);
      double dh = std::remainder(h - hp, 2 * kPiD);
      const double w = 0.5 + (arc - s[i - 1]) / blend;  // 0.5 .. 1
      *heading = hp + dh * w;
    }
  }
};

Route make_route(const Scenario& sc) {
  Route r;
  for (int loop = 0; loop < sc.loops; ++loop) {
    for (std::size_t k = 0; k < sc.path.size(); ++k) {
      if (loop > 0 && k == 0) continue;  // a loop's first vertex is the previous loop's last
      r.x.push_back(sc.path[k].x_m);
      r.y.push_back(sc.path[k].y_m);
      r.pause.push_back(sc.path[k].pause_s);
      const double d = r.s.empty() ? 0 : std::hypot(r.x.back() - r.x[r.x.size() - 2], r.y.back() - r.y[r.y.size() - 2]);
      r.s.push_back(r.s.empty() ? 0 : r.s.back() + d);
    }
  }
  return r;
}

/// The walker's gait as a timeline of steps and pauses.
struct Step {
  double t0, t1;       // start and end time
  double s0, s1;       // arc length at start and end
  double length;       // s1 - s0
  double swing;        // vertical acceleration peak-to-trough of this step
};

Site engine_site_of(const Scenario& sc, Random& r) {
  Site s = sc.site;
  for (SiteBeacon& b : s.beacons) {
    if (sc.engine_exponent != "true") b.path_loss_exponent = sc.engine_exponent_value;
    if (sc.engine_p0_error_db > 0) b.rssi_at_1m_dbm = *b.rssi_at_1m_dbm + r.gaussian(sc.engine_p0_error_db);
    b.shadowing_sigma_db = std::nullopt;
  }
  return s;
}

SimulationOutput simulate_sweep(const Scenario& sc, std::uint64_t seed) {
  Random r(seed);
  SimulationOutput out;
  out.engine_site = engine_site_of(sc, r);
  for (const SiteBeacon& b : sc.site.beacons) {
    const double p0 = b.rssi_at_1m_dbm.value_or(-59), n = b.path_loss_exponent.value_or(2);
    for (double d : sc.sweep_distances_m) {
      // One spot per distance: its shadowing is fixed while the readings are taken there.
      const double spot = r.gaussian(sc.radio.shadowing_sigma_db);
      rssi::RssiSmoother smoother;
      for (int k = 0; k < sc.sweep_readings; ++k) {
        // Drawn in a fixed order, not in an expression's unspecified one.
        const double channel = r.gaussian(sc.radio.channel_sigma_db);
        const double fading = r.gaussian(sc.radio.fading_sigma_db);
        double rssi = p0 - 10 * n * std::log10(d) + spot + channel + fading;
        rssi = std::round(rssi);
        (void)smoother.update(0, static_cast<Real>(rssi), Timestamp::from_us(k * 1000000LL));
        rssi::SmoothedRssi s;
        (void)smoother.smoothed(0, Timestamp::from_us(k * 1000000LL), &s);
        char row[160];
        std::snprintf(row, sizeof row, "%s,%.3f,%.0f,%.4f", b.id.c_str(), d, rssi, static_cast<double>(s.rssi_dbm));
        out.sweep_csv_rows.push_back(row);
      }
    }
  }
  return out;
}

}  // namespace

SimulationOutput simulate(const Scenario& sc, std::uint64_t seed) {
  if (sc.kind == "pathloss_sweep") return simulate_sweep(sc, seed);
  Random r(seed);
  SimulationOutput out;
  out.engine_site = engine_site_of(sc, r);
  const Route route = make_route(sc);
  const WalkerParams& w = sc.walker;
  const ImuParams& imu = sc.imu;
  const RadioParams& rad = sc.radio;
  const double step_period = 60.0 / w.cadence_spm;

  // Gait timeline: steps along the route, pausing at vertices that ask for it.
  std::vector<Step> steps;
  double t = 0, s = 0;
  std::size_t next_vertex = 1;
  if (!route.pause.empty() && route.pause[0] > 0) t += route.pause[0];
  while (s < route.length() - 1e-9) {
    double len = std::max(0.2, w.step_length_m + r.gaussian(w.step_length_sd_m));
    len = std::min(len, route.length() - s);
    if (next_vertex < route.s.size() && s + len >= route.s[next_vertex] - 1e-9 && route.pause[next_vertex] > 0) {
      len = route.s[next_vertex] - s;  // stop at the vertex
    }
    const double swing = std::pow(std::max(len, 0.05) / w.kappa_true, 4);
    steps.push_back({t, t + step_period, s, s + len, len, swing});
    t += step_period;
    s += len;
    while (next_vertex < route.s.size() && route.s[next_vertex] <= s + 1e-9) {
      t += route.pause[next_vertex];
      ++next_vertex;
    }
  }
  const double duration = t + 1.0;
  out.duration_s = duration;
  out.true_steps = static_cast<int>(steps.size());

  // Walker state at time t: arc length, and the vertical/forward/lateral gait accelerations.
  std::size_t cursor = 0;
  auto walker_at = [&](double tt, double* arc, double* a_z, double* a_fwd, bool* walking) {
    while (cursor + 1 < steps.size() && steps[cursor].t1 <= tt) ++cursor;
    while (cursor > 0 && steps[cursor].t0 > tt) --cursor;
    *a_z = *a_fwd = 0;
    *walking = false;
    if (steps.empty() || tt < steps.front().t0) {
      *arc = 0;
      return;
    }
    const Step& st = steps[cursor];
    if (tt >= st.t1) {
      *arc = st.s1;
      return;
    }
    const double phase = (tt - st.t0) / step_period;
    // Smooth progress within the step, vertical bounce sin(2 pi phase) of half the swing.
    *arc = st.s0 + st.length * (phase - std::sin(2 * kPiD * phase) / (2 * kPiD));
    *a_z = 0.5 * st.swing * std::sin(2 * kPiD * phase);
    *a_fwd = 0.25 * st.swing * std::cos(2 * kPiD * phase);
    *walking = true;
  };

  // The walker's pose at time t: gait state and where on the route it is.
  struct Pose {
    double arc = 0, a_z = 0, a_fwd = 0, x = 0, y = 0, heading = 0;
    bool walking = false;
  };
  auto pose_at = [&](double tt) {
    Pose p;
    walker_at(tt, &p.arc, &p.a_z, &p.a_fwd, &p.walking);
    route.at(p.arc, &p.x, &p.y, &p.heading, w.turn_blend_m);
    return p;
  };

  double start_x = 0, start_y = 0, start_heading = 0;
  route.at(0, &start_x, &start_y, &start_heading, w.turn_blend_m);
  out.initial_heading_rad = start_heading;

  // IMU errors, fixed per run.
  const Vec3 accel_bias{static_cast<Real>(r.gaussian(imu.accel_bias_mps2)), static_cast<Real>(r.gaussian(imu.accel_bias_mps2)),
                        static_cast<Real>(r.gaussian(imu.accel_bias_mps2))};
  const double scale[3] = {1 + r.gaussian(imu.accel_scale_error), 1 + r.gaussian(imu.accel_scale_error),
                           1 + r.gaussian(imu.accel_scale_error)};
  const double gyro_bias_z = r.gaussian(imu.gyro_bias_rps);
  const double align_error = r.gaussian(imu.initial_yaw_error_deg * kPiD / 180);
  const double ref_yaw = 2 * kPiD * r.uniform();  // the DMP's own, arbitrary yaw reference
  const double drift_rps = (r.uniform() < 0.5 ? -1 : 1) * imu.yaw_drift_deg_per_min * kPiD / 180 / 60;
  const double yaw_scale = 1 + r.gaussian(imu.yaw_scale_error);

  auto device_yaw = [&](double tt, double walking_heading) {
    // At power-on the device points align_error off the walking direction, then settles.
    const double settle = std::max(0.0, 1.0 - tt / 2.0);
    return walking_heading + align_error * settle;
  };

  std::vector<LogEvent>& ev = out.events;
  auto push = [&](double tt, EventType type, double a, double b, double c, double d) {
    ev.push_back(make_event(tt, type, a, b, c, d));
  };

  // Accelerometer and quaternion at their rates.
  const int n_accel = static_cast<int>(duration * imu.accel_rate_hz);
  for (int k = 0; k < n_accel; ++k) {
    const double tt = k / imu.accel_rate_hz;
    const Pose p = pose_at(tt);
    const double yaw = device_yaw(tt, p.heading);
    const double alat = p.walking ? w.sway_mps2 * std::sin(kPiD * tt / step_period) : 0;
    // World-frame acceleration (forward along the walking direction) plus the gravity reaction.
    const double ax_w = p.a_fwd * std::cos(p.heading) - alat * std::sin(p.heading);
    const double ay_w = p.a_fwd * std::sin(p.heading) + alat * std::cos(p.heading);
    const Quaternion enu_q_body = Quaternion::from_yaw(static_cast<Real>(yaw));
    const Vec3 f_body = enu_q_body.conjugate().rotate({static_cast<Real>(ax_w), static_cast<Real>(ay_w), static_cast<Real>(p.a_z + kG)});
    const double meas[3] = {scale[0] * static_cast<double>(f_body.x) + static_cast<double>(accel_bias.x) + r.gaussian(imu.accel_noise_mps2),
                            scale[1] * static_cast<double>(f_body.y) + static_cast<double>(accel_bias.y) + r.gaussian(imu.accel_noise_mps2),
                            scale[2] * static_cast<double>(f_body.z) + static_cast<double>(accel_bias.z) + r.gaussian(imu.accel_noise_mps2)};
    push(tt, EventType::kAccel, meas[0], meas[1], meas[2], 0);
  }
  const int n_quat = static_cast<int>(duration * imu.quat_rate_hz);
  cursor = 0;
  double unwrapped = 0, prev_q_yaw = 0;
  for (int k = 0; k < n_quat; ++k) {
    const double tt = k / imu.quat_rate_hz;
    // The fused yaw integrates the gyro, so a gyro scale error scales every turn.
    const double yaw_now = device_yaw(tt, pose_at(tt).heading);
    unwrapped = k == 0 ? yaw_now : unwrapped + std::remainder(yaw_now - prev_q_yaw, 2 * kPiD);
    prev_q_yaw = yaw_now;
    const double reported = ref_yaw + yaw_now + (yaw_scale - 1) * (unwrapped - start_heading) +
                            drift_rps * tt + r.gaussian(imu.quat_noise_rad);
    const Quaternion q = Quaternion::from_yaw(static_cast<Real>(reported));
    push(tt, EventType::kQuat, static_cast<double>(q.w), static_cast<double>(q.x), static_cast<double>(q.y), static_cast<double>(q.z));
  }
  // Gyroscope: the yaw rate (finite difference of the device yaw) plus bias and noise.
  const int n_gyro = static_cast<int>(duration * imu.gyro_rate_hz);
  cursor = 0;
  double prev_yaw = 0;
  for (int k = 0; k < n_gyro; ++k) {
    const double tt = k / imu.gyro_rate_hz;
    const double yaw = device_yaw(tt, pose_at(tt).heading);
    const double rate = k == 0 ? 0 : std::remainder(yaw - prev_yaw, 2 * kPiD) * imu.gyro_rate_hz;
    prev_yaw = yaw;
    // Noise drawn in a fixed order, not in an argument list's unspecified one, so that every
    // compiler simulates the same log (z, y, x: the order the committed logs were made in).
    const double noise_z = r.gaussian(imu.gyro_noise_rps);
    const double noise_y = r.gaussian(imu.gyro_noise_rps);
    const double noise_x = r.gaussian(imu.gyro_noise_rps);
    push(tt, EventType::kGyro, noise_x, noise_y, rate * yaw_scale + gyro_bias_z + noise_z, 0);
  }
  // Ground truth: position at 10 Hz, each step at its end.
  cursor = 0;
  for (int k = 0; k <= static_cast<int>(duration * 10); ++k) {
    const double tt = k / 10.0;
    const Pose p = pose_at(tt);
    push(tt, EventType::kTruthPos, p.x, p.y, 0, 0);
  }
  for (const Step& st : steps) push(st.t1, EventType::kTruthStep, st.length, 0, 0, 0);

  // Radio: each beacon advertises on 37, 38, 39 every interval + random delay; the receiver
  // scans one channel per scan interval (rotating), listening for the first scan_window of it.
  std::vector<ShadowField> shadow;
  std::vector<std::array<ShadowField, 3>> channel;
  for (std::size_t b = 0; b < sc.site.beacons.size(); ++b) {
    shadow.emplace_back(r, rad.shadowing_sigma_db, rad.shadowing_corr_m);
    channel.push_back({ShadowField(r, rad.channel_sigma_db, rad.channel_corr_m),
                       ShadowField(r, rad.channel_sigma_db, rad.channel_corr_m),
                       ShadowField(r, rad.channel_sigma_db, rad.channel_corr_m)});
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
    cursor = 0;
    for (double ta = r.uniform() * rad.adv_interval_s; ta < duration;
         ta += rad.adv_interval_s + r.uniform() * rad.adv_delay_max_s) {
      for (int ch = 0; ch < 3; ++ch) {
        const double tp = ta + 0.0005 * ch;
        const auto interval = static_cast<long>(std::floor(tp / rad.scan_interval_s));
        const bool in_window = tp - static_cast<double>(interval) * rad.scan_interval_s < rad.scan_window_s;
        if (!in_window || interval % 3 != ch) continue;
        if (r.uniform() < rad.miss_probability) continue;
        const Pose p = pose_at(tp);
        const double x = p.x, y = p.y, heading = p.heading;
        const double dx = beacon.x_m - x, dy = beacon.y_m - y;
        const double d = std::max(0.1, std::sqrt(dx * dx + dy * dy + rad.height_difference_m * rad.height_difference_m));
        double rssi = p0 - 10 * n * std::log10(d) + shadow[b].at(x, y) + channel[b][static_cast<std::size_t>(ch)].at(x, y) +
                      r.gaussian(rad.fading_sigma_db);
        const double facing = std::cos(std::atan2(dy, dx) - heading);
        if (facing < 0) rssi += rad.body_loss_db * facing;  // body between walker and beacon
        for (const SiteWall& wall : sc.site.walls) {
          if (segments_cross(x, y, beacon.x_m, beacon.y_m, wall)) rssi -= wall.attenuation_db;
        }
        rssi = std::round(rssi);
        if (rssi < rad.sensitivity_dbm) continue;
        received.push_back({tp, b, rssi});
      }
    }
  }
  for (const Rx& rx : received) ev.push_back(make_advert(rx.t, sc.site.beacons[rx.beacon].id, rx.rssi));
  for (double ts = rad.scan_duration_s; ts < duration; ts += rad.scan_duration_s) {
    push(ts, EventType::kScanEnd, 0, 0, 0, 0);
  }
  std::stable_sort(ev.begin(), ev.end(), [](const LogEvent& a, const LogEvent& b) { return a.t_s < b.t_s; });
  return out;
}

}  // namespace indoorfuse::host::sim
