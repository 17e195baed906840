#include "indoorfuse/host/io/imu_logs.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "indoorfuse/host/io/csv.hpp"
#include "indoorfuse/host/io/input_error.hpp"

namespace indoorfuse::host {

namespace {
/// Bounds of a step count in a log's ground truth: more is a corrupt value, not a walk.
constexpr double kMaxTrueSteps = 1e7;
constexpr double kMaxStepsPerRow = 10;
}  // namespace
namespace {

Vec3 vec(double x, double y, double z) {
  return {static_cast<Real>(x), static_cast<Real>(y), static_cast<Real>(z)};
}

void check_time_order(const ImuLog& log, double t, std::size_t line) {
  if (!log.samples.empty() && t < log.samples.back().t_s) {
    throw InputError(log.path, line, "time goes backwards");
  }
}

ImuLog read_csv_log(const std::string& path) {
  // Columns: t_s, then accelerometer and/or gyroscope and optionally the orientation; indices
  // into `present` follow this order.
  const CsvTable table = read_csv(path, {"t_s"},
                                  {"ax_mps2", "ay_mps2", "az_mps2", "qw", "qx", "qy", "qz",
                                   "gx_rps", "gy_rps", "gz_rps"});
  ImuLog log;
  log.path = path;
  auto group = [&](std::size_t first, std::size_t count, const char* what) {
    std::size_t n = 0;
    for (std::size_t i = first; i < first + count; ++i) n += table.present[i] ? 1u : 0u;
    if (n != 0 && n != count) throw InputError(path, 1, std::string("incomplete ") + what);
    return n == count;
  };
  log.has_accel = group(1, 3, "accelerometer columns (need ax_mps2,ay_mps2,az_mps2)");
  log.has_orientation = group(4, 4, "orientation columns (need qw,qx,qy,qz)");
  log.has_gyro = group(8, 3, "gyroscope columns (need gx_rps,gy_rps,gz_rps)");
  if (!log.has_accel && !log.has_gyro) {
    throw InputError(path, 1,
                     "expected header 't_s,ax_mps2,ay_mps2,az_mps2' and/or 't_s,gx_rps,gy_rps,gz_rps'");
  }
  static const char* kNames[] = {"t_s", "ax_mps2", "ay_mps2", "az_mps2", "qw", "qx",
                                 "qy",  "qz",      "gx_rps",  "gy_rps",  "gz_rps"};
  for (const CsvRow& row : table.rows) {
    double v[11] = {};
    for (std::size_t i = 0; i < 11; ++i) {
      if (table.present[i]) v[i] = parse_finite(row.fields[i], path, row.line, kNames[i]);
    }
    check_time_order(log, v[0], row.line);
    ImuSample s;
    s.t_s = v[0];
    s.accel_mps2 = vec(v[1], v[2], v[3]);
    if (log.has_orientation) {
      s.ref_q_body = Quaternion{static_cast<Real>(v[4]), static_cast<Real>(v[5]),
                                static_cast<Real>(v[6]), static_cast<Real>(v[7])};
    }
    if (log.has_gyro) s.gyro_rps = vec(v[8], v[9], v[10]);
    log.samples.push_back(s);
  }
  if (log.samples.empty()) throw InputError(path, 0, "no data rows after the header");
  return log;
}

std::vector<std::string> tokens(const std::string& line, char sep) {
  std::vector<std::string> out;
  std::string tok;
  std::istringstream in(line);
  while (std::getline(in, tok, sep)) {
    const auto b = tok.find_first_not_of(" \t\r");
    if (b == std::string::npos) {
      if (sep != ' ') out.emplace_back();
      continue;
    }
    const auto e = tok.find_last_not_of(" \t\r");
    out.push_back(tok.substr(b, e - b + 1));
  }
  return out;
}

ImuLog read_navigine_log(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path, 0, "cannot open file");
  ImuLog log;
  log.path = path;
  log.has_accel = true;
  std::string line;
  std::size_t line_no = 0;
  bool header = false;
  while (std::getline(in, line)) {
    ++line_no;
    const auto t = tokens(line, ' ');
    if (t.empty()) continue;
    if (!header) {
      if (t.size() != 2) {
        throw InputError(path, line_no, "expected 'TRUE_STEPS TRUE_STEP_LENGTH_M' on the first line");
      }
      const double steps = parse_finite(t[0], path, line_no, "TRUE_STEPS");
      // Checked before any conversion: 1e300 steps is no count (and no integer).
      if (!(steps >= 0 && steps <= kMaxTrueSteps) || steps != std::floor(steps)) {
        throw InputError(path, line_no, "TRUE_STEPS must be a whole number in [0, 10000000]");
      }
      log.true_steps = static_cast<int>(steps);
      log.nominal_step_length_m = parse_finite(t[1], path, line_no, "TRUE_STEP_LENGTH_M");
      header = true;
      continue;
    }
    if (t.size() != 4) {
      throw InputError(path, line_no,
                       "expected 'TIMESTAMP_MS AX AY AZ', found " + std::to_string(t.size()) +
                           " fields");
    }
    const double ms = parse_finite(t[0], path, line_no, "TIMESTAMP_MS");
    ImuSample s;
    s.t_s = ms * 1e-3;
    // Some logs repeat an earlier stretch of the recording after the end (the clock jumps back
    // to a time already covered): those samples are a replay and are skipped.
    if (!log.samples.empty() && s.t_s < log.samples.back().t_s) {
      ++log.skipped_samples;
      continue;
    }
    s.accel_mps2 = vec(parse_finite(t[1], path, line_no, "AX"), parse_finite(t[2], path, line_no, "AY"),
                       parse_finite(t[3], path, line_no, "AZ"));
    log.samples.push_back(s);
  }
  if (!header) throw InputError(path, line_no, "empty file: expected 'TRUE_STEPS TRUE_STEP_LENGTH_M'");
  if (log.samples.empty()) throw InputError(path, line_no, "no accelerometer lines");
  // The logger stamps samples in batches (runs of equal timestamps); spread the samples
  // uniformly over the recorded span so that per-sample times follow the mean rate.
  const std::size_t n = log.samples.size();
  if (n > 1) {
    const double t0 = log.samples.front().t_s;
    const double step = (log.samples.back().t_s - t0) / static_cast<double>(n - 1);
    for (std::size_t i = 0; i < n; ++i) log.samples[i].t_s = t0 + step * static_cast<double>(i);
  }
  return log;
}

/// The optimisation layout of the Oxford set: one folder per trial with an accelerometer table
/// `timestamp_ns,accuracy,ax,ay,az` and a foot-sensor table `timestamp_ns,left,right` (0/1
/// contacts; each 0 -> 1 edge of either foot is one true step), found by content.
ImuLog read_oxford_optimisation(const std::string& accel_path) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::path(accel_path).parent_path();
  std::string steps_path;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir.empty() ? fs::path(".") : dir, ec)) {
    if (!e.is_regular_file()) continue;
    std::ifstream f(e.path());
    std::string first;
    std::getline(f, first);
    const auto t = tokens(first, ',');
    if (t.size() == 3 && (t[1] == "0" || t[1] == "1") && (t[2] == "0" || t[2] == "1")) steps_path = e.path().string();
  }
  if (steps_path.empty()) {
    throw InputError(accel_path, 0, "Oxford optimisation trial: no foot-sensor table 'timestamp,left,right' beside it");
  }
  ImuLog log;
  log.path = accel_path;
  log.has_accel = true;
  log.layout = "optimisation";
  std::ifstream in(accel_path);
  if (!in) throw InputError(accel_path, 0, "cannot open file");
  std::string line;
  std::size_t line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    const auto t = tokens(line, ',');
    if (t.empty() || (t.size() == 1 && t[0].empty())) continue;
    if (t.size() != 5) {
      throw InputError(accel_path, line_no, "expected 5 fields 'timestamp,accuracy,ax,ay,az', found " + std::to_string(t.size()));
    }
    ImuSample s;
    s.t_s = parse_finite(t[0], accel_path, line_no, "timestamp") * 1e-9;
    check_time_order(log, s.t_s, line_no);
    s.accel_mps2 = vec(parse_finite(t[2], accel_path, line_no, "ax"), parse_finite(t[3], accel_path, line_no, "ay"),
                       parse_finite(t[4], accel_path, line_no, "az"));
    log.samples.push_back(s);
  }
  if (log.samples.empty()) throw InputError(accel_path, line_no, "empty file: no accelerometer rows");
  std::ifstream sin(steps_path);
  line_no = 0;
  int prev[2] = {-1, -1};
  while (std::getline(sin, line)) {
    ++line_no;
    const auto t = tokens(line, ',');
    if (t.empty() || (t.size() == 1 && t[0].empty())) continue;
    if (t.size() != 3) throw InputError(steps_path, line_no, "expected 3 fields 'timestamp,left,right'");
    const double ts = parse_finite(t[0], steps_path, line_no, "timestamp") * 1e-9;
    for (int k = 0; k < 2; ++k) {
      const double v = parse_finite(t[1 + static_cast<std::size_t>(k)], steps_path, line_no, k ? "right" : "left");
      if (v != 0 && v != 1) throw InputError(steps_path, line_no, "foot contacts must be 0 or 1");
      const int c = static_cast<int>(v);
      if (prev[k] == 0 && c == 1) log.true_step_times_s.push_back(ts);
      prev[k] = c;
    }
  }
  std::sort(log.true_step_times_s.begin(), log.true_step_times_s.end());
  log.true_steps = static_cast<int>(log.true_step_times_s.size());
  return log;
}

