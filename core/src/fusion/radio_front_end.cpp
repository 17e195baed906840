#include "indoorfuse/fusion/radio_front_end.hpp"

#include "indoorfuse/ranging/slant_range.hpp"

namespace indoorfuse::fusion {

Status RadioFrontEndConfig::validate() const {
  if (rssi.validate() != Status::kOk) return Status::kInvalidConfig;
  if (!(default_sigma_db > 0) || !is_finite(default_sigma_db) || !(likelihood_sigma_scale > 0) ||
      !is_finite(likelihood_sigma_scale) || !is_finite(device_height_m)) {
    return Status::kInvalidConfig;
  }
  return Status::kOk;
}

RadioFrontEnd::RadioFrontEnd(const RadioFrontEndConfig& config, Span<const BeaconInfo> beacons)
    : config_(config), beacons_(beacons), smoother_(config.rssi) {}

Status RadioFrontEnd::on_advert(Timestamp t, std::size_t beacon_index, Real rssi_dbm) {
  if (beacon_index >= beacons_.size()) return Status::kUnknownBeacon;
  return smoother_.update(beacon_index, rssi_dbm, t);
}

void RadioFrontEnd::end_scan(Timestamp t, RadioScan* scan) { end_scan(t, scan, 0, FloorModel{}); }

void RadioFrontEnd::end_scan(Timestamp t, RadioScan* scan, std::int32_t walker_floor, const FloorModel& floors) {
  rssi::HeardBeacon working_set[kMaxHeardBeacons];
  const std::size_t n_heard = smoother_.fresh(t, working_set, kMaxHeardBeacons);
  scan->range_count = 0;
  scan->rssi_count = 0;
  for (std::size_t k = 0; k < n_heard; ++k) {
    const rssi::SmoothedRssi& s = working_set[k].value;
    const BeaconInfo& b = beacons_[working_set[k].beacon_index];
    ranging::PathLossModel model = b.model;
    if (!(model.shadowing_sigma_db > 0)) model.shadowing_sigma_db = config_.default_sigma_db;
    const Real dz = config_.use_heights ? b.height_m - config_.device_height_m : Real(0);
    // The range as the walker's floor sees the beacon: through the floors between.
    const std::int32_t df = b.floor - walker_floor;
    ranging::PathLossModel seen = model;
    seen.rssi_at_1m_dbm -= floors.loss(df < 0 ? -df : df);
    const Real slant = seen.range_m(s.rssi_dbm);
    const ranging::HorizontalRange h = ranging::horizontal_range(
        slant, seen.range_variance_m2(slant), dz + static_cast<Real>(df) * floors.storey_m);
    scan->ranges[scan->range_count++] = {b.position_m, h.range_m, h.range_var_m2};
    if (have_scan_ && !(s.last_heard > last_scan_t_)) continue;  // weighed at an earlier scan
    ranging::PathLossModel likelihood_model = model;
    const Real sigma = b.map_field >= 0 && b.map_sigma_db > 0 ? b.map_sigma_db : model.shadowing_sigma_db;
    likelihood_model.shadowing_sigma_db = sigma * config_.likelihood_sigma_scale;
    scan->rssi_beacon[scan->rssi_count] = working_set[k].beacon_index;
    scan->rssi_floor[scan->rssi_count] = static_cast<std::int8_t>(b.floor);
    scan->rssi_field[scan->rssi_count] = static_cast<std::int16_t>(b.map_field >= 0 ? b.map_field : -1);
    scan->rssi[scan->rssi_count++] = {b.position_m, s.rssi_dbm, likelihood_model, dz};
  }
  last_scan_t_ = t;
  have_scan_ = true;
}

}  // namespace indoorfuse::fusion
