// IMU calibration (MPU-6050 logs) and the Mahony AHRS (x-io Fusion sample).
#include "accuracy_protocols.hpp"
#include "indoorfuse/fusion/inertial_front_end.hpp"
#include "indoorfuse/host/eval/beacon_fits.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "indoorfuse/fusion/localizer.hpp"
#include "indoorfuse/host/io/csv.hpp"
#include "indoorfuse/host/import/importers.hpp"
#include "indoorfuse/host/eval/imu_calibration.hpp"
#include "indoorfuse/host/io/imu_logs.hpp"
#include "indoorfuse/host/io/input_error.hpp"
#include "indoorfuse/host/runtime/replay.hpp"
#include "indoorfuse/host/eval/report.hpp"
#include "indoorfuse/host/eval/step_counting.hpp"
#include "indoorfuse/orientation/mahony_ahrs.hpp"
#include "indoorfuse/ranging/path_loss_fit.hpp"
#include "indoorfuse/steps/step_detector.hpp"
#include "indoorfuse/steps/weinberg_calibration.hpp"
#include "indoorfuse/trilateration/trilaterator.hpp"

namespace indoorfuse::host::detail {

void mpu_protocol(const std::string& dir, std::vector<AccuracyRow>* rows) {
  // Calibrate on the multi-pose log, verify on the other (static) one.
  const std::vector<ImportedRecording> recs = import_dataset("mpu6050-calib", dir);
  const ImuLog* poses = nullptr;
  const ImuLog* still = nullptr;
  for (const ImportedRecording& r : recs) {
    const auto segments = find_still_segments(*r.imu, false, StillOptions{});
    (segments.size() > 1 ? poses : still) = &*r.imu;
  }
  if (!poses || !still) return;
  const AccelCalibrationReport cal = calibrate_accelerometer(*poses, AccelFitMethod::kAuto, StillOptions{});
  const ImuLog& s = *still;
  std::vector<Real> raw, after;
  for (const ImuSample& x : s.samples) {
    raw.push_back(imu::linear_acceleration_mps2(x.accel_mps2, imu::kStandardGravityMps2));
    after.push_back(imu::linear_acceleration_mps2(cal.calibration.apply(x.accel_mps2),
                                                  imu::kStandardGravityMps2));
  }
  const int n = static_cast<int>(raw.size());
  char protocol[160];
  std::snprintf(protocol, sizeof protocol,
                "calibrate on the pose log, verify on the static log (raw RMSE %.4f m/s^2)",
                static_cast<double>(summarize(raw).rmse));
  rows->push_back({"mpu6050-imu-calibration", protocol, "norm(a) - g RMSE after calibration",
                   "m/s^2", static_cast<double>(summarize(after).rmse), std::nullopt, "lower", n});
  const GyroCalibrationReport g = calibrate_gyroscope(s, StillOptions{0.5, 1.0, 0.01});
  rows->push_back({"mpu6050-imu-calibration", "gyro bias from still periods of the static log",
                   "gyro RMSE after bias removal (mean of axes)", "rad/s",
                   (g.after.rmse[0] + g.after.rmse[1] + g.after.rmse[2]) / 3, std::nullopt, "lower",
                   static_cast<int>(g.samples)});
}

void xio_protocol(const std::string& dir, std::vector<AccuracyRow>* rows) {
  for (const ImportedRecording& r : import_dataset("xio-fusion", dir)) {
    orientation::MahonyAhrs ahrs;
    Vec3 gyro{};
    double max_norm_error = 0, still_yaw0 = 0, still_yaw1 = 0;
    bool have0 = false;
    int n = 0;
    for (const LogEvent& e : r.events) {
      if (e.type == EventType::kGyro) {
        gyro = {static_cast<Real>(e.v[0]), static_cast<Real>(e.v[1]), static_cast<Real>(e.v[2])};
        continue;
      }
      if (e.type != EventType::kAccel) continue;
      const Vec3 a{static_cast<Real>(e.v[0]), static_cast<Real>(e.v[1]), static_cast<Real>(e.v[2])};
      if (ahrs.update(gyro, a, Timestamp::from_seconds(e.t_s)) != Status::kOk) continue;
      ++n;
      max_norm_error =
          std::max(max_norm_error, std::fabs(static_cast<double>(ahrs.ref_q_body().norm()) - 1));
      // The file starts still: heading drift over its first 5 s.
      if (e.t_s >= 0.5 && !have0) {
        still_yaw0 = static_cast<double>(ahrs.ref_q_body().yaw_rad());
        have0 = true;
      }
      if (e.t_s <= 5.0) still_yaw1 = static_cast<double>(ahrs.ref_q_body().yaw_rad());
    }
    rows->push_back({"xio-fusion-sample", "Mahony AHRS over the whole log", "max abs(norm(q) - 1)",
                     "", max_norm_error, std::nullopt, "lower", n});
    rows->push_back(
        {"xio-fusion-sample", "Mahony AHRS, still start (0.5-5 s)", "heading drift", "deg/s",
         std::fabs(std::remainder(still_yaw1 - still_yaw0, 2 * M_PI)) * 180 / M_PI / 4.5,
         std::nullopt, "lower", n});
  }
}

}  // namespace indoorfuse::host::detail
