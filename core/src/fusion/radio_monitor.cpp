#include "indoorfuse/fusion/radio_monitor.hpp"

#include <cmath>

namespace indoorfuse::fusion {
namespace {

constexpr Real kTenOverLn10 = Real(4.3429448190325182);  // 10 / ln 10

Real clamp(Real v, Real lo, Real hi) { return v < lo ? lo : (v > hi ? hi : v); }

/// h' C h for a symmetric 3 x 3 C.
Real quadratic(const Real (&c)[3][3], const Real (&h)[3]) {
  Real q = 0;
  for (int r = 0; r < 3; ++r) {
    for (int k = 0; k < 3; ++k) q += h[r] * c[r][k] * h[k];
  }
  return q;
}

}  // namespace

Real shared_shadowing_inflation(Real m, Real rho0, Real cap) {
  // info(n) = n / (1 + (n - 1) rho0): the information of n readings sharing an error with
  // correlation rho0, in readings' worth (n below 1: n).
  auto info = [rho0](Real n) { return n < 1 ? n : n / (Real(1) + (n - Real(1)) * rho0); };
  const Real added = info(m + Real(1)) - info(m);
  return added * cap > Real(1) ? Real(1) / added : cap;
}

Status RadioMonitorConfig::validate() const {
  if (!is_finite(bias_prior_sigma_db) || !(bias_prior_sigma_db >= 0)) return Status::kInvalidConfig;
  if (!is_finite(bias_walk_db_per_sqrt_s) || !(bias_walk_db_per_sqrt_s >= 0))
    return Status::kInvalidConfig;
  if (!is_finite(gate_z) || !(gate_z > 0)) return Status::kInvalidConfig;
  if (!is_finite(shadowing_corr_m) || !(shadowing_corr_m >= 0)) return Status::kInvalidConfig;
  if (!is_finite(shadowing_max_inflation) || !(shadowing_max_inflation >= 1))
    return Status::kInvalidConfig;
  if (!is_finite(shadowing_repeat_corr) || !(shadowing_repeat_corr >= 0) ||
      !(shadowing_repeat_corr <= 1))
    return Status::kInvalidConfig;
  if (!is_finite(anchor_prior_sigma_m) || !(anchor_prior_sigma_m >= 0))
    return Status::kInvalidConfig;
  return Status::kOk;
}

RadioMonitor::RadioMonitor(const RadioMonitorConfig& config)
    : config_(config), config_ok_(config.validate() == Status::kOk) {}

void RadioMonitor::reset() {
  for (Slot& s : slots_) s = Slot{};
  diag_ = RadioMonitorDiagnostics{};
  walked_m_ = 0;
}

RadioMonitor::Slot& RadioMonitor::slot_for(std::size_t beacon_index, Timestamp t) {
  Slot* reuse = nullptr;  // a free slot, else the one updated longest ago
  for (Slot& s : slots_) {
    if (s.used && s.beacon_index == beacon_index) return s;
    if (!reuse || (reuse->used && (!s.used || s.last_t < reuse->last_t))) reuse = &s;
  }
  Slot& s = *reuse;
  s = Slot{};
  s.used = true;
  s.beacon_index = beacon_index;
  s.last_t = t;
  // The beacon's own position prior when the site declares one (a finite value >= 0), else the
  // config's.
  const Real own = beacon_index < site_.size() ? site_[beacon_index].position_sigma_m : Real(-1);
  const Real sigma = is_finite(own) && own >= 0 ? own : config_.anchor_prior_sigma_m;
  s.shifts = sigma > 0;
  s.cov[0][0] = config_.bias_prior_sigma_db * config_.bias_prior_sigma_db;
  s.cov[1][1] = sigma * sigma;
  s.cov[2][2] = sigma * sigma;
  return s;
}

bool RadioMonitor::beacon_shift(std::size_t beacon_index, Vec2* shift_m) const {
  for (const Slot& s : slots_) {
    if (!s.used || s.beacon_index != beacon_index) continue;
    if (shift_m) *shift_m = s.shift_m;
    return true;
  }
  return false;
}

bool RadioMonitor::beacon_offset(std::size_t beacon_index, Real* bias_db,
                                 Real* bias_sigma_db) const {
  for (const Slot& s : slots_) {
    if (!s.used || s.beacon_index != beacon_index) continue;
    if (bias_db) *bias_db = s.bias_db;
    if (bias_sigma_db) *bias_sigma_db = std::sqrt(s.cov[0][0]);
    return true;
  }
  return false;
}

Status RadioMonitor::assess(Timestamp t, Span<const BeaconRssi> heard,
                            const std::size_t* beacon_index, Vec2 mean_m, const Mat2& cov,
                            bool learn_offsets, BeaconRssi* adjusted, RadioAssessment* out,
                            const FloorModel* floors, std::int32_t from_floor,
                            const std::int8_t* beacon_floors, const std::int16_t* beacon_fields) {
  if (!config_ok_) return Status::kInvalidConfig;
  if (heard.size() > kMaxHeardBeacons) return Status::kCapacityExceeded;
  if (!is_finite(mean_m.x) || !is_finite(mean_m.y) || !is_finite(cov.a) || !is_finite(cov.b) ||
      !is_finite(cov.c) || !is_finite(cov.d)) {
    return Status::kNonFiniteInput;
  }
  RadioAssessment a;
  const Real walk2 = config_.bias_walk_db_per_sqrt_s * config_.bias_walk_db_per_sqrt_s;
  Slot* slot[kMaxHeardBeacons];
  Real innovation[kMaxHeardBeacons], variance[kMaxHeardBeacons];
  Vec2 slope[kMaxHeardBeacons];     // each reading's dh/dx at the cloud (anchor shifts: H = (1,
                                    // -slope))
  bool shifting[kMaxHeardBeacons];  // its slot learns the anchor's shift at this reading
  const std::size_t m = heard.size();
  for (std::size_t j = 0; j < m; ++j) {
    const BeaconRssi& b = heard[j];
    adjusted[j] = b;
    if (!config_.enabled) continue;
    Slot& s = slot_for(beacon_index[j], t);
    slot[j] = &s;
    const Real dt = static_cast<Real>((t - s.last_t).seconds());
    s.cov[0][0] += walk2 * (dt > 0 ? dt : Real(0));
    s.last_t = t;
    // The calibrated model (or the radio map) at the predicted cloud: h(mu) and the
    // linearised spread g' P g.
    const std::int32_t field = map_ != nullptr && beacon_fields != nullptr ? beacon_fields[j] : -1;
    const bool mapped = field >= 0 && static_cast<std::size_t>(field) < map_->fields;
    const bool shifts = learn_offsets && s.shifts && !mapped;
    shifting[j] = shifts;
    const Vec2 anchor =
        shifts ? Vec2{b.anchor_m.x + s.shift_m.x, b.anchor_m.y + s.shift_m.y} : b.anchor_m;
    const Real dx = mean_m.x - anchor.x, dy = mean_m.y - anchor.y;
    Real dz = b.height_difference_m;
    Real p0 = b.model.rssi_at_1m_dbm;
    if (floors != nullptr) {
      const std::int32_t df = (beacon_floors ? beacon_floors[j] : 0) - from_floor;
      dz += static_cast<Real>(df) * floors->storey_m;
      p0 -= floors->loss(df < 0 ? -df : df);
    }
    Real d2 = dx * dx + dy * dy + dz * dz;
    if (d2 < Real(0.01)) d2 = Real(0.01);
    Real predicted, gx, gy;
    if (mapped) {
      Vec2 g;
      predicted = map_->expected_dbm(static_cast<std::size_t>(field), mean_m, &g);
      gx = g.x;
      gy = g.y;
    } else {
      predicted = p0 - b.model.exponent * kTenOverLn10 * Real(0.5) * std::log(d2);
      const Real k = -b.model.exponent * kTenOverLn10 / d2;
      gx = k * dx;
      gy = k * dy;
    }
    const Real position_var = gx * gx * cov.a + gx * gy * (cov.b + cov.c) + gy * gy * cov.d;
    const Real sigma2 = b.model.shadowing_sigma_db * b.model.shadowing_sigma_db;
    // Without inertial motion the cloud comes from these same readings: an offset would absorb
    // the tag's movement, so the model is taken as calibrated (offset 0, no offset variance).
    // The learned parameters' spread at this reading: H Sigma H' with H = (1, -gx, -gy) (the
    // model's slope in the anchor is minus its slope in the walker's position); the offset's
    // variance alone without shifts.
    Real offset_var = learn_offsets ? s.cov[0][0] : Real(0);
    if (shifts) {
      slope[j] = {gx, gy};
      offset_var = quadratic(s.cov, {1, -gx, -gy});
    }
    const Real offset = learn_offsets ? s.bias_db : Real(0);
    innovation[j] = b.rssi_dbm - offset - predicted;
    variance[j] = position_var + sigma2 + offset_var;
    a.scan_nis += innovation[j] * innovation[j] / variance[j];
    ++a.beacons;
  }
  ++diag_.scans;
  a.gate = chi_square_quantile(a.beacons, config_.gate_z);
  a.consistent = !config_.enabled || a.beacons == 0 || a.scan_nis <= a.gate;
  if (!a.consistent) ++diag_.gated_scans;
  // A refused scan is no evidence about the offsets either.
  if (config_.enabled && learn_offsets && a.consistent) {
    for (std::size_t j = 0; j < m; ++j) {
      // The offset's Kalman update, the innovation clipped at 3 sigma.
      Slot& s = *slot[j];
      const Real limit = Real(3) * std::sqrt(variance[j]);
      const Real e = clamp(innovation[j], -limit, limit);
      if (shifting[j]) {
        // The three-state update: K = Sigma H' / S, Sigma -= K H Sigma.
        const Real h[3] = {1, -slope[j].x, -slope[j].y};
        Real sh[3];  // Sigma H'
        for (int r = 0; r < 3; ++r)
          sh[r] = s.cov[r][0] * h[0] + s.cov[r][1] * h[1] + s.cov[r][2] * h[2];
        Real k[3];
        for (int r = 0; r < 3; ++r) k[r] = sh[r] / variance[j];
        s.bias_db += k[0] * e;
        s.shift_m.x += k[1] * e;
        s.shift_m.y += k[2] * e;
        for (int r = 0; r < 3; ++r) {
          for (int c = 0; c < 3; ++c) s.cov[r][c] -= k[r] * sh[c];
        }
      } else {
        const Real gain = s.cov[0][0] / variance[j];
        s.bias_db += gain * e;
        s.cov[0][0] *= Real(1) - gain;
      }
      Real sigma2 = heard[j].model.shadowing_sigma_db * heard[j].model.shadowing_sigma_db;
      if (config_.shadowing_corr_m > 0) {
        // The shadowing this reading shares with the beacon's readings used nearby (none for
        // its first).
        Real shared = 0;
        if (s.has_used) {
          const Real walked = walked_m_ - s.used_walked_m;
          shared = s.shared_readings *
                   std::exp(-(walked > 0 ? walked : Real(0)) / config_.shadowing_corr_m);
        }
        sigma2 *= shared_shadowing_inflation(shared, config_.shadowing_repeat_corr,
                                             config_.shadowing_max_inflation);
        s.has_used = true;
        s.used_walked_m = walked_m_;
        s.shared_readings = shared + 1;
      }
      adjusted[j].rssi_dbm = heard[j].rssi_dbm - s.bias_db;
      if (shifting[j]) {
        // The corrected anchor, and the parameters' remaining spread at this reading.
        adjusted[j].anchor_m = {heard[j].anchor_m.x + s.shift_m.x,
                                heard[j].anchor_m.y + s.shift_m.y};
        const Real q = quadratic(s.cov, {1, -slope[j].x, -slope[j].y});
        adjusted[j].model.shadowing_sigma_db = std::sqrt(sigma2 + (q > 0 ? q : Real(0)));
      } else {
        adjusted[j].model.shadowing_sigma_db = std::sqrt(sigma2 + s.cov[0][0]);
      }
    }
  }
  *out = a;
  return Status::kOk;
}

}  // namespace indoorfuse::fusion
