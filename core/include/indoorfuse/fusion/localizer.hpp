// The event-driven engine: the whole pipeline of the seed report behind one object.
//
// Feed timestamped events (event.hpp) in time order to on_event. Two front ends turn them into
// observations: the inertial one (inertial_front_end.hpp: calibration, orientation, steps) and
// the radio one (radio_front_end.hpp: EWMA per beacon, ranges, RSSI observations). One back end
// (back_ends.hpp: lsq, pdr, kf or pf) turns steps and scans into estimates. A mode is a preset:
// a configuration, not a code path:
//   lsq      - lsq back end: a trilateration fix at each scan end (chapter 3);
//   pdr      - pdr back end: dead reckoning from the start (section 4.5);
//   kf       - kf back end, R from each Gauss-Newton fix's covariance;
//   pf       - pf back end, loose coupling on fixes, ESS resampling, site bounds;
//   seed-kf  - the seed's KF: Q = 0.01, R = 200, P0 = 0.01 I, LSQ with the Omega box (Table 10);
//   seed-pf  - the seed's PF: 5000 particles, sigma 20 m on LSQ+Omega fixes, resampling after
//              every update (Table 11);
//   best     - indoorfuse's own: pf tightly coupled to every heard beacon's smoothed RSSI, with
//              heading-bias and step-scale states, site bounds, the radio monitor, ESS
//              resampling and degeneracy recovery.
// After each update (a step, or a scan end) estimate() holds {t, x, y, covariance, status,
// source}. The same events, config and seed give the same output on every platform.
// Memory: everything is in the object except the particle buffers, which the caller provides
// (LocalizerWithStorage<N> bundles them), and the site's beacon table, which is the caller's.
#pragma once

#include <cstddef>
#include <cstdint>

#include "indoorfuse/base/matrix.hpp"
#include "indoorfuse/base/real.hpp"
#include "indoorfuse/base/span.hpp"
#include "indoorfuse/base/status.hpp"
#include "indoorfuse/base/time.hpp"
#include "indoorfuse/fusion/back_ends.hpp"
#include "indoorfuse/fusion/floor_tracker.hpp"
#include "indoorfuse/fusion/room_map.hpp"
#include "indoorfuse/fusion/event.hpp"
#include "indoorfuse/fusion/inertial_front_end.hpp"
#include "indoorfuse/fusion/radio_front_end.hpp"
#include "indoorfuse/trilateration/trilaterator.hpp"

namespace indoorfuse::fusion {

enum class Mode : unsigned char { kLsq, kPdr, kKf, kPf, kSeedKf, kSeedPf, kBest };

/// "lsq", "pdr", "kf", "pf", "seed-kf", "seed-pf", "best".
const char* to_string(Mode mode);
/// kInvalidArgument for an unknown name.
[[nodiscard]] Status parse_mode(const char* name, Mode* mode);
/// The back end a preset runs.
BackEnd back_end_of(Mode mode);

/// Where the engine starts. kKnown: at start_m (the caller knows it: a surveyed entrance, the
/// truth in an evaluation). kFirstFix: nowhere until the radio gives a first accepted fix, then
/// there (steps before it move nothing; no estimate is published). kUnknown: the particle
/// filter spreads its cloud over the site's bounds and lets the radio find the walker (the
/// other back ends, or a site without bounds: as kFirstFix). Dead reckoning alone needs kKnown.
enum class StartPolicy : unsigned char { kKnown, kFirstFix, kUnknown };
/// "known", "first_fix", "unknown".
const char* to_string(StartPolicy start);
/// kInvalidArgument for an unknown name.
[[nodiscard]] Status parse_start(const char* name, StartPolicy* start);

/// The site as the engine sees it. The beacon table belongs to the caller (constant data on a
/// microcontroller, a vector on a host) and must outlive the engine: a site of any size costs
/// the engine nothing until its beacons are heard (the working set is kMaxHeardBeacons).
struct SiteInfo {
  Span<const BeaconInfo> beacons;
  bool has_bounds = false;
  Vec2 bounds_min_m;
  Vec2 bounds_max_m;
  /// Walls a walker cannot cross (the caller's, like the beacons; null: none). The particle
  /// filter modes with pf.site_walls keep their particles' steps from crossing them.
  const WallMap* walls = nullptr;
  /// How many maps `walls` points to: 1 (every floor), or one per floor from min_floor to
  /// max_floor of a multi-floor site (each particle then keeps to its own floor's walls).
  std::size_t wall_maps = 1;
  /// The rooms' raster (room_map.hpp; the caller's, null: none): each estimate then carries
  /// the room it is in, held by a RoomTracker so that it does not flap at a wall.
  const RoomGrid* rooms = nullptr;
  /// How many rasters `rooms` points to: 1 (one plan for every floor), or one per floor of a
  /// multi-floor site (each with its floor; room_grid_of picks the walker's).
  std::size_t room_grids = 1;
  /// A radio map (radio_map.hpp; the caller's, null: none): the tight particle filter weighs
  /// each beacon with a map_field against the map's expectation instead of its path-loss
  /// model (ranges, fixes and the other back ends keep the model).
  const RadioMap* radio_map = nullptr;
  /// A multi-floor site: the floors a walker may be on (beacons carry their own floor). The
  /// particle filter modes then keep a floor per particle (the buffers' floor array), moved by
  /// the barometer, and weigh each beacon through the floors between.
  bool has_floors = false;
  std::int32_t min_floor = 0;
  std::int32_t max_floor = 0;
};

/// Point estimates (the lsq and kf modes) kept to walkable space (decision 0014).
struct WalkableConfig {
  /// kf: a step does not take the state through one of the site's walls; the rest of the step
  /// slides along the wall (WallMap::constrain), wall_margin_m short of it. Radio updates may
  /// still cross (they are evidence of where the walker is, not a motion).
  bool walls = false;
  Real wall_margin_m = Real(0.1);
  /// lsq, kf: an estimate outside every room of a site with rooms moves to the nearest room
  /// cell within this many metres (0: off); further out it stays (and says so by its room).
  Real room_snap_m = 0;
  [[nodiscard]] Status validate() const;
};

/// Every parameter, by the component that owns it.
struct LocalizerConfig {
  Mode mode = Mode::kBest;  ///< The preset this config started from; its back end runs.
  StartPolicy start = StartPolicy::kKnown;
  Vec2 start_m;               ///< With StartPolicy::kKnown.
  Real start_var_m2 = Real(0.01);  ///< Variance of x and y of the start (lsq, pdr, pf estimates).
  InertialFrontEndConfig inertial;
  RadioFrontEndConfig radio;
  trilateration::TrilaterationConfig trilateration;  ///< The fixes of lsq, kf and loose pf.
  PdrBackEndConfig pdr;
  KfBackEndConfig kf;
  PfBackEndConfig pf;
  RoomTrackerConfig rooms;
  FloorTrackerConfig floors;
  WalkableConfig walkable;

