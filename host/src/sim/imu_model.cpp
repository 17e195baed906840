// The IMU observing the walker: the device's true orientation (its heading, and the tilt of
// how it is carried), the accelerometer (scale, bias, noise) in that tilted frame, the device's
// fused quaternion (its own yaw reference, drift, gyro scale error, a slow heading wander and a
// slow tilt error) and the three-axis gyroscope.
#include <cmath>
#include <memory>

#include "models.hpp"

namespace indoorfuse::host::sim::model {
namespace {

constexpr double kDeg = kPiD / 180;

/// The device's true orientation over a walk (world from body).
class DeviceAttitude {
 public:
  DeviceAttitude(const Scenario& sc, Random& r) : imu_(sc.imu) {
    align_error_ = r.gaussian(imu_.initial_yaw_error_deg * kDeg);
    sway_phase_ = 2 * kPiD * r.uniform();
    roll_phase_ = 2 * kPiD * r.uniform();
  }
  double yaw(double t, const Pose& p) const {
    // At power-on the device points align_error off the walking direction, then settles.
    const double settle = std::max(0.0, 1.0 - t / 2.0);
    return p.heading + align_error_ * settle;
  }
  QuatD at(double t, const Pose& p) const {
    // Hand: the tilt bobs with each step; pocket: it swings with the leg, once per stride
    // (two steps). The roll sways once per stride either way (the body's lateral sway).
    const bool pocket = imu_.carry == "pocket";
    const double cycles = pocket ? p.step_phase / 2 : p.step_phase;
    const double sway = imu_.tilt_sway_deg * kDeg * p.gait_level;
    const double pitch = imu_.device_pitch_deg * kDeg + sway * std::sin(2 * kPiD * cycles + sway_phase_);
    const double roll = imu_.device_roll_deg * kDeg + 0.3 * sway * std::sin(kPiD * p.step_phase + roll_phase_);
    return QuatD::axis_angle(0, 0, 1, yaw(t, p)) * QuatD::axis_angle(0, 1, 0, pitch) * QuatD::axis_angle(1, 0, 0, roll);
  }

 private:
  const ImuParams& imu_;
  double align_error_ = 0, sway_phase_ = 0, roll_phase_ = 0;
};

/// The building's magnetic field (uT, ENU) at a point 1.1 m above the floor: the Earth's, a
/// smooth bend, and steel dipoles scattered over the walk's area.
class BuildingField {
 public:
  BuildingField(const ImuParams& imu, const Walker& walker, Random& r)
      : smooth_x_(r, imu.mag_smooth_ut, imu.mag_smooth_corr_m),
        smooth_y_(r, imu.mag_smooth_ut, imu.mag_smooth_corr_m),
        smooth_z_(r, imu.mag_smooth_ut, imu.mag_smooth_corr_m) {
    const double dip = imu.mag_dip_deg * kDeg;
    earth_[1] = imu.mag_field_ut * std::cos(dip);
    earth_[2] = -imu.mag_field_ut * std::sin(dip);
    double lo[2], hi[2];
    walker.route().box(lo, hi);
    for (int a = 0; a < 2; ++a) {
      lo[a] -= 3;
      hi[a] += 3;
    }
    const double area = (hi[0] - lo[0]) * (hi[1] - lo[1]);
    const int n = static_cast<int>(std::lround(area / 100 * imu.mag_dipoles_per_100m2));
    for (int k = 0; k < n; ++k) {
      Dipole d;
      d.p[0] = lo[0] + (hi[0] - lo[0]) * r.uniform();
      d.p[1] = lo[1] + (hi[1] - lo[1]) * r.uniform();
      d.p[2] = 3 * r.uniform();  // floor to ceiling
      double m[3] = {r.gaussian(), r.gaussian(), r.gaussian()};
      const double norm = std::sqrt(m[0] * m[0] + m[1] * m[1] + m[2] * m[2]);
      const double strength = imu.mag_dipole_ut_at_1m * std::exp(r.gaussian(0.7)) / 2;
      for (int a = 0; a < 3; ++a) d.m[a] = strength * m[a] / norm;
      dipoles_.push_back(d);
    }
  }
  void at(double x, double y, double* b) const {
    b[0] = earth_[0] + smooth_x_.at(x, y);
    b[1] = earth_[1] + smooth_y_.at(x, y);
    b[2] = earth_[2] + smooth_z_.at(x, y);
    const double p[3] = {x, y, 1.1};
    for (const Dipole& d : dipoles_) {
      // B = (3 (m . u) u - m) / r^3, m scaled so that the on-axis field at 1 m is 2 |m|.
      double u[3] = {p[0] - d.p[0], p[1] - d.p[1], p[2] - d.p[2]};
      const double dist = std::max(0.3, std::sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2]));
      for (double& c : u) c /= dist;
      const double mu = d.m[0] * u[0] + d.m[1] * u[1] + d.m[2] * u[2];
      const double r3 = dist * dist * dist;
      for (int a = 0; a < 3; ++a) b[a] += (3 * mu * u[a] - d.m[a]) / r3;
    }
  }

