// Helpers every importer uses: finding a format's files, names, events.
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
