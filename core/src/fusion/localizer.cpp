#include "indoorfuse/fusion/localizer.hpp"

#include <cmath>
#include <cstring>

namespace indoorfuse::fusion {
namespace {

steps::StepDetectorConfig magnitude_config(const LocalizerConfig& c) {
  steps::StepDetectorConfig m = c.steps;
  m.detector.min_swing_mps2 = c.magnitude_min_swing_mps2;
  return m;
}

ParticleFilterConfig pf_config(const LocalizerConfig& c, const SiteInfo& site) {
  ParticleFilterConfig p = c.pf;
  if (c.pf_use_site_bounds && site.has_bounds) {
    p.use_bounds = true;
    p.bounds_min_m = site.bounds_min_m;
    p.bounds_max_m = site.bounds_max_m;
  }
  return p;
}

}  // namespace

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

const char* to_string(EstimateSource source) {
  switch (source) {
    case EstimateSource::kNone: return "none";
    case EstimateSource::kStart: return "start";
    case EstimateSource::kFix: return "fix";
    case EstimateSource::kStep: return "step";
    case EstimateSource::kFilterPredict: return "predict";
    case EstimateSource::kFilterUpdate: return "update";
  }
  return "none";
}

LocalizerConfig LocalizerConfig::preset(Mode mode) {
  LocalizerConfig c;
  c.mode = mode;
  c.steps.filter.order = 4;
  c.steps.filter.cutoff_hz = 3;
  c.steps.filter.rate_hz = 125;  // the seed's accelerometer rate (BNO085)
  switch (mode) {
    case Mode::kLsq:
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
      c.steps.filter.prewarp = false;  // appendix A
      c.kf = KalmanConfig{};           // Q = 0.01 I, R = 200 I, P0 = 0.01 I
      c.pf = ParticleFilterConfig::seed_preset();
      c.pf_fix_sigma_m = 20;
      break;
    case Mode::kKf:
      c.trilateration.gauss_newton = true;
      c.trilateration.check_intersections = false;
      c.kf.process_noise_m2 = Mat2::diagonal(Real(0.02), Real(0.02));
      c.kf.initial_variance_m2 = Real(0.25);
      c.kf.innovation_gate = Real(13.8);  // chi-square, 2 dof, 99.9 %
      c.kf_fix_covariance_scale = Real(1);
      break;
    case Mode::kPf:
      c.trilateration.gauss_newton = true;
      c.trilateration.check_intersections = false;
      c.pf.resample = ResamplePolicy::kEssBelow;
      c.pf_fix_sigma_m = Real(2.5);
      c.pf_use_site_bounds = true;
      break;
    case Mode::kBest:
      c.trilateration.gauss_newton = true;
      c.trilateration.check_intersections = false;
      c.pf.resample = ResamplePolicy::kEssBelow;
      c.pf.estimate_heading_bias = true;
      c.pf.heading_bias_init_sigma_rad = Real(0.15);
      // The DMP's heading error grows at every turn (gyro scale error), so the bias state must be
      // free to follow it: 0.05 rad per step.
      c.pf.heading_bias_walk_rad = Real(0.05);
      c.pf.estimate_step_scale = true;
      c.pf.step_scale_init_sigma = Real(0.15);
      c.pf.step_scale_walk = Real(0.004);
      c.pf.heading_sigma_rad = Real(0.06);
      c.pf.step_length_sigma_m = Real(0.06);
      c.pf.position_sigma_m = Real(0.03);
      c.pf.init_radius_m = Real(0.5);
      c.pf_tight = true;
      c.pf_use_site_bounds = true;
      // The particle filter does the smoothing; the EWMA's lag (about a metre at walking speed
      // with eta = 0.2) costs more than its noise reduction gains.
      c.rssi.eta = Real(0.5);
      // Radio that disagrees with the steps: learned offsets, the scan gate, capped residuals
      // (docs/decisions/0003-radio-consistency.md).
      c.radio.enabled = true;
      c.pf.rssi_outlier_cap_sigma = Real(4);
      // Successive scans share their shadowing, so the likelihood counts them as less than
      // independent: sigma x 1.5, the scale at which the engine's 2-sigma ellipses hold 86 % of
      // its errors on the fixed-receiver recordings (docs/decisions/0004-likelihood-sigma.md).
      c.rssi_sigma_scale = Real(1.5);
      break;
  }
  c.steps.filter.prewarp = mode != Mode::kSeedKf && mode != Mode::kSeedPf;
  return c;
}

Status LocalizerConfig::validate(std::size_t particle_capacity) const {
  if (rssi.validate() != Status::kOk || trilateration.validate() != Status::kOk ||
      frame.validate() != Status::kOk || ahrs.validate() != Status::kOk ||
      radio.validate() != Status::kOk ||
      steps.validate() != Status::kOk || kf.validate() != Status::kOk) {
    return Status::kInvalidConfig;
  }
  if (!is_finite(start_m.x) || !is_finite(start_m.y)) return Status::kInvalidConfig;
  if (!accel_calibration.bias_mps2.finite() || !gyro_bias_rps.finite()) return Status::kInvalidConfig;
  const Real(&m)[3][3] = accel_calibration.matrix;
  const Real det = m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) -
                   m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) +
                   m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
  // A scale matrix that folds the axes together (or is not finite) is no calibration.
  if (!is_finite(det) || !(std::fabs(det) > Real(1e-6))) return Status::kInvalidConfig;
  if (!(magnitude_min_swing_mps2 > 0) || !(kf_fix_covariance_scale > 0) ||
      !(kf_min_fix_var_m2 > 0) || !(pf_fix_sigma_m > 0) || !(rssi_sigma_db > 0) ||
      !(rssi_sigma_scale > 0) || !is_finite(device_height_m) ||
      !(pf_no_imu_walk_m_per_sqrt_s >= 0) || !is_finite(pf_no_imu_walk_m_per_sqrt_s)) {
    return Status::kInvalidConfig;
  }
  const bool pf_mode = mode == Mode::kPf || mode == Mode::kSeedPf || mode == Mode::kBest;
  if (pf_mode && pf.validate(particle_capacity) != Status::kOk) return Status::kInvalidConfig;
  return Status::kOk;
}

