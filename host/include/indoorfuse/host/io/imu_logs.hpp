// Readers for accelerometer logs used by the inertial tools.
//
//  * csv: header `t_s` and `ax_mps2,ay_mps2,az_mps2` and/or `gx_rps,gy_rps,gz_rps`, optionally
//    `qw,qx,qy,qz` (device orientation ref_q_body); columns in any order.
//  * navigine: the Navigine pedometer logs (line 1 `TRUE_STEPS STEP_LENGTH_M`, then
//    `TIMESTAMP_MS AX AY AZ`, space separated). The logger stamps samples in batches, so the
//    reader spreads them uniformly over the recorded span; samples stamped earlier than one
//    already read (a replay of an earlier stretch) are skipped and counted.
//  * oxford: the Oxford Step Counter validation files (no header;
//    `timestamp_ns,ax,ay,az,steps_algo,steps_ground_truth,steps_hw`).
//  * mpu6050: the raw MPU-6050 calibration logs (metadata lines `Fs,100` ... then header
//    `ax,ay,az,gx,gy,gz` and signed 16-bit counts), converted with the sensor's nominal
//    factors 16384 counts/g and 131 counts/(deg/s); time from the sample index and Fs.
// All throw InputError with file:line on malformed content.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "indoorfuse/base/quaternion.hpp"
#include "indoorfuse/base/vec3.hpp"

namespace indoorfuse::host {

struct ImuSample {
  double t_s = 0;
  Vec3 accel_mps2;
  std::optional<Vec3> gyro_rps;
  std::optional<Quaternion> ref_q_body;
};

struct ImuLog {
  std::string path;
  std::vector<ImuSample> samples;
  bool has_accel = false;
  bool has_orientation = false;
  bool has_gyro = false;
  std::optional<int> true_steps;               ///< From the log's own ground truth, if any.
  std::optional<double> nominal_step_length_m;
  std::vector<double> true_step_times_s;       ///< Per-step ground truth, if the format has it.
  std::size_t skipped_samples = 0;             ///< Replayed samples dropped by the reader.
  std::string layout;  ///< Which layout of the format, where it has several (oxford: validation, optimisation).

  /// Mean sample rate: (n - 1) / (t_last - t_first). Throws InputError if it cannot be told.
  double rate_hz() const;
};

enum class ImuLogFormat { kCsv, kNavigine, kOxford, kMpu6050 };

/// Parses "csv", "navigine", "oxford", "mpu6050"; throws std::invalid_argument otherwise.
ImuLogFormat parse_imu_log_format(const std::string& name);

ImuLog read_imu_log(const std::string& path, ImuLogFormat format);

}  // namespace indoorfuse::host
