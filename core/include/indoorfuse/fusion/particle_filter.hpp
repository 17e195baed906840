// Heap-free 2-D particle filter for pedestrian tracking (seed report section 5.3, Algorithm 7),
// with the seed's configuration as a preset and indoorfuse's own extensions.
//
// State per particle: position (x, y), a heading bias and a step-length scale (both optional,
// fixed at 0 and 1 when disabled) and a log-domain weight: five floats, 20 bytes, held in
// structure-of-arrays storage that the caller owns (ParticleStorage<N> or any buffers).
//
// Prediction, on each detected step of length L and heading psi:
//   psi_i = psi + b_i + n_psi,  L_i = s_i L + n_L,  x_i += L_i cos psi_i,  y_i += L_i sin psi_i
// plus a small position diffusion; b_i and s_i random-walk when estimated.
// Measurement updates, in log domain:
//  * loose: a position fix z with isotropic Gaussian likelihood, sigma_fix (seed: 20 m);
//  * tight: each heard beacon's smoothed RSSI against the path-loss model at the particle,
//    log p = -1/2 sum_i ((r_i - P0_i + 10 gamma_i log10 d_i) / sigma_i)^2, so one or two beacons
//    already correct the estimate (no trilateration needed).
// Particles outside the optional site bounds get zero weight. When every particle's likelihood
// is negligible (the best log-likelihood below `degeneracy_log_likelihood`), the cloud is
// re-spread around the best available position (the fix, or the caller's fallback) and the
// recovery is counted.
//
// Resampling is systematic (Kitagawa 1996; Douc & Cappe 2005): one uniform offset u in [0, 1/N),
// positions (k + u) / N. The cumulative sum is compared against positions scaled by its own
// final value, so float round-off in the sum can neither skip the last particle nor run past
// the end; offspring counts are exact integers summing to N and resampling is unbiased:
// E[count_i] = N w_i. It runs in place (no second particle buffer): offspring counts are kept in
// the weight array, and each surplus copy overwrites a particle with no offspring. With the
// optional index scratch (ParticleBuffers::resample_scratch, a host's storage has it) the
// surplus copies are paired with the holes in straight-line passes instead of a data-dependent
// search: the same particles land in the same slots.
// The seed resamples after every update; indoorfuse's default resamples when the effective
// sample size 1 / sum w_i^2 falls below a fraction of N.
//
// Noise: Gaussian variates are approximated by Irwin-Hall sums of uniform integers from one
// 32-bit draw: per-step noise takes two variates per draw (sums of four 4-bit nibbles: 61
// levels 0.11 sigma apart, support +-3.25 sigma), initial spreads one per draw (four bytes).
// Unit variance and zero mean are exact; only the far tails are missing. No libm calls.
// Exponentials and logarithms use fast_exp / fast_log2 in float builds.
#pragma once

#include <cstddef>
#include <cstdint>

#include "indoorfuse/base/matrix.hpp"
#include "indoorfuse/base/real.hpp"
#include "indoorfuse/base/rng.hpp"
#include "indoorfuse/base/span.hpp"
#include "indoorfuse/base/status.hpp"
#include "indoorfuse/fusion/radio_map.hpp"
#include "indoorfuse/fusion/room_map.hpp"
#include "indoorfuse/fusion/wall_map.hpp"
#include "indoorfuse/ranging/path_loss.hpp"

