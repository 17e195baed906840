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
  if (!is_finite(rssi_dbm)) return Status::kNonFiniteInput;
  if (rssi_dbm < config_.min_rssi_dbm || rssi_dbm > config_.max_rssi_dbm) {
    return Status::kInvalidArgument;
  }
  const std::size_t found = find(beacon_index);
  Channel* slot = found < kMaxHeardBeacons ? &channels_[found] : nullptr;
  if (slot && t < slot->value.last_heard) return Status::kTimeNotMonotonic;
  if (!slot) {
    // A free slot, else the one heard longest ago.
    for (Channel& ch : channels_) {
      if (!ch.initialised) {
        slot = &ch;
        break;
      }
      if (!slot || ch.value.last_heard < slot->value.last_heard) slot = &ch;
    }
    if (slot->initialised && (t - slot->value.last_heard) <= config_.stale_after) ++evictions_;
    slot->initialised = false;
    slot->beacon_index = beacon_index;
  }
  Channel& ch = *slot;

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

std::size_t RssiSmoother::find(std::size_t beacon_index) const {
  for (std::size_t k = 0; k < kMaxHeardBeacons; ++k) {
    if (channels_[k].initialised && channels_[k].beacon_index == beacon_index) return k;
  }
  return kMaxHeardBeacons;
}

Status RssiSmoother::smoothed(std::size_t beacon_index, Timestamp now, SmoothedRssi* out) const {
  const std::size_t found = find(beacon_index);
  if (found == kMaxHeardBeacons) return Status::kNoData;
  const Channel* ch = &channels_[found];
  if ((now - ch->value.last_heard) > config_.stale_after) return Status::kStale;
  *out = ch->value;
  return Status::kOk;
}

std::size_t RssiSmoother::fresh(Timestamp now, HeardBeacon* out, std::size_t capacity) const {
  std::size_t n = 0;
  for (const Channel& ch : channels_) {
    if (!ch.initialised || (now - ch.value.last_heard) > config_.stale_after) continue;
    if (n == capacity) break;
    // Insertion in ascending beacon index (at most kMaxHeardBeacons entries).
    std::size_t k = n++;
    for (; k > 0 && out[k - 1].beacon_index > ch.beacon_index; --k) out[k] = out[k - 1];
    out[k] = {ch.beacon_index, ch.value};
  }
  return n;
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
  evictions_ = 0;
}

}  // namespace indoorfuse::rssi
