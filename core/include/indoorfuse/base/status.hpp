// Error reporting without exceptions: every fallible core call returns a Status.
#pragma once

namespace indoorfuse {

enum class Status : unsigned char {
  kOk = 0,
  kInvalidArgument,   ///< A parameter is out of its documented domain.
  kInvalidConfig,     ///< A config failed its validate().
  kNonFiniteInput,    ///< NaN or infinity in an input.
  kTimeNotMonotonic,  ///< A timestamp went backwards.
  kUnknownBeacon,     ///< Beacon index outside the configured set.
  kCapacityExceeded,  ///< More items than the compile-time capacity.
  kTooFewBeacons,     ///< Fewer beacons than the solve needs.
  kIllConditioned,    ///< Normal matrix condition number above the bound (seed eq. 15).
  kNoIntersection,    ///< Range circles fail the pairwise test (seed eq. 16).
  kOutsideOmega,      ///< Fix outside the empirical box (seed eq. 17-18).
  kNotConverged,      ///< Iterative solve did not converge.
  kInsufficientData,  ///< Not enough (or not varied enough) samples for a fit.
  kStale,             ///< The value is older than its staleness limit.
  kNoData,           ///< Nothing received yet.
  kRejectedByGate,   ///< A measurement failed its innovation / plausibility gate.
  kDegenerate,       ///< A filter lost all its weight (recovered by re-spreading).
  kDeadReckoning,    ///< An estimate from the steps alone: the radio disagrees with them.
  kOutsideBounds,    ///< An estimate outside the site's bounds.
  kInconsistentRanges,  ///< A fix whose residuals are far beyond the ranges' noise.
};

/// A lowercase snake_case word for the status, stable for scripts (`ok`, `ill_conditioned`,
/// `no_intersection`, `too_few_beacons`, `outside_omega`, ...).
const char* to_string(Status status);

/// True for the statuses of an estimate that is the engine's position, whatever its quality
/// (ok, dead_reckoning, outside_bounds, degenerate: a particle filter that lost the walker and
/// re-spread its cloud); false for a refused fix whose previous position was
/// kept. Scoring counts exactly these.
constexpr bool is_position_estimate(Status status) {
  return status == Status::kOk || status == Status::kDeadReckoning || status == Status::kOutsideBounds ||
         status == Status::kDegenerate;
}

}  // namespace indoorfuse