Localizer::Localizer(const LocalizerConfig& config, const SiteInfo& site, ParticleBuffers particles)
    : config_(config),
      site_(site),
      smoother_(config.rssi),
      frame_(config.frame),
      ahrs_(config.ahrs),
      vertical_steps_(config.steps),
      magnitude_steps_(magnitude_config(config)),
      kf_(config.kf),
      pf_(pf_config(config, site), particles),
      radio_(config.radio),
      pdr_position_m_(config.start_m) {
  init_status_ = config.validate(particles.capacity);
  if (uses_pf() && particles.capacity == 0) init_status_ = Status::kInvalidConfig;
  if (site.beacons.size() > 0 && site.beacons.data() == nullptr) init_status_ = Status::kInvalidConfig;
  for (std::size_t i = 0; init_status_ == Status::kOk && i < site.beacons.size(); ++i) {
    if (!is_finite(site.beacons[i].position_m.x) || !is_finite(site.beacons[i].position_m.y) ||
        site.beacons[i].model.validate() != Status::kOk) {
      init_status_ = Status::kInvalidConfig;
    }
  }
  if (init_status_ != Status::kOk) return;
  kf_.reset(config.start_m);
  if (uses_pf()) {
    (void)pf_.reset(config.start_m);
    (void)refresh_pf_estimate();
  }
  diag_.heading_rad = config.frame.initial_heading_rad;
  estimate_.x_m = config.start_m.x;
  estimate_.y_m = config.start_m.y;
  estimate_.covariance_m2 = kf_.covariance_m2();
  estimate_.status = Status::kOk;
  estimate_.source = EstimateSource::kStart;
}

const ParticleEstimate& Localizer::refresh_pf_estimate() {
  pf_estimate_ = pf_.estimate();
  pf_estimate_fresh_ = true;
  return pf_estimate_;
}

bool Localizer::uses_pf() const {
  return config_.mode == Mode::kPf || config_.mode == Mode::kSeedPf || config_.mode == Mode::kBest;
}
bool Localizer::uses_kf() const { return config_.mode == Mode::kKf || config_.mode == Mode::kSeedKf; }