  [[nodiscard]] Status validate(std::size_t particle_capacity) const;

  /// Defaults of a mode (the seed presets are exact). start_m and the site come separately.
  static LocalizerConfig preset(Mode mode);

  /// The pf back end's configuration as the engine runs it: with a magnetically referenced
  /// heading (inertial.frame.alignment kReferenceIsEnu), filter.heading_bias_turn_walk is
  /// pf.absolute_heading_turn_walk.
  [[nodiscard]] PfBackEndConfig effective_pf() const;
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
  /// With site rooms: the published room (kNoRoom: outside every room) and its probability
  /// (the particle mass in it; for a point estimate 1 or 0).
  std::uint8_t room = kNoRoom;
  Real room_probability = 0;
  /// The floor: on a multi-floor site with a particle filter, the floor holding most of the
  /// particles (floor_probability their share); otherwise, with pressure events, the
  /// barometer's (FloorTracker), from floors.start.
  bool has_floor = false;
  Real floor_probability = 0;
  std::int32_t floor = 0;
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
  std::uint32_t imu_out_of_range = 0; ///< IMU samples beyond the sensor's full scale (refused).
  std::uint32_t steps_dropped = 0;    ///< Steps longer than the inertial max_step_length_m.
  std::uint32_t orientation_jumps = 0;  ///< Quaternions refused as turning faster than the gyro can.
  std::uint32_t magnetic_accepted = 0;  ///< Magnetometer samples the heading aid took as undisturbed.
  std::uint32_t magnetic_refused = 0;   ///< ... and refused as disturbed.
  Real magnetic_drift_rad = 0;          ///< The aid's estimate of the heading's drift.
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
  BackEnd back_end() const { return back_end_; }
  const ParticleFilter& particle_filter() const { return pf_.filter(); }
  const RadioMonitor& radio_monitor() const { return pf_.monitor(); }

 private:
  Status admit(Timestamp t);
  Status refuse(Status why);
  Status accept_accel(Timestamp t, const Vec3& accel_body_mps2);
  Status accept_gyro(Timestamp t, const Vec3& gyro_body_rps);
  Status accept_orientation(Timestamp t, const Quaternion& ref_q_body);
  Status accept_advert(Timestamp t, std::size_t beacon_index, Real rssi_dbm);
  Status accept_scan_end(Timestamp t);
  Status accept_pressure(Timestamp t, Real pressure_hpa);
  Status accept_magnetometer(Timestamp t, const Vec3& field_body_ut);
  void on_step(const Step& step);
  /// kFirstFix (or kUnknown without a cloud to spread): starts the back end at the first
  /// accepted fix. False while there is none.
  bool start_at_fix(const Fix& fix);
  /// Publishes a back end's output (when it has one), marking estimates outside the bounds.
  void publish(Timestamp t, const Output& out);
  /// The estimate's room, when the site has rooms.
  void publish_room();
  /// A point estimate (lsq, kf) kept to walkable space (config walkable.*): `from` is where the
  /// state was before a step (null for a radio update).
  void keep_walkable(const Vec2* from, Output* out);
  /// The floor model of the site's floors and the floors.* config.
  FloorModel floor_model() const;
  /// The floor the walker is on as the engine sees it (for the ranges).
  std::int32_t walker_floor() const;

  LocalizerConfig config_;
  SiteInfo site_;
  BackEnd back_end_;
  Status init_status_ = Status::kOk;
  InertialFrontEnd inertial_;
  RadioFrontEnd radio_;
  LsqBackEnd lsq_;
  PdrBackEnd pdr_;
  KfBackEnd kf_;
  PfBackEnd pf_;
  bool started_ = false;
  bool awaiting_fix_ = false;  ///< No position yet (StartPolicy kFirstFix): nothing published.
  Timestamp last_t_;
  bool updated_ = false;
  Estimate estimate_;
  RoomTracker room_tracker_;
  FloorTracker floor_tracker_;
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
