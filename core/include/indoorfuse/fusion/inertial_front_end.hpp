// The inertial front end: IMU samples in, steps (time, length, heading) out.
//
// Every sample is first corrected by the IMU's calibration (a = S (a_raw - b), seed eq. 20;
// w = w_raw - b_g). Orientation comes from the first source that exists: the device's
// quaternion stream (the BNO085's game rotation vector), else the Mahony AHRS on gyro and
// accelerometer, else none, and then steps are detected on |a| (MagnitudeStepDetector). With an
// orientation, the gravity-free vertical ENU acceleration goes through the Butterworth low-pass
// and the peak/trough detector, and each step's length is Weinberg's (seed chapter 4).
#pragma once

#include <cstdint>

#include "indoorfuse/base/real.hpp"
#include "indoorfuse/base/status.hpp"
#include "indoorfuse/base/time.hpp"
#include "indoorfuse/base/vec3.hpp"
#include "indoorfuse/imu/accel_calibration.hpp"
#include "indoorfuse/orientation/enu_frame.hpp"
#include "indoorfuse/orientation/magnetic_heading.hpp"
#include "indoorfuse/orientation/mahony_ahrs.hpp"
#include "indoorfuse/steps/step_detector.hpp"

namespace indoorfuse::fusion {

struct InertialFrontEndConfig {
  /// The IMU's calibration (`indoorfuse calibrate accel`, `calibrate gyro`); identity and zero:
  /// the samples as they come.
  imu::AccelCalibration accel_calibration;
  Vec3 gyro_bias_rps;
  orientation::EnuFrameConfig frame;  ///< initial_heading_rad: heading of the device at start.
  orientation::MahonyConfig ahrs;
  /// The magnetometer's heading aid (magnetometer events; magnetic_heading.hpp).
  orientation::MagneticHeadingConfig magnetic;
  steps::StepDetectorConfig steps;    ///< filter.rate_hz must be the accelerometer rate.
  /// Delta a of the |a| detector used when there is neither orientation nor gyro.
  Real magnitude_min_swing_mps2 = Real(2.0);
  /// The sensor's full scale: a raw sample with a component beyond it is physically impossible
  /// (a bit error, a unit mix-up) and refused before it reaches the filters. 16 g and
  /// 2000 deg/s are the widest ranges of common MEMS parts (the BNO085 is +-8 g, +-2000 deg/s).
  Real accel_full_scale_mps2 = Real(16 * 9.80665);
  Real gyro_full_scale_rps = Real(34.9066);
  /// A step longer than this is not a step (a spike through the Weinberg fourth root): it is
  /// dropped and counted, the dead reckoning does not jump.
  Real max_step_length_m = Real(2.0);
  /// A quaternion stream that stops, or turns to garbage the frame refuses, for longer than
  /// this is bridged by the gyro (the last accepted orientation turned by the gyro's rate) until
  /// good quaternions return: the heading keeps turning with the walker instead of freezing.
  Real orientation_gap_s = Real(0.25);

  [[nodiscard]] Status validate() const;
};

struct Step {
  Timestamp t;
  Real length_m = 0;
  Real heading_rad = 0;  ///< ENU, anticlockwise from east.
};

class InertialFrontEnd {
 public:
  explicit InertialFrontEnd(const InertialFrontEndConfig& config);

  /// Whether a raw sample lies within the sensor's full scale (the caller refuses it if not).
  bool accel_in_range(const Vec3& raw_accel_body_mps2) const;
  bool gyro_in_range(const Vec3& raw_gyro_body_rps) const;
  /// Steps the detector found that were longer than max_step_length_m (dropped).
  std::uint32_t steps_dropped() const { return steps_dropped_; }

  /// A finite accelerometer sample (the caller checks). Sets *step_detected, and *step when a
  /// step ended at this sample. Returns the status of the orientation and step chain.
  [[nodiscard]] Status on_accel(Timestamp t, const Vec3& raw_accel_body_mps2, bool* step_detected, Step* step);
  /// A finite gyro sample (the caller checks); kept for the AHRS's next accelerometer sample.
  void on_gyro(const Vec3& raw_gyro_body_rps);
  /// Refuses (state untouched) a quaternion the ENU frame refuses, and one that turned from the
  /// last accepted orientation faster than the gyro's full scale allows (a valid-looking unit
  /// quaternion that is garbage).
  [[nodiscard]] Status on_orientation(Timestamp t, const Quaternion& ref_q_body);
  /// Quaternions refused as a turn no gyro could measure.
  std::uint32_t orientation_jumps() const { return orientation_jumps_; }

  /// A finite magnetometer sample in the body frame [uT] (the caller checks): rotated into ENU
  /// by the current orientation and given to the heading aid. Ignored before an orientation.
  [[nodiscard]] Status on_magnetometer(Timestamp t, const Vec3& field_body_ut);
  const orientation::MagneticHeadingAid& magnetic_aid() const { return magnetic_; }

  /// The detector's record of the last step (peak, trough, length), from whichever detector
  /// found it.
  const steps::StepEvent& last_step_event() const { return last_step_event_; }
  /// The heading steps are taken along (the configured initial heading until an orientation),
  /// less the magnetometer's drift estimate.
  Real heading_rad() const;
  bool has_accel() const { return have_accel_; }

 private:
  InertialFrontEndConfig config_;
  orientation::EnuFrame frame_;
  orientation::MahonyAhrs ahrs_;
  steps::VerticalStepDetector vertical_steps_;
  steps::MagnitudeStepDetector magnitude_steps_;
  orientation::MagneticHeadingAid magnetic_;
  Vec3 last_gyro_rps_;
  steps::StepEvent last_step_event_;
  Real heading_rad_ = 0;
  std::int64_t gap_us_;  ///< orientation_gap_s in microseconds (no double arithmetic per sample).
  bool have_gyro_ = false;
  bool have_quaternion_stream_ = false;
  bool have_accel_ = false;
  std::uint32_t steps_dropped_ = 0;
  // The quaternion stream: the last accepted (or gyro-bridged) orientation and when the last
  // good one came.
  Quaternion last_ref_q_;
  Timestamp last_quat_t_;
  Timestamp ref_t_;            ///< last_ref_q_ is the orientation at this time.
  Timestamp previous_quat_t_;  ///< The last quaternion's time, accepted or not.
  Timestamp last_accel_t_;
  bool bridging_ = false;
  std::uint32_t orientation_jumps_ = 0;
  // Refused quaternions: the last one, and since when they have been consistent with each other.
  Quaternion candidate_q_;
  Timestamp candidate_t_;
  Timestamp consistent_since_;
  bool have_candidate_ = false;

  bool turns_too_fast(const Quaternion& from, Timestamp from_t, const Quaternion& to, Timestamp t) const;
};

}  // namespace indoorfuse::fusion
