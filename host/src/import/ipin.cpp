// IPIN 2023 Track 3 logfiles with the BLE beacon locations.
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

bool ipin_first_line(const std::string& l) { return l.rfind("%", 0) == 0 || l.rfind("ACCE;", 0) == 0; }

}  // namespace

/// IPIN 2023 Track 3 logfiles (`TYPE;AppTs;...`, semicolon separated) with BLE_Locations.csv
/// (bleID,Lat,Lon,floor) found beside them. Beacons are named by the minor of their MAC
/// (BE:AC:20:23:00:0N -> BLEN); positions and landmarks (POSI lat/lon) are projected to a local
/// east/north frame, equirectangular about the beacons' centroid. The site holds the beacons
/// on the floors the trial's landmarks are on (every beacon when the log has no landmark, as a
/// blind scoring trial may not); scan windows end every second. The site's bounds are the
/// bounding box of the floor maps' reference points (`pointID,Lat,Lon`, the package's
/// references.csv) when that file is beside the locations file.
std::vector<ImportedRecording> import_ipin(const std::string& path) {
  std::error_code ec;
  fs::path root = fs::is_directory(path, ec) ? fs::path(path) : fs::path(path).parent_path();
  root = fs::absolute(root.empty() ? fs::path(".") : root, ec);  // so that its parents are known
  // The locations file: in the input folder, else in one of the two folders above it (the
  // public package keeps it two levels above its logfiles), found by its header. Each folder is
  // searched to a bounded number of entries, and never a filesystem root.
  constexpr int kLevelsUp = 2;
  constexpr int kMaxEntries = 20000;
  std::string locations;
  fs::path dir = root;
  for (int level = 0; level <= kLevelsUp && locations.empty(); ++level, dir = dir.parent_path()) {
    if (dir.empty() || (level > 0 && dir == dir.parent_path())) break;
    int entries = 0;
    for (auto it = fs::recursive_directory_iterator(dir, fs::directory_options::skip_permission_denied, ec);
         it != fs::recursive_directory_iterator() && ++entries <= kMaxEntries; it.increment(ec)) {
      if (ec) break;
      if (!it->is_regular_file(ec)) continue;
      std::ifstream in(it->path());
      std::string first;
      std::getline(in, first);
      if (first.rfind("bleID,Lat,Lon,floor", 0) == 0) {
        locations = it->path().string();
        break;
      }
    }
  }
  if (locations.empty()) {
    throw InputError(path, 0,
                     "no BLE locations file ('bleID,Lat,Lon,floor') in this folder or the two above it; "
                     "point --input at a folder that holds both the logfiles and BLE_Locations.csv");
  }
  struct Ble {
    std::string id;
    double lat, lon;
    int floor;
  };
  std::vector<Ble> bles;
  {
    const CsvTable t = read_csv(locations, {"bleID", "Lat", "Lon", "floor"});
    for (const CsvRow& row : t.rows) {
      std::string id = row.fields[0];
      id.erase(std::remove(id.begin(), id.end(), '"'), id.end());
      bles.push_back({id, parse_finite(row.fields[1], locations, row.line, "Lat"),
                      parse_finite(row.fields[2], locations, row.line, "Lon"),
                      static_cast<int>(parse_finite(row.fields[3], locations, row.line, "floor"))});
    }
  }
  if (bles.empty()) throw InputError(locations, 0, "no beacons");
  SkippedFiles::used(locations);
  double lat0 = 0, lon0 = 0;
  for (const Ble& b : bles) {
    lat0 += b.lat / static_cast<double>(bles.size());
    lon0 += b.lon / static_cast<double>(bles.size());
  }
  constexpr double kEarthRadiusM = 6371008.8;
  constexpr double kDeg = 3.14159265358979323846 / 180.0;
  auto east = [&](double lon) { return (lon - lon0) * kDeg * kEarthRadiusM * std::cos(lat0 * kDeg); };
  auto north = [&](double lat) { return (lat - lat0) * kDeg * kEarthRadiusM; };
  // The building's extent: the floor maps' surveyed reference points (pointID,Lat,Lon), when
  // their file sits beside the locations file. Their bounding box becomes the site's bounds.
  std::optional<SiteBounds> bounds;
  for (const auto& entry : fs::directory_iterator(fs::path(locations).parent_path(), ec)) {
    if (!entry.is_regular_file(ec)) continue;
    std::ifstream in(entry.path());
    std::string first;
    std::getline(in, first);
    if (first.rfind("pointID,Lat,Lon", 0) != 0) continue;
    const std::string refs = entry.path().string();
    const CsvTable t = read_csv(refs, {"pointID", "Lat", "Lon"});
    SkippedFiles::used(refs);
    for (const CsvRow& row : t.rows) {
      const double x = east(parse_finite(row.fields[2], refs, row.line, "Lon"));
      const double y = north(parse_finite(row.fields[1], refs, row.line, "Lat"));
      if (!bounds) bounds = SiteBounds{x, y, x, y};
      bounds->min_x_m = std::min(bounds->min_x_m, x);
      bounds->min_y_m = std::min(bounds->min_y_m, y);
      bounds->max_x_m = std::max(bounds->max_x_m, x);
      bounds->max_y_m = std::max(bounds->max_y_m, y);
    }
    if (bounds && !(bounds->min_x_m < bounds->max_x_m && bounds->min_y_m < bounds->max_y_m)) {
      throw InputError(refs, 0, "the floor-map reference points span no area");
    }
    break;
  }

  std::vector<ImportedRecording> out;
  for (const std::string& file : find_files(path, ipin_first_line, "IPIN 2023 logfiles")) {
    if (file == locations) continue;
    std::ifstream in(file);
    ImportedRecording r = recording_from(file);
    std::string line;
    std::size_t n = 0;
    std::set<int> floors;
    double next_scan = 1.0, last_t = 0;
    std::vector<LogEvent> adverts;
    while (std::getline(in, line)) {
      ++n;
      if (line.empty() || line[0] == '%' || line[0] == '\r') continue;
      const std::vector<std::string> f = split_plain(line, ';', 64);
      const std::string& type = f[0];
      auto num = [&](std::size_t i, const char* what) {
        if (i >= f.size()) throw InputError(file, n, type + ": missing field " + what);
        return parse_finite(f[i], file, n, what);
      };
      if (type == "ACCE" || type == "GYRO" || type == "MAGN") {
        const EventType et = type == "ACCE" ? EventType::kAccel : type == "GYRO" ? EventType::kGyro : EventType::kMagnetometer;
        r.events.push_back(ev(num(1, "AppTimestamp"), et, num(3, "x"), num(4, "y"), num(5, "z")));
      } else if (type == "AHRS") {
        const double x = num(6, "q2"), y = num(7, "q3"), z = num(8, "q4");
        const double w2 = 1 - x * x - y * y - z * z;
        r.events.push_back(ev(num(1, "AppTimestamp"), EventType::kQuat, w2 > 0 ? std::sqrt(w2) : 0, x, y, z));
      } else if (type == "BLE4") {
        if (f.size() < 8) throw InputError(file, n, "BLE4: expected 'BLE4;AppTs;iBeacon;MAC;RSSI;Power;Major;Minor;UUID'");
        LogEvent a = ev(num(1, "AppTimestamp"), EventType::kAdvert, num(4, "RSSI"));
        a.beacon_id = "BLE" + std::to_string(static_cast<int>(num(7, "Minor")));
        adverts.push_back(a);
      } else if (type == "PRES") {
        r.events.push_back(ev(num(1, "AppTimestamp"), EventType::kPressure, num(3, "pressure")));
      } else if (type == "POSI") {
        const double lat = num(3, "latitude"), lon = num(4, "longitude");
        const double floor = num(5, "floor");
        floors.insert(static_cast<int>(floor));
        r.events.push_back(ev(num(1, "AppTimestamp"), EventType::kTruthPos, east(lon), north(lat)));
        r.events.push_back(ev(num(1, "AppTimestamp"), EventType::kTruthFloor, floor));
      } else {
        continue;
      }
      last_t = std::max(last_t, r.events.empty() ? 0.0 : r.events.back().t_s);
    }
    r.site.bounds = bounds;
    for (const Ble& b : bles) {
      if (!floors.empty() && floors.count(b.floor) == 0) continue;
      SiteBeacon sb;
      sb.id = b.id;
      sb.x_m = east(b.lon);
      sb.y_m = north(b.lat);
      r.site.beacons.push_back(sb);
    }
    for (const LogEvent& a : adverts) {
      if (r.site.find(a.beacon_id) != Site::npos) r.events.push_back(a);
    }
    std::stable_sort(r.events.begin(), r.events.end(), [](const LogEvent& x, const LogEvent& y) { return x.t_s < y.t_s; });
    // Scan ends every second through the recording, one per long silence (not one per second).
    std::vector<LogEvent> scan_ends;
    for (const LogEvent& e : r.events) scan_ends_until(e.t_s, &next_scan, &scan_ends);
    scan_ends_until(last_t, &next_scan, &scan_ends);
    r.events.insert(r.events.end(), scan_ends.begin(), scan_ends.end());
    std::stable_sort(r.events.begin(), r.events.end(), [](const LogEvent& x, const LogEvent& y) { return x.t_s < y.t_s; });
    if (r.events.empty()) throw InputError(file, n, "no sensor lines");
    std::string floor_note = floors.empty() ? "floor unknown (no landmark): every beacon kept" : "floor";
    for (int f : floors) floor_note += " " + std::to_string(f);
    r.comments.push_back(floor_note);
    out.push_back(std::move(r));
  }
  return out;
}

bool looks_like_ipin(const std::string& first_line) { return ipin_first_line(first_line); }

}  // namespace indoorfuse::host::detail
