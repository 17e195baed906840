#include "indoorfuse/rssi/rssi_smoother.hpp"

namespace indoorfuse::rssi {

Status RssiSmootherConfig::validate() const {
  if (!is_finite(eta) || !(eta > Real(0)) || !(eta <= Real(1))) return Status::kInvalidConfig;
  if (stale_after <= Duration()) return Status::kInvalidConfig;
  if (!is_finite(min_rssi_dbm) || !is_finite(max_rssi_dbm) || !(min_rssi_dbm < max_rssi_dbm)) {
    return Status::kInvalidConfig;
  }
  return Status::kOk;
}

RssiSmoother::RssiSmoother(const RssiSmootherConfig& config)
    : config_(config), config_ok_(config.validate() == Status::kOk) {}

Status RssiSmoother::update(std::size_t beacon_index, Real rssi_dbm, Timestamp t) {
  if (!config_ok_) return Status::kInvalidConfig;
  if (beacon_index >= kMaxBeacons) return Status::kUnknownBeacon;
  if (!is_finite(rssi_dbm)) return Status::kNonFiniteInput;
  if (rssi_dbm < config_.min_rssi_dbm || rssi_dbm > config_.max_rssi_dbm) {
    return Status::kInvalidArgument;
  }
  Channel& ch = channels_[beacon_index];
  if (ch.initialised && t < ch.value.last_heard) return Status::kTimeNotMonotonic;

  const bool restart = !ch.initialised || (t - ch.value.last_heard) > config_.stale_after;
  if (restart) {
    ch.value.rssi_dbm = rssi_dbm;
    ch.value.readings = 1;
    ch.initialised = true;
  } else {
    // Seed eq. 2: the new reading weighted by eta, the previous output by (1 - eta).
    ch.value.rssi_dbm = config_.eta * rssi_dbm + (Real(1) - config_.eta) * ch.value.rssi_dbm;
    if (ch.value.readings < 0xFFFFFFFFu) ++ch.value.readings;
  }
  ch.value.last_heard = t;
  return Status::kOk;
}

Status RssiSmoother::smoothed(std::size_t beacon_index, Timestamp now, SmoothedRssi* out) const {
  if (beacon_index >= kMaxBeacons) return Status::kUnknownBeacon;
  const Channel& ch = channels_[beacon_index];
  if (!ch.initialised) return Status::kNoData;
  if ((now - ch.value.last_heard) > config_.stale_after) return Status::kStale;
  *out = ch.value;
  return Status::kOk;
}

std::size_t RssiSmoother::fresh_count(Timestamp now) const {
  std::size_t count = 0;
  for (const Channel& ch : channels_) {
    if (ch.initialised && (now - ch.value.last_heard) <= config_.stale_after) ++count;
  }
  return count;
}

void RssiSmoother::reset() {
  for (Channel& ch : channels_) ch = Channel{};
}

}  // namespace indoorfuse::rssi