namespace indoorfuse::fusion {

/// Particles the prediction handles side by side, each lane with its own random stream: 8
/// floats fill an AVX register (two SSE ones); on a scalar FPU the lanes are a loop.
constexpr std::size_t kParticleLanes = 8;

/// Caller-owned particle arrays (structure of arrays), each of `capacity` elements.
struct ParticleBuffers {
  Real* x_m = nullptr;
  Real* y_m = nullptr;
  Real* log_weight = nullptr;
  Real* heading_bias_rad = nullptr;
  Real* step_scale = nullptr;
  std::size_t capacity = 0;
  /// Optional: each particle's floor (set_floors). Null: a one-floor filter.
  std::int8_t* floor = nullptr;
  /// Optional: `capacity` indices of scratch for the resampler (see the header comment). Null:
  /// the resampler searches for holes as it copies (fewer bytes, more branches: a Cortex-M's
  /// short pipeline does not mind them).
  std::uint32_t* resample_scratch = nullptr;
};

/// Whether ParticleStorage<N> carries the resampler's index scratch: on a host, where a
/// mispredicted branch costs tens of cycles, yes; on a Cortex-M, where RAM is the budget, no.
#if defined(__ARM_ARCH_PROFILE) && __ARM_ARCH_PROFILE == 'M'
constexpr bool kStorageHasResampleScratch = false;
#else
constexpr bool kStorageHasResampleScratch = true;
#endif

/// In-object storage for up to N particles.
template <std::size_t N>
struct ParticleStorage {
  static_assert(N > 0, "need at least one particle");
  Real x_m[N];
  Real y_m[N];
  Real log_weight[N];
  Real heading_bias_rad[N];
  Real step_scale[N];
  std::int8_t floor[N];
  std::uint32_t resample_scratch[kStorageHasResampleScratch ? N : 1];
  ParticleBuffers buffers() {
    std::uint32_t* const scratch = kStorageHasResampleScratch ? resample_scratch : nullptr;
    return {x_m, y_m, log_weight, heading_bias_rad, step_scale, N, floor, scratch};
  }
};

/// Bytes of state per particle (the floor byte included).
constexpr std::size_t kParticleBytes = 5 * sizeof(Real) + sizeof(std::int8_t);
/// Bytes per particle of ParticleStorage<N>: the state and, on a host, the resampler's scratch.
constexpr std::size_t kParticleStorageBytes =
    kParticleBytes + (kStorageHasResampleScratch ? sizeof(std::uint32_t) : 0);

/// The floors a multi-storey site's particles may be on, and what a floor between a particle
/// and a beacon does to the beacon's signal: the storeys' height adds to the distance, and each
/// floor crossed attenuates (the first loss_db, each further one loss_extra_db: the indoor
/// floor-penetration form of ITU-R P.1238).
struct FloorModel {
  std::int32_t min_floor = 0;
  std::int32_t max_floor = 0;
  Real storey_m = Real(4);
  Real loss_db = Real(15);
  Real loss_extra_db = Real(4);
  /// The most floors a site may span (one byte per particle).
  static constexpr std::int32_t kMaxSpan = 32;
  [[nodiscard]] Status validate() const;
  /// The loss of a signal crossing `floors` floors (0 for none) [dB].
  Real loss(std::int32_t floors) const {
    return floors <= 0 ? Real(0) : loss_db + loss_extra_db * static_cast<Real>(floors - 1);
  }
};

enum class ResamplePolicy : unsigned char {
  kEveryUpdate,  ///< The seed: after every measurement update.
  kEssBelow,     ///< When ESS < ess_threshold * N.
};

struct ParticleFilterConfig {
  std::size_t particles = 5000;  ///< Active particles, <= the buffers' capacity.
  std::uint64_t seed = 1;

  Real init_radius_m = Real(1.0);        ///< reset(): uniform in a disc around the start.
  Real step_length_sigma_m = Real(0.1);  ///< Per-step length noise.
  Real heading_sigma_rad = Real(0.1);    ///< Per-step heading noise.
  Real position_sigma_m = Real(0.02);    ///< Per-step diffusion of x and y.

  bool estimate_heading_bias = false;
  Real heading_bias_init_sigma_rad = Real(0.2);
  Real heading_bias_walk_rad = Real(0.005);  ///< Random walk per step.
  /// Random walk per radian the heading turned since the last step (an integrated heading's
  /// scale error grows with turning, not with walking straight): each step's bias walk is
  /// sqrt(heading_bias_walk_rad^2 + (this * |turn|)^2). 0: per step only.
  Real heading_bias_turn_walk = 0;
  bool estimate_step_scale = false;
  Real step_scale_init_sigma = Real(0.1);
  Real step_scale_walk = Real(0.005);