Status Localizer::admit(Timestamp t) {
  updated_ = false;
  ++diag_.events;
  if (init_status_ != Status::kOk) {
    ++diag_.refused_events;
    return init_status_;
  }
  if (started_ && t < last_t_) {
    ++diag_.refused_events;
    return Status::kTimeNotMonotonic;
  }
  return Status::kOk;
}

void Localizer::publish(Timestamp t, Vec2 position, const Mat2& cov, Status status,
                        EstimateSource source) {
  if (status == Status::kOk && !radio_consistent_) status = Status::kDeadReckoning;
  if (site_.has_bounds &&
      (position.x < site_.bounds_min_m.x || position.x > site_.bounds_max_m.x ||
       position.y < site_.bounds_min_m.y || position.y > site_.bounds_max_m.y)) {
    ++diag_.outside_bounds;
    if (status == Status::kOk || status == Status::kDeadReckoning) status = Status::kOutsideBounds;
  }
  estimate_ = Estimate{t, position.x, position.y, cov, status, source};
  updated_ = true;
}

const char* to_string(EventKind kind) {
  switch (kind) {
    case EventKind::kAccel: return "accel";
    case EventKind::kGyro: return "gyro";
    case EventKind::kOrientation: return "orientation";
    case EventKind::kAdvert: return "advert";
    case EventKind::kScanEnd: return "scan_end";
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

Status Localizer::accept_accel(Timestamp t, const Vec3& raw_accel) {
  Status st = admit(t);
  if (st != Status::kOk) return st;
  if (!raw_accel.finite()) {
    ++diag_.refused_events;
    return Status::kNonFiniteInput;
  }
  const Vec3 accel = config_.accel_calibration.apply(raw_accel);
  started_ = true;
  last_t_ = t;
  have_accel_ = true;
  bool step = false;
  Real length = 0;
  if (!have_quaternion_stream_ && have_gyro_) {
    st = ahrs_.update(last_gyro_rps_, accel, t);
    if (st == Status::kOk) st = frame_.update_orientation(ahrs_.ref_q_body());
  }
  if (frame_.initialised()) {
    Vec3 linear;
    st = frame_.linear_acceleration(accel, &linear);
    if (st == Status::kOk) st = vertical_steps_.update(linear.z, t, &step);
    if (step) length = vertical_steps_.last_step().length_m;
    diag_.heading_rad = frame_.heading_rad();
  } else if (!have_quaternion_stream_) {
    st = magnitude_steps_.update(accel, t, &step);
    if (step) length = magnitude_steps_.last_step().length_m;
  }
  if (step) on_step(t, length);
  return st;
}

Status Localizer::accept_gyro(Timestamp t, const Vec3& gyro) {
  const Status st = admit(t);
  if (st != Status::kOk) return st;
  if (!gyro.finite()) {
    ++diag_.refused_events;
    return Status::kNonFiniteInput;
  }
  started_ = true;
  last_t_ = t;
  last_gyro_rps_ = gyro - config_.gyro_bias_rps;
  have_gyro_ = true;
  return Status::kOk;
}

Status Localizer::accept_orientation(Timestamp t, const Quaternion& q) {
  Status st = admit(t);
  if (st != Status::kOk) return st;
  st = frame_.update_orientation(q);
  if (st != Status::kOk) {
    ++diag_.refused_events;
    return st;
  }
  started_ = true;
  last_t_ = t;
  have_quaternion_stream_ = true;
  diag_.heading_rad = frame_.heading_rad();
  return Status::kOk;
}

Status Localizer::accept_advert(Timestamp t, std::size_t beacon_index, Real rssi_dbm) {
  Status st = admit(t);
  if (st != Status::kOk) return st;
  if (beacon_index >= site_.beacons.size()) {
    ++diag_.refused_events;
    return Status::kUnknownBeacon;
  }
  st = smoother_.update(beacon_index, rssi_dbm, t);
  if (st != Status::kOk) {
    ++diag_.refused_events;
    return st;
  }
  started_ = true;
  last_t_ = t;
  return Status::kOk;
}

void Localizer::on_step(Timestamp t, Real length_m) {
  ++diag_.steps;
  const Real heading = diag_.heading_rad;
  const Vec2 u{length_m * std::cos(heading), length_m * std::sin(heading)};
  switch (config_.mode) {
    case Mode::kLsq:
      return;
    case Mode::kPdr: {
      pdr_position_m_ += u;
      Mat2 cov = estimate_.covariance_m2 + config_.kf.process_noise_m2;
      publish(t, pdr_position_m_, cov, Status::kOk, EstimateSource::kStep);
      return;
    }
    case Mode::kKf:
    case Mode::kSeedKf:
      if (kf_.predict(u) == Status::kOk) {
        publish(t, kf_.state_m(), kf_.covariance_m2(), Status::kOk, EstimateSource::kFilterPredict);
      }
      return;
    case Mode::kPf:
    case Mode::kSeedPf:
    case Mode::kBest:
      if (pf_.predict_step(length_m, heading) == Status::kOk) {
        const ParticleEstimate& e = refresh_pf_estimate();
        publish(t, e.mean_m, e.covariance_m2, Status::kOk, EstimateSource::kFilterPredict);
      }
      return;
  }
}

Status Localizer::accept_scan_end(Timestamp t) {
  const Status st = admit(t);
  if (st != Status::kOk) return st;
  started_ = true;
  last_t_ = t;
  ++diag_.scans;
  if (config_.mode == Mode::kPdr) return Status::kOk;

  trilateration::RangeObservation obs[kMaxHeardBeacons];
  BeaconRssi heard[kMaxHeardBeacons];
  bool fresh[kMaxHeardBeacons];
  rssi::HeardBeacon working_set[kMaxHeardBeacons];
  const std::size_t n_heard = smoother_.fresh(t, working_set, kMaxHeardBeacons);
  std::size_t n = 0;
  for (std::size_t k = 0; k < n_heard; ++k) {
    const rssi::SmoothedRssi& s = working_set[k].value;
    const BeaconInfo& b = site_.beacons[working_set[k].beacon_index];
    ranging::PathLossModel model = b.model;
    if (!(model.shadowing_sigma_db > 0)) model.shadowing_sigma_db = config_.rssi_sigma_db;
    const Real range = model.range_m(s.rssi_dbm);
    const Real dz = config_.use_heights ? b.height_m - config_.device_height_m : Real(0);
    obs[n] = {b.position_m, range, model.range_variance_m2(range)};
    if (dz != 0) {
      // Slant to horizontal; the variance follows d(horizontal) / d(slant) = slant / horizontal
      // (capped: near the foot of a beacon the horizontal range says little).
      const Real h2 = range * range - dz * dz;
      const Real horizontal = h2 > Real(0.01) ? std::sqrt(h2) : Real(0.1);
      const Real gain = range / horizontal < Real(10) ? range / horizontal : Real(10);
      obs[n].range_m = horizontal;
      obs[n].range_var_m2 *= gain * gain;
    }
    ranging::PathLossModel likelihood_model = model;
    likelihood_model.shadowing_sigma_db = model.shadowing_sigma_db * config_.rssi_sigma_scale;
    // The tight likelihood takes only beacons heard since the last scan end: a silent beacon's
    // smoothed value is evidence the filter has already weighed (the smoother keeps it for
    // stale_after, several scans), and counting it again at every scan overweights it.
    fresh[n] = !have_scan_ || s.last_heard > last_scan_t_;
    heard[n] = {b.position_m, s.rssi_dbm, likelihood_model, dz};
    ++n;
  }
  std::size_t n_fresh = 0;
  std::size_t fresh_index[kMaxHeardBeacons];
  for (std::size_t k = 0; k < n; ++k) {
    if (!fresh[k]) continue;
    fresh_index[n_fresh] = working_set[k].beacon_index;
    heard[n_fresh++] = heard[k];
  }
  if (uses_pf() && !have_accel_ && have_scan_ && config_.pf_no_imu_walk_m_per_sqrt_s > 0) {
    // No steps will come: the tag's motion between scans is a random walk.
    const Real dt = static_cast<Real>((t - last_scan_t_).seconds());
    (void)pf_.predict_random_walk(config_.pf_no_imu_walk_m_per_sqrt_s * std::sqrt(dt > 0 ? dt : Real(0)));
    pf_estimate_fresh_ = false;
  }
  last_scan_t_ = t;
  have_scan_ = true;
  trilateration::TrilaterationResult fix;
  const Status fix_status = trilateration::trilaterate(
      config_.trilateration, Span<const trilateration::RangeObservation>(obs, n), &fix);
  diag_.last_fix_status = fix_status;
  if (fix_status == Status::kOk) {
    ++diag_.fixes_ok;
  } else {
    ++diag_.fixes_refused;
  }
  const bool fix_ok = fix_status == Status::kOk;

  switch (config_.mode) {
    case Mode::kLsq:
      if (fix_ok) {
        publish(t, fix.position_m, fix.covariance_m2, Status::kOk, EstimateSource::kFix);
      } else {
        publish(t, {estimate_.x_m, estimate_.y_m}, estimate_.covariance_m2, fix_status,
                EstimateSource::kFix);
      }
      return Status::kOk;
    case Mode::kSeedKf:
    case Mode::kKf: {
      if (!fix_ok) return Status::kOk;
      Mat2 r = config_.kf.measurement_noise_m2;
      if (config_.mode == Mode::kKf) {
        r = fix.covariance_m2 * config_.kf_fix_covariance_scale;
        r.a = r.a < config_.kf_min_fix_var_m2 ? config_.kf_min_fix_var_m2 : r.a;
        r.d = r.d < config_.kf_min_fix_var_m2 ? config_.kf_min_fix_var_m2 : r.d;
        if (!(r.determinant() > 0)) r = Mat2::diagonal(config_.kf_min_fix_var_m2, config_.kf_min_fix_var_m2);
      }
      if (kf_.update(fix.position_m, r) == Status::kOk) {
        publish(t, kf_.state_m(), kf_.covariance_m2(), Status::kOk, EstimateSource::kFilterUpdate);
      }
      return Status::kOk;
    }
    case Mode::kPf:
    case Mode::kSeedPf:
    case Mode::kBest: {
      Status u = Status::kNoData;
      const std::uint32_t recoveries_before = pf_.diagnostics().degeneracy_recoveries;
      if (config_.pf_tight) {
        if (n_fresh > 0) {
          BeaconRssi adjusted[kMaxHeardBeacons];
          RadioAssessment ra;
          // The cloud as the last step or update left it (a pass over the particles only when it
          // moved since without a published estimate).
          const ParticleEstimate prior = pf_estimate_fresh_ ? pf_estimate_ : refresh_pf_estimate();
          if (radio_.assess(t, Span<const BeaconRssi>(heard, n_fresh), fresh_index, prior.mean_m,
                            prior.covariance_m2, have_accel_, adjusted, &ra) != Status::kOk) {
            ra.consistent = true;  // cannot happen for a finite cloud; the readings as they are
            for (std::size_t k = 0; k < n_fresh; ++k) adjusted[k] = heard[k];
          }
          radio_consistent_ = ra.consistent;
          if (ra.consistent) {
            u = pf_.update_rssi(Span<const BeaconRssi>(adjusted, n_fresh), fix_ok ? &fix.position_m : nullptr);
          } else {
            ++diag_.scans_gated;
            publish(t, prior.mean_m, prior.covariance_m2, Status::kDeadReckoning,
                    EstimateSource::kFilterPredict);
          }
        }
      } else if (fix_ok) {
        u = pf_.update_fix(fix.position_m, config_.pf_fix_sigma_m);
      }
      if (u == Status::kOk) {
        // When no particle explained the readings the cloud was re-spread: the filter had lost
        // the walker, and says so.
        const bool lost = pf_.diagnostics().degeneracy_recoveries != recoveries_before;
        const ParticleEstimate& e = refresh_pf_estimate();
        publish(t, e.mean_m, e.covariance_m2, lost ? Status::kDegenerate : Status::kOk,
                EstimateSource::kFilterUpdate);
      }
      return Status::kOk;
    }
    case Mode::kPdr:
      break;
  }
  return Status::kOk;
}

}  // namespace indoorfuse::fusion
