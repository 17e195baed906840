#include "indoorfuse/fusion/particle_filter.hpp"

#include <cmath>
#include <cstring>
#include <type_traits>

#include "indoorfuse/base/capacity.hpp"
#include "indoorfuse/base/fast_math.hpp"
#include "indoorfuse/base/quaternion.hpp"
#include "particle_filter_internal.hpp"
#include "particle_lanes.hpp"

namespace indoorfuse::fusion {

using detail::kImpossible;

namespace {

constexpr Real kIrwinHallScale = Real(1.0 / 147.79715829625);  // 1 / sqrt(4 * (256^2 - 1) / 12)

/// cos and sin of a + d for a known (cos a, sin a) and a small d, by Taylor polynomials of d
/// (4th / 5th order: error < 7e-5 for |d| < 0.6 rad); a larger d takes the range-reduced
/// fast_sincos (no libm whatever d is). The prediction keeps d small by rotating about the
/// cloud's mean heading bias, so the second branch is for stragglers.
inline void rotate_small(Real cos_a, Real sin_a, Real d, Real* c, Real* s) {
  Real cd = 0;
  Real sd = 0;
  if (d > Real(-0.6) && d < Real(0.6)) {
    const Real d2 = d * d;
    cd = Real(1) - d2 * (Real(0.5) - d2 * Real(1.0 / 24));
    sd = d * (Real(1) - d2 * (Real(1.0 / 6) - d2 * Real(1.0 / 120)));
  } else {
    fast_sincos(d, &sd, &cd);
  }
  *c = cos_a * cd - sin_a * sd;
  *s = sin_a * cd + cos_a * sd;
}

/// Approximately standard normal: the Irwin-Hall sum of the four bytes of one draw.
inline Real irwin_hall(Rng& rng) {
  const std::uint32_t u = rng.next_u32();
  const auto sum =
      static_cast<std::int32_t>((u & 0xFF) + ((u >> 8) & 0xFF) + ((u >> 16) & 0xFF) + (u >> 24));
  return static_cast<Real>(sum - 510) * kIrwinHallScale;
}

/// Two approximately standard normal variates from one draw: each is the sum of four uniform
/// 4-bit nibbles (Irwin-Hall of order 4 on 61 levels, mean 30, variance 85), added lane-wise
/// with two masks. Used for the per-step noise, where one RNG call per particle matters.
constexpr Real kNibbleScale = Real(1.0 / 9.21954445729288731);  // 1 / sqrt(4 * 255 / 12)
inline void irwin_hall_pair(Rng& rng, Real* a, Real* b) {
  const std::uint32_t u = rng.next_u32();
  const std::uint32_t pairs = (u & 0x0F0F0F0Fu) + ((u >> 4) & 0x0F0F0F0Fu);          // 4 x (0..30)
  const std::uint32_t quads = (pairs & 0x00FF00FFu) + ((pairs >> 8) & 0x00FF00FFu);  // 2 x (0..60)
  *a = static_cast<Real>(static_cast<std::int32_t>(quads & 0xFFFFu) - 30) * kNibbleScale;
  *b = static_cast<Real>(static_cast<std::int32_t>(quads >> 16) - 30) * kNibbleScale;
}

/// Position diffusion: independent N(0, sigma^2) increments of x and y from one draw.
inline void diffuse(Rng& rng, Real* x, Real* y, Real sigma) {
  Real nx = 0;
  Real ny = 0;
  irwin_hall_pair(rng, &nx, &ny);
  *x += nx * sigma;
  *y += ny * sigma;
}

}  // namespace

Status ParticleFilterConfig::validate(std::size_t capacity) const {
  if (particles < 1 || particles > capacity) return Status::kInvalidConfig;
  const Real values[] = {init_radius_m,
                         step_length_sigma_m,
                         heading_sigma_rad,
                         position_sigma_m,
                         heading_bias_init_sigma_rad,
                         heading_bias_walk_rad,
                         step_scale_init_sigma,
                         step_scale_walk,
                         recovery_radius_m,
                         rssi_outlier_cap_sigma,
                         wall_penalty_nats,
                         heading_bias_turn_walk};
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
    : config_(config), p_(buffers), n_(config.particles), rng_(config.seed), lanes_(config.seed) {
  ok_ = p_.x_m && p_.y_m && p_.log_weight && p_.heading_bias_rad && p_.step_scale &&
        config.validate(p_.capacity) == Status::kOk;
  if (ok_ && p_.resample_scratch) {  // the resampler keeps it all zeros between calls
    for (std::size_t i = 0; i < n_; ++i) p_.resample_scratch[i] = 0;
  }
  if (ok_) (void)reset({0, 0}, config_.init_radius_m);
}

Real ParticleFilter::gaussian() { return irwin_hall(rng_); }

void ParticleFilter::spread(Vec2 centre, Real radius, bool keep_states) {
  uniform_ = true;
  mass_lost_ = 0;
  estimate_cached_ = false;
  if (!keep_states) bias_ref_ = 0;  // fresh biases are centred on zero
  has_last_step_heading_ = false;
  for (std::size_t i = 0; i < n_; ++i) {
    const Real r = radius * std::sqrt(rng_.uniform());
    const Real a = Real(2) * kPi * rng_.uniform();
    p_.x_m[i] = centre.x + r * std::cos(a);
    p_.y_m[i] = centre.y + r * std::sin(a);
    if (!keep_states) {
      p_.heading_bias_rad[i] = config_.estimate_heading_bias
                                   ? gaussian() * config_.heading_bias_init_sigma_rad
                                   : Real(0);
      p_.step_scale[i] = config_.estimate_step_scale
                             ? Real(1) + gaussian() * config_.step_scale_init_sigma
                             : Real(1);
    }
  }
}

void ParticleFilter::set_walls(const WallMap* walls, std::size_t n) {
  bool any = false;
  for (std::size_t k = 0; walls != nullptr && k < n; ++k) any = any || !walls[k].empty();
  walls_ = any ? walls : nullptr;
  wall_maps_ = any ? n : 0;
}

Status ParticleFilter::set_radio_map(const RadioMap* map) {
  if (map == nullptr || map->empty()) {
    radio_map_ = nullptr;
    return Status::kOk;
  }
  if (map->validate() != Status::kOk) return Status::kInvalidArgument;
  radio_map_ = map;
  return Status::kOk;
}

const WallMap* ParticleFilter::walls_of(std::int32_t floor) const {
  if (wall_maps_ <= 1 || !floors_) return walls_;
  const std::int32_t k = floor - floor_model_.min_floor;
  return k >= 0 && static_cast<std::size_t>(k) < wall_maps_ ? &walls_[k] : walls_;
}

Status FloorModel::validate() const {
  if (!(min_floor <= max_floor) || max_floor - min_floor >= kMaxSpan) return Status::kInvalidConfig;
  if (min_floor < -128 || max_floor > 127) return Status::kInvalidConfig;
  if (!is_finite(storey_m) || !(storey_m > 0) || !is_finite(loss_db) || !(loss_db >= 0) ||
      !is_finite(loss_extra_db) || !(loss_extra_db >= 0)) {
    return Status::kInvalidConfig;
  }
  return Status::kOk;
}

Status ParticleFilter::set_floors(const FloorModel& model, std::int32_t start_floor) {
  if (!ok_) return Status::kInvalidConfig;
  if (p_.floor == nullptr) return Status::kInvalidArgument;
  if (model.validate() != Status::kOk) return Status::kInvalidConfig;
  floors_ = true;
  floor_model_ = model;
  start_floor_ = start_floor < model.min_floor   ? model.min_floor
                 : start_floor > model.max_floor ? model.max_floor
                                                 : start_floor;
  for (std::size_t i = 0; i < n_; ++i) p_.floor[i] = static_cast<std::int8_t>(start_floor_);
  floors_mixed_ = false;
  floors_common_ = start_floor_;
  return Status::kOk;
}

void ParticleFilter::check_floors_mixed() {
  if (!floors_ || n_ == 0) return;
  const std::int8_t f0 = p_.floor[0];
  bool mixed = false;
  for (std::size_t i = 1; i < n_; ++i) mixed |= p_.floor[i] != f0;
  floors_mixed_ = mixed;
  floors_common_ = f0;
}

void ParticleFilter::shift_floors(std::int32_t delta) {
  if (!ok_ || !floors_ || delta == 0) return;
  bool any_out = false;
  for (std::size_t i = 0; i < n_; ++i) {
    const std::int32_t f = p_.floor[i] + delta;
    any_out |= f < floor_model_.min_floor || f > floor_model_.max_floor;
  }
  if (any_out && uniform_) {
    for (std::size_t i = 0; i < n_; ++i) p_.log_weight[i] = 0;
    uniform_ = false;
  }
  for (std::size_t i = 0; i < n_; ++i) {
    std::int32_t f = p_.floor[i] + delta;
    if (f < floor_model_.min_floor || f > floor_model_.max_floor) {
      f = f < floor_model_.min_floor ? floor_model_.min_floor : floor_model_.max_floor;
      p_.log_weight[i] -= config_.wall_penalty_nats;  // a floor the site does not have
    }
    p_.floor[i] = static_cast<std::int8_t>(f);
  }
  estimate_cached_ = false;
  if (any_out) {
    normalise();
    if (diag_.last_ess < config_.ess_threshold * static_cast<Real>(n_))
      resample_from_log_weights(0);
  }
  check_floors_mixed();
}

std::int32_t ParticleFilter::floor_estimate(Real* probability) const {
  if (!floors_ || n_ == 0) {
    if (probability) *probability = 1;
    return floors_ ? start_floor_ : 0;
  }
  if (!floors_mixed_) {
    if (probability) *probability = 1;
    return floors_common_;
  }
  Real mass[FloorModel::kMaxSpan] = {};
  Real total = 0;
  for (std::size_t i = 0; i < n_; ++i) {
    const Real w = uniform_ ? Real(1) : fast_exp(p_.log_weight[i]);
    total += w;
    mass[p_.floor[i] - floor_model_.min_floor] += w;
  }
  std::int32_t best = 0;
  for (std::int32_t k = 1; k <= floor_model_.max_floor - floor_model_.min_floor; ++k) {
    if (mass[k] > mass[best]) best = k;
  }
  if (probability) *probability = total > 0 ? mass[best] / total : Real(0);
  return floor_model_.min_floor + best;
}

Status ParticleFilter::reset(Vec2 start, Real radius) {
  if (!ok_) return Status::kInvalidConfig;
  if (!is_finite(start.x) || !is_finite(start.y) || !is_finite(radius))
    return Status::kNonFiniteInput;
  if (radius < 0) return Status::kInvalidArgument;
  spread(start, radius, /*keep_states=*/false);
  if (floors_) {
    for (std::size_t i = 0; i < n_; ++i) p_.floor[i] = static_cast<std::int8_t>(start_floor_);
    floors_mixed_ = false;
    floors_common_ = start_floor_;
  }
  diag_ = ParticleDiagnostics{};
  diag_.last_ess = static_cast<Real>(n_);
  return Status::kOk;
}

Status ParticleFilter::reset_uniform(Vec2 lo, Vec2 hi) {
  if (!ok_) return Status::kInvalidConfig;
  if (!is_finite(lo.x) || !is_finite(lo.y) || !is_finite(hi.x) || !is_finite(hi.y))
    return Status::kNonFiniteInput;
  if (!(lo.x <= hi.x) || !(lo.y <= hi.y)) return Status::kInvalidArgument;
  spread({lo.x, lo.y}, Real(0), /*keep_states=*/false);  // the states; positions below
  for (std::size_t i = 0; i < n_; ++i) {
    p_.x_m[i] = lo.x + (hi.x - lo.x) * rng_.uniform();
    p_.y_m[i] = lo.y + (hi.y - lo.y) * rng_.uniform();
  }
  if (floors_) {
    // A start nobody knows is on any of the site's floors, in equal shares.
    const std::int32_t span = floor_model_.max_floor - floor_model_.min_floor + 1;
    for (std::size_t i = 0; i < n_; ++i) {
      p_.floor[i] = static_cast<std::int8_t>(
          floor_model_.min_floor + static_cast<std::int32_t>(i % static_cast<std::size_t>(span)));
    }
    check_floors_mixed();
  }
  diag_ = ParticleDiagnostics{};
  diag_.last_ess = static_cast<Real>(n_);
  return Status::kOk;
}

namespace {

constexpr std::size_t K = kParticleLanes;

struct PredictArgs {
  Real length_m, c0, s0, bias_ref;
  Real sh, sl, sp, bias_walk, scale_walk;
};

#if !INDOORFUSE_PF_SCALAR
namespace v = detail::lanes;

/// The prediction of one slice of `count` (<= v::kN) particles from i0, one vector
/// (particle_lanes.hpp): particle i0 + l draws from the slice's stream l, also past `count` (as
/// on the device). The rotation is the small-angle polynomial unless some lane's angle is beyond
/// its range; then fast_sincos lane by lane (no libm). kFull: count == v::kN.
template <bool kBias, bool kScale, bool kDiffuse, bool kFull>
inline void predict_slice(v::RngV& r, const ParticleBuffers& p, std::size_t i0, std::size_t count,
                          const PredictArgs& a, v::RealV* bias_sum) {
  const std::size_t n = kFull ? v::kN : count;
  v::RealV n_heading, n_length, walk_b, walk_s, ex, ey;
  v::nibble_pair(r.next(), kNibbleScale, &n_heading, &n_length);
  if (kBias || kScale) v::nibble_pair(r.next(), kNibbleScale, &walk_b, &walk_s);
  if (kDiffuse) v::nibble_pair(r.next(), kNibbleScale, &ex, &ey);
  if (!kFull && n == 0) return;
  v::RealV d = n_heading * a.sh;
  v::RealV length = v::splat(a.length_m);
  if (kBias) {
    const v::RealV bias = v::load_n(p.heading_bias_rad + i0, n) + walk_b * a.bias_walk;
    v::store_n(p.heading_bias_rad + i0, bias, n);
    d += bias - a.bias_ref;
    // The lanes past a partial slice hold no particle.
    *bias_sum += kFull ? bias : v::first_lanes(bias, n);
  }
  if (kScale) {
    const v::RealV scale = v::load_n(p.step_scale + i0, n) + walk_s * a.scale_walk;
    v::store_n(p.step_scale + i0, scale, n);
    length *= scale;
  }
  length += n_length * a.sl;
  v::RealV cd, sd;
  if (!v::any((d >= Real(0.6)) | (d <= Real(-0.6)))) {
    const v::RealV d2 = d * d;
    cd = Real(1) - d2 * (Real(0.5) - d2 * Real(1.0 / 24));
    sd = d * (Real(1) - d2 * (Real(1.0 / 6) - d2 * Real(1.0 / 120)));
  } else {
    for (std::size_t l = 0; l < v::kN; ++l) {
      Real s = 0, c = 0;
      fast_sincos(d[l], &s, &c);
      sd[l] = s;
      cd[l] = c;
    }
  }
  const v::RealV cos_h = a.c0 * cd - a.s0 * sd;
  const v::RealV sin_h = a.s0 * cd + a.c0 * sd;
  v::RealV x = v::load_n(p.x_m + i0, n) + length * cos_h;
  v::RealV y = v::load_n(p.y_m + i0, n) + length * sin_h;
  if (kDiffuse) {
    x += ex * a.sp;
    y += ey * a.sp;
  }
  v::store_n(p.x_m + i0, x, n);
  v::store_n(p.y_m + i0, y, n);
}

/// The prediction of particles [begin, end) (begin a multiple of K): chunks of K particles,
/// each K / v::kN vector slices with their own streams, held in registers for the whole range.
/// Returns the range's summed bias after the walk.
template <bool kBias, bool kScale, bool kDiffuse>
Real predict_lanes(RngLanes<K>* rng, const ParticleBuffers& p, std::size_t begin, std::size_t end,
                   const PredictArgs& a) {
  constexpr std::size_t kSlices = K / v::kN;
  static_assert(kSlices * v::kN == K, "a chunk's streams fill whole vectors");
  std::uint32_t words[4][K];
  rng->get_state(words);
  v::RngV r[kSlices];
  for (std::size_t g = 0; g < kSlices; ++g) {
    std::memcpy(&r[g].s0, words[0] + g * v::kN, sizeof r[g].s0);
    std::memcpy(&r[g].s1, words[1] + g * v::kN, sizeof r[g].s1);
    std::memcpy(&r[g].s2, words[2] + g * v::kN, sizeof r[g].s2);
    std::memcpy(&r[g].s3, words[3] + g * v::kN, sizeof r[g].s3);
  }
  v::RealV bias_sum{};
  std::size_t i0 = begin;
  for (; i0 + K <= end; i0 += K) {
    for (std::size_t g = 0; g < kSlices; ++g) {
      predict_slice<kBias, kScale, kDiffuse, true>(r[g], p, i0 + g * v::kN, v::kN, a, &bias_sum);
    }
  }
  if (i0 < end) {
    for (std::size_t g = 0; g < kSlices; ++g) {
      const std::size_t first = i0 + g * v::kN;
      const std::size_t count = first >= end ? 0 : (end - first < v::kN ? end - first : v::kN);
      predict_slice<kBias, kScale, kDiffuse, false>(r[g], p, first, count, a, &bias_sum);
    }
  }
  for (std::size_t g = 0; g < kSlices; ++g) {
    std::memcpy(words[0] + g * v::kN, &r[g].s0, sizeof r[g].s0);
    std::memcpy(words[1] + g * v::kN, &r[g].s1, sizeof r[g].s1);
    std::memcpy(words[2] + g * v::kN, &r[g].s2, sizeof r[g].s2);
    std::memcpy(words[3] + g * v::kN, &r[g].s3, sizeof r[g].s3);
  }
  rng->set_state(words);
  Real total = 0;
  for (std::size_t l = 0; l < v::kN; ++l) total += bias_sum[l];
  return kBias ? total : Real(0);
}
#endif

#if defined(__ARM_ARCH_PROFILE) && __ARM_ARCH_PROFILE == 'M'
/// On a microcontroller's scalar FPU the staging arrays above cost loads and stores and the
/// unrolled lanes cost flash: each particle is predicted whole, drawing its lane's three numbers
/// in a row. Lane streams are independent, so every particle gets the noise it gets on the host
/// (the rotation's polynomial is chosen per particle here, per chunk there: 1e-5 m apart).
inline std::uint32_t pair_levels(std::uint32_t u) {
  const std::uint32_t pairs = (u & 0x0F0F0F0Fu) + ((u >> 4) & 0x0F0F0F0Fu);
  return (pairs & 0x00FF00FFu) + ((pairs >> 8) & 0x00FF00FFu);
}
inline Real level_lo(std::uint32_t q) {
  return static_cast<Real>(static_cast<std::int32_t>(q & 0xFFFFu) - 30) * kNibbleScale;
}
inline Real level_hi(std::uint32_t q) {
  return static_cast<Real>(static_cast<std::int32_t>(q >> 16) - 30) * kNibbleScale;
}

template <bool kBias, bool kScale, bool kDiffuse, bool kFull>
inline void predict_chunk(RngLanes<K>& rng, const ParticleBuffers& p, std::size_t i0,
                          std::size_t count, const PredictArgs& a, Real* bias_sum) {
  constexpr int kDraws = 1 + ((kBias || kScale) ? 1 : 0) + (kDiffuse ? 1 : 0);
  for (std::size_t l = 0; l < K; ++l) {
    std::uint32_t u[3];
    rng.next_u32_lane(l, u, kDraws);  // every lane draws, as on the host, also past `count`
    if (!kFull && l >= count) continue;
    const std::size_t i = i0 + l;
    const std::uint32_t q0 = pair_levels(u[0]);
    Real d = level_lo(q0) * a.sh;
    Real length = a.length_m;
    if (kBias || kScale) {
      const std::uint32_t q1 = pair_levels(u[1]);
      if (kBias) {
        const Real b = p.heading_bias_rad[i] + level_lo(q1) * a.bias_walk;
        p.heading_bias_rad[i] = b;
        d += b - a.bias_ref;
        bias_sum[0] += b;
      }
      if (kScale) {
        const Real sc = p.step_scale[i] + level_hi(q1) * a.scale_walk;
        p.step_scale[i] = sc;
        length *= sc;
      }
    }
    length += level_hi(q0) * a.sl;
    Real c = 0;
    Real s = 0;
    rotate_small(a.c0, a.s0, d, &c, &s);
    p.x_m[i] += length * c;
    p.y_m[i] += length * s;
    if (kDiffuse) {
      const std::uint32_t q2 = pair_levels(u[kDraws - 1]);
      p.x_m[i] += level_lo(q2) * a.sp;
      p.y_m[i] += level_hi(q2) * a.sp;
    }
  }
}
#endif

/// The prediction with heading-bias and/or step-scale states, specialised at compile time on
/// which states are estimated, for particles [begin, end) (begin a multiple of K). Particle i
/// draws from lane i % K.
/// Each particle's heading is heading + bias_ref + (its bias - bias_ref) + noise: (c0, s0) is
/// the rotation to heading + bias_ref, so the per-particle angle is the bias's distance from
/// the reference. Returns the range's summed bias after the walk (the next step's reference is
/// the cloud's mean).
template <bool kBias, bool kScale, bool kDiffuse>
Real predict_loop(RngLanes<K>* rng, const ParticleBuffers& p, std::size_t begin, std::size_t end,
                  Real length_m, Real c0, Real s0, Real bias_ref, Real bias_walk,
                  const ParticleFilterConfig& cfg) {
  const PredictArgs a{length_m,
                      c0,
                      s0,
                      bias_ref,
                      cfg.heading_sigma_rad,
                      cfg.step_length_sigma_m,
                      cfg.position_sigma_m,
                      bias_walk,
                      cfg.step_scale_walk};
#if !INDOORFUSE_PF_SCALAR
  return predict_lanes<kBias, kScale, kDiffuse>(rng, p, begin, end, a);
#else
  Real bias_sum[K] = {};
  std::size_t i0 = begin;
  for (; i0 + K <= end; i0 += K)
    predict_chunk<kBias, kScale, kDiffuse, true>(*rng, p, i0, K, a, bias_sum);
  if (i0 < end) predict_chunk<kBias, kScale, kDiffuse, false>(*rng, p, i0, end - i0, a, bias_sum);
  Real total = 0;
  for (std::size_t l = 0; l < K; ++l) total += bias_sum[l];
  return kBias ? total : Real(0);
#endif
}

/// Without bias and scale states the per-step noise takes 61 x 61 discrete values (the nibble
/// sums of irwin_hall_pair): cos and sin of the perturbed heading and the perturbed length are
/// tabulated once per step (61 entries each, the same rotation predict_loop evaluates per
/// particle), so a particle costs one draw, three table loads and two multiply-adds.
constexpr int kNibbleLevels = 61;

/// The per-step tables of predict_loop_tabulated.
struct StepTables {
  Real cos_at[kNibbleLevels];
  Real sin_at[kNibbleLevels];
  Real length_at[kNibbleLevels];
  void fill(Real length_m, Real c0, Real s0, const ParticleFilterConfig& cfg) {
    for (int q = 0; q < kNibbleLevels; ++q) {
      const Real level = static_cast<Real>(q - 30) * kNibbleScale;
      rotate_small(c0, s0, level * cfg.heading_sigma_rad, &cos_at[q], &sin_at[q]);
      length_at[q] = length_m + level * cfg.step_length_sigma_m;
    }
  }
};

template <bool kDiffuse>
void predict_loop_tabulated(Rng* rng_state, const ParticleBuffers& p, std::size_t begin,
                            std::size_t end, const StepTables& t, const ParticleFilterConfig& cfg) {
  Rng rng = *rng_state;
  Real* const x = p.x_m;
  Real* const y = p.y_m;
  const Real sp = cfg.position_sigma_m;
  for (std::size_t i = begin; i < end; ++i) {
    const std::uint32_t u = rng.next_u32();
    const std::uint32_t pairs = (u & 0x0F0F0F0Fu) + ((u >> 4) & 0x0F0F0F0Fu);
    const std::uint32_t quads = (pairs & 0x00FF00FFu) + ((pairs >> 8) & 0x00FF00FFu);
    const std::uint32_t heading_level = quads & 0xFFFFu;  // the first variate: heading
    const Real length = t.length_at[quads >> 16];         // the second: length
    x[i] += length * t.cos_at[heading_level];
    y[i] += length * t.sin_at[heading_level];
    if (kDiffuse) diffuse(rng, &x[i], &y[i], sp);
  }
  *rng_state = rng;
}

/// Particles a wall-checked prediction moves at a time (their old positions on the stack).
constexpr std::size_t kWallBlock = 128;
static_assert(kWallBlock % K == 0, "blocks keep each particle on its lane");

/// The moves (from -> to, `count` of them) that may meet a wall, by their clearance: listed in
/// `near`, their number returned. No wall comes nearer a point than its cell's clearance, so a
/// disc of that radius about a move's midpoint holds no wall; when the radius exceeds half the
/// move, the disc covers the move and it crosses nothing. A midpoint off the grid or not a
/// number is near (clamping it into the grid moved it). Cells are a row times the columns plus
/// a column, computed in Real: exact while the grid has fewer than 2^24 cells
/// (WallMap::build_clearance's limit).
inline std::size_t near_moves(const WallClearance& cl, const Real* from_x, const Real* from_y,
                              const Real* to_x, const Real* to_y, std::size_t count,
                              std::uint32_t* near) {  // count <= kWallBlock
  const Real inv = Real(1) / kClearanceCellM;
  const Real cells_per_cm = Real(0.01) * inv;
  const Real col_hi = static_cast<Real>(cl.cols) - Real(0.5),
             row_hi = static_cast<Real>(cl.rows) - Real(0.5);
  const Real cols = static_cast<Real>(cl.cols);
  const Real ox = cl.origin_m.x, oy = cl.origin_m.y;
  const std::uint8_t* const clearance_cm = cl.clearance_cm.data();
  std::size_t n_near = 0;
  std::size_t k = 0;
#if !INDOORFUSE_PF_SCALAR
  std::int32_t cells[kWallBlock];
  Real quarter_move2[kWallBlock];
  {
    namespace v = detail::lanes;
    const v::RealV vox = v::splat(ox), voy = v::splat(oy), vinv = v::splat(inv),
                   half = v::splat(Real(0.5));
    const v::RealV vcol_hi = v::splat(col_hi), vrow_hi = v::splat(row_hi), vcols = v::splat(cols);
    const v::RealV zero{}, off_grid = v::splat(Real(1e30));
    for (; k + v::kN <= count; k += v::kN) {
      const v::RealV fx = v::load(from_x + k), fy = v::load(from_y + k);
      const v::RealV tx = v::load(to_x + k), ty = v::load(to_y + k);
      const v::RealV mx = ((fx + tx) * half - vox) * vinv, my = ((fy + ty) * half - voy) * vinv;
      // max(m, 0) is 0 for a NaN (maxps' second operand), then min(., hi) clamps the top.
      const v::RealV cx = v::min(v::max(mx, zero), vcol_hi), cy = v::min(v::max(my, zero), vrow_hi);
      const v::RealV row = v::to_real(__builtin_convertvector(cy, v::I32V));
      const v::RealV col = v::to_real(__builtin_convertvector(cx, v::I32V));
      const v::I32V cell = __builtin_convertvector(row * vcols + col, v::I32V);
      std::memcpy(cells + k, &cell, sizeof cell);
      const v::RealV dx = (tx - fx) * vinv, dy = (ty - fy) * vinv;
      // A clamped midpoint (also a NaN) gets a move no clearance clears.
      v::store(quarter_move2 + k,
               ((mx != cx) | (my != cy)) ? off_grid : (dx * dx + dy * dy) * Real(0.25));
    }
  }
  for (std::size_t j = 0; j < k; ++j) {  // the byte loads, one at a time
    const Real clear =
        static_cast<Real>(clearance_cm[static_cast<std::uint32_t>(cells[j])]) * cells_per_cm;
    near[n_near] = static_cast<std::uint32_t>(j);
    n_near += quarter_move2[j] < clear * clear ? 0 : 1;
  }
#endif
  for (; k < count; ++k) {
    const Real mx = ((from_x[k] + to_x[k]) * Real(0.5) - ox) * inv;
    const Real my = ((from_y[k] + to_y[k]) * Real(0.5) - oy) * inv;
    const Real lx = mx > 0 ? mx : Real(0), ly = my > 0 ? my : Real(0);  // a NaN: 0
    const Real cx = lx < col_hi ? lx : col_hi, cy = ly < row_hi ? ly : row_hi;
    const Real row = static_cast<Real>(static_cast<std::int32_t>(cy));
    const Real col = static_cast<Real>(static_cast<std::int32_t>(cx));
    const auto cell = static_cast<std::uint32_t>(static_cast<std::int32_t>(row * cols + col));
    const Real clear = static_cast<Real>(clearance_cm[cell]) * cells_per_cm;
    const Real dx = (to_x[k] - from_x[k]) * inv, dy = (to_y[k] - from_y[k]) * inv;
    const bool cleared = (dx * dx + dy * dy) * Real(0.25) < clear * clear && mx == cx && my == cy;
    near[n_near] = static_cast<std::uint32_t>(k);
    n_near += cleared ? 0 : 1;
  }
  return n_near;
}

}  // namespace

Status ParticleFilter::predict_step(Real length_m, Real heading_rad) {
  if (!ok_) return Status::kInvalidConfig;
  if (!is_finite(length_m) || !is_finite(heading_rad)) return Status::kNonFiniteInput;
  if (length_m < 0) return Status::kInvalidArgument;
  estimate_cached_ = false;
  const bool bias = config_.estimate_heading_bias;
  const bool scale = config_.estimate_step_scale;
  const bool diffuse = config_.position_sigma_m > 0;
  // One libm call per step, for the rotation to the reference heading.
  const Real ref = bias ? bias_ref_ : Real(0);
  const Real c0 = std::cos(heading_rad + ref);
  const Real s0 = std::sin(heading_rad + ref);
  Real bias_walk = config_.heading_bias_walk_rad;
  if (bias && config_.heading_bias_turn_walk > 0 && has_last_step_heading_) {
    const Real turn = wrap_pi(heading_rad - last_step_heading_) * config_.heading_bias_turn_walk;
    bias_walk = std::sqrt(bias_walk * bias_walk + turn * turn);
  }
  last_step_heading_ = heading_rad;
  has_last_step_heading_ = true;
  const bool tabulated = !bias && !scale;
  StepTables tables;
  if (tabulated) tables.fill(length_m, c0, s0, config_);
  auto predict_range = [&](std::size_t begin, std::size_t end) -> Real {
    if (tabulated) {
      if (diffuse) {
        predict_loop_tabulated<true>(&rng_, p_, begin, end, tables, config_);
      } else {
        predict_loop_tabulated<false>(&rng_, p_, begin, end, tables, config_);
      }
      return 0;
    }
    if (bias && scale && diffuse)
      return predict_loop<true, true, true>(&lanes_, p_, begin, end, length_m, c0, s0, ref,
                                            bias_walk, config_);
    if (bias && scale)
      return predict_loop<true, true, false>(&lanes_, p_, begin, end, length_m, c0, s0, ref,
                                             bias_walk, config_);
    if (bias)
      return predict_loop<true, false, true>(&lanes_, p_, begin, end, length_m, c0, s0, ref,
                                             bias_walk, config_);
    return predict_loop<false, true, true>(&lanes_, p_, begin, end, length_m, c0, s0, ref,
                                           bias_walk, config_);
  };
  Real bias_total = 0;
  if (walls_ == nullptr) {
    bias_total = predict_range(0, n_);
  } else {
    // Block by block: the block's old positions, its prediction, then each particle's move
    // against the walls.
    Real old_x[kWallBlock], old_y[kWallBlock];
    // Every particle on one floor (or one map for all): that floor's map, with its clearance
    // shortcut. Particles on different floors with a map per floor: each its own floor's map.
    const bool per_particle = floors_ && floors_mixed_ && wall_maps_ > 1;
    const WallMap& step_map = *walls_of(floors_common_);
    std::size_t crossed = 0;
    Real lost = 0;  // the crossing particles' share of the posterior
    const bool was_uniform = uniform_;
    const Real uniform_share = Real(1) / static_cast<Real>(n_);
    for (std::size_t b = 0; b < n_; b += kWallBlock) {
      const std::size_t e = b + kWallBlock < n_ ? b + kWallBlock : n_;
      for (std::size_t i = b; i < e; ++i) {
        old_x[i - b] = p_.x_m[i];
        old_y[i - b] = p_.y_m[i];
      }
      bias_total += predict_range(b, e);
      const std::size_t count = e - b;
      // Which moves may meet a wall: every move without a clearance grid, else near_moves().
      std::uint32_t near[kWallBlock];
      std::size_t n_near = 0;
      const WallClearance& cl = step_map.clearance();
      if (cl.cols == 0 || per_particle) {
        for (std::size_t k = 0; k < count; ++k) near[k] = static_cast<std::uint32_t>(k);
        n_near = count;
      } else {
        n_near = near_moves(cl, old_x, old_y, p_.x_m + b, p_.y_m + b, count, near);
      }
      for (std::size_t j = 0; j < n_near; ++j) {
        const std::size_t k = near[j], i = b + k;
        const Vec2 from{old_x[k], old_y[k]}, to{p_.x_m[i], p_.y_m[i]};
        if (per_particle ? !walls_of(p_.floor[i])->crosses(from, to)
                         : !step_map.crosses_indexed(from, to))
          continue;
        if (was_uniform) {
          if (crossed == 0) {
            for (std::size_t q = 0; q < n_; ++q)
              p_.log_weight[q] = 0;  // the scratch becomes weights
          }
          lost += uniform_share;
        } else {
          lost += fast_exp(p_.log_weight[i]);
        }
        p_.log_weight[i] -= config_.wall_penalty_nats;
        ++crossed;
      }
    }
    diag_.wall_crossings += static_cast<std::uint32_t>(crossed);
    if (crossed > 0) {
      uniform_ = false;
      // The weights stay as they are (the next update normalises them) until half the
      // posterior since the last normalisation has gone into walls; then normalise, and
      // resample if too few particles are left.
      mass_lost_ += lost;
      if (mass_lost_ >= Real(0.5)) {
        normalise();
        if (diag_.last_ess < config_.ess_threshold * static_cast<Real>(n_))
          resample_from_log_weights(0);
      }
    }
  }
  if (bias) bias_ref_ = bias_total / static_cast<Real>(n_);
  apply_bounds();
  return Status::kOk;
}

Status ParticleFilter::predict_random_walk(Real sigma_m) {
  if (!ok_) return Status::kInvalidConfig;
  if (!is_finite(sigma_m)) return Status::kNonFiniteInput;
  if (sigma_m < 0) return Status::kInvalidArgument;
  estimate_cached_ = false;
  Rng rng = rng_;
  for (std::size_t i = 0; i < n_; ++i) diffuse(rng, &p_.x_m[i], &p_.y_m[i], sigma_m);
  rng_ = rng;
  apply_bounds();
  return Status::kOk;
}

void ParticleFilter::apply_bounds() {
  if (!config_.use_bounds) return;
  // Particles that left the site are impossible. Their share of the posterior is gone from the
  // weights, which are normalised again only when half of it has gone since the last
  // normalisation (as for walls); the next update normalises them anyway. Uniform weights are
  // normalised here exactly: -log of the particles left.
  const Real x_lo = config_.bounds_min_m.x, x_hi = config_.bounds_max_m.x;
  const Real y_lo = config_.bounds_min_m.y, y_hi = config_.bounds_max_m.y;
  const Real* const x = p_.x_m;
  const Real* const y = p_.y_m;
  Real* const lw = p_.log_weight;
  const auto outside = [&](std::size_t i) {
    return static_cast<std::int32_t>(x[i] < x_lo) | static_cast<std::int32_t>(x[i] > x_hi) |
           static_cast<std::int32_t>(y[i] < y_lo) | static_cast<std::int32_t>(y[i] > y_hi);
  };
  std::size_t n_out = 0;
  if (uniform_) {
#if !INDOORFUSE_PF_SCALAR
    // A look first (an integer OR, branch-free: it vectorises): when nobody left, the uniform
    // weights stay unwritten. (A scalar core pays per pass: it writes as it looks.)
    std::int32_t any_out = 0;
    for (std::size_t i = 0; i < n_; ++i) any_out |= outside(i);
    if (!any_out) return;
#endif
    // Uniform weights are not stored: every slot is written, 0 inside and impossible outside,
    // while counting (branch-free); then -log(n_in) is added, unless nobody left.
    for (std::size_t i = 0; i < n_; ++i) {
      const std::int32_t out = outside(i);
      lw[i] = out ? kImpossible : Real(0);
      n_out += static_cast<std::size_t>(out);
    }
    if (n_out == 0 || n_out == n_) return;  // all inside, or the whole cloud out: still uniform
    const Real c = -std::log(static_cast<Real>(n_ - n_out));
    for (std::size_t i = 0; i < n_; ++i) lw[i] += c;  // (impossible stays impossible)
    uniform_ = false;
    mass_lost_ = 0;
    return;
  }
  Real lost = 0;
  std::size_t i = 0;
#if !INDOORFUSE_PF_SCALAR
  {
    // Vector code: a particle that left (and was not already impossible) gives its weight to
    // `lost` and becomes impossible; the others are written back as they were.
    namespace v = detail::lanes;
    const v::RealV vx_lo = v::splat(x_lo), vx_hi = v::splat(x_hi), vy_lo = v::splat(y_lo),
                   vy_hi = v::splat(y_hi), impossible = v::splat(kImpossible),
                   possible = v::splat(kImpossible * Real(0.5));
    v::RealV lane_lost{}, lane_out{};
    for (; i + v::kN <= n_; i += v::kN) {
      const v::RealV px = v::load(x + i), py = v::load(y + i), w = v::load(lw + i);
      const auto left =
          ((px < vx_lo) | (px > vx_hi) | (py < vy_lo) | (py > vy_hi)) & (w > possible);
      if (!v::any(left)) continue;  // the rule: few particles leave in a step
      lane_lost += left ? v::exp(w) : v::RealV{};
      lane_out += left ? v::splat(Real(1)) : v::RealV{};
      v::store(lw + i, left ? impossible : w);
    }
    for (std::size_t l = 0; l < v::kN; ++l) {
      lost += lane_lost[l];
      n_out += static_cast<std::size_t>(lane_out[l]);
    }
  }
#endif
  for (; i < n_; ++i) {
    if (outside(i) && lw[i] > kImpossible * Real(0.5)) {  // the few that left this step
      lost += fast_exp(lw[i]);
      lw[i] = kImpossible;
      ++n_out;
    }
  }
  if (n_out == 0) return;
  mass_lost_ += lost;
  if (mass_lost_ >= Real(0.5)) normalise();
}

}  // namespace indoorfuse::fusion
