// Navigine position_estimation logs: transmitters, measurement logs, benchmarks.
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

/// Navigine's position_estimation logs: a folder with one transmitters file and measurement
/// logs, each with (optionally) its benchmarks file in the same folder, all found by content;
/// one recording per measurement log.
std::vector<ImportedRecording> import_navigine_ble(const std::string& path) {
  std::error_code ec;
  if (!fs::is_directory(path, ec)) throw InputError(path, 0, "navigine-ble expects a folder with transmitters, measurements and benchmarks files");
  std::vector<std::string> tx_files, meas_files, bench_files;
  for (const auto& entry : fs::recursive_directory_iterator(path, ec)) {
    if (entry.is_directory(ec)) continue;
    (void)readable_first_line(entry);  // an unreadable file is an error, not a file left out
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
    // Anything else (a README, notes, images) is not part of the layout: listed as skipped.
    else SkippedFiles::note(entry.path().string(), "not a transmitters, measurements or benchmarks file");
  }
  if (tx_files.size() != 1 || meas_files.empty()) {
    throw InputError(path, 0, "expected one transmitters file ('(major,minor,UUID) x y BEACON') and measurement logs");
  }
  SkippedFiles::used(tx_files[0]);
  for (const std::string& b : bench_files) SkippedFiles::used(b);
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
      scan_ends_until(t, &next_scan, &r.events);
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

}  // namespace indoorfuse::host::detail
