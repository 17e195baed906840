// Helpers the RSS-only importers share (kolakowski.cpp, position_annotated.cpp, uji_ble.cpp).
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "formats.hpp"
#include "indoorfuse/host/io/csv.hpp"
#include "indoorfuse/host/io/input_error.hpp"

namespace indoorfuse::host::detail::rss {

namespace fs = std::filesystem;


inline bool blank(const std::string& l) { return l.find_first_not_of(" \t\r") == std::string::npos; }

inline std::string first_line(const fs::path& p) {
  std::ifstream in(p);
  std::string l;
  std::getline(in, l);
  if (!l.empty() && l.back() == '\r') l.pop_back();
  return l;
}

/// Regular files under `dir` (recursively) whose first line passes `test`, sorted; the others
/// are noted as skipped (unless another scan uses them), an unreadable one is an InputError.
inline std::vector<std::string> files_where(const std::string& dir, bool (*test)(const std::string&),
                                            const std::string& what) {
  std::error_code ec;
  if (fs::is_regular_file(dir, ec)) {
    if (test(first_line(dir))) return {dir};
    SkippedFiles::note(dir, "not one of the " + what + ": its first line does not match");
    return {};
  }
  return files_under(dir, test, what);
}

/// The dataset root to search for side files: the folder itself, or up to two levels above a
/// file (tables sit one folder below the root in the public layouts).
inline std::vector<std::string> roots_of(const std::string& path) {
  std::error_code ec;
  if (fs::is_directory(path, ec)) return {path};
  if (!fs::is_regular_file(path, ec)) throw InputError(path, 0, "no such file or directory");
  const fs::path parent = fs::path(path).parent_path();
  return {parent.empty() ? std::string(".") : parent.string(),
          parent.has_parent_path() ? parent.parent_path().string() : std::string()};
}

/// The side files of a dataset (anchor lists, map parameters) by content: for each test, the
/// files passing it under the first root (roots_of) where the first test finds any.
inline std::vector<std::vector<std::string>> side_files(
    const std::string& path, std::initializer_list<bool (*)(const std::string&)> tests) {
  std::vector<std::vector<std::string>> out(tests.size());
  for (const std::string& root : roots_of(path)) {
    if (root.empty()) continue;
    std::size_t k = 0;
    for (auto test : tests) out[k++] = files_where(root, test, "side tables");
    if (!out[0].empty()) break;
  }
  for (const auto& files : out) {
    for (const std::string& f : files) SkippedFiles::used(f);
  }
  return out;
}

/// Closes every 1 s window that holds an advert with a scan end at its end (gaps without
/// adverts get none), then sorts by time (stable, so same-time events keep their order).
inline void finish(ImportedRecording* r) {
  std::vector<double> ends;
  for (const LogEvent& e : r->events) {
    if (e.type == EventType::kAdvert) ends.push_back(std::floor(e.t_s) + 1.0);
  }
  std::sort(ends.begin(), ends.end());
  ends.erase(std::unique(ends.begin(), ends.end()), ends.end());
  for (double t : ends) r->events.push_back(make_event(t, EventType::kScanEnd));
  std::stable_sort(r->events.begin(), r->events.end(),
                   [](const LogEvent& a, const LogEvent& b) { return a.t_s < b.t_s; });
}

inline std::string fmt(double v) {
  std::ostringstream o;
  o.precision(15);
  o << v;
  return o.str();
}

// ---------------------------------------------------------------------------------------------
// Kolakowski flat

inline bool is_anchor_table(const std::string& l) { return l == "id,x,y,z"; }

inline bool is_rss_frame_table(const std::string& l) {
  const auto f = split_fields(l);
  const bool ts = std::find(f.begin(), f.end(), "ts") != f.end();
  const bool rssi = std::any_of(f.begin(), f.end(),
                                [](const std::string& s) { return s.rfind("rssi_", 0) == 0; });
  return ts && rssi;
}

inline bool is_layout_table(const std::string& l) { return l == "x,y"; }

}  // namespace indoorfuse::host::detail::rss
