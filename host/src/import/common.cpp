// Helpers every importer uses: finding a format's files, names, events.
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <stdexcept>

#include "formats.hpp"
#include "indoorfuse/host/io/csv.hpp"
#include "indoorfuse/host/io/imu_logs.hpp"
#include "indoorfuse/host/io/input_error.hpp"

namespace indoorfuse::host {
namespace {
thread_local SkippedFiles* innermost = nullptr;
}  // namespace

SkippedFiles::SkippedFiles() : outer_(innermost) { innermost = this; }
SkippedFiles::~SkippedFiles() { innermost = outer_; }
void SkippedFiles::note(const std::string& path, const std::string& reason) {
  if (innermost) innermost->files_.push_back({path, reason});
}
void SkippedFiles::used(const std::string& path) {
  if (innermost) innermost->used_.insert(path);
}
std::vector<SkippedFile> SkippedFiles::files() const {
  std::vector<SkippedFile> out;
  std::set<std::string> listed;
  for (const SkippedFile& f : files_) {
    if (!used_.count(f.path) && listed.insert(f.path).second) out.push_back(f);
  }
  return out;
}
}  // namespace indoorfuse::host

namespace indoorfuse::host::detail {

namespace fs = std::filesystem;

std::string readable_first_line(const fs::directory_entry& entry) {
  std::error_code ec;
  if (!entry.is_regular_file(ec)) {
    throw InputError(entry.path().string(), 0,
                     fs::is_symlink(entry.symlink_status(ec)) ? "cannot read: a broken link" : "cannot read: not a regular file");
  }
  std::ifstream in(entry.path());
  if (!in) throw InputError(entry.path().string(), 0, "cannot open file");
  std::string first;
  std::getline(in, first);
  if (in.bad()) throw InputError(entry.path().string(), 1, "read error");
  if (!first.empty() && first.back() == '\r') first.pop_back();
  return first;
}

std::vector<std::string> files_under(const std::string& path, const std::function<bool(const std::string&)>& looks_right,
                                     const std::string& what) {
  std::vector<std::string> out;
  std::error_code ec;
  if (fs::is_regular_file(path, ec)) return {path};
  if (!fs::is_directory(path, ec)) throw InputError(path, 0, "no such file or directory");
  for (auto it = fs::recursive_directory_iterator(path, ec); !ec && it != fs::recursive_directory_iterator();
       it.increment(ec)) {
    if (it->is_directory(ec)) continue;
    const std::string file = it->path().string();
    if (looks_right(readable_first_line(*it))) {
      out.push_back(file);
    } else {
      SkippedFiles::note(file, "not one of the " + what + ": its first line does not match");
    }
  }
  if (ec) throw InputError(path, 0, "cannot list the folder: " + ec.message());
  std::sort(out.begin(), out.end());
  return out;
}

/// Files under `path` (or `path` itself) whose content starts like the format expects.
std::vector<std::string> find_files(const std::string& path, bool (*looks_right)(const std::string& first_line),
                                    const std::string& what) {
  const std::vector<std::string> out = files_under(path, looks_right, what);
  if (out.empty()) throw InputError(path, 0, "no " + what + " found under this folder");
  return out;
}

std::string stem(const std::string& path) { return fs::path(path).stem().string(); }

LogEvent ev(double t, EventType type, double a, double b, double c, double d) {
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
  r.imu = log;
  return r;
}

/// The whole token is a finite number.
void scan_ends_until(double t, double* next_scan, std::vector<LogEvent>* events) {
  constexpr double kLongSilence = 60;  // seconds
  if (t - *next_scan > kLongSilence) {
    events->push_back(ev(*next_scan, EventType::kScanEnd));  // closes the last heard window
    *next_scan = std::floor(t);                               // the window t falls in
  }
  for (; *next_scan <= t; *next_scan += 1.0) events->push_back(ev(*next_scan, EventType::kScanEnd));
}

bool is_number(const std::string& token) {
  if (token.empty()) return false;
  char* end = nullptr;
  const double v = std::strtod(token.c_str(), &end);
  return end == token.c_str() + token.size() && std::isfinite(v);
}

}  // namespace indoorfuse::host::detail
