// Whole-log IMU calibration: still-period segmentation, the static fits of the core, and the
// verification statistics of seed Tables 7-8.
#pragma once

#include <string>
#include <vector>

#include "indoorfuse/base/error_stats.hpp"
#include "indoorfuse/host/io/imu_logs.hpp"
#include "indoorfuse/imu/accel_calibration.hpp"
#include "indoorfuse/imu/still_segmenter.hpp"

namespace indoorfuse::host {

enum class AccelFitMethod { kAuto, kSixPose, kDiagonal, kEllipsoid };

/// "auto", "six-pose", "diagonal", "ellipsoid"; throws std::invalid_argument otherwise.
AccelFitMethod parse_accel_fit_method(const std::string& name);
const char* to_string(AccelFitMethod method);

struct StillOptions {
  double window_s = 0.5;
  double min_segment_s = 1.0;
  double std_threshold = 0.1;  ///< Per-axis std bound, signal units (m/s^2 or rad/s).
};

/// Still segments of the accelerometer (gyro = false) or gyroscope stream of a log.
std::vector<imu::StillSegment> find_still_segments(const ImuLog& log, bool gyro,
                                                   const StillOptions& options);

struct AccelCalibrationReport {
  imu::AccelCalibration calibration;
  AccelFitMethod method = AccelFitMethod::kAuto;  ///< The method that produced it.
  std::size_t poses = 0;
  ErrorStats before;  ///< |a| - g over every still sample, raw.
  ErrorStats after;   ///< The same, calibrated.
};

/// Auto: ellipsoid with 12 or more poses, else diagonal with 6 or more. Throws InputError
/// naming the log when the poses do not support the requested fit.
AccelCalibrationReport calibrate_accelerometer(const ImuLog& log, AccelFitMethod method,
                                               const StillOptions& options);

struct AxisStats {
  double mean[3] = {0, 0, 0};
  double std[3] = {0, 0, 0};
  double rmse[3] = {0, 0, 0};
};

struct GyroCalibrationReport {
  Vec3 bias_rps;
  std::size_t segments = 0;
  std::size_t samples = 0;
  AxisStats before;  ///< Per axis over the still samples, raw (seed Table 8 shape).
  AxisStats after;   ///< Bias removed.
};

GyroCalibrationReport calibrate_gyroscope(const ImuLog& log, const StillOptions& options);

}  // namespace indoorfuse::host
