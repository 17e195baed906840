// x-io Fusion sensor logs (gyroscope in deg/s, accelerometer in g).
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

bool xio_first_line(const std::string& l) { return l.rfind("Time (s),Gyroscope X (deg/s)", 0) == 0; }

}  // namespace

std::vector<ImportedRecording> import_xio(const std::string& path) {
  std::vector<ImportedRecording> out;
  for (const std::string& file : find_files(path, xio_first_line, "x-io Fusion sensor logs")) {
    std::ifstream in(file);
    std::string line;
    std::getline(in, line);
    ImportedRecording r = recording_from(file);
    std::size_t line_no = 1;
    constexpr double kDegToRad = 3.14159265358979323846 / 180.0;
    constexpr double kG = 9.80665;
    double last_t = -1e300;
    while (std::getline(in, line)) {
      ++line_no;
      if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
      const std::vector<std::string> f = split_plain(line, ',', 10);
      if (f.size() != 10) {
        throw InputError(file, line_no, "expected 10 fields, found " + (f.size() > 10 ? std::string("more") : std::to_string(f.size())));
      }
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

bool looks_like_xio(const std::string& first_line) { return xio_first_line(first_line); }

}  // namespace indoorfuse::host::detail