ImuLog read_oxford_log(const std::string& path) {
  {
    // The optimisation layout's accelerometer table has 5 fields.
    std::ifstream probe(path);
    std::string first;
    std::getline(probe, first);
    if (tokens(first, ',').size() == 5) return read_oxford_optimisation(path);
  }
  std::ifstream in(path);
  if (!in) throw InputError(path, 0, "cannot open file");
  ImuLog log;
  log.path = path;
  log.has_accel = true;
  log.layout = "validation";
  std::string line;
  std::size_t line_no = 0;
  double last_truth = -1;
  while (std::getline(in, line)) {
    ++line_no;
    const auto t = tokens(line, ',');
    if (t.empty() || (t.size() == 1 && t[0].empty())) continue;
    if (t.size() != 7) {
      throw InputError(path, line_no,
                       "expected 7 fields 'timestamp,acc_x,acc_y,acc_z,steps_algo,"
                       "steps_ground_truth,steps_hw', found " + std::to_string(t.size()));
    }
    ImuSample s;
    s.t_s = parse_finite(t[0], path, line_no, "timestamp") * 1e-9;
    check_time_order(log, s.t_s, line_no);
    s.accel_mps2 = vec(parse_finite(t[1], path, line_no, "acc_x"), parse_finite(t[2], path, line_no, "acc_y"),
                       parse_finite(t[3], path, line_no, "acc_z"));
    const double truth = parse_finite(t[5], path, line_no, "steps_ground_truth");
    // A cumulative count: whole, at most ten million, and at most kMaxStepsPerRow more than the
    // row before (one sample cannot hold a walk; 1e10 here made the reader allocate without end).
    if (!(truth >= 0 && truth <= kMaxTrueSteps) || truth != std::floor(truth)) {
      throw InputError(path, line_no, "steps_ground_truth must be a whole number in [0, 10000000]");
    }
    if (last_truth >= 0 && truth - last_truth > kMaxStepsPerRow) {
      throw InputError(path, line_no, "steps_ground_truth grows by " + std::to_string(static_cast<long long>(truth - last_truth)) +
                                          " in one row (at most " + std::to_string(static_cast<int>(kMaxStepsPerRow)) + ")");
    }
    if (last_truth >= 0 && truth > last_truth) {
      for (double k = last_truth; k < truth; k += 1) log.true_step_times_s.push_back(s.t_s);
    }
    last_truth = truth;
    log.samples.push_back(s);
  }
  if (log.samples.empty()) throw InputError(path, line_no, "empty file: no accelerometer rows");
  log.true_steps = static_cast<int>(last_truth);
  return log;
}

