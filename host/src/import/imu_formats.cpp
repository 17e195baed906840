// The IMU-only formats: Navigine pedometer logs, Oxford Step Counter files, MPU-6050
// calibration logs (read by io/imu_logs.cpp; the recording keeps the ImuLog it came from).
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


std::vector<ImportedRecording> import_imu(const std::string& path, bool (*first)(const std::string&), ImuLogFormat f,
                                          const char* what) {
  std::vector<ImportedRecording> out;
  for (const std::string& file : find_files(path, first, what)) out.push_back(from_imu_log(read_imu_log(file, f)));
  return out;
}

}  // namespace

std::vector<ImportedRecording> import_navigine_steps(const std::string& path) {
  return import_imu(path, navigine_first_line, ImuLogFormat::kNavigine, "Navigine pedometer logs");
}
std::vector<ImportedRecording> import_oxford_steps(const std::string& path) {
  return import_imu(path, oxford_first_line, ImuLogFormat::kOxford, "Oxford Step Counter validation files");
}
std::vector<ImportedRecording> import_mpu6050(const std::string& path) {
  return import_imu(path, mpu_first_line, ImuLogFormat::kMpu6050, "MPU-6050 calibration logs");
}

bool looks_like_navigine_steps(const std::string& first_line) { return navigine_first_line(first_line); }
bool looks_like_oxford_steps(const std::string& first_line) { return oxford_first_line(first_line); }
bool looks_like_mpu6050(const std::string& first_line) { return mpu_first_line(first_line); }

}  // namespace indoorfuse::host::detail
