#include "indoorfuse/trilateration/trilaterator.hpp"

#include <cmath>

#include "indoorfuse/base/chi_square.hpp"
#include "indoorfuse/base/error_stats.hpp"

namespace indoorfuse::trilateration {
namespace {

Real abs_real(Real v) { return v < Real(0) ? -v : v; }

Real variance_of(const TrilaterationConfig& config, const RangeObservation& o) {
  return o.range_var_m2 > Real(0) ? o.range_var_m2 : config.default_range_var_m2;
}

/// Rows of the linearised system A p = b with the chosen reference subtracted.
/// Row i: a_i = 2 (anchor_i - anchor_ref), b_i = |anchor_i|^2 - |anchor_ref|^2 - d_i^2 + d_ref^2
/// (sign arranged so that A p = b; seed eq. 12 writes the same with the last beacon as ref).
/// The system is built in coordinates centred on the beacons' centroid, so that site
/// coordinates far from the origin do not cost float precision in the squared terms.
struct LinearSystem {
  Mat2 normal;      // A^T A
  Vec2 rhs;         // A^T b, centred coordinates
  Vec2 origin;      // centroid of the anchors, absolute
  Vec2 ref_anchor;  // mean anchor or last anchor, absolute
  Real ref_sq = 0;  // mean |anchor|^2 - d^2 term, or the last beacon's, centred
};

LinearSystem build_system(const TrilaterationConfig& config, Span<const RangeObservation> obs) {
  const std::size_t n = obs.size();
  const Real inv_n = Real(1) / static_cast<Real>(n);
  LinearSystem sys;
  for (const RangeObservation& o : obs) sys.origin += o.anchor_m;
  sys.origin = sys.origin * inv_n;
  if (config.reference == LinearReference::kMean) {
    Real mean_sq = 0;
    for (const RangeObservation& o : obs) {
      mean_sq += (o.anchor_m - sys.origin).squared_norm() - o.range_m * o.range_m;
    }
    sys.ref_anchor = sys.origin;
    sys.ref_sq = mean_sq * inv_n;
  } else {
    const RangeObservation& last = obs[n - 1];
    sys.ref_anchor = last.anchor_m;
    sys.ref_sq = (last.anchor_m - sys.origin).squared_norm() - last.range_m * last.range_m;
  }
  const std::size_t rows = config.reference == LinearReference::kMean ? n : n - 1;
  for (std::size_t i = 0; i < rows; ++i) {
    const RangeObservation& o = obs[i];
    const Vec2 a = (o.anchor_m - sys.ref_anchor) * Real(2);
    const Real b = (o.anchor_m - sys.origin).squared_norm() - o.range_m * o.range_m - sys.ref_sq;
    sys.normal += Mat2::outer(a, a);
    sys.rhs += a * b;
  }
  return sys;
}

/// First-order covariance of the linear solution. With G = (A^T A)^-1 A^T, the solution is
/// p = G b and b_i depends on d_i^2 (var 4 d_i^2 var_i) and on the reference's d^2 terms.
Mat2 linear_covariance(const TrilaterationConfig& config, Span<const RangeObservation> obs,
                       const LinearSystem& sys, const Mat2& normal_inv) {
  const std::size_t n = obs.size();
  Mat2 cov{};
  if (config.reference == LinearReference::kMean) {
    // A's rows sum to zero, so G annihilates the shared mean term: cov = sum g_i g_i^T D_i.
    for (std::size_t i = 0; i < n; ++i) {
      const RangeObservation& o = obs[i];
      const Vec2 g = normal_inv * ((o.anchor_m - sys.ref_anchor) * Real(2));
      const Real d_var = Real(4) * o.range_m * o.range_m * variance_of(config, o);
      cov += Mat2::outer(g, g) * d_var;
    }
  } else {
    Vec2 g_sum{};
    for (std::size_t i = 0; i + 1 < n; ++i) {
      const RangeObservation& o = obs[i];
      const Vec2 g = normal_inv * ((o.anchor_m - sys.ref_anchor) * Real(2));
      cov += Mat2::outer(g, g) * (Real(4) * o.range_m * o.range_m * variance_of(config, o));
      g_sum += g;
    }
    const RangeObservation& last = obs[n - 1];
    cov += Mat2::outer(g_sum, g_sum) *
           (Real(4) * last.range_m * last.range_m * variance_of(config, last));
  }
  return cov.symmetrised();
}

/// Weighted squared range residuals (the objective of eq. 6 with weights 1/var).
Real weighted_cost(const TrilaterationConfig& config, Span<const RangeObservation> obs, Vec2 p) {
  Real cost = 0;
  for (const RangeObservation& o : obs) {
    const Real r = (p - o.anchor_m).norm() - o.range_m;
    cost += r * r / variance_of(config, o);
  }
  return cost;
}

/// J^T W J and J^T W r at p. Residual r_i = |p - a_i| - d_i, gradient (p - a_i)/|p - a_i|.
void gauss_newton_terms(const TrilaterationConfig& config, Span<const RangeObservation> obs, Vec2 p,
                        Mat2* jtwj, Vec2* jtwr) {
  *jtwj = Mat2{};
  *jtwr = Vec2{};
  for (const RangeObservation& o : obs) {
    const Vec2 delta = p - o.anchor_m;
    const Real dist = delta.norm();
    if (!(dist > Real(1e-9))) continue;  // at the anchor the gradient is undefined
    const Vec2 j = delta * (Real(1) / dist);
    const Real w = Real(1) / variance_of(config, o);
    *jtwj += Mat2::outer(j, j) * w;
    *jtwr += j * (w * (dist - o.range_m));
  }
}

}  // namespace

Status TrilaterationConfig::validate() const {
  if (!is_finite(max_condition_number) || !(max_condition_number >= Real(1))) {
    return Status::kInvalidConfig;
  }
  if (!is_finite(intersection_tolerance_m) || intersection_tolerance_m < Real(0)) {
    return Status::kInvalidConfig;
  }
  if (!is_finite(intersection_sigmas) || intersection_sigmas < Real(0)) return Status::kInvalidConfig;
  if (!is_finite(residual_gate_z) || residual_gate_z < Real(0)) return Status::kInvalidConfig;
  if (use_omega && (!(omega_m.x > Real(0)) || !(omega_m.y > Real(0)) || !is_finite(omega_m.x) ||
                    !is_finite(omega_m.y))) {
    return Status::kInvalidConfig;
  }
  if (max_iterations < 1 || !(tolerance_m > Real(0))) return Status::kInvalidConfig;
  if (!(default_range_var_m2 > Real(0)) || !is_finite(default_range_var_m2)) {
    return Status::kInvalidConfig;
  }
  return Status::kOk;
}

Status check_pairwise_intersections(Span<const RangeObservation> obs, Real tolerance_m, Real sigmas,
                                   Real default_var_m2) {
  auto var = [&](const RangeObservation& o) { return o.range_var_m2 > 0 ? o.range_var_m2 : default_var_m2; };
  for (std::size_t i = 0; i < obs.size(); ++i) {
    for (std::size_t j = i + 1; j < obs.size(); ++j) {
      const Real separation = (obs[i].anchor_m - obs[j].anchor_m).norm();
      const Real tolerance = sigmas > 0 ? tolerance_m + sigmas * std::sqrt(var(obs[i]) + var(obs[j])) : tolerance_m;
      // Seed eq. 16: the circles are too small to meet.
      if (obs[i].range_m + obs[j].range_m + tolerance < separation) {
        return Status::kNoIntersection;
      }
      // One circle strictly inside the other: also no common point.
      if (abs_real(obs[i].range_m - obs[j].range_m) > separation + tolerance) {
        return Status::kNoIntersection;
      }
    }
  }
  return Status::kOk;
}

Status trilaterate(const TrilaterationConfig& config, Span<const RangeObservation> obs,
                   TrilaterationResult* result) {
  TrilaterationResult out;
  auto finish = [&](Status st) {
    out.status = st;
    *result = out;
    return st;
  };
  if (config.validate() != Status::kOk) return finish(Status::kInvalidConfig);
  for (const RangeObservation& o : obs) {
    if (!is_finite(o.anchor_m.x) || !is_finite(o.anchor_m.y) || !is_finite(o.range_m) ||
        !is_finite(o.range_var_m2)) {
      return finish(Status::kNonFiniteInput);
    }
    if (o.range_m < Real(0)) return finish(Status::kInvalidArgument);
  }
  if (obs.size() < 3) return finish(Status::kTooFewBeacons);
  if (obs.size() > kMaxHeardBeacons) return finish(Status::kCapacityExceeded);

  const LinearSystem sys = build_system(config, obs);
  out.condition_number = spd_condition_number(sys.normal);
  if (!(out.condition_number <= config.max_condition_number)) {
    return finish(Status::kIllConditioned);
  }
  if (config.check_intersections &&
      check_pairwise_intersections(obs, config.intersection_tolerance_m, config.intersection_sigmas,
                                   config.default_range_var_m2) != Status::kOk) {
    return finish(Status::kNoIntersection);
  }

  const Mat2 normal_inv = sys.normal.inverse();
  // Seed eq. 10/14: p = (A^T A)^-1 A^T b, solved in centred coordinates and shifted back.
  Vec2 p = normal_inv * sys.rhs + sys.origin;
  out.covariance_m2 = linear_covariance(config, obs, sys, normal_inv);

  if (config.gauss_newton) {
    Real cost = weighted_cost(config, obs, p);
    for (int it = 0; it < config.max_iterations; ++it) {
      Mat2 jtwj;
      Vec2 jtwr;
      gauss_newton_terms(config, obs, p, &jtwj, &jtwr);
      if (!(spd_condition_number(jtwj) <= Real(1) / (kRealEpsilon * Real(16)))) break;
      const Vec2 step = jtwj.inverse() * jtwr;
      // Step halving keeps every accepted iterate at a lower cost than the linear start.
      Real scale = 1;
      bool accepted = false;
      for (int h = 0; h < 8 && !accepted; ++h, scale *= Real(0.5)) {
        const Vec2 candidate = p - step * scale;
        const Real c = weighted_cost(config, obs, candidate);
        if (c <= cost) {
          p = candidate;
          cost = c;
          accepted = true;
        }
      }
      ++out.iterations;
      if (!accepted || step.norm() * scale < config.tolerance_m) break;
    }
    Mat2 jtwj;
    Vec2 jtwr;
    gauss_newton_terms(config, obs, p, &jtwj, &jtwr);
    if (spd_condition_number(jtwj) <= Real(1) / (kRealEpsilon * Real(16))) {
      out.covariance_m2 = jtwj.inverse().symmetrised();
    }
  }

  out.position_m = p;
  Real sum_sq = 0;
  Real weighted = 0;
  for (const RangeObservation& o : obs) {
    const Real r = (p - o.anchor_m).norm() - o.range_m;
    (void)out.residuals_m.push_back(r);  // capacity checked above
    sum_sq += r * r;
    weighted += r * r / variance_of(config, o);
  }
  out.rms_residual_m = std::sqrt(sum_sq / static_cast<Real>(obs.size()));
  out.weighted_residual_sq = weighted;
  if (config.residual_gate_z > 0 &&
      !(weighted <= chi_square_quantile(obs.size() - 2, config.residual_gate_z))) {
    return finish(Status::kInconsistentRanges);
  }

  if (config.use_omega && !(abs_real(p.x) < config.omega_m.x && abs_real(p.y) < config.omega_m.y)) {
    return finish(Status::kOutsideOmega);
  }
  return finish(Status::kOk);
}

Status upper_quartiles(Span<const Vec2> fixes, Span<Real> scratch, Vec2* p75_m) {
  if (fixes.empty()) return Status::kNoData;
  if (scratch.size() < fixes.size()) return Status::kInvalidArgument;
  const Span<Real> work = scratch.subspan(0, fixes.size());
  ErrorStats stats;
  for (std::size_t i = 0; i < fixes.size(); ++i) work[i] = fixes[i].x;
  Status st = summarize_in_place(work, &stats);
  if (st != Status::kOk) return st;
  const Real p75_x = stats.p75;
  for (std::size_t i = 0; i < fixes.size(); ++i) work[i] = fixes[i].y;
  st = summarize_in_place(work, &stats);
  if (st != Status::kOk) return st;
  *p75_m = Vec2{p75_x, stats.p75};
  return Status::kOk;
}

Status OmegaEstimator::add_experiment(Vec2 p75_m) {
  if (!is_finite(p75_m.x) || !is_finite(p75_m.y)) return Status::kNonFiniteInput;
  if (count_ == 0) {
    max_p75_m_ = p75_m;
  } else {
    if (p75_m.x > max_p75_m_.x) max_p75_m_.x = p75_m.x;
    if (p75_m.y > max_p75_m_.y) max_p75_m_.y = p75_m.y;
  }
  ++count_;
  return Status::kOk;
}

Status OmegaEstimator::omega(Vec2* omega_m) const {
  if (count_ == 0) return Status::kNoData;
  *omega_m = Vec2{std::floor(max_p75_m_.x), std::floor(max_p75_m_.y)};
  return Status::kOk;
}

}  // namespace indoorfuse::trilateration
