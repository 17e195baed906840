// The fusion back ends: what turns the front ends' steps and scans into estimates.
//
//   lsq  - the trilateration fix of each scan (seed chapter 3), nothing else;
//   pdr  - dead reckoning from the start (seed section 4.5, pdr::DeadReckoner);
//   kf   - Kalman filter, steps as control, fixes as measurements with a fixed R (seed eq.
//          38-39) or the fix's own covariance;
//   pf   - particle filter on steps, coupled loosely to fixes or tightly to every heard
//          beacon's RSSI, with the radio monitor's offsets and scan gate.
// Each owns its sub-config and state; none allocates. A back end answers a step or a scan with
// an Output: whether to publish, and what.
#pragma once

#include <cstdint>

#include "indoorfuse/base/matrix.hpp"
#include "indoorfuse/base/real.hpp"
#include "indoorfuse/base/status.hpp"
#include "indoorfuse/base/time.hpp"
#include "indoorfuse/fusion/inertial_front_end.hpp"
#include "indoorfuse/fusion/kalman_filter.hpp"
#include "indoorfuse/fusion/particle_filter.hpp"
#include "indoorfuse/fusion/radio_front_end.hpp"
#include "indoorfuse/fusion/radio_monitor.hpp"
#include "indoorfuse/pdr/dead_reckoner.hpp"
#include "indoorfuse/trilateration/trilaterator.hpp"

namespace indoorfuse::fusion {

enum class EstimateSource : unsigned char {
  kNone,
  kStart,
  kFix,
  kStep,
  kFilterPredict,
  kFilterUpdate
};
const char* to_string(EstimateSource source);

enum class BackEnd : unsigned char { kLsq, kPdr, kKf, kPf };
/// "lsq", "pdr", "kf", "pf".
const char* to_string(BackEnd back_end);

/// A back end's answer to a step or a scan.
struct Output {
  bool publish = false;
  Vec2 position_m;
  Mat2 covariance_m2;
  Status status = Status::kOk;
  EstimateSource source = EstimateSource::kNone;
};

/// A trilateration fix as the scan gave it.
struct Fix {
  Status status = Status::kNoData;
  trilateration::TrilaterationResult result;
  bool ok() const { return status == Status::kOk; }
};

/// lsq: each fix is the estimate; a refused fix keeps the last position with the refusal.
class LsqBackEnd {
 public:
  Output on_scan(const Fix& fix, Vec2 last_position_m, const Mat2& last_covariance_m2) const;
};

struct PdrBackEndConfig {
  Real step_var_m2 = Real(0.01);  ///< Variance added to x and y at each step.
  [[nodiscard]] Status validate() const;
};

class PdrBackEnd {
 public:
  explicit PdrBackEnd(const PdrBackEndConfig& config) : config_(config) {}
  void reset(Vec2 start_m) { reckoner_.reset(start_m); }
  Output on_step(const Step& step, const Mat2& last_covariance_m2);
  const pdr::DeadReckoner& reckoner() const { return reckoner_; }

 private:
  PdrBackEndConfig config_;
  pdr::DeadReckoner reckoner_;
};

struct KfBackEndConfig {
  KalmanConfig filter;
  /// true: R = the fix's covariance x fix_covariance_scale (floor min_fix_var_m2 on the
  /// diagonal); false: R = filter.measurement_noise_m2 (the seed's fixed R = 200 I).
  bool noise_from_fix = false;
  Real fix_covariance_scale = Real(1);
  Real min_fix_var_m2 = Real(0.25);
  /// A tag without an accelerometer (RSSI only): until the first accelerometer event, each scan
  /// first adds a random walk of this many metres per sqrt(s) to the covariance, as the pf back
  /// end does. 0: no prediction without steps (the seed's KF).
  Real no_imu_walk_m_per_sqrt_s = Real(0);
  [[nodiscard]] Status validate() const;
};

class KfBackEnd {
 public:
  explicit KfBackEnd(const KfBackEndConfig& config) : config_(config), kf_(config.filter) {}
  void reset(Vec2 start_m) { kf_.reset(start_m); }
  Output on_step(const Step& step);
  /// `moving` as for PfBackEnd::on_scan.
  Output on_scan(Timestamp t, const Fix& fix, bool moving);
  const KalmanFilter& filter() const { return kf_; }
  void set_state(Vec2 x_m) { kf_.set_state(x_m); }

