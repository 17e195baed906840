// The IMU observing the walker: accelerometer (scale, bias, noise), the device's fused
// quaternion (its own yaw reference, drift and gyro scale error) and the gyroscope.
#include <cmath>

#include "indoorfuse/base/quaternion.hpp"
#include "models.hpp"

namespace indoorfuse::host::sim::model {

void simulate_imu(const Scenario& sc, Walker& walker, Random& r, double start_heading, std::vector<LogEvent>* events) {
  const ImuParams& imu = sc.imu;
  const double duration = walker.duration_s();
  std::vector<LogEvent>& ev = *events;
  auto push = [&](double tt, EventType type, double a, double b, double c, double d) {
    ev.push_back(make_event(tt, type, a, b, c, d));
  };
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


  // Accelerometer and quaternion at their rates.
  const int n_accel = static_cast<int>(duration * imu.accel_rate_hz);
  for (int k = 0; k < n_accel; ++k) {
    const double tt = k / imu.accel_rate_hz;
    const Pose p = walker.pose_at(tt);
    const double yaw = device_yaw(tt, p.heading);
    const double alat = p.walking ? sc.walker.sway_mps2 * std::sin(kPiD * tt / walker.step_period_s()) : 0;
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
  walker.rewind();
  double unwrapped = 0, prev_q_yaw = 0;
  for (int k = 0; k < n_quat; ++k) {
    const double tt = k / imu.quat_rate_hz;
    // The fused yaw integrates the gyro, so a gyro scale error scales every turn.
    const double yaw_now = device_yaw(tt, walker.pose_at(tt).heading);
    unwrapped = k == 0 ? yaw_now : unwrapped + std::remainder(yaw_now - prev_q_yaw, 2 * kPiD);
    prev_q_yaw = yaw_now;
    const double reported = ref_yaw + yaw_now + (yaw_scale - 1) * (unwrapped - start_heading) +
                            drift_rps * tt + r.gaussian(imu.quat_noise_rad);
    const Quaternion q = Quaternion::from_yaw(static_cast<Real>(reported));
    push(tt, EventType::kQuat, static_cast<double>(q.w), static_cast<double>(q.x), static_cast<double>(q.y), static_cast<double>(q.z));
  }
  // Gyroscope: the yaw rate (finite difference of the device yaw) plus bias and noise.
  const int n_gyro = static_cast<int>(duration * imu.gyro_rate_hz);
  walker.rewind();
  double prev_yaw = 0;
  for (int k = 0; k < n_gyro; ++k) {
    const double tt = k / imu.gyro_rate_hz;
    const double yaw = device_yaw(tt, walker.pose_at(tt).heading);
    const double rate = k == 0 ? 0 : std::remainder(yaw - prev_yaw, 2 * kPiD) * imu.gyro_rate_hz;
    prev_yaw = yaw;
    // Noise drawn in a fixed order, not in an argument list's unspecified one, so that every
    // compiler simulates the same log (z, y, x: the order the committed logs were made in).
    const double noise_z = r.gaussian(imu.gyro_noise_rps);
    const double noise_y = r.gaussian(imu.gyro_noise_rps);
    const double noise_x = r.gaussian(imu.gyro_noise_rps);
    push(tt, EventType::kGyro, noise_x, noise_y, rate * yaw_scale + gyro_bias_z + noise_z, 0);
  }
}

}  // namespace indoorfuse::host::sim::model
