// Complete step detectors: low-pass filter + peak/trough state machine.
//
//  * VerticalStepDetector: the seed's pipeline (section 4.3-4.4) on the gravity-free vertical
//    ENU acceleration from EnuFrame: 4th-order Butterworth at 3 Hz, then PeakTroughDetector.
//  * MagnitudeStepDetector: for logs without orientation (phone accelerometer only): the
//    norm |a| of the raw accelerometer, minus a slowly tracked mean (first-order high-pass that
//    removes gravity and the sensor's scale error), then the same filter and detector.
#pragma once

#include "indoorfuse/base/real.hpp"
#include "indoorfuse/base/status.hpp"
#include "indoorfuse/base/time.hpp"
#include "indoorfuse/base/vec3.hpp"
#include "indoorfuse/imu/butterworth.hpp"
#include "indoorfuse/imu/sos_filter.hpp"
#include "indoorfuse/steps/peak_trough_detector.hpp"

namespace indoorfuse::steps {

struct StepDetectorConfig {
  imu::ButterworthConfig filter;  ///< Seed: order 4, 3 Hz, at the accelerometer rate.
  PeakTroughConfig detector;
  /// Time constant of the mean tracker of MagnitudeStepDetector.
  Real gravity_tracking_s = Real(2.0);

  [[nodiscard]] Status validate() const;
};

class VerticalStepDetector {
 public:
  explicit VerticalStepDetector(const StepDetectorConfig& config = {});
  /// Feeds the gravity-free vertical acceleration (ENU z) at the configured rate.
  [[nodiscard]] Status update(Real vertical_accel_mps2, Timestamp t, bool* step_detected);
  const StepEvent& last_step() const { return detector_.last_step(); }
  std::uint32_t step_count() const { return detector_.step_count(); }
  /// The latest filtered sample.
  Real filtered_mps2() const { return filtered_; }
  Status config_status() const { return config_status_; }

 private:
  Status config_status_;
  imu::SosFilter filter_;
  PeakTroughDetector detector_;
  bool started_ = false;
  Real filtered_ = 0;
};

class MagnitudeStepDetector {
 public:
  explicit MagnitudeStepDetector(const StepDetectorConfig& config = {});
  /// Feeds one raw accelerometer sample (any frame, gravity included).
  [[nodiscard]] Status update(const Vec3& accel_mps2, Timestamp t, bool* step_detected);
  const StepEvent& last_step() const { return detector_.last_step(); }
  std::uint32_t step_count() const { return detector_.step_count(); }
  Real filtered_mps2() const { return filtered_; }
  Status config_status() const { return config_status_; }

 private:
  Status config_status_;
  Real mean_alpha_ = 0;
  imu::SosFilter filter_;
  PeakTroughDetector detector_;
  bool started_ = false;
  Real mean_norm_ = 0;
  Real filtered_ = 0;
};

}  // namespace indoorfuse::steps
