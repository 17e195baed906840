// The inertial chain on real logs nobody here recorded (../shared/data).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <dirent.h>
#include <string>
#include <vector>

#include "indoorfuse/host/eval/imu_calibration.hpp"
#include "indoorfuse/host/io/imu_logs.hpp"
#include "indoorfuse/host/eval/report.hpp"
#include "indoorfuse/host/eval/step_counting.hpp"
#include "test_support.hpp"

namespace indoorfuse::host {
namespace {

std::vector<std::string> files_in(const std::string& dir, const std::string& suffix) {
  std::vector<std::string> out;
  if (DIR* d = opendir(dir.c_str())) {
    while (dirent* e = readdir(d)) {
      const std::string name = e->d_name;
      if (name.size() > suffix.size() && name.compare(name.size() - suffix.size(), suffix.size(), suffix) == 0) {
        out.push_back(dir + "/" + name);
      }
    }
    closedir(d);
  }
  std::sort(out.begin(), out.end());
  return out;
}

TEST(NavigineLogs, SummedStepErrorAtMostFour) {
  const std::string dir = test::data_dir() + "/navigine-pedometer-logs";
  INDOORFUSE_REQUIRE_DATA(dir);
  const auto logs = files_in(dir, ".log");
  ASSERT_EQ(logs.size(), 7u);
  int summed = 0;
  for (const auto& path : logs) {
    const ImuLog log = read_imu_log(path, ImuLogFormat::kNavigine);
    const StepCountResult r = count_steps(log, default_step_count_options());
    const int error = static_cast<int>(r.steps.size()) - *log.true_steps;
    summed += std::abs(error);
    std::printf("%-60s true %4d detected %4zu error %+d\n", path.c_str(), *log.true_steps,
                r.steps.size(), error);
  }
  std::printf("summed absolute error: %d steps (Navigine's own pedometer: 2)\n", summed);
  EXPECT_LE(summed, 4);
}

TEST(OxfordLogs, StepCountAccuracy) {
  const std::string dir = test::data_dir() + "/oxford-step-counter/validation";
  INDOORFUSE_REQUIRE_DATA(dir);
  const auto logs = files_in(dir, ".csv");
  ASSERT_FALSE(logs.empty());
  double accuracy_sum = 0;
  for (const auto& path : logs) {
    const ImuLog log = read_imu_log(path, ImuLogFormat::kOxford);
    const StepCountResult r = count_steps(log, default_step_count_options());
    const double accuracy =
        100.0 * (1.0 - std::fabs(static_cast<double>(r.steps.size()) - *log.true_steps) / *log.true_steps);
    accuracy_sum += accuracy;
    std::printf("%-70s true %4d detected %4zu accuracy %.1f %%\n", path.c_str(), *log.true_steps,
                r.steps.size(), accuracy);
  }
  const double mean = accuracy_sum / static_cast<double>(logs.size());
  std::printf("mean accuracy %.2f %% (Salvi et al. 2018: about 95 %%)\n", mean);
  EXPECT_GE(mean, 95.0);
}

TEST(Mpu6050, CalibrationReducesRmseOnTheHeldOutStaticLog) {
  const std::string dir = test::data_dir() + "/mpu6050-imu-calibration";
  INDOORFUSE_REQUIRE_DATA(dir + "/example_data_calibration.csv");
  const ImuLog poses = read_imu_log(dir + "/example_data_calibration.csv", ImuLogFormat::kMpu6050);
  const AccelCalibrationReport report =
      calibrate_accelerometer(poses, AccelFitMethod::kAuto, StillOptions{});
  EXPECT_GE(report.poses, 6u);
  EXPECT_LT(report.after.rmse, report.before.rmse * 0.2);
  // Verified on the other file, which the fit never saw: the sensor lying still for 100 s.
  const ImuLog still = read_imu_log(dir + "/imu_static_test.csv", ImuLogFormat::kMpu6050);
  std::vector<Real> raw, calibrated;
  for (const ImuSample& s : still.samples) {
    raw.push_back(imu::linear_acceleration_mps2(s.accel_mps2, imu::kStandardGravityMps2));
    calibrated.push_back(imu::linear_acceleration_mps2(report.calibration.apply(s.accel_mps2),
                                                       imu::kStandardGravityMps2));
  }
  const ErrorStats before = summarize(raw), after = summarize(calibrated);
  std::printf("held-out |a|-g RMSE: raw %.4f, calibrated %.4f m/s^2 (%s fit, %zu poses)\n",
              static_cast<double>(before.rmse), static_cast<double>(after.rmse),
              to_string(report.method), report.poses);
  EXPECT_LT(after.rmse, before.rmse * 0.1);
  EXPECT_LT(after.rmse, 0.1);

  const GyroCalibrationReport gyro = calibrate_gyroscope(still, StillOptions{0.5, 1.0, 0.01});
  for (int a = 0; a < 3; ++a) {
    EXPECT_LT(std::fabs(gyro.after.mean[a]), 1e-4);
    EXPECT_LT(gyro.after.rmse[a], gyro.before.rmse[a]);
  }
}

}  // namespace
}  // namespace indoorfuse::host
