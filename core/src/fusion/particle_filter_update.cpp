// The particle filter's updates: the loose (fix) and tight (per-beacon RSSI) likelihoods,
// degeneracy recovery, normalisation, resampling and the estimate.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <type_traits>

#include "indoorfuse/base/capacity.hpp"
#include "indoorfuse/base/fast_math.hpp"
#include "indoorfuse/fusion/particle_filter.hpp"
#include "particle_filter_internal.hpp"
#include "particle_lanes.hpp"

namespace indoorfuse::fusion {

using detail::kImpossible;
using detail::kTenLog10PerLog2Sq;

/// The weighted sums of estimate(): positions about (x0, y0), biases and scales as they are.
struct ParticleFilter::Moments {
  Real sw = 0, mx = 0, my = 0, mb = 0, ms = 0, sxx = 0, sxy = 0, syy = 0;
  void add(Real w, Real dx, Real dy, Real b, Real s) {
    sw += w;
    mx += w * dx;
    my += w * dy;
    mb += w * b;
    ms += w * s;
    sxx += w * dx * dx;
    sxy += w * dx * dy;
    syy += w * dy * dy;
  }
};

namespace {

using Moments = ParticleFilter::Moments;

/// Moments kept per lane, for the normaliser's vectorised loop.
struct LaneMoments {
  Real sw[detail::kLanes] = {}, mx[detail::kLanes] = {}, my[detail::kLanes] = {},
       mb[detail::kLanes] = {}, ms[detail::kLanes] = {}, sxx[detail::kLanes] = {},
       sxy[detail::kLanes] = {}, syy[detail::kLanes] = {};
  void add(std::size_t l, Real w, Real dx, Real dy, Real b, Real s) {
    sw[l] += w;
    mx[l] += w * dx;
    my[l] += w * dy;
    mb[l] += w * b;
    ms[l] += w * s;
    sxx[l] += w * dx * dx;
    sxy[l] += w * dx * dy;
    syy[l] += w * dy * dy;
  }
  Moments total() const {
    Moments m;
    for (std::size_t l = 0; l < detail::kLanes; ++l) {
      m.sw += sw[l];
      m.mx += mx[l];
      m.my += my[l];
      m.mb += mb[l];
      m.ms += ms[l];
      m.sxx += sxx[l];
      m.sxy += sxy[l];
      m.syy += syy[l];
    }
    return m;
  }
};

template <bool kUniform>
Moments moments(const ParticleBuffers& p, std::size_t n, Real x0, Real y0) {
  const Real uniform_w = Real(1) / static_cast<Real>(n);
  Moments m;
  std::size_t i = 0;
#if !INDOORFUSE_PF_SCALAR
  // Whole vectors of particles with the sums kept per lane (particle_lanes.hpp), the rest as
  // on the device.
  namespace v = detail::lanes;
  {
    v::RealV sw{}, mx{}, my{}, mb{}, ms{}, sxx{}, sxy{}, syy{};
    const v::RealV vx0 = v::splat(x0), vy0 = v::splat(y0);
    for (; i + v::kN <= n; i += v::kN) {
      v::RealV w;
      if (kUniform) {
        w = v::splat(uniform_w);
      } else {
        w = v::exp(v::load(p.log_weight + i));
      }
      const v::RealV dx = v::load(p.x_m + i) - vx0, dy = v::load(p.y_m + i) - vy0;
      const v::RealV wdx = w * dx, wdy = w * dy;
      sw += w;
      mx += wdx;
      my += wdy;
      mb += w * v::load(p.heading_bias_rad + i);
      ms += w * v::load(p.step_scale + i);
      sxx += wdx * dx;
      sxy += wdx * dy;
      syy += wdy * dy;
    }
    static_assert(v::kN <= detail::kLanes, "the vectors' lanes fit the per-lane sums");
    LaneMoments lanes;
    for (std::size_t l = 0; l < v::kN; ++l) {
      lanes.sw[l] = sw[l];
      lanes.mx[l] = mx[l];
      lanes.my[l] = my[l];
      lanes.mb[l] = mb[l];
      lanes.ms[l] = ms[l];
      lanes.sxx[l] = sxx[l];
      lanes.sxy[l] = sxy[l];
      lanes.syy[l] = syy[l];
    }
    m = lanes.total();
  }
#endif
  for (; i < n; ++i) {
    const Real w = kUniform ? uniform_w : fast_exp(p.log_weight[i]);
    m.add(w, p.x_m[i] - x0, p.y_m[i] - y0, p.heading_bias_rad[i], p.step_scale[i]);
  }
  return m;
}

/// A mapped beacon's terms for nb particles: the survey's expectation at each. A radio map is
/// what the walker's receiver heard where it was surveyed: no floors or heights are applied to
/// it. Kept out of line: the path-loss loops beside it are the Cortex-M4F's hot path (what kept
/// their cost as it was without maps is the readings' order, mapped ones last: update_rssi).
#if defined(__GNUC__)
__attribute__((noinline))
#endif
void add_map_terms(const RadioMap& map, Real inv_cell, std::size_t field, Real rssi, Real inv_sigma, Real cap,
                   const Real* px, const Real* py, std::size_t nb, Real* ll) {
  const Real* const f =
      map.mean_dbm.data() + field * static_cast<std::size_t>(map.cols) * static_cast<std::size_t>(map.rows);
  for (std::size_t i = 0; i < nb; ++i) {
    const RadioMapCell c = radio_map_cell(map, inv_cell, px[i], py[i]);
    const Real r = (rssi - radio_map_value(f, map.cols, c)) * inv_sigma;
    const Real r2 = r * r;
    ll[i] -= r2 < cap ? r2 : cap;
  }
}

}  // namespace

Status ParticleFilter::update_fix(Vec2 fix, Real sigma_m) {
  if (!ok_) return Status::kInvalidConfig;
  if (!is_finite(fix.x) || !is_finite(fix.y) || !is_finite(sigma_m)) return Status::kNonFiniteInput;
  if (!(sigma_m > 0)) return Status::kInvalidArgument;
  estimate_cached_ = false;
  const Real k = Real(-0.5) / (sigma_m * sigma_m);
  if (uniform_ && config_.resample == ResamplePolicy::kEveryUpdate) {
    // The seed's loop (uniform weights after the last resampling, resampling after this
    // update) in one fused pass: likelihood, weight and cumulative sum together. A fix
    // likelihood is at most 1, so exp(ll) needs no maximum subtracted. Degeneracy is judged on
    // the summed likelihood: below e^floor no particle can explain the fix (the best one is
    // below it too), and the cloud is re-spread.
    Real* const cum = p_.log_weight;
    const Real* const px = p_.x_m;
    const Real* const py = p_.y_m;
    const Real k2 = k * Real(1.44269504088896341);  // e^(k d^2) = 2^(k log2(e) d^2)
#if INDOORFUSE_PF_SCALAR
    Real cumulative = 0;
    for (std::size_t i = 0; i < n_; ++i) {
      const Real dx = px[i] - fix.x;
      const Real dy = py[i] - fix.y;
      cumulative += fast_exp2_nonpositive(k2 * (dx * dx + dy * dy));
      cum[i] = cumulative;
    }
#else
    for (std::size_t i = 0; i < n_; ++i) {  // straight-line: vectorises
      const Real dx = px[i] - fix.x;
      const Real dy = py[i] - fix.y;
      cum[i] = fast_exp2_nonpositive(k2 * (dx * dx + dy * dy));
    }
    detail::inclusive_prefix_sum(cum, n_);
    const Real cumulative = cum[n_ - 1];
#endif
    ++diag_.updates;
    const Real log_total = cumulative > 0 ? std::log(cumulative) : kImpossible;
    diag_.last_max_log_likelihood = log_total;  // log of the sum: bounds the best from above
    if (log_total < config_.degeneracy_log_likelihood) {
      spread(fix, config_.recovery_radius_m, /*keep_states=*/true);
      ++diag_.degeneracy_recoveries;
      diag_.last_ess = static_cast<Real>(n_);
      return Status::kOk;
    }
    resample_from_cumulative();
    return Status::kOk;
  }
  Real max_ll = kImpossible;
  Real max_lw = kImpossible;
  Real* const lw = p_.log_weight;
  const Real* const x = p_.x_m;
  const Real* const y = p_.y_m;
  const bool uniform = uniform_;
  for (std::size_t i = 0; i < n_; ++i) {
    const Real dx = x[i] - fix.x;
    const Real dy = y[i] - fix.y;
    const Real ll = k * (dx * dx + dy * dy);
    const Real prior = uniform ? Real(0) : lw[i];
    const Real w = prior + ll;
    lw[i] = w;
    if (prior > kImpossible * Real(0.5)) max_ll = ll > max_ll ? ll : max_ll;
    max_lw = w > max_lw ? w : max_lw;
  }
  uniform_ = false;
  return finish_update(max_ll, max_lw, fix);
}

Status ParticleFilter::update_rssi(Span<const BeaconRssi> beacons, const Vec2* fallback_m,
                                   const std::int8_t* beacon_floors, const std::int16_t* beacon_fields) {
  if (!ok_) return Status::kInvalidConfig;
  if (beacons.empty()) return Status::kTooFewBeacons;
  constexpr std::size_t kMax = kMaxHeardBeacons;
  if (beacons.size() > kMax) return Status::kCapacityExceeded;
  Real ax[kMax], ay[kMax], dz[kMax], p0[kMax], slope[kMax], inv_sigma[kMax], rssi[kMax];
  // Each reading's radio-map field, or -1: its path-loss model (no map: every reading's model).
  // The path-loss readings go to [0, m_model) of the arrays above, the mapped ones to
  // [m_model, m) (their field in map_field), so the path-loss loops below run as without a map.
  const std::int16_t* const field = radio_map_ != nullptr ? beacon_fields : nullptr;
  std::int16_t map_field[kMax];
  std::int8_t floor_of[kMax];  // each reading's beacon's floor, in the arrays' order
  std::size_t m_model = 0, m_end = beacons.size();
  for (std::size_t i = 0; i < beacons.size(); ++i) {
    const BeaconRssi& b = beacons[i];
    const bool mapped = field != nullptr && field[i] >= 0;
    if (mapped && static_cast<std::size_t>(field[i]) >= radio_map_->fields) return Status::kInvalidArgument;
    const std::size_t j = mapped ? --m_end : m_model++;
    if (mapped) map_field[j] = field[i];
    floor_of[j] = beacon_floors ? beacon_floors[i] : std::int8_t{0};
    if (!is_finite(b.rssi_dbm) || !is_finite(b.anchor_m.x) || !is_finite(b.anchor_m.y) ||
        !is_finite(b.height_difference_m)) {
      return Status::kNonFiniteInput;
    }
    if (b.model.validate() != Status::kOk || !(b.model.shadowing_sigma_db > 0)) {
      return Status::kInvalidArgument;
    }
    ax[j] = b.anchor_m.x;
    ay[j] = b.anchor_m.y;
    dz[j] = b.height_difference_m;
    p0[j] = b.model.rssi_at_1m_dbm;
    if (floors_ && !floors_mixed_) {
      // Every particle on one floor: the floors between it and the beacon, once per beacon.
      const std::int32_t df = floor_of[j] - floors_common_;
      dz[j] += static_cast<Real>(df) * floor_model_.storey_m;
      p0[j] -= floor_model_.loss(df < 0 ? -df : df);
    }
    slope[j] = b.model.exponent * kTenLog10PerLog2Sq;
    inv_sigma[j] = Real(0.70710678118654752) / b.model.shadowing_sigma_db;  // sqrt(1/2) / sigma
    rssi[j] = b.rssi_dbm;
  }
  const std::size_t m = beacons.size();
  const bool any_mapped = m_model < m;
  estimate_cached_ = false;
  // In residual / (sqrt(2) sigma) units the cap at c sigma is c^2 / 2; "off" is a cap no
  // residual reaches.
  const Real cap = config_.rssi_outlier_cap_sigma > 0
                       ? Real(0.5) * config_.rssi_outlier_cap_sigma * config_.rssi_outlier_cap_sigma
                       : Real(1e30);
  // Blocks of particles with the beacons outside: each beacon's loop over a block is
  // straight-line arithmetic (the clamps are min/max, log2 is bit operations and a polynomial)
  // that the compiler turns into SIMD lanes; the maxima are kept per lane, branch-free.
  detail::LaneMax max_ll;
  detail::LaneMax max_lw;
  Real* const lw = p_.log_weight;
  const Real* const px = p_.x_m;
  const Real* const py = p_.y_m;
  const bool uniform = uniform_;
  const bool per_particle_floor = floors_ && floors_mixed_;
  // Particles on different floors take the block loop below (each its own floors).
  const bool block_loop = per_particle_floor;
  const RadioMap* const map = radio_map_;
  const Real map_inv_cell = map != nullptr ? Real(1) / map->cell_m : Real(0);
  const Real storey = floor_model_.storey_m, loss_first = floor_model_.loss_db,
             loss_extra = floor_model_.loss_extra_db;
#if !INDOORFUSE_PF_SCALAR
  if (!block_loop) {
    // One vector of particles at a time, its positions held in registers across the beacons
    // (particle_lanes.hpp); the maxima are kept per lane.
    namespace v = detail::lanes;
    v::RealV lane_max_ll = v::splat(kImpossible), lane_max_lw = v::splat(kImpossible);
    // Each beacon's constants broadcast once, not once per vector of particles.
    // (The arithmetic is the block loop's below, operation for operation: the same weights.)
    struct BeaconLanes {
      v::RealV x, y, h2, p0, slope, inv_sigma, rssi;
    };
    BeaconLanes bl[kMax];
    for (std::size_t j = 0; j < m_model; ++j) {
      bl[j] = {v::splat(ax[j]),    v::splat(ay[j]),        v::splat(dz[j] * dz[j]), v::splat(p0[j]),
               v::splat(slope[j]), v::splat(inv_sigma[j]), v::splat(rssi[j])};
    }
    const v::RealV cap_v = v::splat(cap), floor_d2 = v::splat(Real(0.01));
    // The radio map's grid in lanes (radio_map_cell's arithmetic, operation for operation).
    const v::RealV map_ox = v::splat(any_mapped ? map->origin_m.x : Real(0));
    const v::RealV map_oy = v::splat(any_mapped ? map->origin_m.y : Real(0));
    const v::RealV map_inv = v::splat(map_inv_cell), zero = v::splat(Real(0));
    const Real map_cols = any_mapped ? static_cast<Real>(map->cols) : Real(0);
    const v::RealV map_max_x = v::splat(any_mapped ? static_cast<Real>(map->cols - 1) : Real(0));
    const v::RealV map_max_y = v::splat(any_mapped ? static_cast<Real>(map->rows - 1) : Real(0));
    const v::RealV map_last_x = v::splat(any_mapped ? static_cast<Real>(map->cols - 2) : Real(0));
    const v::RealV map_last_y = v::splat(any_mapped ? static_cast<Real>(map->rows - 2) : Real(0));
    const v::RealV map_cols_v = v::splat(map_cols);
    const std::size_t map_nodes = any_mapped ? static_cast<std::size_t>(map->cols) * map->rows : 0;
    // One vector of particles from i0 (nv of them; kFull: nv == kN, whole-vector loads).
    // (kMapped: the scan has mapped readings; a separate instantiation, so that a scan without
    // them compiles as it did before maps.)
    const auto vector_update = [&](std::size_t i0, std::size_t nv, auto full, auto mapped) {
      constexpr bool kFull = decltype(full)::value;
      constexpr bool kMapped = decltype(mapped)::value;
      const v::RealV x = kFull ? v::load(px + i0) : v::load_partial(px + i0, nv);
      const v::RealV y = kFull ? v::load(py + i0) : v::load_partial(py + i0, nv);
      v::RealV ll{};
      for (std::size_t j = 0; j < m_model; ++j) {
        const BeaconLanes& b = bl[j];
        const v::RealV dx = x - b.x, dy = y - b.y;
        v::RealV d2 = dx * dx + dy * dy + b.h2;
        d2 = v::max(d2, floor_d2);  // the model does not hold inside 10 cm
        const v::RealV predicted = b.p0 - b.slope * v::log2_coarse(d2);
        const v::RealV r = (b.rssi - predicted) * b.inv_sigma;  // residual / (sqrt(2) sigma)
        const v::RealV r2 = r * r;
        ll -= r2 < cap_v ? r2 : cap_v;
      }
      if (kMapped) {
        // The mapped readings: each lane's cell in vector code, its four nodes loaded lane by
        // lane (no gather in the portable lanes), the bilinear blend in vector code.
        const v::RealV fx = v::min(v::max((x - map_ox) * map_inv, zero), map_max_x);
        const v::RealV fy = v::min(v::max((y - map_oy) * map_inv, zero), map_max_y);
        const v::RealV ix = v::min(v::to_real(__builtin_convertvector(fx, v::I32V)), map_last_x);
        const v::RealV iy = v::min(v::to_real(__builtin_convertvector(fy, v::I32V)), map_last_y);
        const v::RealV tx = fx - ix, ty = fy - iy;
        const v::I32V cell = __builtin_convertvector(iy * map_cols_v + ix, v::I32V);
        const std::size_t cols = map->cols;
        for (std::size_t j = m_model; j < m; ++j) {
          const Real* const f = map->mean_dbm.data() + static_cast<std::size_t>(map_field[j]) * map_nodes;
          v::RealV a, b, d, e;
          for (std::size_t l = 0; l < v::kN; ++l) {
            const Real* const q = f + static_cast<std::size_t>(cell[l]);
            a[l] = q[0];
            b[l] = q[1];
            d[l] = q[cols];
            e[l] = q[cols + 1];
          }
          const v::RealV lower = a + tx * (b - a), upper = d + tx * (e - d);
          const v::RealV r = (v::splat(rssi[j]) - (lower + ty * (upper - lower))) * v::splat(inv_sigma[j]);
          const v::RealV r2 = r * r;
          ll -= r2 < cap_v ? r2 : cap_v;
        }
      }
      v::RealV prior{};
      if (!uniform) prior = kFull ? v::load(lw + i0) : v::load_partial(lw + i0, nv);
      const v::RealV w = prior + ll;
      // For the maximum: a particle ruled out before this update, and a lane past the end,
      // count as impossible.
      v::RealV ll_seen = prior > kImpossible * Real(0.5) ? ll : v::splat(kImpossible);
      v::RealV w_seen = w;
      if (kFull) {
        v::store(lw + i0, w);
      } else {
        v::store_partial(lw + i0, w, nv);
        ll_seen = v::first_lanes_or(ll_seen, nv, kImpossible);
        w_seen = v::first_lanes_or(w_seen, nv, kImpossible);
      }
      lane_max_ll = ll_seen > lane_max_ll ? ll_seen : lane_max_ll;
      lane_max_lw = w_seen > lane_max_lw ? w_seen : lane_max_lw;
    };
    std::size_t i0 = 0;
    if (any_mapped) {
      for (; i0 + v::kN <= n_; i0 += v::kN) vector_update(i0, v::kN, std::true_type{}, std::true_type{});
      if (i0 < n_) vector_update(i0, n_ - i0, std::false_type{}, std::true_type{});
    } else {
      for (; i0 + v::kN <= n_; i0 += v::kN) vector_update(i0, v::kN, std::true_type{}, std::false_type{});
      if (i0 < n_) vector_update(i0, n_ - i0, std::false_type{}, std::false_type{});
    }
    Real lanes_out[v::kN];
    v::store(lanes_out, lane_max_ll);
    max_ll.add(lanes_out, v::kN);
    v::store(lanes_out, lane_max_lw);
    max_lw.add(lanes_out, v::kN);
  }
#endif
  for (std::size_t i0 = 0; i0 < n_ && (INDOORFUSE_PF_SCALAR || block_loop); i0 += detail::kBlock) {
    const std::size_t nb = n_ - i0 < detail::kBlock ? n_ - i0 : detail::kBlock;
    Real ll[detail::kBlock];
    for (std::size_t i = 0; i < nb; ++i) ll[i] = 0;
    for (std::size_t j = m_model; any_mapped && j < m; ++j) {
      add_map_terms(*map, map_inv_cell, static_cast<std::size_t>(map_field[j]), rssi[j], inv_sigma[j], cap,
                    px + i0, py + i0, nb, ll);
    }
    if (per_particle_floor) {
      // Particles on different floors: each sees each beacon through its own floors
      // (FloorModel::loss, branch-free).
      const std::int8_t* const pfl = p_.floor + i0;
      for (std::size_t j = 0; j < m_model; ++j) {
        const Real bx = ax[j], by = ay[j], bdz = dz[j], bp0 = p0[j], bslope = slope[j];
        const Real binv = inv_sigma[j], brssi = rssi[j];
        const std::int32_t bf = floor_of[j];
        for (std::size_t i = 0; i < nb; ++i) {
          const std::int32_t df = bf - pfl[i];
          const std::int32_t adf = df < 0 ? -df : df;
          const Real loss =
              adf > 0 ? loss_first + loss_extra * static_cast<Real>(adf - 1) : Real(0);
          const Real dx = px[i0 + i] - bx;
          const Real dy = py[i0 + i] - by;
          const Real h = bdz + static_cast<Real>(df) * storey;
          Real d2 = dx * dx + dy * dy + h * h;
          d2 = d2 > Real(0.01) ? d2 : Real(0.01);
          const Real predicted = bp0 - loss - bslope * fast_log2_coarse(d2);
          const Real r = (brssi - predicted) * binv;
          const Real r2 = r * r;
          ll[i] -= r2 < cap ? r2 : cap;
        }
      }
    }
    for (std::size_t j = 0; j < m_model && !per_particle_floor; ++j) {
      const Real bx = ax[j], by = ay[j], bh2 = dz[j] * dz[j], bp0 = p0[j], bslope = slope[j];
      const Real binv = inv_sigma[j], brssi = rssi[j];
      for (std::size_t i = 0; i < nb; ++i) {
        const Real dx = px[i0 + i] - bx;
        const Real dy = py[i0 + i] - by;
        Real d2 = dx * dx + dy * dy + bh2;
        d2 = d2 > Real(0.01) ? d2 : Real(0.01);  // the model does not hold inside 10 cm
        const Real predicted = bp0 - bslope * fast_log2_coarse(d2);
        const Real r = (brssi - predicted) * binv;  // residual / (sqrt(2) sigma)
        const Real r2 = r * r;
        ll[i] -= r2 < cap ? r2 : cap;
      }
    }
    for (std::size_t i = 0; i < nb; ++i) {
      const Real prior = uniform ? Real(0) : lw[i0 + i];
      const Real w = prior + ll[i];
      lw[i0 + i] = w;
      ll[i] = prior > kImpossible * Real(0.5) ? ll[i] : kImpossible;  // for the maximum
    }
    max_ll.add(ll, nb);
    max_lw.add(lw + i0, nb);
  }
  const Real best_ll = max_ll.value();
  const Real best_lw = max_lw.value();
  uniform_ = false;
  if (best_ll < config_.degeneracy_log_likelihood && !fallback_m) {
    // Lost: re-spread around the cloud's centre (its weights carry no information now).
    Vec2 centre{};
    for (std::size_t i = 0; i < n_; ++i) centre += Vec2{p_.x_m[i], p_.y_m[i]};
    centre = centre * (Real(1) / static_cast<Real>(n_));
    return finish_update(best_ll, best_lw, centre);
  }
  return finish_update(best_ll, best_lw, fallback_m ? *fallback_m : Vec2{});
}

Status ParticleFilter::finish_update(Real max_ll, Real max_lw, Vec2 recovery_centre) {
  ++diag_.updates;
  diag_.last_max_log_likelihood = max_ll;
  if (max_ll < config_.degeneracy_log_likelihood) {
    // No particle explains the measurement: the cloud has lost the walker.
    spread(recovery_centre, config_.recovery_radius_m, /*keep_states=*/true);
    ++diag_.degeneracy_recoveries;
    diag_.last_ess = static_cast<Real>(n_);
    return Status::kOk;
  }
  if (config_.resample == ResamplePolicy::kEveryUpdate) {
    resample_from_log_weights(max_lw);  // one exp per particle: no separate normalisation
    return Status::kOk;
  }
  normalise(max_lw);  // the update found the maximum: no pass to look for it again
  if (diag_.last_ess < config_.ess_threshold * static_cast<Real>(n_)) {
    resample_from_log_weights(0);  // normalised: max_lw no longer needed
  }
  return Status::kOk;
}

Real ParticleFilter::max_log_weight() const {
  Real max_lw = kImpossible;
  for (std::size_t i = 0; i < n_; ++i) {
    if (p_.log_weight[i] > max_lw) max_lw = p_.log_weight[i];
  }
  return max_lw;
}

void ParticleFilter::normalise() {
  if (!uniform_) normalise(max_log_weight());
}

void ParticleFilter::normalise(Real max_lw) {
  mass_lost_ = 0;
  if (uniform_) return;
#if INDOORFUSE_PF_SCALAR
  Real sum = 0;
  Real sum_sq = 0;
  for (std::size_t i = 0; i < n_; ++i) {
    const Real w = fast_exp_nonpositive(p_.log_weight[i] - max_lw);
    sum += w;
    sum_sq += w * w;
  }
#else
  // Per-lane partial sums (the loop vectorises), and the estimate's moments from the same
  // weights, so that the estimate after an update costs no second pass.
  detail::LaneSum squares;
  LaneMoments moments_lanes;
  const Real x0 = p_.x_m[0];
  const Real y0 = p_.y_m[0];
  std::size_t i = 0;
  for (; i + detail::kLanes <= n_; i += detail::kLanes) {
    for (std::size_t l = 0; l < detail::kLanes; ++l) {
      const std::size_t k = i + l;
      const Real w = fast_exp_nonpositive(p_.log_weight[k] - max_lw);
      squares.lane[l] += w * w;
      moments_lanes.add(l, w, p_.x_m[k] - x0, p_.y_m[k] - y0, p_.heading_bias_rad[k],
                        p_.step_scale[k]);
    }
  }
  for (; i < n_; ++i) {
    const Real w = fast_exp_nonpositive(p_.log_weight[i] - max_lw);
    squares.lane[0] += w * w;
    moments_lanes.add(0, w, p_.x_m[i] - x0, p_.y_m[i] - y0, p_.heading_bias_rad[i],
                      p_.step_scale[i]);
  }
  const Moments m = moments_lanes.total();
  const Real sum = m.sw;
  const Real sum_sq = squares.value();
#endif
  const Real offset = max_lw + std::log(sum);
  for (std::size_t k = 0; k < n_; ++k) p_.log_weight[k] -= offset;
  diag_.last_ess = sum * sum / sum_sq;
#if !INDOORFUSE_PF_SCALAR
  cached_estimate_ = estimate_from(m, x0, y0);
  estimate_cached_ = true;
#endif
}

void ParticleFilter::resample_from_log_weights(Real max_lw) {
  Real* slot = p_.log_weight;  // becomes the cumulative sum, then the offspring counts
  if (uniform_) {
    for (std::size_t i = 0; i < n_; ++i) slot[i] = static_cast<Real>(i + 1);
  } else {
    detail::LaneSum squares;
    std::size_t i = 0;
    for (; i + detail::kLanes <= n_; i += detail::kLanes) {  // vectorises
      for (std::size_t l = 0; l < detail::kLanes; ++l) {
        const Real w = fast_exp_nonpositive(slot[i + l] - max_lw);
        squares.lane[l] += w * w;
        slot[i + l] = w;
      }
    }
    for (; i < n_; ++i) {
      const Real w = fast_exp_nonpositive(slot[i] - max_lw);
      squares.lane[0] += w * w;
      slot[i] = w;
    }
    detail::inclusive_prefix_sum(slot, n_);
    const Real cumulative = slot[n_ - 1];
    diag_.last_ess = cumulative * cumulative / squares.value();
  }
  resample_from_cumulative();
}

void ParticleFilter::resample_from_cumulative() {
  estimate_cached_ = false;
  const Real n_real = static_cast<Real>(n_);
  Real* slot = p_.log_weight;
  // Positions (k + u) * total / N against the cumulative sum as float summed it: the last
  // position is below the final cumulative value, so no index runs past the end.
  // The k-th position is (k + u) in units of total / N, so the number of positions at or below
  // the cumulative weight C_i is floor(C_i N / total - u) + 1, clamped to N; offspring counts
  // are the differences. This is branch-free and exact in the counts: they sum to N whatever
  // round-off the float sum carries, because the last count is pinned to N.
  const Real total = slot[n_ - 1];
  const Real scale = n_real / total;
  const Real u0 = rng_.uniform();
  // Counts are integers kept in the weight slots' bytes (memcpy: no aliasing, no float round
  // trip), so the copy loop below reads them without conversions.
  using Count = std::conditional_t<sizeof(Real) == 8, std::uint64_t, std::uint32_t>;
  const auto put = [](Real* at, Count c) { std::memcpy(at, &c, sizeof c); };
  const auto get = [](const Real* at) {
    Count c;
    std::memcpy(&c, at, sizeof c);
    return c;
  };
  const auto n = static_cast<Count>(n_);
  const std::size_t last = n_ - 1;  // n_ >= 1
  // Positions at or below C_i: floor(C_i N / total - u + 1); the argument is positive, so
  // truncation is the floor. C_i does not decrease, so neither does `below`.
  const auto below_at = [&](std::size_t i) {
    const auto below =
        static_cast<Count>(static_cast<std::int32_t>(slot[i] * scale - u0 + Real(1)));
    return below > n ? n : below;
  };
#if INDOORFUSE_PF_SCALAR
  Count below_prev = 0;
  for (std::size_t i = 0; i < last; ++i) {
    const Count below = below_at(i);
    put(&slot[i], below - below_prev);
    below_prev = below;
  }
  put(&slot[last], n - below_prev);  // the last count is pinned: the counts sum to N
#else
  // Two straight-line passes (both vectorise): the positions at or below each C_i, then,
  // from the end down, the differences of neighbours.
  for (std::size_t i = 0; i < last; ++i) put(&slot[i], below_at(i));
  put(&slot[last], n);  // the last is pinned: the counts sum to N
  for (std::size_t i = last; i > 0; --i) put(&slot[i], get(&slot[i]) - get(&slot[i - 1]));
#endif
  // In place: each surplus copy overwrites a particle without offspring. Bias and scale are
  // copied only when they are states (otherwise they are the same constant everywhere).
  // The holes are taken in increasing order, so the search goes on after the last one filled
  // (a filled hole keeps its count 0: the loop above it has passed, or, ahead of it, a count of
  // 0 asks for no copies). The buffers and flags are locals: the counts' byte copies could
  // otherwise alias them and make every copy reload them.
  const bool states = config_.estimate_heading_bias || config_.estimate_step_scale;
  const bool floors = floors_mixed_;
  Real* const x = p_.x_m;
  Real* const y = p_.y_m;
  Real* const bias = p_.heading_bias_rad;
  Real* const step_scale = p_.step_scale;
  std::int8_t* const floor = p_.floor;
  const auto copy = [&](std::size_t to, std::size_t from) {
    x[to] = x[from];
    y[to] = y[from];
    if (states) {
      bias[to] = bias[from];
      step_scale[to] = step_scale[from];
    }
    if (floors) floor[to] = floor[from];
  };
  if (std::uint32_t* const source = p_.resample_scratch) {
    // The same pairing without searching: the k-th hole (k-th particle without offspring, in
    // increasing order) takes the k-th surplus copy (particles in increasing order, each
    // count - 1 times). One pass lists the holes in place over the counts (the k-th hole is at
    // or after slot k, so no count is overwritten before it is read) and marks where each
    // particle's surplus starts in `source` (a particle without surplus marks the start of the
    // next one's, which overwrites it); a running maximum then fills each particle's run. No
    // branch depends on the weights. `source` is all zeros between calls (the constructor
    // clears it, the copy loop clears what it reads), so the maximum meets no stale index.
    Count holes = 0;
    Count surplus = 0;
    for (std::size_t i = 0; i < n_; ++i) {
      const Count c = get(&slot[i]);
      put(&slot[holes], static_cast<Count>(i));
      holes += static_cast<Count>(c == 0);
      source[surplus] = static_cast<std::uint32_t>(i);  // surplus <= its total (the holes) < n_
      surplus += c > 1 ? c - 1 : 0;
    }
    std::uint32_t from = 0;
    for (Count k = 0; k < holes; ++k) {  // holes == surplus: the counts sum to N
      from = source[k] > from ? source[k] : from;
      source[k] = 0;
      copy(static_cast<std::size_t>(get(&slot[k])), from);
    }
    source[holes] = 0;  // the last mark, past every run (holes < n_: some particle has offspring)
  } else {
    std::size_t hole = 0;
    for (std::size_t i = 0; i < n_; ++i) {
      for (Count c = get(&slot[i]); c > 1; --c) {
        while (get(&slot[hole]) != 0) ++hole;
        copy(hole, i);
        ++hole;
      }
    }
  }
  if (floors_mixed_) check_floors_mixed();
  uniform_ = true;
  mass_lost_ = 0;
  ++diag_.resamples;
  if (config_.resample == ResamplePolicy::kEssBelow) diag_.last_ess = n_real;
}

Status ParticleFilter::resample_now() {
  if (!ok_) return Status::kInvalidConfig;
  normalise();
  resample_from_log_weights(0);
  return Status::kOk;
}

void ParticleFilter::room_mass(const RoomGrid& rooms, Real* mass) const {
  for (std::size_t r = 0; r < rooms.rooms; ++r) mass[r] = 0;
  if (!ok_ || n_ == 0) return;
  Real total = 0;
  for (std::size_t i = 0; i < n_; ++i) {
    const Real w = uniform_ ? Real(1) : fast_exp(p_.log_weight[i]);
    total += w;
    const std::uint8_t r = rooms.at({p_.x_m[i], p_.y_m[i]});
    if (r < rooms.rooms) mass[r] += w;
  }
  if (!(total > 0)) return;
  for (std::size_t r = 0; r < rooms.rooms; ++r) mass[r] /= total;
}

void ParticleFilter::room_mass(const RoomGrid* grids, std::size_t n, Real* mass) const {
  if (n == 1 || !floors_) return room_mass(grids[0], mass);
  const std::size_t rooms = grids[0].rooms;
  for (std::size_t r = 0; r < rooms; ++r) mass[r] = 0;
  if (!ok_ || n_ == 0) return;
  Real total = 0;
  for (std::size_t i = 0; i < n_; ++i) {
    const Real w = uniform_ ? Real(1) : fast_exp(p_.log_weight[i]);
    total += w;
    const RoomGrid* g = room_grid_of(grids, n, p_.floor[i]);
    const std::uint8_t r = g != nullptr ? g->at({p_.x_m[i], p_.y_m[i]}) : kNoRoom;
    if (r < rooms) mass[r] += w;
  }
  if (!(total > 0)) return;
  for (std::size_t r = 0; r < rooms; ++r) mass[r] /= total;
}

Real ParticleFilter::weight(std::size_t i) const {
  if (i >= n_) return 0;
  return uniform_ ? Real(1) / static_cast<Real>(n_) : fast_exp(p_.log_weight[i]);
}

ParticleEstimate ParticleFilter::estimate() const {
  if (!ok_) return ParticleEstimate{};
  if (estimate_cached_) return cached_estimate_;
  // One pass, one weight per particle: the moments are taken about the first particle (inside
  // the cloud, as a rule), so E[d^2] - E[d]^2 cancels few digits (estimate_from).
  const Real x0 = p_.x_m[0];
  const Real y0 = p_.y_m[0];
  return estimate_from(uniform_ ? moments<true>(p_, n_, x0, y0) : moments<false>(p_, n_, x0, y0),
                       x0, y0);
}

ParticleEstimate ParticleFilter::estimate_from(const Moments& m, Real x0, Real y0) const {
  ParticleEstimate e;
  const Real inv = Real(1) / m.sw;
  const Real dx = m.mx * inv;
  const Real dy = m.my * inv;
  e.mean_m = {x0 + dx, y0 + dy};
  e.heading_bias_rad = m.mb * inv;
  e.step_scale = m.ms * inv;
  Real cxx = std::max(Real(0), m.sxx * inv - dx * dx);
  Real cyy = std::max(Real(0), m.syy * inv - dy * dy);
  Real cxy = m.sxy * inv - dx * dy;
  // When the sums about (x0, y0) would cancel more than three digits (the first particle far
  // out in a tight cloud), a second pass about the mean computes the covariance exactly.
  constexpr Real kMaxCancellation = Real(1000);
  if (m.sxx * inv > kMaxCancellation * cxx || m.syy * inv > kMaxCancellation * cyy) {
    const Moments c = uniform_ ? moments<true>(p_, n_, e.mean_m.x, e.mean_m.y)
                               : moments<false>(p_, n_, e.mean_m.x, e.mean_m.y);
    const Real inv_c = Real(1) / c.sw;
    cxx = c.sxx * inv_c;
    cxy = c.sxy * inv_c;
    cyy = c.syy * inv_c;
  }
  e.covariance_m2 = {cxx, cxy, cxy, cyy};
  e.ess = diag_.last_ess;
  return e;
}

}  // namespace indoorfuse::fusion