ImuLog read_mpu6050_log(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path, 0, "cannot open file");
  ImuLog log;
  log.path = path;
  log.has_gyro = true;
  log.has_accel = true;
  std::string line;
  std::size_t line_no = 0;
  double rate_hz = 0;
  bool header = false;
  constexpr double kCountsPerG = 16384.0;
  constexpr double kCountsPerDps = 131.0;
  constexpr double kG = 9.80665;
  constexpr double kDegToRad = 3.14159265358979323846 / 180.0;
  while (std::getline(in, line)) {
    ++line_no;
    const auto t = tokens(line, ',');
    if (t.empty() || (t.size() == 1 && t[0].empty())) continue;
    if (!header) {
      if (t[0] == "ax") {
        if (t.size() != 6) throw InputError(path, line_no, "expected header 'ax,ay,az,gx,gy,gz'");
        if (!(rate_hz > 0)) throw InputError(path, line_no, "missing 'Fs,<rate>' line before the header");
        header = true;
      } else if (t[0] == "Fs" && t.size() >= 2) {
        rate_hz = parse_finite(t[1], path, line_no, "Fs");
      }
      continue;
    }
    if (t.size() != 6) {
      throw InputError(path, line_no, "expected 6 fields 'ax,ay,az,gx,gy,gz', found " +
                                          std::to_string(t.size()));
    }
    double v[6];
    static const char* kNames[] = {"ax", "ay", "az", "gx", "gy", "gz"};
    for (int i = 0; i < 6; ++i) v[i] = parse_finite(t[static_cast<std::size_t>(i)], path, line_no, kNames[i]);
    ImuSample s;
    s.t_s = static_cast<double>(log.samples.size()) / rate_hz;
    s.accel_mps2 = vec(v[0] / kCountsPerG * kG, v[1] / kCountsPerG * kG, v[2] / kCountsPerG * kG);
    s.gyro_rps = vec(v[3] / kCountsPerDps * kDegToRad, v[4] / kCountsPerDps * kDegToRad,
                     v[5] / kCountsPerDps * kDegToRad);
    log.samples.push_back(s);
  }
  if (!header) throw InputError(path, line_no, "missing header 'ax,ay,az,gx,gy,gz'");
  if (log.samples.empty()) throw InputError(path, line_no, "no data rows after the header");
  return log;
}

}  // namespace

double ImuLog::rate_hz() const {
  if (samples.size() < 2 || !(samples.back().t_s > samples.front().t_s)) {
    throw InputError(path, 0, "cannot tell the sample rate: need two samples with distinct times");
  }
  return static_cast<double>(samples.size() - 1) / (samples.back().t_s - samples.front().t_s);
}

ImuLogFormat parse_imu_log_format(const std::string& name) {
  if (name == "csv") return ImuLogFormat::kCsv;
  if (name == "navigine") return ImuLogFormat::kNavigine;
  if (name == "oxford") return ImuLogFormat::kOxford;
  if (name == "mpu6050") return ImuLogFormat::kMpu6050;
  throw std::invalid_argument("unknown log format '" + name + "' (expected csv, navigine, oxford, mpu6050)");
}

ImuLog read_imu_log(const std::string& path, ImuLogFormat format) {
  switch (format) {
    case ImuLogFormat::kCsv: return read_csv_log(path);
    case ImuLogFormat::kNavigine: return read_navigine_log(path);
    case ImuLogFormat::kOxford: return read_oxford_log(path);
    case ImuLogFormat::kMpu6050: return read_mpu6050_log(path);
  }
  throw std::invalid_argument("unknown log format");
}

}  // namespace indoorfuse::host