  ResamplePolicy resample = ResamplePolicy::kEssBelow;
  Real ess_threshold = Real(0.5);  ///< Fraction of N.

  bool use_bounds = false;
  Vec2 bounds_min_m;
  Vec2 bounds_max_m;

  /// Degeneracy: best per-particle log-likelihood of an update below this triggers recovery.
  Real degeneracy_log_likelihood = Real(-40);
  /// Tight update: a beacon's residual beyond this many sigma weighs as if it were this many
  /// sigma (the log of a Gaussian plus a uniform outlier floor: 3 sigma matches 5 % outliers
  /// spread over 60 dB at sigma 6 dB). 0: pure Gaussian.
  Real rssi_outlier_cap_sigma = 0;
  Real recovery_radius_m = Real(1.5);
  /// With walls (set_walls): a particle whose step crosses one loses this much log-weight
  /// (e^-30: removed from the posterior unless every particle crossed, when their relative
  /// weights stand and the cloud is not emptied by a map it disagrees with).
  Real wall_penalty_nats = Real(30);

  [[nodiscard]] Status validate(std::size_t capacity) const;

  /// The seed's configuration (section 5.3): 5000 particles spread uniformly in a disc around
  /// the start, fix likelihood sigma 20 m (passed to update_fix), resampling after every update,
  /// no bias/scale states, no bounds.
  static ParticleFilterConfig seed_preset();
};

/// One beacon's smoothed RSSI for the tight-coupling update.
struct BeaconRssi {
  Vec2 anchor_m;
  Real rssi_dbm = 0;
  ranging::PathLossModel model;  ///< P0, gamma and sigma (shadowing_sigma_db > 0).
  /// Height of the anchor above the mobile radio: the model's distance is the slant one,
  /// sqrt(horizontal^2 + height^2). 0 for a planar site.
  Real height_difference_m = 0;
};

/// The largest radio-map field a reading can name (the fields travel as int16 beside the
/// readings, as the floors travel as int8).
constexpr std::int32_t kMaxRadioMapField = 32767;

struct ParticleEstimate {
  Vec2 mean_m;
  Mat2 covariance_m2;
  Real ess = 0;  ///< Effective sample size 1 / sum w^2, in particles.
  Real heading_bias_rad = 0;
  Real step_scale = 1;
};

struct ParticleDiagnostics {
  std::uint32_t updates = 0;
  std::uint32_t resamples = 0;
  std::uint32_t degeneracy_recoveries = 0;
  Real last_ess = 0;
  /// Best per-particle log-likelihood of the last update (in the seed preset's fused loop: the
  /// log of the summed likelihood, which is at least the best one).
  Real last_max_log_likelihood = 0;
  /// Particle steps that crossed a wall (set_walls), summed over the predictions.
  std::uint32_t wall_crossings = 0;
};

class ParticleFilter {
 public:
  /// The buffers must outlive the filter. An invalid config or too small buffers make every
  /// call fail with kInvalidConfig.
  ParticleFilter(const ParticleFilterConfig& config, ParticleBuffers buffers);

  /// Spreads the particles uniformly in a disc of radius_m around start_m, equal weights.
  [[nodiscard]] Status reset(Vec2 start_m, Real radius_m);
  [[nodiscard]] Status reset(Vec2 start_m) { return reset(start_m, config_.init_radius_m); }
  /// Spreads the particles uniformly over the box [lo, hi] (a start nobody knows), equal
  /// weights, fresh heading-bias and step-scale states.
  [[nodiscard]] Status reset_uniform(Vec2 lo_m, Vec2 hi_m);

