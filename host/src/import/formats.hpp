// The importers, one per dataset format (private to the host library; reached through
// import_dataset() and the registry in registry.cpp), and the helpers they share.
//
// RSS-only formats: each recording's site holds the fixed radios (receivers in kolakowski and
// position-annotated, beacons in uji-ble and rss-table); the events are adverts, truth
// positions and 1 s scan ends. Recording comments carry what the protocols need beyond the
// event log:
//   part <name>            which part of the dataset (calibration, tests, static, track, ...)
//   tag_height_m <z>       height of the mobile radio, when the dataset documents it
//   static_position_m x y z   for a static recording
#pragma once

#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>
#include <vector>

#include "indoorfuse/host/import/importers.hpp"
#include "indoorfuse/host/io/imu_logs.hpp"

namespace indoorfuse::host::detail {

// --- shared helpers (common.cpp) ---

/// Files under `path` (or `path` itself) whose first line looks like the format; sorted.
/// InputError when there is no such path or no such file.
/// The first line of a file met in a folder scan (without a trailing '\r'); InputError when it
/// cannot be read at all (a broken link, a device, a read error).
std::string readable_first_line(const std::filesystem::directory_entry& entry);
/// Files under `path` whose first line passes `looks_right` (`path` itself when it is a file),
/// sorted; each other file is noted in SkippedFiles as "not one of the `what`".
std::vector<std::string> files_under(const std::string& path, const std::function<bool(const std::string&)>& looks_right,
                                     const std::string& what);
std::vector<std::string> find_files(const std::string& path, bool (*looks_right)(const std::string& first_line),
                                    const std::string& what);
/// The file name without folder and extension.
std::string stem(const std::string& path);
/// An empty recording of `file`: its name (the stem) and source.
inline ImportedRecording recording_from(const std::string& file) {
  ImportedRecording r;
  r.name = stem(file);
  r.source = file;
  return r;
}
LogEvent ev(double t, EventType type, double a = 0, double b = 0, double c = 0, double d = 0);
/// An IMU log as a recording (accel, gyro, truth steps; its counts in comments; the log kept).
ImportedRecording from_imu_log(const ImuLog& log);
/// The whole token is a finite number.
bool is_number(const std::string& token);

/// Scan ends at whole seconds (next_scan, next_scan + 1, ...) up to t, into `events`; a silence
/// longer than a minute gets one scan end at its start and one at its end, not one per second
/// (a timestamp of 1e12 s made a reader emit a scan end per second up to it).
void scan_ends_until(double t, double* next_scan, std::vector<LogEvent>* events);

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

// --- one detector per format: does a file's first line look like the format's key file? ---

bool looks_like_navigine_steps(const std::string& first_line);
bool looks_like_oxford_steps(const std::string& first_line);
bool looks_like_mpu6050(const std::string& first_line);
bool looks_like_xio(const std::string& first_line);
bool looks_like_ng(const std::string& first_line);
bool looks_like_ilc(const std::string& first_line);
bool looks_like_ipin(const std::string& first_line);
bool looks_like_kolakowski(const std::string& first_line);
bool looks_like_position_annotated(const std::string& first_line);
bool looks_like_uji_ble(const std::string& first_line);

// --- one reader per format ---

std::vector<ImportedRecording> import_navigine_steps(const std::string& path);  // imu_formats.cpp
std::vector<ImportedRecording> import_oxford_steps(const std::string& path);    // imu_formats.cpp
std::vector<ImportedRecording> import_mpu6050(const std::string& path);         // imu_formats.cpp
std::vector<ImportedRecording> import_xio(const std::string& path);             // xio.cpp
std::vector<ImportedRecording> import_ng(const std::string& path);              // ng.cpp
std::vector<ImportedRecording> import_navigine_ble(const std::string& path);    // navigine_ble.cpp
std::vector<ImportedRecording> import_ilc(const std::string& path);             // ilc.cpp
std::vector<ImportedRecording> import_ipin(const std::string& path);            // ipin.cpp

/// Kolakowski flat: anchors.csv (`id,x,y,z`) and every `*_df.csv` table (`ts` in ns, optional
/// `x`,`y`, `rssi_<anchor id>` columns) under the folder (kolakowski.cpp).
std::vector<ImportedRecording> import_kolakowski(const std::string& path);

/// Daniş et al.: the `*.dev` receiver list, every track (`trk`, 16 fields per line, truth in
/// each line) and every static set (`hst`, 4 fields, position in the file name
/// `<receiver>_<x>_<y>_<z>.mbd`; the receivers of one position are merged into one recording)
/// (position_annotated.cpp).
std::vector<ImportedRecording> import_position_annotated(const std::string& path);

/// UJI BLE database: per zone (`rss/<zone>_rss.csv` with `_crd`, `_ids` beside it and
/// `dep/<zone>.csv`), one recording per phone and campaign; fingerprint k is the burst of
/// adverts at t = k s, its truth at t = k s and a scan end at k + 0.5 s (uji_ble.cpp).
std::vector<ImportedRecording> import_uji_ble(const std::string& path);

/// A plain RSSI table (docs/event-log.md, "import rss-table"): every CSV whose header has `t_s`
/// or `point`, in the long form (`beacon_id`, `rssi_dbm`) or the wide form (one column per
/// beacon), optional truth `x_m`, `y_m`; a beacon list (`beacon_id,x_m,y_m[,z_m,...]`) in the
/// folder becomes the site. One recording per table (import_rss_table.cpp).
std::vector<ImportedRecording> import_rss_table(const std::string& path);

}  // namespace indoorfuse::host::detail
