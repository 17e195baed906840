#include "indoorfuse/base/status.hpp"

namespace indoorfuse {

const char* to_string(Status status) {
  switch (status) {
    case Status::kOk:
      return "ok";
    case Status::kInvalidArgument:
      return "invalid_argument";
    case Status::kInvalidConfig:
      return "invalid_config";
    case Status::kNonFiniteInput:
      return "non_finite_input";
    case Status::kTimeNotMonotonic:
      return "time_not_monotonic";
    case Status::kUnknownBeacon:
      return "unknown_beacon";
    case Status::kCapacityExceeded:
      return "capacity_exceeded";
    case Status::kTooFewBeacons:
      return "too_few_beacons";
    case Status::kIllConditioned:
      return "ill_conditioned";
    case Status::kNoIntersection:
      return "no_intersection";
    case Status::kOutsideOmega:
      return "outside_omega";
    case Status::kNotConverged:
      return "not_converged";
    case Status::kInsufficientData:
      return "insufficient_data";
    case Status::kStale:
      return "stale";
    case Status::kNoData:
      return "no_data";
    case Status::kRejectedByGate:
      return "rejected_by_gate";
    case Status::kDegenerate:
      return "degenerate";
    case Status::kDeadReckoning:
      return "dead_reckoning";
    case Status::kOutsideBounds:
      return "outside_bounds";
    case Status::kInconsistentRanges:
      return "inconsistent_ranges";
  }
  return "unknown_status";
}

}  // namespace indoorfuse