  /// Step-triggered prediction. kNonFiniteInput / kInvalidArgument (negative length).
  [[nodiscard]] Status predict_step(Real length_m, Real heading_rad);

  /// Time-triggered prediction for a tracker without steps (RSSI-only tracking of a tag):
  /// x and y each take an independent N(0, sigma_m^2) increment; bounds as for steps.
  /// kNonFiniteInput / kInvalidArgument (negative sigma).
  [[nodiscard]] Status predict_random_walk(Real sigma_m);

  /// Loose coupling: Gaussian likelihood of a position fix.
  [[nodiscard]] Status update_fix(Vec2 fix_m, Real sigma_m);

  /// Tight coupling on beacons' smoothed RSSI. `fallback_m` (e.g. an LSQ fix or the strongest
  /// beacon's position) is where a degenerate cloud is re-spread; when null the current mean
  /// is used. kTooFewBeacons for an empty span, kCapacityExceeded above kMaxHeardBeacons.
  /// `beacon_floors` (one per beacon, or null: all on floor 0): with the filter's floors
  /// (set_floors) a particle on another floor sees a beacon through the floors between them.
  /// `beacon_fields` (optional, one per reading): the reading's field in the radio map
  /// (set_radio_map), or -1 for its path-loss model; a mapped reading's expectation comes from
  /// the map, its sigma from model.shadowing_sigma_db. A field beyond the map:
  /// kInvalidArgument. Without a map the fields are ignored.
  [[nodiscard]] Status update_rssi(Span<const BeaconRssi> beacons, const Vec2* fallback_m = nullptr,
                                   const std::int8_t* beacon_floors = nullptr,
                                   const std::int16_t* beacon_fields = nullptr);

  /// Walls the particles' steps may not cross (the caller's map, which must outlive the
  /// filter; null or empty: none). A crossing particle's weight falls by wall_penalty_nats,
  /// and the cloud is resampled when its effective size falls below the ESS threshold.
  void set_walls(const WallMap* walls) { set_walls(walls, 1); }
  /// One map per floor of the filter's floors (set_floors; `n` of them, the first for its
  /// min_floor): each particle keeps to its own floor's walls. n = 1: one map for every floor.
  void set_walls(const WallMap* walls, std::size_t n);

  /// The radio map that readings with a field (update_rssi) are weighed against (the caller's,
  /// which must outlive the filter; null or empty: every beacon takes its path-loss model). A map that
  /// fails RadioMap::validate() is not taken (kInvalidArgument).
  [[nodiscard]] Status set_radio_map(const RadioMap* map);
  const RadioMap* radio_map() const { return radio_map_; }

  /// A floor state per particle (needs the buffers' floor array): every particle starts on
  /// start_floor (clamped to the model's range) and reset_uniform spreads them over the range.
  /// kInvalidArgument without a floor buffer, kInvalidConfig for a bad model.
  [[nodiscard]] Status set_floors(const FloorModel& model, std::int32_t start_floor);
  bool has_floors() const { return floors_; }
  const FloorModel& floor_model() const { return floor_model_; }
  /// The barometer went up (delta > 0) or down by delta floors: every particle moves with it;
  /// one that would leave the site's floors stays at the top (bottom) and loses
  /// wall_penalty_nats of log-weight (unless every particle does: nothing is emptied).
  void shift_floors(std::int32_t delta);
  /// The floor holding most of the posterior, and that mass (1 without floors).
  std::int32_t floor_estimate(Real* probability = nullptr) const;

  /// The posterior's mass in each of rooms.rooms rooms (`mass`, that many entries; the rest is
  /// outside every room): one raster lookup and one weight per particle.
  void room_mass(const RoomGrid& rooms, Real* mass) const;
  /// The same over one raster per floor (`grids`, n of them, all numbering the same rooms):
  /// each particle is looked up in its own floor's raster.
  void room_mass(const RoomGrid* grids, std::size_t n, Real* mass) const;