 private:
  struct Dipole {
    double p[3], m[3];
  };
  ShadowField smooth_x_, smooth_y_, smooth_z_;
  double earth_[3] = {0, 0, 0};
  std::vector<Dipole> dipoles_;
};

void simulate_magnetometer(const Scenario& sc, Walker& walker, const DeviceAttitude& attitude,
                           const BuildingField& field, Random& r, std::vector<LogEvent>* events) {
  const ImuParams& imu = sc.imu;
  double hard_iron[3];
  for (double& h : hard_iron) h = r.gaussian(imu.mag_hard_iron_ut);
  const int n = static_cast<int>(walker.duration_s() * imu.mag_rate_hz);
  walker.rewind();
  for (int k = 0; k < n; ++k) {
    const double tt = k / imu.mag_rate_hz;
    const Pose p = walker.pose_at(tt);
    double b_world[3], b_body[3];
    field.at(p.x, p.y, b_world);
    attitude.at(tt, p).conjugate().rotate(b_world, b_body);
    double meas[3];
    for (int a = 0; a < 3; ++a) meas[a] = b_body[a] + hard_iron[a] + r.gaussian(imu.mag_noise_ut);
    events->push_back(make_event(tt, EventType::kMagnetometer, meas[0], meas[1], meas[2], 0));
  }
}

/// The barometer: an isothermal atmosphere (scale height R T / g, T = 288.15 K: the engine's
/// international formula is another model) at the device, 1.1 m above the walker's floor, over
/// a sea-level pressure that drifts as a random walk, with noise and 0.01 hPa steps.
void simulate_barometer(const Scenario& sc, Walker& walker, Random& r, std::vector<LogEvent>* events) {
  const ImuParams& imu = sc.imu;
  constexpr double kScaleHeightM = 287.05 * 288.15 / kG;
  double p0 = 1013.25 + r.gaussian(10.0);
  const double dt = 1 / imu.pressure_rate_hz;
  const double drift_sd = imu.pressure_drift_hpa_per_h * std::sqrt(dt / 3600);
  const int n = static_cast<int>(walker.duration_s() * imu.pressure_rate_hz);
  walker.rewind();
  for (int k = 0; k < n; ++k) {
    const double tt = k * dt;
    const Pose p = walker.pose_at(tt);
    const double z = p.level * sc.radio.storey_m + 1.1;
    const double hpa = p0 * std::exp(-z / kScaleHeightM) + r.gaussian(imu.pressure_noise_hpa);
    events->push_back(make_event(tt, EventType::kPressure, std::round(hpa * 100) / 100, 0, 0, 0));
    p0 += r.gaussian(drift_sd);
  }
}

}  // namespace

