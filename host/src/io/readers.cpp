#include "indoorfuse/host/io/readers.hpp"

#include <map>

#include "indoorfuse/host/io/csv.hpp"
#include "indoorfuse/host/io/input_error.hpp"

namespace indoorfuse::host {

std::vector<ranging::RssiDistanceSample> read_pathloss_csv(const std::string& path) {
  const CsvTable table = read_csv(path, {"distance_m", "rssi_dbm"});
  std::vector<ranging::RssiDistanceSample> samples;
  for (const CsvRow& row : table.rows) {
    const double d = parse_finite(row.fields[0], path, row.line, "distance_m");
    const double r = parse_finite(row.fields[1], path, row.line, "rssi_dbm");
    if (!(d > 0)) throw InputError(path, row.line, "column 'distance_m': expected a distance > 0");
    samples.push_back({static_cast<Real>(d), static_cast<Real>(r)});
  }
  if (samples.empty()) throw InputError(path, 0, "no data rows after the header");
  return samples;
}

std::vector<RangeFix> read_ranges_csv(const std::string& path, const Site& site, ReadingKind kind) {
  const bool rssi = kind == ReadingKind::kRssi;
  const char* column = rssi ? "rssi_dbm" : "range_m";
  const CsvTable table = read_csv(path, {"t_s", "beacon_id", column}, {"range_sd_m"});
  std::map<double, RangeFix> fixes;
  for (const CsvRow& row : table.rows) {
    const double t = parse_finite(row.fields[0], path, row.line, "t_s");
    const std::string& id = row.fields[1];
    const double range = parse_finite(row.fields[2], path, row.line, column);
    const std::size_t index = site.find(id);
    if (index == Site::npos) {
      throw InputError(path, row.line, "unknown beacon id '" + id + "' (not in " + site.path + ")");
    }
    if (!rssi && range < 0) throw InputError(path, row.line, "column 'range_m': expected a range >= 0");
    double sd = 0;
    if (table.present[3] && !row.fields[3].empty()) {
      sd = parse_finite(row.fields[3], path, row.line, "range_sd_m");
      if (!(sd > 0)) throw InputError(path, row.line, "column 'range_sd_m': expected a standard deviation > 0");
    }
    RangeFix& fix = fixes[t];
    fix.t_s = t;
    for (const RangeReading& r : fix.readings) {
      if (r.beacon_index == index) {
        throw InputError(path, row.line,
                         "beacon '" + id + "' appears twice at t_s " + row.fields[0] +
                             " (first on line " + std::to_string(r.line) + ")");
      }
    }
    fix.readings.push_back({index, range, sd, row.line});
  }
  if (fixes.empty()) throw InputError(path, 0, "no data rows after the header");
  std::vector<RangeFix> out;
  out.reserve(fixes.size());
  for (auto& [t, fix] : fixes) out.push_back(std::move(fix));
  return out;
}

}  // namespace indoorfuse::host
