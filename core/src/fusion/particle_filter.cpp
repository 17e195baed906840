#include "indoorfuse/fusion/particle_filter.hpp"

#include <cmath>

#include "indoorfuse/base/fast_math.hpp"

namespace indoorfuse::fusion {
namespace {

constexpr Real kImpossible = Real(-1e30);  // log-weight of a particle outside the site
constexpr Real kIrwinHallScale = Real(1.0 / 147.79715829625);  // 1 / sqrt(4 * (256^2 - 1) / 12)
/// 10 log10(d) = (5 / log2 10) log2(d^2).
constexpr Real kTenLog10PerLog2Sq = Real(5.0 / 3.32192809488736234787);

/// cos and sin of a + d for a known (cos a, sin a) and a small d, by Taylor polynomials of d
/// (4th / 5th order: error < 5e-5 for |d| < 0.6 rad); larger d falls back to libm.
inline void rotate_small(Real cos_a, Real sin_a, Real d, Real* c, Real* s) {
  Real cd = 0;
  Real sd = 0;
  if (d > Real(-0.6) && d < Real(0.6)) {
    const Real d2 = d * d;
    cd = Real(1) - d2 * (Real(0.5) - d2 * Real(1.0 / 24));
    sd = d * (Real(1) - d2 * (Real(1.0 / 6) - d2 * Real(1.0 / 120)));
  } else {
    cd = std::cos(d);
    sd = std::sin(d);
  }
  *c = cos_a * cd - sin_a * sd;
  *s = sin_a * cd + cos_a * sd;
}

}  // namespace

Status ParticleFilterConfig::validate(std::size_t capacity) const {
  if (particles < 1 || particles > capacity) return Status::kInvalidConfig;
  const Real values[] = {init_radius_m, step_length_sigma_m, heading_sigma_rad, position_sigma_m,
                         heading_bias_init_sigma_rad, heading_bias_walk_rad, step_scale_init_sigma,
                         step_scale_walk, recovery_radius_m};
  for (Real v : values) {
    if (!is_finite(v) || v < 0) return Status::kInvalidConfig;
  }
  if (!(ess_threshold > 0) || !(ess_threshold <= 1)) return Status::kInvalidConfig;
  if (!(degeneracy_log_likelihood < 0)) return Status::kInvalidConfig;
  if (use_bounds && !(bounds_min_m.x < bounds_max_m.x && bounds_min_m.y < bounds_max_m.y)) {
    return Status::kInvalidConfig;
  }
  return Status::kOk;
}

ParticleFilterConfig ParticleFilterConfig::seed_preset() {
  ParticleFilterConfig c;
  c.particles = 5000;
  c.init_radius_m = Real(1.0);
  c.step_length_sigma_m = Real(0.1);
  c.heading_sigma_rad = Real(0.1);
  c.position_sigma_m = 0;
  c.resample = ResamplePolicy::kEveryUpdate;
  return c;
}

ParticleFilter::ParticleFilter(const ParticleFilterConfig& config, ParticleBuffers buffers)
    : config_(config), p_(buffers), n_(config.particles), rng_(config.seed) {
  ok_ = p_.x_m && p_.y_m && p_.log_weight && p_.heading_bias_rad && p_.step_scale &&
        config.validate(p_.capacity) == Status::kOk;
  if (ok_) (void)reset({0, 0}, config_.init_radius_m);
}

Real ParticleFilter::gaussian() {
  const std::uint32_t u = rng_.next_u32();
  const auto sum = static_cast<std::int32_t>((u & 0xFF) + ((u >> 8) & 0xFF) + ((u >> 16) & 0xFF) + (u >> 24));
  return static_cast<Real>(sum - 510) * kIrwinHallScale;
}

void ParticleFilter::spread(Vec2 centre, Real radius, bool keep_states) {
  const Real log_w = -std::log(static_cast<Real>(n_));
  for (std::size_t i = 0; i < n_; ++i) {
    const Real r = radius * std::sqrt(rng_.uniform());
    const Real a = Real(2) * kPi * rng_.uniform();
    p_.x_m[i] = centre.x + r * std::cos(a);
    p_.y_m[i] = centre.y + r * std::sin(a);
    p_.log_weight[i] = log_w;
    if (!keep_states) {
      p_.heading_bias_rad[i] =
          config_.estimate_heading_bias ? gaussian() * config_.heading_bias_init_sigma_rad : Real(0);
      p_.step_scale[i] =
          config_.estimate_step_scale ? Real(1) + gaussian() * config_.step_scale_init_sigma : Real(1);
    }
  }
}

Status ParticleFilter::reset(Vec2 start, Real radius) {
  if (!ok_) return Status::kInvalidConfig;
  if (!is_finite(start.x) || !is_finite(start.y) || !is_finite(radius)) return Status::kNonFiniteInput;
  if (radius < 0) return Status::kInvalidArgument;
  spread(start, radius, /*keep_states=*/false);
  diag_ = ParticleDiagnostics{};
  diag_.last_ess = static_cast<Real>(n_);
  return Status::kOk;
}

Status ParticleFilter::predict_step(Real length_m, Real heading_rad) {
  if (!ok_) return Status::kInvalidConfig;
  if (!is_finite(length_m) || !is_finite(heading_rad)) return Status::kNonFiniteInput;
  if (length_m < 0) return Status::kInvalidArgument;
  const Real c0 = std::cos(heading_rad);
  const Real s0 = std::sin(heading_rad);
  const Real sl = config_.step_length_sigma_m;
  const Real sh = config_.heading_sigma_rad;
  const Real sp = config_.position_sigma_m;
  const bool walk_bias = config_.estimate_heading_bias && config_.heading_bias_walk_rad > 0;
  const bool walk_scale = config_.estimate_step_scale && config_.step_scale_walk > 0;
  for (std::size_t i = 0; i < n_; ++i) {
    if (walk_bias) p_.heading_bias_rad[i] += gaussian() * config_.heading_bias_walk_rad;
    if (walk_scale) p_.step_scale[i] += gaussian() * config_.step_scale_walk;
    Real c = 0;
    Real s = 0;
    rotate_small(c0, s0, p_.heading_bias_rad[i] + gaussian() * sh, &c, &s);
    const Real length = p_.step_scale[i] * length_m + gaussian() * sl;
    p_.x_m[i] += length * c;
    p_.y_m[i] += length * s;
    if (sp > 0) {
      p_.x_m[i] += gaussian() * sp;
      p_.y_m[i] += gaussian() * sp;
    }
  }
  if (config_.use_bounds) {
    // Particles that left the site are impossible.
    for (std::size_t i = 0; i < n_; ++i) {
      if (p_.x_m[i] < config_.bounds_min_m.x || p_.x_m[i] > config_.bounds_max_m.x ||
          p_.y_m[i] < config_.bounds_min_m.y || p_.y_m[i] > config_.bounds_max_m.y) {
        p_.log_weight[i] = kImpossible;
      }
    }
    normalise();
  }
  return Status::kOk;
}

Status ParticleFilter::update_fix(Vec2 fix, Real sigma_m) {
  if (!ok_) return Status::kInvalidConfig;
  if (!is_finite(fix.x) || !is_finite(fix.y) || !is_finite(sigma_m)) return Status::kNonFiniteInput;
  if (!(sigma_m > 0)) return Status::kInvalidArgument;
  const Real k = Real(-0.5) / (sigma_m * sigma_m);
  Real max_ll = kImpossible;
  for (std::size_t i = 0; i < n_; ++i) {
    const Real dx = p_.x_m[i] - fix.x;
    const Real dy = p_.y_m[i] - fix.y;
    const Real ll = k * (dx * dx + dy * dy);
    p_.log_weight[i] += ll;
    if (ll > max_ll && p_.log_weight[i] > kImpossible * Real(0.5)) max_ll = ll;
  }
  return finish_update(max_ll, fix);
}

Status ParticleFilter::update_rssi(Span<const BeaconRssi> beacons, const Vec2* fallback_m) {
  if (!ok_) return Status::kInvalidConfig;
  if (beacons.empty()) return Status::kTooFewBeacons;
  constexpr std::size_t kMax = 64;
  if (beacons.size() > kMax) return Status::kCapacityExceeded;
  Real ax[kMax], ay[kMax], p0[kMax], slope[kMax], inv_sigma[kMax], rssi[kMax];
  for (std::size_t j = 0; j < beacons.size(); ++j) {
    const BeaconRssi& b = beacons[j];
    if (!is_finite(b.rssi_dbm) || !is_finite(b.anchor_m.x) || !is_finite(b.anchor_m.y)) {
      return Status::kNonFiniteInput;
    }
    if (b.model.validate() != Status::kOk || !(b.model.shadowing_sigma_db > 0)) {
      return Status::kInvalidArgument;
    }
    ax[j] = b.anchor_m.x;
    ay[j] = b.anchor_m.y;
    p0[j] = b.model.rssi_at_1m_dbm;
    slope[j] = b.model.exponent * kTenLog10PerLog2Sq;
    inv_sigma[j] = Real(1) / b.model.shadowing_sigma_db;
    rssi[j] = b.rssi_dbm;
  }
  const std::size_t m = beacons.size();
  Real max_ll = kImpossible;
  for (std::size_t i = 0; i < n_; ++i) {
    Real ll = 0;
    for (std::size_t j = 0; j < m; ++j) {
      const Real dx = p_.x_m[i] - ax[j];
      const Real dy = p_.y_m[i] - ay[j];
      Real d2 = dx * dx + dy * dy;
      if (d2 < Real(0.01)) d2 = Real(0.01);  // the model does not hold inside 10 cm
      const Real predicted = p0[j] - slope[j] * fast_log2(d2);
      const Real r = (rssi[j] - predicted) * inv_sigma[j];
      ll -= Real(0.5) * r * r;
    }
    p_.log_weight[i] += ll;
    if (ll > max_ll && p_.log_weight[i] > kImpossible * Real(0.5)) max_ll = ll;
  }
  const Vec2 centre = fallback_m ? *fallback_m : estimate().mean_m;
  return finish_update(max_ll, centre);
}

Status ParticleFilter::finish_update(Real max_ll, Vec2 recovery_centre) {
  ++diag_.updates;
  diag_.last_max_log_likelihood = max_ll;
  if (max_ll < config_.degeneracy_log_likelihood) {
    // No particle explains the measurement: the cloud has lost the walker.
    spread(recovery_centre, config_.recovery_radius_m, /*keep_states=*/true);
    ++diag_.degeneracy_recoveries;
    diag_.last_ess = static_cast<Real>(n_);
    return Status::kOk;
  }
  normalise();
  if (config_.resample == ResamplePolicy::kEveryUpdate ||
      diag_.last_ess < config_.ess_threshold * static_cast<Real>(n_)) {
    resample();
  }
  return Status::kOk;
}

void ParticleFilter::normalise() {
  Real max_lw = kImpossible;
  for (std::size_t i = 0; i < n_; ++i) {
    if (p_.log_weight[i] > max_lw) max_lw = p_.log_weight[i];
  }
  Real sum = 0;
  Real sum_sq = 0;
  for (std::size_t i = 0; i < n_; ++i) {
    const Real w = fast_exp(p_.log_weight[i] - max_lw);
    sum += w;
    sum_sq += w * w;
  }
  const Real offset = max_lw + std::log(sum);
  for (std::size_t i = 0; i < n_; ++i) p_.log_weight[i] -= offset;
  diag_.last_ess = sum * sum / sum_sq;
}

void ParticleFilter::resample() {
  // Offspring counts by systematic resampling, written over the (normalised) log-weights.
  Real* count = p_.log_weight;
  const Real n_real = static_cast<Real>(n_);
  // Total of the weights as float sums them: positions are scaled by it (round-off guard).
  Real total = 0;
  for (std::size_t i = 0; i < n_; ++i) total += fast_exp(p_.log_weight[i]);
  const Real spacing = total / n_real;
  const Real u0 = rng_.uniform();
  Real position = u0 * spacing;
  Real cumulative = 0;
  std::size_t taken = 0;
  for (std::size_t i = 0; i < n_; ++i) {
    cumulative += fast_exp(p_.log_weight[i]);
    std::size_t c = 0;
    while (taken < n_ && position < cumulative) {
      ++c;
      ++taken;
      // Recomputed from k, not accumulated, so the positions carry no running round-off.
      position = (static_cast<Real>(taken) + u0) * spacing;
    }
    count[i] = static_cast<Real>(c);
  }
  // Any positions left by round-off at the very end go to the last particle.
  if (taken < n_) count[n_ - 1] += static_cast<Real>(n_ - taken);
  // Surplus copies fill the slots of particles without offspring.
  std::size_t hole = 0;
  for (std::size_t i = 0; i < n_; ++i) {
    for (auto c = static_cast<std::size_t>(count[i]); c > 1; --c) {
      while (count[hole] != Real(0)) ++hole;
      p_.x_m[hole] = p_.x_m[i];
      p_.y_m[hole] = p_.y_m[i];
      p_.heading_bias_rad[hole] = p_.heading_bias_rad[i];
      p_.step_scale[hole] = p_.step_scale[i];
      count[hole] = 1;
    }
  }
  const Real log_w = -std::log(n_real);
  for (std::size_t i = 0; i < n_; ++i) p_.log_weight[i] = log_w;
  ++diag_.resamples;
  diag_.last_ess = n_real;
}

Status ParticleFilter::resample_now() {
  if (!ok_) return Status::kInvalidConfig;
  resample();
  return Status::kOk;
}

Real ParticleFilter::weight(std::size_t i) const { return i < n_ ? fast_exp(p_.log_weight[i]) : Real(0); }

ParticleEstimate ParticleFilter::estimate() const {
  ParticleEstimate e;
  if (!ok_) return e;
  Real sw = 0, mx = 0, my = 0, mb = 0, ms = 0;
  for (std::size_t i = 0; i < n_; ++i) {
    const Real w = fast_exp(p_.log_weight[i]);
    sw += w;
    mx += w * p_.x_m[i];
    my += w * p_.y_m[i];
    mb += w * p_.heading_bias_rad[i];
    ms += w * p_.step_scale[i];
  }
  const Real inv = Real(1) / sw;
  e.mean_m = {mx * inv, my * inv};
  e.heading_bias_rad = mb * inv;
  e.step_scale = ms * inv;
  Real cxx = 0, cxy = 0, cyy = 0;
  for (std::size_t i = 0; i < n_; ++i) {
    const Real w = fast_exp(p_.log_weight[i]) * inv;
    const Real dx = p_.x_m[i] - e.mean_m.x;
    const Real dy = p_.y_m[i] - e.mean_m.y;
    cxx += w * dx * dx;
    cxy += w * dx * dy;
    cyy += w * dy * dy;
  }
  e.covariance_m2 = {cxx, cxy, cxy, cyy};
  e.ess = diag_.last_ess;
  return e;
}

}  // namespace indoorfuse::fusion
