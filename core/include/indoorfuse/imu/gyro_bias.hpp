// Gyroscope zero-rate bias from still periods (seed report eq. 22 with S = I): the
// sample-weighted mean of the gyro over every still segment.
#pragma once

#include <cstddef>

#include "indoorfuse/base/compensated_sum.hpp"
#include "indoorfuse/base/status.hpp"
#include "indoorfuse/base/vec3.hpp"
#include "indoorfuse/imu/still_segmenter.hpp"

namespace indoorfuse::imu {

class GyroBiasEstimator {
 public:
  /// Adds a still segment of the gyro stream (its mean in rad/s).
  [[nodiscard]] Status add_segment(const StillSegment& segment);
  /// kNoData before the first segment.
  [[nodiscard]] Status bias(Vec3* bias_rps) const;
  std::size_t samples() const { return samples_; }

 private:
  CompensatedSum sum_[3];
  std::size_t samples_ = 0;
};

/// omega_cal = omega_raw - bias (seed eq. 22, S = I).
inline Vec3 apply_gyro_bias(const Vec3& gyro_rps, const Vec3& bias_rps) { return gyro_rps - bias_rps; }

}  // namespace indoorfuse::imu
