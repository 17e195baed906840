// The event-driven engine: the whole pipeline of the seed report behind one object.
//
// Feed timestamped events in time order: accelerometer, gyroscope, device orientation
// (quaternion), BLE advert (beacon index, RSSI) and end of a scan window. The engine smooths
// RSSI per beacon (eq. 2), detects steps on the vertical ENU acceleration (chapter 4; with its
// own Mahony AHRS when no quaternion stream arrives, or on |a| when neither orientation nor gyro
// is available), and fuses according to the mode:
//   lsq      - trilateration fix at each scan end (chapter 3), nothing else;
//   pdr      - dead reckoning from the start (section 4.5);
//   kf       - Kalman filter, steps as control, Gauss-Newton fixes with their own covariance;
//   pf       - particle filter, loose coupling on fixes, ESS resampling;
//   seed-kf  - the seed's KF: Q = 0.01, R = 200, P0 = 0.01 I, LSQ with the Omega box (Table 10);
//   seed-pf  - the seed's PF: 5000 particles, sigma 20 m on LSQ+Omega fixes, resampling after
//              every update (Table 11);
//   best     - indoorfuse's own: particle filter tightly coupled to every heard beacon's
//              smoothed RSSI, with heading-bias and step-scale states, site bounds, ESS
//              resampling and degeneracy recovery.
// After each update (a step, or a scan end) estimate() holds {t, x, y, covariance, status,
// source}. The same events, config and seed give the same output on every platform.
// Memory: everything is in the object except the particle buffers, which the caller provides
// (LocalizerWithStorage<N> bundles them).
#pragma once

#include <cstddef>
#include <cstdint>

#include "indoorfuse/base/capacity.hpp"
#include "indoorfuse/base/matrix.hpp"
#include "indoorfuse/base/quaternion.hpp"
#include "indoorfuse/base/real.hpp"
#include "indoorfuse/base/span.hpp"
#include "indoorfuse/base/status.hpp"
#include "indoorfuse/base/time.hpp"
#include "indoorfuse/base/vec3.hpp"
#include "indoorfuse/fusion/event.hpp"
#include "indoorfuse/fusion/kalman_filter.hpp"
#include "indoorfuse/fusion/particle_filter.hpp"
#include "indoorfuse/fusion/radio_monitor.hpp"
#include "indoorfuse/imu/accel_calibration.hpp"
#include "indoorfuse/orientation/enu_frame.hpp"
#include "indoorfuse/orientation/mahony_ahrs.hpp"
#include "indoorfuse/ranging/path_loss.hpp"
#include "indoorfuse/rssi/rssi_smoother.hpp"
#include "indoorfuse/steps/step_detector.hpp"
#include "indoorfuse/trilateration/trilaterator.hpp"

