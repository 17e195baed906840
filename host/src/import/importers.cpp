#include "indoorfuse/host/import/importers.hpp"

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

#include "indoorfuse/host/io/csv.hpp"
#include "indoorfuse/host/io/imu_logs.hpp"
#include "indoorfuse/host/io/input_error.hpp"
#include "importers_rss.hpp"

namespace indoorfuse::host {
namespace {

namespace fs = std::filesystem;

/// Files under `path` (or `path` itself) whose content starts like the format expects.
std::vector<std::string> find_files(const std::string& path, bool (*looks_right)(const std::string& first_line),
                                    const std::string& what) {
  std::vector<std::string> out;
  std::error_code ec;
  if (fs::is_regular_file(path, ec)) return {path};
  if (!fs::is_directory(path, ec)) throw InputError(path, 0, "no such file or directory");
  for (const auto& entry : fs::recursive_directory_iterator(path, ec)) {
    if (!entry.is_regular_file()) continue;
    std::ifstream in(entry.path());
    std::string first;
    std::getline(in, first);
    if (looks_right(first)) out.push_back(entry.path().string());
  }
  std::sort(out.begin(), out.end());
  if (out.empty()) throw InputError(path, 0, "no " + what + " found under this folder");
  return out;
}

std::string stem(const std::string& path) { return fs::path(path).stem().string(); }

LogEvent ev(double t, EventType type, double a = 0, double b = 0, double c = 0, double d = 0) {
  return make_event(t, type, a, b, c, d);
}

ImportedRecording from_imu_log(const ImuLog& log) {
  ImportedRecording r;
  r.name = stem(log.path);
  r.source = log.path;
  const double t0 = log.samples.empty() ? 0 : log.samples.front().t_s;
  for (const ImuSample& s : log.samples) {
    const double t = s.t_s - t0;
    if (log.has_accel) {
      r.events.push_back(ev(t, EventType::kAccel, static_cast<double>(s.accel_mps2.x), static_cast<double>(s.accel_mps2.y),
                            static_cast<double>(s.accel_mps2.z)));
    }
    if (s.gyro_rps) {
      r.events.push_back(ev(t, EventType::kGyro, static_cast<double>(s.gyro_rps->x), static_cast<double>(s.gyro_rps->y),
                            static_cast<double>(s.gyro_rps->z)));
    }
  }
  for (double t : log.true_step_times_s) r.events.push_back(ev(t - t0, EventType::kTruthStep, 0));
  if (log.true_steps) r.comments.push_back("true_steps " + std::to_string(*log.true_steps));
  if (log.nominal_step_length_m) {
    std::ostringstream o;
    o << "nominal_step_length_m " << *log.nominal_step_length_m;
    r.comments.push_back(o.str());
  }
  if (log.skipped_samples) r.comments.push_back("skipped_replayed_samples " + std::to_string(log.skipped_samples));
  return r;
}

bool navigine_first_line(const std::string& l) {
  std::istringstream in(l);
  double steps = 0, len = 0;
  std::string rest;
  return static_cast<bool>(in >> steps >> len) && !(in >> rest) && steps >= 0 && len > 0 && len < 3;
}

/// Validation files (7 fields) and the optimisation layout's accelerometer tables (5 fields:
/// timestamp, accuracy, x, y, z).
bool oxford_first_line(const std::string& l) {
  const auto commas = std::count(l.begin(), l.end(), ',');
  return (commas == 6 || commas == 4) && !l.empty() && std::isdigit(static_cast<unsigned char>(l[0]));
}

bool mpu_first_line(const std::string& l) { return l.rfind("Fs,", 0) == 0; }

bool xio_first_line(const std::string& l) { return l.rfind("Time (s),Gyroscope X (deg/s)", 0) == 0; }

bool ng_first_line(const std::string& l) { return l.rfind("device,elapsed,rss", 0) == 0; }

std::vector<ImportedRecording> import_imu(const std::string& path, bool (*first)(const std::string&), ImuLogFormat f,
                                          const char* what) {
  std::vector<ImportedRecording> out;
  for (const std::string& file : find_files(path, first, what)) out.push_back(from_imu_log(read_imu_log(file, f)));
  return out;
}

std::vector<ImportedRecording> import_xio(const std::string& path) {
  std::vector<ImportedRecording> out;
  for (const std::string& file : find_files(path, xio_first_line, "x-io Fusion sensor logs")) {
    std::ifstream in(file);
    std::string line;
    std::getline(in, line);
    ImportedRecording r;
    r.name = stem(file);
    r.source = file;
    std::size_t line_no = 1;
    constexpr double kDegToRad = 3.14159265358979323846 / 180.0;
    constexpr double kG = 9.80665;
    double last_t = -1e300;
    while (std::getline(in, line)) {
      ++line_no;
      if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
      std::vector<std::string> f;
      std::string tok;
      std::istringstream ls(line);
      while (std::getline(ls, tok, ',')) f.push_back(tok);
      if (f.size() != 10) throw InputError(file, line_no, "expected 10 fields, found " + std::to_string(f.size()));
      double v[10];
      for (int i = 0; i < 10; ++i) v[i] = parse_finite(f[static_cast<std::size_t>(i)], file, line_no, "field " + std::to_string(i + 1));
      if (v[0] < last_t) throw InputError(file, line_no, "time goes backwards");
      last_t = v[0];
      r.events.push_back(ev(v[0], EventType::kGyro, v[1] * kDegToRad, v[2] * kDegToRad, v[3] * kDegToRad));
      r.events.push_back(ev(v[0], EventType::kAccel, v[4] * kG, v[5] * kG, v[6] * kG));
    }
    if (r.events.empty()) throw InputError(file, line_no, "no samples");
    out.push_back(std::move(r));
  }
  return out;
}

std::vector<ImportedRecording> import_ng(const std::string& path) {
  std::vector<ImportedRecording> out;
  for (const std::string& file : find_files(path, ng_first_line, "Ng et al. RSS-distance tables")) {
    const CsvTable t = read_csv(file, {"device", "rss", "dist"});
    ImportedRecording r;
    r.name = stem(file);
    r.source = file;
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

/// Calls fn(line_no, tokens) for each non-blank line of `file`, the tokens split at white space.
template <typename Fn>
void for_each_token_line(const std::string& file, Fn fn) {
  std::ifstream in(file);
  std::string l;
  std::size_t n = 0;
  while (std::getline(in, l)) {
    ++n;
    if (l.find_first_not_of(" \t\r") == std::string::npos) continue;
    std::istringstream tokens(l);
    fn(n, tokens);
  }
}

/// Navigine's position_estimation logs: a folder with one transmitters file and measurement
/// logs, each with (optionally) its benchmarks file in the same folder, all found by content;
/// one recording per measurement log.
/// The whole token is a finite number.
bool is_number(const std::string& token) {
  if (token.empty()) return false;
  char* end = nullptr;
  const double v = std::strtod(token.c_str(), &end);
  return end == token.c_str() + token.size() && std::isfinite(v);
}

std::vector<ImportedRecording> import_navigine_ble(const std::string& path) {
  std::error_code ec;
  if (!fs::is_directory(path, ec)) throw InputError(path, 0, "navigine-ble expects a folder with transmitters, measurements and benchmarks files");
  std::vector<std::string> tx_files, meas_files, bench_files;
  for (const auto& entry : fs::recursive_directory_iterator(path, ec)) {
    if (!entry.is_regular_file()) continue;
    std::ifstream in(entry.path());
    std::string l;
    while (std::getline(in, l) && l.find_first_not_of(" \t\r") == std::string::npos) {
    }
    std::istringstream ls(l);
    std::string a, b, c, d;
    ls >> a >> b >> c >> d;
    if (!a.empty() && a.front() == '(' && d == "BEACON") tx_files.push_back(entry.path().string());
    else if (!b.empty() && b.front() == '(' && d == "BEACON") meas_files.push_back(entry.path().string());
    else if (is_number(a) && is_number(b) && is_number(c)) bench_files.push_back(entry.path().string());
    // Anything else (a README, notes, images) is not part of the layout and is ignored.
  }
  if (tx_files.size() != 1 || meas_files.empty()) {
    throw InputError(path, 0, "expected one transmitters file ('(major,minor,UUID) x y BEACON') and measurement logs");
  }
  ImportedRecording base;
  for_each_token_line(tx_files[0], [&](std::size_t n, std::istringstream& ls) {
    std::string id, x, y, kind;
    if (!(ls >> id >> x >> y >> kind) || kind != "BEACON") {
      throw InputError(tx_files[0], n, "expected '(major,minor,UUID) x_m y_m BEACON'");
    }
    SiteBeacon b;
    b.id = id;
    b.x_m = parse_finite(x, tx_files[0], n, "x_m");
    b.y_m = parse_finite(y, tx_files[0], n, "y_m");
    if (base.site.find(id) != Site::npos) throw InputError(tx_files[0], n, "duplicate transmitter " + id);
    base.site.beacons.push_back(b);
  });
  std::vector<ImportedRecording> out;
  std::sort(meas_files.begin(), meas_files.end());
  for (const std::string& mf : meas_files) {
    ImportedRecording r = base;
    r.name = stem(mf);
    r.source = mf;
    double t0 = -1, last = -1e300, next_scan = 1.0;
    for_each_token_line(mf, [&](std::size_t n, std::istringstream& ls) {
      std::string ts, id, rssi, kind;
      if (!(ls >> ts >> id >> rssi >> kind) || kind != "BEACON") {
        throw InputError(mf, n, "expected 'ts_ms (major,minor,UUID) rssi_dbm BEACON'");
      }
      const double t_ms = parse_finite(ts, mf, n, "ts_ms");
      if (t0 < 0) t0 = t_ms;
      const double t = (t_ms - t0) / 1000.0;
      if (t < last) throw InputError(mf, n, "time goes backwards");
      last = t;
      if (r.site.find(id) == Site::npos) return;  // a transmitter not on the map
      for (; t >= next_scan; next_scan += 1.0) r.events.push_back(ev(next_scan, EventType::kScanEnd));
      r.events.push_back(make_advert(t, id, parse_finite(rssi, mf, n, "rssi_dbm")));
    });
    r.events.push_back(ev(next_scan, EventType::kScanEnd));
    // Ground truth: the benchmarks files beside this measurement log (one track per folder).
    const fs::path folder = fs::path(mf).parent_path();
    for (const std::string& bf : bench_files) {
      if (fs::path(bf).parent_path() != folder) continue;
      for_each_token_line(bf, [&](std::size_t n, std::istringstream& ls) {
        std::string x, y, t;
        if (!(ls >> x >> y >> t)) throw InputError(bf, n, "expected 'x_m y_m t_s orientation sublocation'");
        r.events.push_back(ev(parse_finite(t, bf, n, "t_s"), EventType::kTruthPos, parse_finite(x, bf, n, "x_m"),
                              parse_finite(y, bf, n, "y_m")));
      });
    }
    std::stable_sort(r.events.begin(), r.events.end(), [](const LogEvent& a, const LogEvent& b) { return a.t_s < b.t_s; });
    out.push_back(std::move(r));
  }
  return out;
}

bool ilc_first_line(const std::string& l) { return l.rfind("#\tstartTime:", 0) == 0; }

/// Microsoft Indoor Location Competition 2.0 path files: tab-separated `<ms> <TYPE> values`.
/// Accelerometer, gyroscope, rotation vector (w from the unit norm) and waypoints (truth) are
/// imported; Wi-Fi and iBeacon lines are not (the dataset gives no beacon positions).
std::vector<ImportedRecording> import_ilc(const std::string& path) {
  std::vector<ImportedRecording> out;
  for (const std::string& file : find_files(path, ilc_first_line, "ILC 2.0 path files")) {
    std::ifstream in(file);
    ImportedRecording r;
    r.name = stem(file);
    r.source = file;
    std::string line;
    std::size_t n = 0;
    double t0 = -1;
    while (std::getline(in, line)) {
      ++n;
      if (line.empty() || line[0] == '#') continue;
      std::vector<std::string> f;
      std::string tok;
      std::istringstream ls(line);
      while (std::getline(ls, tok, '\t')) f.push_back(tok);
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
    out.push_back(std::move(r));
  }
  return out;
}

bool ipin_first_line(const std::string& l) { return l.rfind("%", 0) == 0 || l.rfind("ACCE;", 0) == 0; }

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
    ImportedRecording r;
    r.name = stem(file);
    r.source = file;
    std::string line;
    std::size_t n = 0;
    std::set<int> floors;
    double next_scan = 1.0, last_t = 0;
    std::vector<LogEvent> adverts;
    while (std::getline(in, line)) {
      ++n;
      if (line.empty() || line[0] == '%' || line[0] == '\r') continue;
      std::vector<std::string> f;
      std::string tok;
      std::istringstream ls(line);
      while (std::getline(ls, tok, ';')) f.push_back(tok);
      const std::string& type = f[0];
      auto num = [&](std::size_t i, const char* what) {
        if (i >= f.size()) throw InputError(file, n, type + ": missing field " + what);
        return parse_finite(f[i], file, n, what);
      };
      if (type == "ACCE" || type == "GYRO") {
        r.events.push_back(ev(num(1, "AppTimestamp"), type == "ACCE" ? EventType::kAccel : EventType::kGyro,
                              num(3, "x"), num(4, "y"), num(5, "z")));
      } else if (type == "AHRS") {
        const double x = num(6, "q2"), y = num(7, "q3"), z = num(8, "q4");
        const double w2 = 1 - x * x - y * y - z * z;
        r.events.push_back(ev(num(1, "AppTimestamp"), EventType::kQuat, w2 > 0 ? std::sqrt(w2) : 0, x, y, z));
      } else if (type == "BLE4") {
        if (f.size() < 8) throw InputError(file, n, "BLE4: expected 'BLE4;AppTs;iBeacon;MAC;RSSI;Power;Major;Minor;UUID'");
        LogEvent a = ev(num(1, "AppTimestamp"), EventType::kAdvert, num(4, "RSSI"));
        a.beacon_id = "BLE" + std::to_string(static_cast<int>(num(7, "Minor")));
        adverts.push_back(a);
      } else if (type == "POSI") {
        const double lat = num(3, "latitude"), lon = num(4, "longitude");
        floors.insert(static_cast<int>(num(5, "floor")));
        r.events.push_back(ev(num(1, "AppTimestamp"), EventType::kTruthPos, east(lon), north(lat)));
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
    for (; next_scan <= last_t; next_scan += 1.0) r.events.push_back(ev(next_scan, EventType::kScanEnd));
    std::stable_sort(r.events.begin(), r.events.end(), [](const LogEvent& x, const LogEvent& y) { return x.t_s < y.t_s; });
    if (r.events.empty()) throw InputError(file, n, "no sensor lines");
    std::string floor_note = floors.empty() ? "floor unknown (no landmark): every beacon kept" : "floor";
    for (int f : floors) floor_note += " " + std::to_string(f);
    r.comments.push_back(floor_note);
    out.push_back(std::move(r));
  }
  return out;
}

}  // namespace

std::vector<std::string> importer_formats() {
  return {"navigine-steps", "oxford-steps", "mpu6050-calib", "xio-fusion", "ng-rss-distance", "navigine-ble", "ilc2020", "ipin2023", "kolakowski", "position-annotated", "uji-ble", "rss-table"};
}

std::vector<ImportedRecording> import_dataset(const std::string& format, const std::string& path) {
  if (format == "navigine-steps") return import_imu(path, navigine_first_line, ImuLogFormat::kNavigine, "Navigine pedometer logs");
  if (format == "oxford-steps") return import_imu(path, oxford_first_line, ImuLogFormat::kOxford, "Oxford Step Counter validation files");
  if (format == "mpu6050-calib") return import_imu(path, mpu_first_line, ImuLogFormat::kMpu6050, "MPU-6050 calibration logs");
  if (format == "xio-fusion") return import_xio(path);
  if (format == "ng-rss-distance") return import_ng(path);
  if (format == "navigine-ble") return import_navigine_ble(path);
  if (format == "ilc2020") return import_ilc(path);
  if (format == "ipin2023") return import_ipin(path);
  if (format == "kolakowski") return detail::import_kolakowski(path);
  if (format == "position-annotated") return detail::import_position_annotated(path);
  if (format == "uji-ble") return detail::import_uji_ble(path);
  if (format == "rss-table") return detail::import_rss_table(path);
  throw std::invalid_argument("unknown import format '" + format + "'");
}

void write_recording_log(const std::string& path, const ImportedRecording& rec) {
  std::ostringstream body;
  write_event_log(body, rec.events);
  std::string text = body.str();
  // Comments go right after the two header lines.
  std::string comments;
  comments += "# source " + rec.source + "\n";
  for (const std::string& c : rec.comments) comments += "# " + c + "\n";
  const auto second = text.find('\n', text.find('\n') + 1);
  text.insert(second + 1, comments);
  std::ofstream out(path);
  if (!out) throw InputError(path, 0, "cannot write file");
  out << text;
}

}  // namespace indoorfuse::host
