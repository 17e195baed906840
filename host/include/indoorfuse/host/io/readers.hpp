// Readers for the tools' CSV inputs. All throw InputError with file:line and what was expected.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "indoorfuse/host/io/site.hpp"
#include "indoorfuse/ranging/path_loss_fit.hpp"

namespace indoorfuse::host {

/// `distance_m,rssi_dbm` rows (distance > 0, both finite); at least one row.
std::vector<ranging::RssiDistanceSample> read_pathloss_csv(const std::string& path);

struct RangeReading {
  std::size_t beacon_index = 0;  ///< Index into Site::beacons.
  double range_m = 0;             ///< The range, or with ReadingKind::kRssi the RSSI in dBm.
  double range_sd_m = 0;  ///< From the optional `range_sd_m` column; 0 when not given.
  std::size_t line = 0;
};

struct RangeFix {
  double t_s = 0;
  std::vector<RangeReading> readings;
};

enum class ReadingKind { kRange, kRssi };

/// `t_s,beacon_id,range_m[,range_sd_m]` rows (kRssi: `t_s,beacon_id,rssi_dbm`) grouped into one
/// fix per distinct t_s, in ascending time. Rejects unknown beacon ids, a beacon listed twice in
/// one fix, negative ranges, non-finite values and an empty file.
std::vector<RangeFix> read_ranges_csv(const std::string& path, const Site& site,
                                      ReadingKind kind = ReadingKind::kRange);

}  // namespace indoorfuse::host
