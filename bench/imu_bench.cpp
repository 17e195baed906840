// Per-sample cost of the inertial chain: calibration apply + rotation into ENU + gravity
// removal + Butterworth + step detector (and the |a| detector, and the Mahony AHRS).
#include <benchmark/benchmark.h>

#include <cmath>
#include <vector>

#include "indoorfuse/base/rng.hpp"
#include "indoorfuse/imu/accel_calibration.hpp"
#include "indoorfuse/orientation/enu_frame.hpp"
#include "indoorfuse/orientation/mahony_ahrs.hpp"
#include "indoorfuse/steps/step_detector.hpp"

namespace {

using namespace indoorfuse;

struct Samples {
  std::vector<Vec3> accel;
  std::vector<Vec3> gyro;
  std::vector<Quaternion> q;
};

Samples make_walk(int n) {
  Rng rng(3);
  Samples s;
  for (int k = 0; k < n; ++k) {
    const Real t = static_cast<Real>(k) / Real(125);
    const Quaternion q = Quaternion::from_yaw(Real(0.1) * t);
    s.q.push_back(q);
    s.accel.push_back(q.conjugate().rotate({0, 0, Real(9.80665) + Real(2.5) * std::sin(Real(11.5) * t)}) +
                      Vec3{rng.gaussian(0, Real(0.2)), rng.gaussian(0, Real(0.2)), rng.gaussian(0, Real(0.2))});
    s.gyro.push_back({rng.gaussian(0, Real(0.01)), rng.gaussian(0, Real(0.01)), Real(0.1)});
  }
  return s;
}

void BM_VerticalChainPerSample(benchmark::State& state) {
  const Samples s = make_walk(4096);
  imu::AccelCalibration cal;
  cal.bias_mps2 = {Real(0.02), Real(-0.01), Real(0.03)};
  orientation::EnuFrame frame;
  steps::StepDetectorConfig cfg;
  cfg.filter.rate_hz = 125;
  steps::VerticalStepDetector detector(cfg);
  std::int64_t k = 0;
  std::size_t i = 0;
  for (auto _ : state) {
    Vec3 linear;
    bool step = false;
    (void)frame.update_orientation(s.q[i]);
    (void)frame.linear_acceleration(cal.apply(s.accel[i]), &linear);
    (void)detector.update(linear.z, Timestamp::from_us(k * 8000), &step);
    benchmark::DoNotOptimize(step);
    ++k;
    i = (i + 1) & 4095;
  }
  state.SetItemsProcessed(state.iterations());
}

void BM_MagnitudeChainPerSample(benchmark::State& state) {
  const Samples s = make_walk(4096);
  steps::StepDetectorConfig cfg;
  cfg.filter.rate_hz = 125;
  cfg.detector.min_swing_mps2 = 2;
  steps::MagnitudeStepDetector detector(cfg);
  std::int64_t k = 0;
  std::size_t i = 0;
  for (auto _ : state) {
    bool step = false;
    (void)detector.update(s.accel[i], Timestamp::from_us(k * 8000), &step);
    benchmark::DoNotOptimize(step);
    ++k;
    i = (i + 1) & 4095;
  }
  state.SetItemsProcessed(state.iterations());
}

void BM_MahonyPerSample(benchmark::State& state) {
  const Samples s = make_walk(4096);
  orientation::MahonyAhrs ahrs;
  std::int64_t k = 0;
  std::size_t i = 0;
  for (auto _ : state) {
    (void)ahrs.update(s.gyro[i], s.accel[i], Timestamp::from_us(k * 10000));
    benchmark::DoNotOptimize(ahrs.ref_q_body());
    ++k;
    i = (i + 1) & 4095;
  }
  state.SetItemsProcessed(state.iterations());
}

BENCHMARK(BM_VerticalChainPerSample);
BENCHMARK(BM_MagnitudeChainPerSample);
BENCHMARK(BM_MahonyPerSample);

}  // namespace
