// N-beacon range trilateration in the horizontal ENU plane.
//
// Linear least squares (seed report eq. 11-14, generalised from 3 to any N >= 3 beacons):
// subtracting one range equation from the others removes the quadratic terms and leaves
// A p = b. Two references are offered:
//  * kLastBeacon - subtract the last beacon's equation, exactly as seed eq. 12 does;
//  * kMean       - subtract the mean of all equations, so the solution does not depend on the
//                  order in which the beacons are listed (the default).
// Before every solve the 2-norm condition number of A^T A is checked against a bound (seed
// eq. 15: 10^3, from float's 6-7 digits); the seed checked it once at boot for a fixed layout,
// which misses a changing set of heard beacons. Every pair of range circles must intersect
// (seed eq. 16, plus the containment case |d_i - d_j| > separation that eq. 16 misses), and the
// fix may be required to lie inside the empirical box Omega of eq. 17-18.
//
// Graceful forms of those checks (the defaults; the seed presets keep the strict ones):
//  * the pair test allows intersection_sigmas standard deviations of slack per pair,
//    sqrt(var_i + var_j) (the spread of r_i + r_j and of r_i - r_j), so noisy ranges that
//    barely miss each other still give a fix; intersection_sigmas = 0 is eq. 16 as written;
//  * after the solve, the weighted residuals sum(r_i^2 / var_i) are held against the chi-square
//    quantile with N - 2 degrees of freedom at residual_gate_z standard deviations (99.9 % by
//    default): a fix whose ranges cannot be reconciled within their noise is refused
//    (kInconsistentRanges), whatever else passed (N >= 3, so at least one degree of freedom).
//
// Optionally the linear solution seeds a weighted Gauss-Newton refinement of the nonlinear
// range residuals of eq. 6-7, each residual weighted by the inverse of its range variance.
// The covariance reported is (J^T W J)^-1 for Gauss-Newton and the first-order propagation of
// the range variances through the linear solution otherwise.
#pragma once

#include <cstddef>

#include "indoorfuse/base/capacity.hpp"
#include "indoorfuse/base/fixed_vector.hpp"
#include "indoorfuse/base/matrix.hpp"
#include "indoorfuse/base/real.hpp"
#include "indoorfuse/base/span.hpp"
#include "indoorfuse/base/status.hpp"

namespace indoorfuse::trilateration {

enum class LinearReference : unsigned char { kMean, kLastBeacon };

struct TrilaterationConfig {
  Real max_condition_number = Real(1e3);       ///< Seed eq. 15.
  bool check_intersections = true;             ///< Seed eq. 16 and containment.
  Real intersection_tolerance_m = Real(1e-3);  ///< Slack for exact-range round-off in eq. 16.
  /// Eq. 16 slack in standard deviations of the two ranges (0: the seed's strict test).
  Real intersection_sigmas = Real(3);
  /// Residual gate: z of the chi-square quantile (0: off, the seed's form).
  Real residual_gate_z = Real(3.09);
  bool use_omega = false;                      ///< Seed eq. 18.
  Vec2 omega_m{Real(6), Real(5)};              ///< |x| < omega.x and |y| < omega.y (seed: 6, 5).
  LinearReference reference = LinearReference::kMean;
  bool gauss_newton = false;  ///< Refine with weighted Gauss-Newton (eq. 6-7).
  int max_iterations = 20;
  Real tolerance_m = Real(1e-4);        ///< Stop when the GN step is shorter than this.
  Real default_range_var_m2 = Real(1);  ///< Used for observations that give variance <= 0.

  [[nodiscard]] Status validate() const;
};

/// One range to one beacon.
struct RangeObservation {
  Vec2 anchor_m;          ///< Beacon position, ENU metres.
  Real range_m = 0;       ///< Horizontal range, >= 0.
  Real range_var_m2 = 0;  ///< Variance of range_m; <= 0 means "use the config default".
};

struct TrilaterationResult {
  Status status = Status::kNoData;
  Vec2 position_m;  ///< Valid for kOk and kOutsideOmega (the rejected fix).
  Mat2 covariance_m2;
  Real condition_number = 0;                   ///< cond(A^T A) of the linear system.
  int iterations = 0;                          ///< Gauss-Newton iterations taken.
  FixedVector<Real, kMaxHeardBeacons> residuals_m;  ///< |p - anchor_i| - range_i, input order.
  Real rms_residual_m = 0;
  Real weighted_residual_sq = 0;  ///< sum r_i^2 / var_i, what the residual gate tests.
};

/// Solves for the position. Refusals, in the order they are checked: kInvalidConfig,
/// kNonFiniteInput, kInvalidArgument (negative range), kTooFewBeacons (< 3),
/// kCapacityExceeded (> kMaxHeardBeacons), kIllConditioned, kNoIntersection, and, after the solve,
/// kInconsistentRanges and kOutsideOmega. Only kOk, kInconsistentRanges and kOutsideOmega fill
/// position_m.
[[nodiscard]] Status trilaterate(const TrilaterationConfig& config,
                                 Span<const RangeObservation> observations,
                                 TrilaterationResult* result);

/// The pairwise circle test alone (seed eq. 16 plus containment): kOk or kNoIntersection. Each
/// pair may miss by tolerance_m + sigmas * sqrt(var_i + var_j) (variances <= 0 count as
/// default_var_m2).
[[nodiscard]] Status check_pairwise_intersections(Span<const RangeObservation> observations,
                                                  Real tolerance_m, Real sigmas = 0,
                                                  Real default_var_m2 = 1);

/// Upper quartile of the x and of the y coordinates of one experiment's fixes (the inputs of
/// seed eq. 17). scratch needs fixes.size() elements.
[[nodiscard]] Status upper_quartiles(Span<const Vec2> fixes, Span<Real> scratch, Vec2* p75_m);

/// Estimates Omega from repeated experiments (seed eq. 17): the floor of the largest upper
/// quartile over all experiments, per axis.
class OmegaEstimator {
 public:
  /// Adds one experiment's upper quartiles (see upper_quartiles()).
  [[nodiscard]] Status add_experiment(Vec2 p75_m);
  std::size_t experiments() const { return count_; }
  /// kNoData before the first experiment.
  [[nodiscard]] Status omega(Vec2* omega_m) const;

 private:
  Vec2 max_p75_m_{};
  std::size_t count_ = 0;
};

}  // namespace indoorfuse::trilateration