  /// Systematic resampling now, whatever the policy.
  [[nodiscard]] Status resample_now();

  ParticleEstimate estimate() const;
  /// Weighted sums over the particles, from which estimate() is made (defined with it).
  struct Moments;
  const ParticleDiagnostics& diagnostics() const { return diag_; }
  std::size_t size() const { return n_; }
  /// The particle arrays. A caller that writes them directly (a test, a benchmark) does so
  /// right after reset() or a prediction or update, before estimate(): estimate() may return
  /// what the last normalisation computed.
  const ParticleBuffers& buffers() const { return p_; }
  /// Normalised weight of particle i (after a prediction that met walls or the site's bounds
  /// and before the next update, the weights may sum to between 1/2 and 1: the share of the
  /// particles that crossed or left is gone).
  Real weight(std::size_t i) const;

 private:
  Real gaussian();
  /// After the log-likelihoods were added to the log-weights: degeneracy check (re-spread),
  /// normalisation and resampling by policy.
  Status finish_update(Real max_log_likelihood, Real max_log_weight, Vec2 recovery_centre);
  /// Log-weights -> normalised log-weights (one exp per particle); sets last_ess.
  void normalise();
  /// The same when the largest log-weight is already known.
  void normalise(Real max_lw);
  /// Systematic resampling from unnormalised linear weights exp(lw_i - max_lw).
  void resample_from_log_weights(Real max_lw);
  /// Systematic resampling when log_weight[] already holds the cumulative linear weights.
  void resample_from_cumulative();
  Real max_log_weight() const;
  /// The estimate from the weighted sums of positions about (x0, y0).
  ParticleEstimate estimate_from(const Moments& m, Real x0, Real y0) const;
  void spread(Vec2 centre_m, Real radius_m, bool keep_states);
  /// Particles outside the bounds (when used) get zero weight.
  void apply_bounds();
  /// After the particles' floors changed: whether they still share one.
  void check_floors_mixed();

  ParticleFilterConfig config_;
  ParticleBuffers p_;
  std::size_t n_ = 0;
  bool ok_ = false;
  Rng rng_;
  /// The prediction's noise: one generator per SIMD lane (kParticleLanes particles at a time).
  RngLanes<kParticleLanes> lanes_;
  ParticleDiagnostics diag_;
  /// After resampling every weight is 1/N and log_weight[] holds scratch: updates then start
  /// from zero instead of reading it.
  bool uniform_ = true;
  /// The cloud's mean heading bias after the last prediction: the next prediction rotates
  /// about heading + bias_ref_, so each particle's own angle stays small and on a polynomial.
  Real bias_ref_ = 0;
  /// The last step's heading (for heading_bias_turn_walk); none after a reset.
  Real last_step_heading_ = 0;
  bool has_last_step_heading_ = false;
  /// The estimate as the last normalisation computed it from its weights (on a host; a scalar
  /// FPU computes it on demand), valid until the particles or weights change again.
  ParticleEstimate cached_estimate_;
  bool estimate_cached_ = false;
  /// The map for a particle on `floor` (the one map, without floors or with one map).
  const WallMap* walls_of(std::int32_t floor) const;
  const RadioMap* radio_map_ = nullptr;  ///< Validated, non-empty, or null.
  const WallMap* walls_ = nullptr;  ///< The first map (null: no walls) ...
  std::size_t wall_maps_ = 0;       ///< ... of this many.
  /// The share of the posterior (as last normalised) that has crossed walls or left the site's
  /// bounds since: the weights are normalised again when it reaches one half, or by the next
  /// update.
  Real mass_lost_ = 0;
  bool floors_ = false;
  FloorModel floor_model_;
  std::int32_t start_floor_ = 0;
  /// Whether the particles are on different floors (else all on floors_common_): the tight
  /// update then takes each particle's own floor.
  bool floors_mixed_ = false;
  std::int32_t floors_common_ = 0;
};

}  // namespace indoorfuse::fusion
