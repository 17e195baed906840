// Microsoft Indoor Location Competition 2.0 path files.
#include "indoorfuse/host/import/floor_map.hpp"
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

bool ilc_first_line(const std::string& l) { return l.rfind("#\tstartTime:", 0) == 0; }

}  // namespace

/// Microsoft Indoor Location Competition 2.0 path files: tab-separated `<ms> <TYPE> values`.
/// Accelerometer, gyroscope, rotation vector (w from the unit norm) and waypoints (truth) are
/// imported; Wi-Fi and iBeacon lines are not (the dataset gives no beacon positions). The
/// floor's plan beside the path files (`geojson_map.json`, `floor_info.json`) becomes the
/// recording's site: walls and the floor's bounds.
std::vector<ImportedRecording> import_ilc(const std::string& path) {
  std::vector<ImportedRecording> out;
  for (const std::string& file : find_files(path, ilc_first_line, "ILC 2.0 path files")) {
    std::ifstream in(file);
    ImportedRecording r = recording_from(file);
    std::string line;
    std::size_t n = 0;
    double t0 = -1;
    while (std::getline(in, line)) {
      ++n;
      if (line.empty() || line[0] == '#') continue;
      const std::vector<std::string> f = split_plain(line, '\t', 64);
      if (f.size() < 2) throw InputError(file, n, "expected '<time ms> <TYPE> values'");
      const std::string& type = f[1];
      const bool waypoint = type == "TYPE_WAYPOINT", acc = type == "TYPE_ACCELEROMETER",
                 gyr = type == "TYPE_GYROSCOPE", rot = type == "TYPE_ROTATION_VECTOR";
      if (!waypoint && !acc && !gyr && !rot) continue;
      const std::size_t need = waypoint ? 4 : 5;
      if (f.size() < need) {
        throw InputError(file, n, type + ": expected " + std::to_string(need - 2) + " values, found " + std::to_string(f.size() - 2));
      }
      const double ms = parse_finite(f[0], file, n, "time");
      if (t0 < 0) t0 = ms;
      const double t = (ms - t0) / 1000.0;
      const double a = parse_finite(f[2], file, n, "value 1"), b = parse_finite(f[3], file, n, "value 2");
      if (waypoint) {
        r.events.push_back(ev(t, EventType::kTruthPos, a, b));
        continue;
      }
      const double c = parse_finite(f[4], file, n, "value 3");
      if (acc) r.events.push_back(ev(t, EventType::kAccel, a, b, c));
      if (gyr) r.events.push_back(ev(t, EventType::kGyro, a, b, c));
      if (rot) {
        const double w2 = 1 - a * a - b * b - c * c;
        r.events.push_back(ev(t, EventType::kQuat, w2 > 0 ? std::sqrt(w2) : 0, a, b, c));
      }
    }
    std::stable_sort(r.events.begin(), r.events.end(), [](const LogEvent& x, const LogEvent& y) { return x.t_s < y.t_s; });
    if (r.events.empty()) throw InputError(file, n, "no sensor or waypoint lines");
    // The floor's plan, when it is beside the path files: a site of walls (no beacon positions
    // are given) for map matching.
    std::string geojson, floor_info;
    if (find_ilc_floor_map(file, &geojson, &floor_info)) {
      const FloorMap plan = load_ilc_floor_map(geojson, floor_info);
      r.site.walls = plan.walls;
      r.site.bounds = plan.bounds;
      r.comments.push_back("floor_plan " + geojson + " (" + std::to_string(plan.walls.size()) + " walls)");
    }
    out.push_back(std::move(r));
  }
  return out;
}

bool looks_like_ilc(const std::string& first_line) { return ilc_first_line(first_line); }

}  // namespace indoorfuse::host::detail