namespace indoorfuse::fusion {

enum class Mode : unsigned char { kLsq, kPdr, kKf, kPf, kSeedKf, kSeedPf, kBest };

/// "lsq", "pdr", "kf", "pf", "seed-kf", "seed-pf", "best".
const char* to_string(Mode mode);
/// kInvalidArgument for an unknown name.
[[nodiscard]] Status parse_mode(const char* name, Mode* mode);

enum class EstimateSource : unsigned char { kNone, kStart, kFix, kStep, kFilterPredict, kFilterUpdate };
const char* to_string(EstimateSource source);

/// One beacon as the engine knows it: position and calibrated radio.
struct BeaconInfo {
  Vec2 position_m;
  ranging::PathLossModel model;
  Real height_m = 0;  ///< Above the floor; used when LocalizerConfig::use_heights is set.
};

/// The site as the engine sees it. The beacon table belongs to the caller (constant data on a
/// microcontroller, a vector on a host) and must outlive the engine: a site of any size costs
/// the engine nothing until its beacons are heard (the working set is kMaxHeardBeacons).
struct SiteInfo {
  Span<const BeaconInfo> beacons;
  bool has_bounds = false;
  Vec2 bounds_min_m;
  Vec2 bounds_max_m;
};

struct LocalizerConfig {
  Mode mode = Mode::kBest;
  Vec2 start_m;
  rssi::RssiSmootherConfig rssi;
  trilateration::TrilaterationConfig trilateration;
  /// The IMU's calibration, applied to every sample before anything else reads it:
  /// a = S (a_raw - b) (`indoorfuse calibrate accel`, seed eq. 20) and w = w_raw - b_g
  /// (`calibrate gyro`). Identity and zero: the samples as they come.
  imu::AccelCalibration accel_calibration;
  Vec3 gyro_bias_rps;
  orientation::EnuFrameConfig frame;  ///< initial_heading_rad: heading of the device at start.
  orientation::MahonyConfig ahrs;
  steps::StepDetectorConfig steps;    ///< filter.rate_hz must be the accelerometer rate.
  /// Delta a of the |a| detector used when there is neither orientation nor gyro.
  Real magnitude_min_swing_mps2 = Real(2.0);
  KalmanConfig kf;
  /// kf mode: R = fix covariance * this (floor kf_min_fix_var_m2); seed-kf uses kf.R.
  Real kf_fix_covariance_scale = Real(1);
  Real kf_min_fix_var_m2 = Real(0.25);
  ParticleFilterConfig pf;
  bool pf_use_site_bounds = false;  ///< Take the PF bounds from the site when it has them.
  Real pf_fix_sigma_m = Real(20);  ///< Loose coupling (seed: 20 m).
  bool pf_tight = false;           ///< Likelihood on per-beacon RSSI instead of fixes.
  /// Motion model of the particle filter for a tag without an accelerometer (RSSI-only
  /// tracking, e.g. a server following BLE tags): until the first accelerometer event, each
  /// scan end first spreads the particles by a random walk of this many metres per sqrt(s).
  /// Without it a filter with no steps never predicts and its cloud collapses.
  Real pf_no_imu_walk_m_per_sqrt_s = Real(0.7);
  /// Beacons mounted high (ceilings, walls) and a device carried at hand height: with
  /// use_heights the path-loss ranges are slant ranges; LSQ fixes take the horizontal range
  /// sqrt(r^2 - dz^2) (at least 0.1 m) and the tight likelihood the slant distance, with
  /// dz = beacon height - device_height_m. Off: the site is planar.
  bool use_heights = false;
  Real device_height_m = Real(1.2);
  /// Shadowing sigma used by the tight likelihood when the site gives none.
  Real rssi_sigma_db = Real(4);
  /// The tight likelihood's sigma is the beacon's sigma times this: shadowing is correlated in
  /// space, so successive scans are not independent evidence and the nominal sigma overweights
  /// them.
  Real rssi_sigma_scale = Real(1);
  /// Tight PF: per-beacon offsets, fades and the scan gate (radio_monitor.hpp). Off unless the
  /// preset turns it on (`best`).
  RadioMonitorConfig radio{false};

  [[nodiscard]] Status validate(std::size_t particle_capacity) const;

  /// Defaults of a mode (the seed presets are exact). start_m and the site come separately.
  static LocalizerConfig preset(Mode mode);
};

struct Estimate {
  Timestamp t;
  Real x_m = 0;
  Real y_m = 0;
  Mat2 covariance_m2;
  /// kOk; kDeadReckoning when the radio disagrees with the steps and the estimate follows the
  /// steps alone; kOutsideBounds when it lies outside the site's bounds; else why the last fix
  /// was refused (position kept).
  Status status = Status::kNoData;
  EstimateSource source = EstimateSource::kNone;
};

struct LocalizerDiagnostics {
  std::uint32_t events = 0;
  std::uint32_t refused_events = 0;
  std::uint32_t steps = 0;
  std::uint32_t scans = 0;
  std::uint32_t fixes_ok = 0;
  std::uint32_t fixes_refused = 0;
  std::uint32_t scans_gated = 0;      ///< Tight PF scans the radio monitor refused.
  std::uint32_t outside_bounds = 0;   ///< Estimates published outside the site's bounds.
  Status last_fix_status = Status::kNoData;
  Real heading_rad = 0;
};

class Localizer {
 public:
  /// `site` is copied, its beacon table is not (it must outlive the engine). particles may be
  /// empty for modes without a particle filter.
  Localizer(const LocalizerConfig& config, const SiteInfo& site, ParticleBuffers particles);

