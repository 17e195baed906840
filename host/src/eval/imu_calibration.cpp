#include "indoorfuse/host/eval/imu_calibration.hpp"

#include <cmath>
#include <stdexcept>

#include "indoorfuse/host/io/input_error.hpp"
#include "indoorfuse/host/eval/report.hpp"
#include "indoorfuse/imu/gyro_bias.hpp"

namespace indoorfuse::host {
namespace {

Vec3 signal_of(const ImuSample& s, bool gyro) { return gyro ? *s.gyro_rps : s.accel_mps2; }

/// Per-axis mean, std (n - 1) and RMSE about zero.
AxisStats axis_stats(const std::vector<Vec3>& values) {
  AxisStats st;
  const double n = static_cast<double>(values.size());
  if (values.empty()) return st;
  for (int a = 0; a < 3; ++a) {
    double sum = 0, sum_sq = 0;
    for (const Vec3& v : values) {
      sum += static_cast<double>(v[a]);
      sum_sq += static_cast<double>(v[a]) * static_cast<double>(v[a]);
    }
    st.mean[a] = sum / n;
    double c = 0;
    for (const Vec3& v : values) c += (static_cast<double>(v[a]) - st.mean[a]) * (static_cast<double>(v[a]) - st.mean[a]);
    st.std[a] = values.size() > 1 ? std::sqrt(c / (n - 1)) : 0;
    st.rmse[a] = std::sqrt(sum_sq / n);
  }
  return st;
}

}  // namespace

AccelFitMethod parse_accel_fit_method(const std::string& name) {
  if (name == "auto") return AccelFitMethod::kAuto;
  if (name == "six-pose") return AccelFitMethod::kSixPose;
  if (name == "diagonal") return AccelFitMethod::kDiagonal;
  if (name == "ellipsoid") return AccelFitMethod::kEllipsoid;
  throw std::invalid_argument("unknown fit method '" + name + "'");
}

const char* to_string(AccelFitMethod method) {
  switch (method) {
    case AccelFitMethod::kAuto: return "auto";
    case AccelFitMethod::kSixPose: return "six-pose";
    case AccelFitMethod::kDiagonal: return "diagonal";
    case AccelFitMethod::kEllipsoid: return "ellipsoid";
  }
  return "auto";
}

std::vector<imu::StillSegment> find_still_segments(const ImuLog& log, bool gyro,
                                                   const StillOptions& options) {
  if (gyro && !log.has_gyro) throw InputError(log.path, 0, "the log has no gyroscope columns");
  if (!gyro && !log.has_accel) throw InputError(log.path, 0, "the log has no accelerometer columns");
  const double rate = log.rate_hz();
  // Checked before any conversion: a NaN or negative window meant "the largest window".
  const auto within = [](double v, double lo, double hi) { return v > lo && v <= hi; };  // false for NaN
  if (!within(options.window_s, 0, 3600)) throw std::invalid_argument("--still-window-s must be in (0, 3600] s");
  if (!within(options.min_segment_s, 0, 86400)) throw std::invalid_argument("--still-min-s must be in (0, 86400] s");
  if (!within(options.std_threshold, 0, 1e6)) throw std::invalid_argument("--still-std must be in (0, 1e6]");
  if (!within(rate, 0, 1e6)) throw InputError(log.path, 0, "no sampling rate can be taken from the timestamps");
  imu::StillSegmenterConfig cfg;
  cfg.window_samples = static_cast<std::size_t>(std::lround(options.window_s * rate));
  if (cfg.window_samples > imu::kMaxStillWindow) cfg.window_samples = imu::kMaxStillWindow;
  cfg.min_segment_samples = static_cast<std::size_t>(std::lround(options.min_segment_s * rate));
  if (cfg.min_segment_samples < cfg.window_samples) cfg.min_segment_samples = cfg.window_samples;
  cfg.std_threshold = static_cast<Real>(options.std_threshold);
  if (cfg.validate() != Status::kOk) {
    throw InputError(log.path, 0, "still-period settings are invalid for this log's rate");
  }
  imu::StillSegmenter segmenter(cfg);
  std::vector<imu::StillSegment> out;
  for (const ImuSample& s : log.samples) {
    if (segmenter.update(signal_of(s, gyro), Timestamp::from_seconds(s.t_s)) != Status::kOk) {
      throw InputError(log.path, 0, "sample refused by the still-period detector");
    }
    if (segmenter.segment_ready()) out.push_back(segmenter.take_segment());
  }
  segmenter.flush();
  if (segmenter.segment_ready()) out.push_back(segmenter.take_segment());
  return out;
}

AccelCalibrationReport calibrate_accelerometer(const ImuLog& log, AccelFitMethod method,
                                               const StillOptions& options) {
  const auto segments = find_still_segments(log, false, options);
  std::vector<Vec3> poses;
  for (const auto& s : segments) poses.push_back(s.mean);
  AccelCalibrationReport report;
  report.poses = poses.size();
  const Span<const Vec3> span(poses.data(), poses.size());
  const Real g = imu::kStandardGravityMps2;
  AccelFitMethod chosen = method;
  if (method == AccelFitMethod::kAuto) {
    chosen = poses.size() >= 12 ? AccelFitMethod::kEllipsoid : AccelFitMethod::kDiagonal;
  }
  Status st = Status::kOk;
  switch (chosen) {
    case AccelFitMethod::kSixPose: st = imu::fit_accel_six_pose(span, g, &report.calibration); break;
    case AccelFitMethod::kDiagonal: st = imu::fit_accel_diagonal(span, g, &report.calibration); break;
    case AccelFitMethod::kEllipsoid:
    case AccelFitMethod::kAuto: st = imu::fit_accel_ellipsoid(span, g, &report.calibration); break;
  }
  if (st != Status::kOk && method == AccelFitMethod::kAuto && chosen == AccelFitMethod::kEllipsoid) {
    chosen = AccelFitMethod::kDiagonal;
    st = imu::fit_accel_diagonal(span, g, &report.calibration);
  }
  if (st != Status::kOk) {
    throw InputError(log.path, 0,
                     std::string("cannot fit the ") + to_string(chosen) + " calibration (" +
                         to_string(st) + ") from " + std::to_string(poses.size()) +
                         " still poses: six-pose needs each axis held along +g and -g, "
                         "diagonal 6 or more poses, ellipsoid 9 or more, well spread");
  }
  report.method = chosen;
  std::vector<Real> before, after;
  for (const auto& seg : segments) {
    for (std::uint64_t i = seg.first_index; i <= seg.last_index; ++i) {
      const Vec3& a = log.samples[i].accel_mps2;
      before.push_back(imu::linear_acceleration_mps2(a, g));
      after.push_back(imu::linear_acceleration_mps2(report.calibration.apply(a), g));
    }
  }
  report.before = summarize(before);
  report.after = summarize(after);
  return report;
}

GyroCalibrationReport calibrate_gyroscope(const ImuLog& log, const StillOptions& options) {
  const auto segments = find_still_segments(log, true, options);
  imu::GyroBiasEstimator estimator;
  for (const auto& s : segments) (void)estimator.add_segment(s);
  GyroCalibrationReport report;
  if (estimator.bias(&report.bias_rps) != Status::kOk) {
    throw InputError(log.path, 0, "no still period found in the gyroscope log");
  }
  report.segments = segments.size();
  report.samples = estimator.samples();
  std::vector<Vec3> raw, corrected;
  for (const auto& seg : segments) {
    for (std::uint64_t i = seg.first_index; i <= seg.last_index; ++i) {
      raw.push_back(*log.samples[i].gyro_rps);
      corrected.push_back(imu::apply_gyro_bias(*log.samples[i].gyro_rps, report.bias_rps));
    }
  }
  report.before = axis_stats(raw);
  report.after = axis_stats(corrected);
  return report;
}

}  // namespace indoorfuse::host
