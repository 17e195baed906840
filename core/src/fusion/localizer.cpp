#include "indoorfuse/fusion/localizer.hpp"

#include <cstring>

namespace indoorfuse::fusion {

const char* to_string(Mode mode) {
  switch (mode) {
    case Mode::kLsq: return "lsq";
    case Mode::kPdr: return "pdr";
    case Mode::kKf: return "kf";
    case Mode::kPf: return "pf";
    case Mode::kSeedKf: return "seed-kf";
    case Mode::kSeedPf: return "seed-pf";
    case Mode::kBest: return "best";
  }
  return "unknown";
}

Status parse_mode(const char* name, Mode* mode) {
  const Mode all[] = {Mode::kLsq, Mode::kPdr, Mode::kKf, Mode::kPf, Mode::kSeedKf, Mode::kSeedPf, Mode::kBest};
  for (Mode m : all) {
    if (std::strcmp(name, to_string(m)) == 0) {
      *mode = m;
      return Status::kOk;
    }
  }
  return Status::kInvalidArgument;
}


const char* to_string(StartPolicy start) {
  switch (start) {
    case StartPolicy::kKnown: return "known";
    case StartPolicy::kFirstFix: return "first_fix";
    case StartPolicy::kUnknown: return "unknown";
  }
  return "invalid";
}

Status parse_start(const char* name, StartPolicy* start) {
  const StartPolicy all[] = {StartPolicy::kKnown, StartPolicy::kFirstFix, StartPolicy::kUnknown};
  for (StartPolicy s : all) {
    if (std::strcmp(name, to_string(s)) == 0) {
      *start = s;
      return Status::kOk;
    }
  }
  return Status::kInvalidArgument;
}

BackEnd back_end_of(Mode mode) {
  switch (mode) {
    case Mode::kLsq: return BackEnd::kLsq;
    case Mode::kPdr: return BackEnd::kPdr;
    case Mode::kKf:
    case Mode::kSeedKf: return BackEnd::kKf;
    case Mode::kPf:
    case Mode::kSeedPf:
    case Mode::kBest: return BackEnd::kPf;
  }
  return BackEnd::kLsq;
}

LocalizerConfig LocalizerConfig::preset(Mode mode) {
  LocalizerConfig c;
  c.mode = mode;
  steps::StepDetectorConfig& steps = c.inertial.steps;
  steps.filter.order = 4;
  steps.filter.cutoff_hz = 3;
  steps.filter.rate_hz = 125;  // the seed's accelerometer rate (BNO085)
  steps.filter.prewarp = true;
  switch (mode) {
    case Mode::kLsq:
      c.walkable.room_snap_m = 2;  // decision 0014
      break;
    case Mode::kPdr:
      break;
    case Mode::kSeedKf:
    case Mode::kSeedPf:
      // The seed's trilateration: eq. 12 with the last node as reference, eq. 15-16 checks and
      // the Omega box of its FC-132 experiments (Omega = (6, 5) m).
      c.trilateration.reference = trilateration::LinearReference::kLastBeacon;
      c.trilateration.use_omega = true;
      c.trilateration.omega_m = {6, 5};
      c.trilateration.intersection_sigmas = 0;  // eq. 16 as written
      c.trilateration.residual_gate_z = 0;
      steps.filter.prewarp = false;  // appendix A
      c.kf.filter = KalmanConfig{};  // Q = 0.01 I, R = 200 I, P0 = 0.01 I
      c.pf.filter = ParticleFilterConfig::seed_preset();
      c.pf.fix_sigma_m = 20;
      c.inertial.magnetic.enabled = false;  // the seed's heading is the game rotation vector's
      break;
    case Mode::kKf:
      c.walkable.room_snap_m = 2;  // decision 0014
      c.trilateration.gauss_newton = true;
      c.trilateration.check_intersections = false;
      c.kf.filter.process_noise_m2 = Mat2::diagonal(Real(0.02), Real(0.02));
      c.kf.filter.initial_variance_m2 = Real(0.25);
      c.kf.filter.innovation_gate = Real(13.8);  // chi-square, 2 dof, 99.9 %
      c.kf.noise_from_fix = true;
      c.kf.fix_covariance_scale = Real(1);
      // The pf back end's motion model for a tag without an accelerometer.
      c.kf.no_imu_walk_m_per_sqrt_s = Real(0.7);
      break;
    case Mode::kPf:
      c.trilateration.gauss_newton = true;
      c.trilateration.check_intersections = false;
      c.pf.filter.resample = ResamplePolicy::kEssBelow;
      c.pf.fix_sigma_m = Real(2.5);
      c.pf.site_bounds = true;
      c.pf.site_walls = true;
      break;
    case Mode::kBest: {
      c.trilateration.gauss_newton = true;
      c.trilateration.check_intersections = false;
      ParticleFilterConfig& pf = c.pf.filter;
      pf.resample = ResamplePolicy::kEssBelow;
      pf.estimate_heading_bias = true;
      pf.heading_bias_init_sigma_rad = Real(0.15);
      // An integrated heading's error grows at every turn (the gyro's scale error), hardly while
      // walking straight: the bias walks 0.075 rad per radian turned beside 0.01 rad per step
      // (docs/decisions/0015-turn-driven-heading-bias.md).
      pf.heading_bias_walk_rad = Real(0.01);
      pf.heading_bias_turn_walk = Real(0.075);
      c.pf.absolute_heading_turn_walk = Real(0.075);  // decision 0017: not moved
      pf.estimate_step_scale = true;
      pf.step_scale_init_sigma = Real(0.15);
      pf.step_scale_walk = Real(0.004);
      pf.heading_sigma_rad = Real(0.06);
      pf.step_length_sigma_m = Real(0.06);
      pf.position_sigma_m = Real(0.03);
      pf.init_radius_m = Real(0.5);
      c.pf.tight = true;
      c.pf.site_bounds = true;
      c.pf.site_walls = true;
      // The particle filter does the smoothing; the EWMA's lag (about a metre at walking speed
      // with eta = 0.2) costs more than its noise reduction gains.
      c.radio.rssi.eta = Real(0.5);
      // Radio that disagrees with the steps: learned offsets, the scan gate, capped residuals
      // (docs/decisions/0003-radio-consistency.md).
      c.pf.monitor.enabled = true;
      pf.rssi_outlier_cap_sigma = Real(4);
      // Successive scans share their shadowing, so the likelihood counts them as less than
      // independent: sigma x 1.5, the scale at which the engine's 2-sigma ellipses hold 86 % of
      // its errors on the fixed-receiver recordings (docs/decisions/0004-likelihood-sigma.md).
      c.radio.likelihood_sigma_scale = Real(1.5);
      // ... but a walker standing still hears each beacon through the same shadowing scan after
      // scan, which no constant scale covers: readings taken without a step between share their
      // error (correlation 0.45), so however long the walker stands, a beacon adds at most about
      // two readings' worth (docs/decisions/0021-standing-still-readings.md).
      c.pf.monitor.shadowing_corr_m = Real(0.1);
      c.pf.monitor.shadowing_repeat_corr = Real(0.45);
      break;
    }
  }
  return c;
}

Status LocalizerConfig::validate(std::size_t particle_capacity) const {
  if (!is_finite(start_m.x) || !is_finite(start_m.y) || !(start_var_m2 >= 0) || !is_finite(start_var_m2)) {
    return Status::kInvalidConfig;
  }
  if (start != StartPolicy::kKnown && start != StartPolicy::kFirstFix && start != StartPolicy::kUnknown) {
    return Status::kInvalidConfig;  // (an image or a cast can hold any byte)
  }
  // Dead reckoning has no absolute reference: it cannot find a start it was not given.
  if (back_end_of(mode) == BackEnd::kPdr && start != StartPolicy::kKnown) return Status::kInvalidConfig;
  if (inertial.validate() != Status::kOk || radio.validate() != Status::kOk ||
      trilateration.validate() != Status::kOk || pdr.validate() != Status::kOk || kf.validate() != Status::kOk) {
    return Status::kInvalidConfig;
  }
  if (back_end_of(mode) == BackEnd::kPf && pf.validate(particle_capacity) != Status::kOk) return Status::kInvalidConfig;
  if (rooms.validate() != Status::kOk || floors.validate() != Status::kOk || walkable.validate() != Status::kOk) {
    return Status::kInvalidConfig;
  }
  return Status::kOk;
}

const char* to_string(EventKind kind) {
  switch (kind) {
    case EventKind::kAccel: return "accel";
    case EventKind::kGyro: return "gyro";
    case EventKind::kOrientation: return "orientation";
    case EventKind::kAdvert: return "advert";
    case EventKind::kScanEnd: return "scan_end";
    case EventKind::kPressure: return "pressure";
    case EventKind::kMagnetometer: return "magnetometer";
  }
  return "unknown";
}

Status Localizer::on_event(const Event& e) {
  switch (e.kind()) {
    case EventKind::kAccel: return accept_accel(e.t(), e.as_accel()->accel_body_mps2);
    case EventKind::kGyro: return accept_gyro(e.t(), e.as_gyro()->gyro_body_rps);
    case EventKind::kOrientation: return accept_orientation(e.t(), e.as_orientation()->ref_q_body);
    case EventKind::kAdvert: return accept_advert(e.t(), e.as_advert()->beacon_index, e.as_advert()->rssi_dbm);
    case EventKind::kScanEnd: return accept_scan_end(e.t());
    case EventKind::kPressure: return accept_pressure(e.t(), e.as_pressure()->pressure_hpa);
    case EventKind::kMagnetometer: return accept_magnetometer(e.t(), e.as_magnetometer()->field_body_ut);
  }
  updated_ = false;
  ++diag_.events;
  ++diag_.refused_events;
  return Status::kInvalidArgument;
}

Status Localizer::on_advert(Timestamp t, std::size_t beacon_index, Real rssi_dbm) {
  // An index beyond 32 bits names no beacon; it must not wrap onto one that exists.
  if (beacon_index > 0xFFFFFFFFu) beacon_index = 0xFFFFFFFFu;
  return on_event(Event::advert(t, static_cast<std::uint32_t>(beacon_index), rssi_dbm));
}


PfBackEndConfig LocalizerConfig::effective_pf() const {
  PfBackEndConfig p = pf;
  if (inertial.frame.alignment == orientation::FrameAlignment::kReferenceIsEnu) {
    p.filter.heading_bias_turn_walk = pf.absolute_heading_turn_walk;
  }
  return p;
}

Localizer::Localizer(const LocalizerConfig& config, const SiteInfo& site, ParticleBuffers particles)
    : config_(config),
      site_(site),
      back_end_(back_end_of(config.mode)),
      inertial_(config.inertial),
      radio_(config.radio, site.beacons),
      pdr_(config.pdr),
      kf_(config.kf),
      pf_(config.effective_pf(), particles, site.has_bounds, site.bounds_min_m, site.bounds_max_m),
      room_tracker_(config.rooms),
      floor_tracker_(config.floors) {
  pf_.set_walls(site.walls, site.wall_maps);
  pf_.set_site_beacons(site.beacons);
  init_status_ = config.validate(particles.capacity);
  if (pf_.set_radio_map(site.radio_map) != Status::kOk) init_status_ = Status::kInvalidConfig;
  if (back_end_ == BackEnd::kPf && particles.capacity == 0) init_status_ = Status::kInvalidConfig;
  if (site.beacons.size() > 0 && site.beacons.data() == nullptr) init_status_ = Status::kInvalidConfig;
  for (std::size_t i = 0; init_status_ == Status::kOk && i < site.beacons.size(); ++i) {
    if (!is_finite(site.beacons[i].position_m.x) || !is_finite(site.beacons[i].position_m.y) ||
        site.beacons[i].model.validate() != Status::kOk) {
      init_status_ = Status::kInvalidConfig;
    }
    // A beacon's map field must be one of the map's (or -1).
    const std::int32_t f = site.beacons[i].map_field;
    if (f >= 0 && (site.radio_map == nullptr || f > kMaxRadioMapField ||
                   static_cast<std::size_t>(f) >= site.radio_map->fields)) {
      init_status_ = Status::kInvalidConfig;
    }
  }
  if (init_status_ == Status::kOk && site.has_floors) {
    if (floor_model().validate() != Status::kOk) init_status_ = Status::kInvalidConfig;
    // The particle modes keep a floor per particle when the buffers have room for it.
    if (back_end_ == BackEnd::kPf && particles.floor != nullptr &&
        pf_.set_floors(floor_model(), config.floors.start_floor) != Status::kOk) {
      init_status_ = Status::kInvalidConfig;
    }
  }
  if (init_status_ != Status::kOk) return;
  Mat2 start_cov = Mat2::diagonal(config.start_var_m2, config.start_var_m2);
  switch (back_end_) {
    case BackEnd::kLsq: break;
    case BackEnd::kPdr: pdr_.reset(config.start_m); break;
    case BackEnd::kKf:
      kf_.reset(config.start_m);
      start_cov = kf_.filter().covariance_m2();
      break;
    case BackEnd::kPf: pf_.reset(config.start_m); break;
  }
  diag_.heading_rad = inertial_.heading_rad();
  estimate_.x_m = config.start_m.x;
  estimate_.y_m = config.start_m.y;
  estimate_.covariance_m2 = start_cov;
  estimate_.status = Status::kOk;
  estimate_.source = EstimateSource::kStart;
  if (config.start == StartPolicy::kUnknown && back_end_ == BackEnd::kPf && site.has_bounds) {
    // Anywhere in the building: the cloud over the bounds, its mean and spread the estimate.
    const ParticleEstimate& e = pf_.reset_uniform(site.bounds_min_m, site.bounds_max_m);
    estimate_.x_m = e.mean_m.x;
    estimate_.y_m = e.mean_m.y;
    estimate_.covariance_m2 = e.covariance_m2;
  } else if (config.start != StartPolicy::kKnown) {
    awaiting_fix_ = true;
    estimate_.status = Status::kNoData;
    estimate_.source = EstimateSource::kNone;
  }
}

bool Localizer::start_at_fix(const Fix& fix) {
  if (!fix.ok()) return false;
  const Vec2 at = fix.result.position_m;
  switch (back_end_) {
    case BackEnd::kLsq: break;
    case BackEnd::kPdr: break;  // (refused by validate)
    case BackEnd::kKf: kf_.reset(at); break;
    case BackEnd::kPf: {
      // A disc as wide as the fix is uncertain (two standard deviations), at least the
      // configured start radius.
      const Mat2& c = fix.result.covariance_m2;
      const Real sd = std::sqrt(std::fmax(Real(0), Real(0.5) * (c.a + c.d)));
      const Real radius = std::fmax(config_.pf.filter.init_radius_m, Real(2) * (is_finite(sd) ? sd : Real(0)));
      (void)pf_.reset_at(at, radius);
      break;
    }
  }
  awaiting_fix_ = false;
  return true;
}

Status Localizer::admit(Timestamp t) {
  updated_ = false;
  ++diag_.events;
  if (init_status_ != Status::kOk) return refuse(init_status_);
  if (started_ && t < last_t_) return refuse(Status::kTimeNotMonotonic);
  return Status::kOk;
}

Status Localizer::refuse(Status why) {
  ++diag_.refused_events;
  return why;
}

void Localizer::publish(Timestamp t, const Output& out) {
  if (!out.publish) return;
  Status status = out.status;
  const Vec2 p = out.position_m;
  if (site_.has_bounds && (p.x < site_.bounds_min_m.x || p.x > site_.bounds_max_m.x ||
                           p.y < site_.bounds_min_m.y || p.y > site_.bounds_max_m.y)) {
    ++diag_.outside_bounds;
    if (status == Status::kOk || status == Status::kDeadReckoning) status = Status::kOutsideBounds;
  }
  estimate_ = Estimate{t, p.x, p.y, out.covariance_m2, status, out.source};
  if (site_.rooms != nullptr && !site_.rooms->empty()) publish_room();
  if (back_end_ == BackEnd::kPf && pf_.filter().has_floors()) {
    estimate_.has_floor = true;
    estimate_.floor = pf_.filter().floor_estimate(&estimate_.floor_probability);
  } else {
    estimate_.has_floor = floor_tracker_.has_floor() || site_.has_floors;
    estimate_.floor = floor_tracker_.floor();
    estimate_.floor_probability = estimate_.has_floor ? Real(1) : Real(0);
  }
  updated_ = true;
}

void Localizer::keep_walkable(const Vec2* from, Output* out) {
  if (!out->publish) return;
  Vec2 p = out->position_m;
  if (from != nullptr && config_.walkable.walls && site_.walls != nullptr) {
    // The walker's floor's walls (a multi-floor site may have a map per floor).
    const std::int32_t k = site_.wall_maps > 1 ? walker_floor() - site_.min_floor : 0;
    const WallMap& walls = k >= 0 && static_cast<std::size_t>(k) < site_.wall_maps ? site_.walls[k] : site_.walls[0];
    if (!walls.empty()) p = walls.constrain(*from, p, config_.walkable.wall_margin_m);
  }
  if (config_.walkable.room_snap_m > 0 && site_.rooms != nullptr) {
    const RoomGrid* rooms = room_grid_of(site_.rooms, site_.room_grids, walker_floor());
    Vec2 q;
    if (rooms != nullptr && !rooms->empty() && nearest_room_point(*rooms, p, config_.walkable.room_snap_m, &q)) p = q;
  }
  if (p.x == out->position_m.x && p.y == out->position_m.y) return;
  out->position_m = p;
  if (back_end_ == BackEnd::kKf) kf_.set_state(p);
}

Status WalkableConfig::validate() const {
  if (!is_finite(wall_margin_m) || !(wall_margin_m >= 0) || !is_finite(room_snap_m) || !(room_snap_m >= 0)) {
    return Status::kInvalidConfig;
  }
  return Status::kOk;
}

FloorModel Localizer::floor_model() const {
  FloorModel m;
  m.min_floor = site_.min_floor;
  m.max_floor = site_.max_floor;
  m.storey_m = config_.floors.floor_height_m;
  m.loss_db = config_.floors.beacon_loss_db;
  m.loss_extra_db = config_.floors.beacon_loss_extra_db;
  return m;
}

std::int32_t Localizer::walker_floor() const {
  if (back_end_ == BackEnd::kPf && pf_.filter().has_floors()) return pf_.filter().floor_estimate();
  return floor_tracker_.floor();
}

void Localizer::publish_room() {
  const RoomGrid& rooms = *site_.rooms;
  Real mass[kMaxRooms];
  if (back_end_ == BackEnd::kPf) {
    pf_.filter().room_mass(site_.rooms, site_.room_grids, mass);
  } else {
    for (std::size_t r = 0; r < rooms.rooms; ++r) mass[r] = 0;
    const RoomGrid* g = room_grid_of(site_.rooms, site_.room_grids, walker_floor());
    const std::uint8_t r = g != nullptr ? g->at({estimate_.x_m, estimate_.y_m}) : kNoRoom;
    if (r < rooms.rooms) mass[r] = 1;
  }
  estimate_.room = room_tracker_.update(mass, rooms.rooms);
  estimate_.room_probability = room_tracker_.probability();
}

Status Localizer::accept_accel(Timestamp t, const Vec3& accel) {
  const Status admitted = admit(t);
  if (admitted != Status::kOk) return admitted;
  if (!accel.finite()) return refuse(Status::kNonFiniteInput);
  if (!inertial_.accel_in_range(accel)) {
    ++diag_.imu_out_of_range;
    return refuse(Status::kInvalidArgument);
  }
  started_ = true;
  last_t_ = t;
  bool detected = false;
  Step step;
  const Status st = inertial_.on_accel(t, accel, &detected, &step);
  diag_.heading_rad = inertial_.heading_rad();
  diag_.steps_dropped = inertial_.steps_dropped();
  if (detected) on_step(step);
  return st;
}

Status Localizer::accept_gyro(Timestamp t, const Vec3& gyro) {
  const Status admitted = admit(t);
  if (admitted != Status::kOk) return admitted;
  if (!gyro.finite()) return refuse(Status::kNonFiniteInput);
  if (!inertial_.gyro_in_range(gyro)) {
    ++diag_.imu_out_of_range;
    return refuse(Status::kInvalidArgument);
  }
  started_ = true;
  last_t_ = t;
  inertial_.on_gyro(gyro);
  return Status::kOk;
}

Status Localizer::accept_orientation(Timestamp t, const Quaternion& q) {
  const Status admitted = admit(t);
  if (admitted != Status::kOk) return admitted;
  const Status st = inertial_.on_orientation(t, q);
  diag_.orientation_jumps = inertial_.orientation_jumps();
  if (st != Status::kOk) return refuse(st);
  started_ = true;
  last_t_ = t;
  diag_.heading_rad = inertial_.heading_rad();
  return Status::kOk;
}

Status Localizer::accept_advert(Timestamp t, std::size_t beacon_index, Real rssi_dbm) {
  const Status admitted = admit(t);
  if (admitted != Status::kOk) return admitted;
  const Status st = radio_.on_advert(t, beacon_index, rssi_dbm);
  if (st != Status::kOk) return refuse(st);
  started_ = true;
  last_t_ = t;
  return Status::kOk;
}

void Localizer::on_step(const Step& step) {
  ++diag_.steps;
  if (awaiting_fix_) return;  // no position to move yet
  switch (back_end_) {
    case BackEnd::kLsq: return;
    case BackEnd::kPdr: return publish(step.t, pdr_.on_step(step, estimate_.covariance_m2));
    case BackEnd::kKf: {
      const Vec2 from = kf_.filter().state_m();
      Output out = kf_.on_step(step);
      keep_walkable(&from, &out);
      return publish(step.t, out);
    }
    case BackEnd::kPf: return publish(step.t, pf_.on_step(step));
  }
}

Status Localizer::accept_pressure(Timestamp t, Real pressure_hpa) {
  const Status admitted = admit(t);
  if (admitted != Status::kOk) return admitted;
  const std::int32_t before = floor_tracker_.floor();
  const Status st = floor_tracker_.on_pressure(t, pressure_hpa);
  if (st != Status::kOk) return refuse(st);
  last_t_ = t;
  // The barometer's change of floor moves every particle with it (a floor the site does not
  // have costs the particles that would reach it).
  if (back_end_ == BackEnd::kPf && floor_tracker_.floor() != before) pf_.shift_floors(floor_tracker_.floor() - before);
  return Status::kOk;  // the next published estimate carries the floor
}

Status Localizer::accept_magnetometer(Timestamp t, const Vec3& field_body_ut) {
  const Status admitted = admit(t);
  if (admitted != Status::kOk) return admitted;
  if (!field_body_ut.finite()) return refuse(Status::kNonFiniteInput);
  const Status st = inertial_.on_magnetometer(t, field_body_ut);
  if (st != Status::kOk) return refuse(st);
  last_t_ = t;
  const orientation::MagneticHeadingAid& aid = inertial_.magnetic_aid();
  diag_.magnetic_accepted = aid.accepted();
  diag_.magnetic_refused = aid.refused();
  diag_.magnetic_drift_rad = aid.drift_rad();
  diag_.heading_rad = inertial_.heading_rad();
  return Status::kOk;  // the next step takes the corrected heading
}

Status Localizer::accept_scan_end(Timestamp t) {
  const Status admitted = admit(t);
  if (admitted != Status::kOk) return admitted;
  started_ = true;
  last_t_ = t;
  ++diag_.scans;
  if (back_end_ == BackEnd::kPdr) return Status::kOk;  // dead reckoning hears no radio

  RadioScan scan;
  if (site_.has_floors) {
    radio_.end_scan(t, &scan, walker_floor(), floor_model());
  } else {
    radio_.end_scan(t, &scan);
  }
  Fix fix;
  fix.status = trilateration::trilaterate(config_.trilateration, scan.range_span(), &fix.result);
  diag_.last_fix_status = fix.status;
  if (fix.ok()) {
    ++diag_.fixes_ok;
  } else {
    ++diag_.fixes_refused;
  }
  if (awaiting_fix_ && !start_at_fix(fix)) return Status::kOk;  // still nowhere: nothing to publish
  switch (back_end_) {
    case BackEnd::kLsq: {
      Output out = lsq_.on_scan(fix, {estimate_.x_m, estimate_.y_m}, estimate_.covariance_m2);
      keep_walkable(nullptr, &out);
      publish(t, out);
      break;
    }
    case BackEnd::kKf: {
      Output out = kf_.on_scan(t, fix, inertial_.has_accel());
      keep_walkable(nullptr, &out);
      publish(t, out);
      break;
    }
    case BackEnd::kPf:
      publish(t, pf_.on_scan(t, scan, fix, inertial_.has_accel()));
      diag_.scans_gated = pf_.scans_gated();
      break;
    case BackEnd::kPdr: break;
  }
  return Status::kOk;
}

}  // namespace indoorfuse::fusion
