// Ng et al. BLE RSS-distance tables (one CSV per device).
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <stdexcept>

#include "formats.hpp"
#include "indoorfuse/host/io/csv.hpp"
#include "indoorfuse/host/io/imu_logs.hpp"
#include "indoorfuse/host/io/input_error.hpp"

namespace indoorfuse::host::detail {

namespace fs = std::filesystem;

namespace {

bool ng_first_line(const std::string& l) { return l.rfind("device,elapsed,rss", 0) == 0; }

}  // namespace

std::vector<ImportedRecording> import_ng(const std::string& path) {
  std::vector<ImportedRecording> out;
  for (const std::string& file : find_files(path, ng_first_line, "Ng et al. RSS-distance tables")) {
    const CsvTable t = read_csv(file, {"device", "rss", "dist"});
    ImportedRecording r = recording_from(file);
    r.csv.push_back("beacon_id,distance_m,rssi_dbm");
    for (const CsvRow& row : t.rows) {
      const double rss = parse_finite(row.fields[1], file, row.line, "rss");
      const double cm = parse_finite(row.fields[2], file, row.line, "dist");
      if (!(cm > 0)) throw InputError(file, row.line, "column 'dist': expected a distance > 0 (cm)");
      std::ostringstream o;
      o << row.fields[0] << ',' << cm / 100.0 << ',' << rss;
      r.csv.push_back(o.str());
    }
    if (t.rows.empty()) throw InputError(file, 0, "no data rows");
    out.push_back(std::move(r));
  }
  return out;
}

bool looks_like_ng(const std::string& first_line) { return ng_first_line(first_line); }

}  // namespace indoorfuse::host::detail