  /// kOk when the config, site and buffers are usable; otherwise every event is refused
  /// with this status.
  Status init_status() const { return init_status_; }

  /// The one entry point: an accelerometer, gyroscope, orientation, advert or scan-end event
  /// (event.hpp). Refuses bad input (kNonFiniteInput, kTimeNotMonotonic, kUnknownBeacon,
  /// kInvalidArgument) and leaves the state untouched. `updated()` tells whether the event
  /// produced a new estimate.
  [[nodiscard]] Status on_event(const Event& event);

  // Conveniences that build the Event and call on_event.
  [[nodiscard]] Status on_accel(Timestamp t, const Vec3& accel_body_mps2) {
    return on_event(Event::accel(t, accel_body_mps2));
  }
  [[nodiscard]] Status on_gyro(Timestamp t, const Vec3& gyro_body_rps) {
    return on_event(Event::gyro(t, gyro_body_rps));
  }
  [[nodiscard]] Status on_orientation(Timestamp t, const Quaternion& ref_q_body) {
    return on_event(Event::orientation(t, ref_q_body));
  }
  [[nodiscard]] Status on_advert(Timestamp t, std::size_t beacon_index, Real rssi_dbm);
  [[nodiscard]] Status on_scan_end(Timestamp t) { return on_event(Event::scan_end(t)); }

  bool updated() const { return updated_; }
  const Estimate& estimate() const { return estimate_; }
  const LocalizerDiagnostics& diagnostics() const { return diag_; }
  const LocalizerConfig& config() const { return config_; }
  const ParticleFilter& particle_filter() const { return pf_; }
  const RadioMonitor& radio_monitor() const { return radio_; }

 private:
  Status admit(Timestamp t);
  Status accept_accel(Timestamp t, const Vec3& accel_body_mps2);
  Status accept_gyro(Timestamp t, const Vec3& gyro_body_rps);
  Status accept_orientation(Timestamp t, const Quaternion& ref_q_body);
  Status accept_advert(Timestamp t, std::size_t beacon_index, Real rssi_dbm);
  Status accept_scan_end(Timestamp t);
  void on_step(Timestamp t, Real length_m);
  void publish(Timestamp t, Vec2 position, const Mat2& cov, Status status, EstimateSource source);
  bool uses_pf() const;
  /// pf_.estimate(), kept for the radio monitor's prior.
  const ParticleEstimate& refresh_pf_estimate();
  bool uses_kf() const;

  LocalizerConfig config_;
  SiteInfo site_;
  Status init_status_ = Status::kOk;
  rssi::RssiSmoother smoother_;
  orientation::EnuFrame frame_;
  orientation::MahonyAhrs ahrs_;
  steps::VerticalStepDetector vertical_steps_;
  steps::MagnitudeStepDetector magnitude_steps_;
  KalmanFilter kf_;
  ParticleFilter pf_;
  RadioMonitor radio_;
  ParticleEstimate pf_estimate_;  ///< The cloud's estimate after its last change, when fresh.
  bool pf_estimate_fresh_ = false;
  bool radio_consistent_ = true;
  Vec2 pdr_position_m_;
  Vec3 last_gyro_rps_;
  bool have_gyro_ = false;
  bool have_quaternion_stream_ = false;
  bool started_ = false;
  Timestamp last_t_;
  Timestamp last_scan_t_;  ///< For the tight likelihood's fresh-readings rule.
  bool have_scan_ = false;
  bool have_accel_ = false;
  bool updated_ = false;
  Estimate estimate_;
  LocalizerDiagnostics diag_;
};

/// A Localizer with in-object storage for N particles.
template <std::size_t N>
class LocalizerWithStorage {
 public:
  LocalizerWithStorage(const LocalizerConfig& config, const SiteInfo& site)
      : engine_(config, site, storage_.buffers()) {}
  Localizer& engine() { return engine_; }
  const Localizer& engine() const { return engine_; }

 private:
  ParticleStorage<N> storage_;  // declared first: constructed before the engine uses it
  Localizer engine_;
};

}  // namespace indoorfuse::fusion