 private:
  KfBackEndConfig config_;
  KalmanFilter kf_;
  Timestamp last_scan_t_;
  bool have_scan_ = false;
};

struct PfBackEndConfig {
  ParticleFilterConfig filter;
  bool site_bounds = false;     ///< Take the filter's bounds from the site when it has them.
  bool site_walls = false;      ///< Keep the particles' steps from crossing the site's walls.
  Real fix_sigma_m = Real(20);  ///< Loose coupling: sigma of a fix (seed: 20 m).
  bool tight = false;           ///< Likelihood on per-beacon RSSI instead of fixes.
  /// Motion model for a tag without an accelerometer (RSSI-only tracking, e.g. a server
  /// following BLE tags): until the first accelerometer event, each scan first spreads the
  /// particles by a random walk of this many metres per sqrt(s). Without it a filter with no
  /// steps never predicts and its cloud collapses.
  Real no_imu_walk_m_per_sqrt_s = Real(0.7);
  /// Tight coupling: per-beacon offsets, fades and the scan gate (radio_monitor.hpp).
  RadioMonitorConfig monitor{false};
  /// filter.heading_bias_turn_walk is for a heading integrated from the gyro, whose scale error
  /// adds up at every turn. A heading referenced to magnetic north (orientation alignment
  /// "enu", Android's rotation vector) is pulled back to the field after each turn: the filter
  /// runs with this turn walk instead (docs/decisions/0017-absolute-heading-bias.md).
  Real absolute_heading_turn_walk = 0;
  [[nodiscard]] Status validate(std::size_t particle_capacity) const;
};

class PfBackEnd {
 public:
  /// `bounds`: the site's, used when config.site_bounds is set and has_bounds.
  PfBackEnd(const PfBackEndConfig& config, ParticleBuffers particles, bool has_bounds,
            Vec2 bounds_min_m, Vec2 bounds_max_m);
  void reset(Vec2 start_m);
  /// The cloud in a disc of `radius_m` around `at_m` (the start at a first fix).
  void reset_at(Vec2 at_m, Real radius_m);
  /// The cloud over [lo, hi] (a start nobody knows); returns its estimate.
  const ParticleEstimate& reset_uniform(Vec2 lo_m, Vec2 hi_m);
  /// The site's walls (when config.site_walls; the map must outlive the back end).
  void set_walls(const WallMap* walls, std::size_t n = 1) {
    pf_.set_walls(config_.site_walls ? walls : nullptr, n);
  }
  /// The site's beacon table, for the beacons' own position priors (RadioMonitor::set_site).
  void set_site_beacons(Span<const BeaconInfo> beacons) { monitor_.set_site(beacons); }
  /// The site's radio map for the tight update and the radio monitor (null: none);
  /// kInvalidArgument for a map that fails RadioMap::validate().
  [[nodiscard]] Status set_radio_map(const RadioMap* map) {
    const Status s = pf_.set_radio_map(map);
    monitor_.set_radio_map(pf_.radio_map());
    return s;
  }
  /// A floor per particle (the site's floors; the particle buffers' floor array).
  [[nodiscard]] Status set_floors(const FloorModel& model, std::int32_t start_floor) {
    return pf_.set_floors(model, start_floor);
  }
  /// The barometer changed floor by delta: the particles move with it.
  void shift_floors(std::int32_t delta) {
    pf_.shift_floors(delta);
    estimate_fresh_ = false;
  }
  Output on_step(const Step& step);
  /// `moving`: steps carry the position (an accelerometer has been heard); without, the no-IMU
  /// random walk predicts and the radio monitor learns no offsets.
  Output on_scan(Timestamp t, const RadioScan& scan, const Fix& fix, bool moving);

  const ParticleFilter& filter() const { return pf_; }
  const RadioMonitor& monitor() const { return monitor_; }
  std::uint32_t scans_gated() const { return scans_gated_; }

 private:
  /// pf_.estimate(), kept for the radio monitor's prior.
  const ParticleEstimate& refresh_estimate();

  PfBackEndConfig config_;
  ParticleFilter pf_;
  RadioMonitor monitor_;
  ParticleEstimate estimate_;  ///< The cloud's estimate after its last change, when fresh.
  bool estimate_fresh_ = false;
  bool radio_consistent_ = true;
  Timestamp last_scan_t_;
  bool have_scan_ = false;
  std::uint32_t scans_gated_ = 0;
};

}  // namespace indoorfuse::fusion
