// Compile-time capacities of the core. Everything the engine stores lives in fixed arrays of
// these sizes, so memory use is known at link time.
#pragma once

#include <cstddef>

namespace indoorfuse {

/// Beacons one site (and one trilateration solve) may hold.
#ifndef INDOORFUSE_MAX_BEACONS
#define INDOORFUSE_MAX_BEACONS 64
#endif
constexpr std::size_t kMaxBeacons = INDOORFUSE_MAX_BEACONS;

}  // namespace indoorfuse
