// Compile-time capacities of the core. Everything the engine stores lives in fixed arrays of
// these sizes, so memory use is known at link time.
#pragma once

#include <cstddef>

namespace indoorfuse {

/// Beacons the engine works with at once: the RSSI smoother's slots (the working set of
/// recently heard beacons) and the observations of one trilateration solve or likelihood
/// update. A site may map any number of beacons (fusion::SiteInfo points at the caller's
/// table); what costs memory and time is how many are heard together. When more are heard than
/// this, the one heard longest ago gives up its slot (RssiSmoother::evictions()).
#ifndef INDOORFUSE_MAX_HEARD_BEACONS
#define INDOORFUSE_MAX_HEARD_BEACONS 64
#endif
constexpr std::size_t kMaxHeardBeacons = INDOORFUSE_MAX_HEARD_BEACONS;

}  // namespace indoorfuse