void simulate_imu(const Scenario& sc, Walker& walker, Random& r, double start_heading, std::vector<LogEvent>* events) {
  const ImuParams& imu = sc.imu;
  const double duration = walker.duration_s();
  std::vector<LogEvent>& ev = *events;
  auto push = [&](double tt, EventType type, double a, double b, double c, double d) {
    ev.push_back(make_event(tt, type, a, b, c, d));
  };
  // IMU errors, fixed per run.
  double accel_bias[3], scale[3], gyro_bias[3];
  for (double& b : accel_bias) b = r.gaussian(imu.accel_bias_mps2);
  for (double& s : scale) s = 1 + r.gaussian(imu.accel_scale_error);
  for (double& b : gyro_bias) b = r.gaussian(imu.gyro_bias_rps);
  const DeviceAttitude attitude(sc, r);
  const double ref_yaw = 2 * kPiD * r.uniform();  // the DMP's own, arbitrary yaw reference
  const double drift_rps = (r.uniform() < 0.5 ? -1 : 1) * imu.yaw_drift_deg_per_min * kDeg / 60;
  const double yaw_scale = 1 + r.gaussian(imu.yaw_scale_error);
  const SlowError wander(r, imu.yaw_wander_deg * kDeg, imu.yaw_wander_corr_s);
  const SlowError tilt_error_x(r, imu.quat_tilt_error_deg * kDeg, imu.tilt_error_corr_s);
  const SlowError tilt_error_y(r, imu.quat_tilt_error_deg * kDeg, imu.tilt_error_corr_s);

  // Accelerometer: the specific force (acceleration plus the gravity reaction) in the tilted
  // device frame; the lever arm of the device's own swing is left out.
  const int n_accel = static_cast<int>(duration * imu.accel_rate_hz);
  for (int k = 0; k < n_accel; ++k) {
    const double tt = k / imu.accel_rate_hz;
    const Pose p = walker.pose_at(tt);
    const double alat = p.walking ? sc.walker.sway_mps2 * std::sin(kPiD * tt / walker.step_period_s()) : 0;
    const double f_world[3] = {p.a_fwd * std::cos(p.heading) - alat * std::sin(p.heading),
                               p.a_fwd * std::sin(p.heading) + alat * std::cos(p.heading), p.a_z + kG};
    double f_body[3];
    attitude.at(tt, p).conjugate().rotate(f_world, f_body);
    double meas[3];
    for (int a = 0; a < 3; ++a) meas[a] = scale[a] * f_body[a] + accel_bias[a] + r.gaussian(imu.accel_noise_mps2);
    push(tt, EventType::kAccel, meas[0], meas[1], meas[2], 0);
  }
  // A magnetically referenced rotation vector needs the building's field (from a stream of its
  // own, drawn only then, so a game rotation vector simulates what it always did).
  const bool magnetic_reference = imu.quat_mag_time_constant_s > 0;
  std::unique_ptr<BuildingField> field;
  Random rf(magnetic_reference ? static_cast<std::uint64_t>(r.uniform() * 9007199254740992.0) : 0);
  if (magnetic_reference) field = std::make_unique<BuildingField>(imu, walker, rf);
  // The fused quaternion. A game rotation vector: the true orientation seen from the DMP's own
  // yaw reference, with a heading error (gyro scale error on every turn, drift, a slow wander,
  // noise). A rotation vector: referenced to magnetic north (the map's +y), its yaw error
  // integrating the gyro's (scale error, drift) and pulled with the time constant towards where
  // the local field points: a complementary filter's error, bounded by the building's field
  // rather than growing. Both with a slow tilt error, applied in the world frame.
  const int n_quat = static_cast<int>(duration * imu.quat_rate_hz);
  walker.rewind();
  double unwrapped = 0, prev_q_yaw = 0, magnetic_error = 0;
  for (int k = 0; k < n_quat; ++k) {
    const double tt = k / imu.quat_rate_hz;
    const Pose p = walker.pose_at(tt);
    const double yaw_now = attitude.yaw(tt, p);
    const double turned = k == 0 ? 0 : std::remainder(yaw_now - prev_q_yaw, 2 * kPiD);
    unwrapped = k == 0 ? yaw_now : unwrapped + turned;
    prev_q_yaw = yaw_now;
    double yaw_error = 0;
    if (magnetic_reference) {
      // Where the local field's horizontal part points, east of north: the yaw the device
      // believes north to be at (tilt compensated perfectly).
      double b[3];
      field->at(p.x, p.y, b);
      const double deflection = std::atan2(b[0], b[1]);
      const double dt = 1 / imu.quat_rate_hz;
      if (k == 0) {
        magnetic_error = deflection;
      } else {
        magnetic_error += (yaw_scale - 1) * turned + drift_rps * dt;
        magnetic_error += std::remainder(deflection - magnetic_error, 2 * kPiD) * dt / imu.quat_mag_time_constant_s;
      }
      yaw_error = magnetic_error + r.gaussian(imu.quat_noise_rad);
    } else {
      yaw_error = ref_yaw + (yaw_scale - 1) * (unwrapped - start_heading) + drift_rps * tt + wander.at(tt) +
                  r.gaussian(imu.quat_noise_rad);
    }
    const double ex = tilt_error_x.at(tt) + r.gaussian(imu.quat_noise_rad);
    const double ey = tilt_error_y.at(tt) + r.gaussian(imu.quat_noise_rad);
    const QuatD q = QuatD::axis_angle(0, 0, 1, yaw_error) * QuatD::axis_angle(1, 0, 0, ex) *
                    QuatD::axis_angle(0, 1, 0, ey) * attitude.at(tt, p);
    const double sign = q.w < 0 ? -1 : 1;  // the hemisphere a DMP reports
    push(tt, EventType::kQuat, sign * q.w, sign * q.x, sign * q.y, sign * q.z);
  }
  // Gyroscope: the body rates of the true orientation (from consecutive samples), with the
  // scale error, a bias per axis and noise.
  const int n_gyro = static_cast<int>(duration * imu.gyro_rate_hz);
  walker.rewind();
  QuatD prev;
  for (int k = 0; k < n_gyro; ++k) {
    const double tt = k / imu.gyro_rate_hz;
    const QuatD q = attitude.at(tt, walker.pose_at(tt));
    double rate[3] = {0, 0, 0};
    if (k > 0) {
      QuatD d = prev.conjugate() * q;  // body-frame rotation over the sample
      if (d.w < 0) d = {-d.w, -d.x, -d.y, -d.z};
      const double vn = std::sqrt(d.x * d.x + d.y * d.y + d.z * d.z);
      const double angle = 2 * std::atan2(vn, d.w);
      if (vn > 0) {
        rate[0] = d.x / vn * angle * imu.gyro_rate_hz;
        rate[1] = d.y / vn * angle * imu.gyro_rate_hz;
        rate[2] = d.z / vn * angle * imu.gyro_rate_hz;
      }
    }
    prev = q;
    // Noise drawn in a fixed order, not in an argument list's unspecified one, so that every
    // compiler simulates the same log.
    const double noise_z = r.gaussian(imu.gyro_noise_rps);
    const double noise_y = r.gaussian(imu.gyro_noise_rps);
    const double noise_x = r.gaussian(imu.gyro_noise_rps);
    push(tt, EventType::kGyro, rate[0] * yaw_scale + gyro_bias[0] + noise_x, rate[1] * yaw_scale + gyro_bias[1] + noise_y,
         rate[2] * yaw_scale + gyro_bias[2] + noise_z, 0);
  }
  if (imu.pressure_rate_hz > 0) {
    Random rp(static_cast<std::uint64_t>(r.uniform() * 9007199254740992.0));
    simulate_barometer(sc, walker, rp, events);
  }
  if (imu.mag_rate_hz > 0) {
    // Drawn from a stream of its own (seeded from the run's only when there is a magnetometer,
    // so a scenario without one simulates what it always did).
    Random rm(static_cast<std::uint64_t>(r.uniform() * 9007199254740992.0));
    if (field) {
      simulate_magnetometer(sc, walker, attitude, *field, rm, events);  // the rotation vector's field
    } else {
      const BuildingField own(imu, walker, rm);
      simulate_magnetometer(sc, walker, attitude, own, rm, events);
    }
  }
}

}  // namespace indoorfuse::host::sim::model
