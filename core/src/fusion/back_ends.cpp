#include "indoorfuse/fusion/back_ends.hpp"

#include <cmath>

namespace indoorfuse::fusion {
namespace {

ParticleFilterConfig with_bounds(const PfBackEndConfig& c, bool has_bounds, Vec2 lo, Vec2 hi) {
  ParticleFilterConfig p = c.filter;
  if (c.site_bounds && has_bounds) {
    p.use_bounds = true;
    p.bounds_min_m = lo;
    p.bounds_max_m = hi;
  }
  return p;
}

}  // namespace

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

const char* to_string(BackEnd back_end) {
  switch (back_end) {
    case BackEnd::kLsq: return "lsq";
    case BackEnd::kPdr: return "pdr";
    case BackEnd::kKf: return "kf";
    case BackEnd::kPf: return "pf";
  }
  return "unknown";
}

Output LsqBackEnd::on_scan(const Fix& fix, Vec2 last_position_m, const Mat2& last_covariance_m2) const {
  if (fix.ok()) return {true, fix.result.position_m, fix.result.covariance_m2, Status::kOk, EstimateSource::kFix};
  return {true, last_position_m, last_covariance_m2, fix.status, EstimateSource::kFix};
}

Status PdrBackEndConfig::validate() const {
  return step_var_m2 >= 0 && is_finite(step_var_m2) ? Status::kOk : Status::kInvalidConfig;
}

Output PdrBackEnd::on_step(const Step& step, const Mat2& last_covariance_m2) {
  if (reckoner_.add_step(step.t, step.length_m, step.heading_rad) != Status::kOk) return {};
  const Mat2 cov = last_covariance_m2 + Mat2::diagonal(config_.step_var_m2, config_.step_var_m2);
  return {true, reckoner_.position_m(), cov, Status::kOk, EstimateSource::kStep};
}

Status KfBackEndConfig::validate() const {
  if (filter.validate() != Status::kOk) return Status::kInvalidConfig;
  if (!(fix_covariance_scale > 0) || !is_finite(fix_covariance_scale) || !(min_fix_var_m2 > 0) ||
      !is_finite(min_fix_var_m2) || !(no_imu_walk_m_per_sqrt_s >= 0) || !is_finite(no_imu_walk_m_per_sqrt_s)) {
    return Status::kInvalidConfig;
  }
  return Status::kOk;
}

Output KfBackEnd::on_step(const Step& step) {
  const Vec2 u{step.length_m * std::cos(step.heading_rad), step.length_m * std::sin(step.heading_rad)};
  if (kf_.predict(u) != Status::kOk) return {};
  return {true, kf_.state_m(), kf_.covariance_m2(), Status::kOk, EstimateSource::kFilterPredict};
}

Output KfBackEnd::on_scan(Timestamp t, const Fix& fix, bool moving) {
  bool predicted = false;
  if (!moving && have_scan_ && config_.no_imu_walk_m_per_sqrt_s > 0) {
    // No steps will come: the tag's motion between scans is a random walk.
    const Real dt = static_cast<Real>((t - last_scan_t_).seconds());
    const Real q = config_.no_imu_walk_m_per_sqrt_s * config_.no_imu_walk_m_per_sqrt_s * (dt > 0 ? dt : Real(0));
    predicted = kf_.predict({}, Mat2::diagonal(q, q)) == Status::kOk;
  }
  last_scan_t_ = t;
  have_scan_ = true;
  const Output predicted_only{predicted, kf_.state_m(), kf_.covariance_m2(), Status::kOk, EstimateSource::kFilterPredict};
  if (!fix.ok()) return predicted_only;
  Mat2 r = config_.filter.measurement_noise_m2;
  if (config_.noise_from_fix) {
    const Real floor = config_.min_fix_var_m2;
    r = fix.result.covariance_m2 * config_.fix_covariance_scale;
    r.a = r.a < floor ? floor : r.a;
    r.d = r.d < floor ? floor : r.d;
    if (!(r.determinant() > 0)) r = Mat2::diagonal(floor, floor);
  }
  if (kf_.update(fix.result.position_m, r) != Status::kOk) return predicted_only;
  return {true, kf_.state_m(), kf_.covariance_m2(), Status::kOk, EstimateSource::kFilterUpdate};
}

Status PfBackEndConfig::validate(std::size_t particle_capacity) const {
  if (filter.validate(particle_capacity) != Status::kOk || monitor.validate() != Status::kOk) {
    return Status::kInvalidConfig;
  }
  if (!(fix_sigma_m > 0) || !is_finite(fix_sigma_m) || !(no_imu_walk_m_per_sqrt_s >= 0) ||
      !is_finite(no_imu_walk_m_per_sqrt_s) || !(absolute_heading_turn_walk >= 0) ||
      !is_finite(absolute_heading_turn_walk)) {
    return Status::kInvalidConfig;
  }
  return Status::kOk;
}

PfBackEnd::PfBackEnd(const PfBackEndConfig& config, ParticleBuffers particles, bool has_bounds, Vec2 lo, Vec2 hi)
    : config_(config), pf_(with_bounds(config, has_bounds, lo, hi), particles), monitor_(config.monitor) {}

void PfBackEnd::reset(Vec2 start_m) {
  (void)pf_.reset(start_m);
  (void)refresh_estimate();
}

void PfBackEnd::reset_at(Vec2 at_m, Real radius_m) {
  (void)pf_.reset(at_m, radius_m);
  (void)refresh_estimate();
}

const ParticleEstimate& PfBackEnd::reset_uniform(Vec2 lo_m, Vec2 hi_m) {
  (void)pf_.reset_uniform(lo_m, hi_m);
  return refresh_estimate();
}

const ParticleEstimate& PfBackEnd::refresh_estimate() {
  estimate_ = pf_.estimate();
  estimate_fresh_ = true;
  return estimate_;
}

Output PfBackEnd::on_step(const Step& step) {
  if (pf_.predict_step(step.length_m, step.heading_rad) != Status::kOk) return {};
  monitor_.walked(step.length_m);
  const ParticleEstimate& e = refresh_estimate();
  // After a scan the radio monitor refused, the estimate follows the steps alone until the
  // radio agrees again.
  return {true, e.mean_m, e.covariance_m2, radio_consistent_ ? Status::kOk : Status::kDeadReckoning,
          EstimateSource::kFilterPredict};
}

Output PfBackEnd::on_scan(Timestamp t, const RadioScan& scan, const Fix& fix, bool moving) {
  if (!moving && have_scan_ && config_.no_imu_walk_m_per_sqrt_s > 0) {
    // No steps will come: the tag's motion between scans is a random walk.
    const Real dt = static_cast<Real>((t - last_scan_t_).seconds());
    (void)pf_.predict_random_walk(config_.no_imu_walk_m_per_sqrt_s * std::sqrt(dt > 0 ? dt : Real(0)));
    estimate_fresh_ = false;
  }
  last_scan_t_ = t;
  have_scan_ = true;

  Status u = Status::kNoData;
  const std::uint32_t recoveries_before = pf_.diagnostics().degeneracy_recoveries;
  if (config_.tight) {
    if (scan.rssi_count == 0) return {};
    BeaconRssi adjusted[kMaxHeardBeacons];
    RadioAssessment ra;
    // The cloud as the last step or update left it (a pass over the particles only when it
    // moved since without a published estimate).
    const ParticleEstimate prior = estimate_fresh_ ? estimate_ : refresh_estimate();
    // With floors the monitor weighs each beacon as the cloud's likeliest floor sees it; the
    // filter then takes the corrected readings with the beacons' own floors, each particle
    // through its own.
    const bool floors = pf_.has_floors();
    if (monitor_.assess(t, scan.rssi_span(), scan.rssi_beacon, prior.mean_m, prior.covariance_m2, moving, adjusted,
                        &ra, floors ? &pf_.floor_model() : nullptr, floors ? pf_.floor_estimate() : 0,
                        scan.rssi_floor, scan.rssi_field) != Status::kOk) {
      ra.consistent = true;  // cannot happen for a finite cloud; the readings as they are
      for (std::size_t k = 0; k < scan.rssi_count; ++k) adjusted[k] = scan.rssi[k];
    }
    radio_consistent_ = ra.consistent;
    if (!ra.consistent) {
      ++scans_gated_;
      return {true, prior.mean_m, prior.covariance_m2, Status::kDeadReckoning, EstimateSource::kFilterPredict};
    }
    u = pf_.update_rssi(Span<const BeaconRssi>(adjusted, scan.rssi_count), fix.ok() ? &fix.result.position_m : nullptr,
                        scan.rssi_floor, scan.rssi_field);
  } else if (fix.ok()) {
    u = pf_.update_fix(fix.result.position_m, config_.fix_sigma_m);
  }
  if (u != Status::kOk) return {};
  // When no particle explained the readings the cloud was re-spread: the filter had lost the
  // walker, and says so.
  const bool lost = pf_.diagnostics().degeneracy_recoveries != recoveries_before;
  const ParticleEstimate& e = refresh_estimate();
  return {true, e.mean_m, e.covariance_m2, lost ? Status::kDegenerate : Status::kOk, EstimateSource::kFilterUpdate};
}

}  // namespace indoorfuse::fusion
