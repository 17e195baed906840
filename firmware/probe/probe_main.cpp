// Cortex-M4F probe: exercises every core component so that the linker keeps all of them, and
// returns a value derived from their results so that nothing is optimised away. It is a link
// test, not a behaviour test (the behaviour is tested on the host in both precisions).
#include <cmath>

#include "indoorfuse/base/error_stats.hpp"
#include "indoorfuse/base/fixed_vector.hpp"
#include "indoorfuse/base/rng.hpp"
#include "indoorfuse/base/time.hpp"
#include "indoorfuse/ranging/path_loss.hpp"
#include "indoorfuse/ranging/path_loss_fit.hpp"
#include "indoorfuse/rssi/rssi_smoother.hpp"
#include "indoorfuse/trilateration/trilaterator.hpp"
#include "indoorfuse/imu/accel_calibration.hpp"
#include "indoorfuse/imu/gyro_bias.hpp"
#include "indoorfuse/imu/still_segmenter.hpp"
#include "indoorfuse/orientation/enu_frame.hpp"
#include "indoorfuse/orientation/mahony_ahrs.hpp"
#include "indoorfuse/pdr/dead_reckoner.hpp"
#include "indoorfuse/steps/step_detector.hpp"
#include "indoorfuse/steps/weinberg_calibration.hpp"

namespace {

using indoorfuse::Real;

indoorfuse::rssi::RssiSmoother g_smoother;
indoorfuse::ranging::RssiDistanceSample g_sweep[41];
Real g_scratch[64];
indoorfuse::imu::StillSegmenter g_segmenter;
indoorfuse::Vec3 g_poses[12];
indoorfuse::steps::WeinbergSample g_strides[16];
indoorfuse::steps::KappaCandidate g_kappa_scratch[16];
indoorfuse::pdr::StepRecord g_history[16];

/// The inertial chain on a synthetic walk: AHRS -> ENU -> filter -> steps -> PDR.
int run_inertial(indoorfuse::Rng& rng, indoorfuse::Real* out) {
  using namespace indoorfuse;
  orientation::MahonyAhrs ahrs;
  orientation::EnuFrame frame;
  steps::StepDetectorConfig cfg;
  cfg.filter.rate_hz = 100;
  steps::VerticalStepDetector vertical(cfg);
  steps::MagnitudeStepDetector magnitude(cfg);
  pdr::DeadReckoner walker({0, 0}, Span<pdr::StepRecord>(g_history, 16));
  imu::GyroBiasEstimator gyro_bias;
  std::size_t strides = 0;
  for (int k = 0; k < 1000; ++k) {
    const Timestamp t = Timestamp::from_us(k * 10000LL);
    const Real bounce = Real(2.5) * std::sin(Real(0.113) * static_cast<Real>(k));
    const Vec3 accel{rng.gaussian(0, Real(0.1)), rng.gaussian(0, Real(0.1)), Real(9.80665) + bounce};
    const Vec3 gyro{0, 0, Real(0.05)};
    if (ahrs.update(gyro, accel, t) != Status::kOk) return 20;
    if (frame.update_orientation(ahrs.ref_q_body()) != Status::kOk) return 21;
    Vec3 linear;
    if (frame.linear_acceleration(accel, &linear) != Status::kOk) return 22;
    bool step = false;
    if (vertical.update(linear.z, t, &step) != Status::kOk) return 23;
    if (step) {
      if (walker.add_step(t, vertical.last_step().length_m, frame.heading_rad()) != Status::kOk) return 24;
      if (strides < 16) {
        g_strides[strides++] = {Real(0.7), vertical.last_step().peak_mps2 - vertical.last_step().trough_mps2};
      }
    }
    if (magnitude.update(accel, t, &step) != Status::kOk) return 25;
    if (g_segmenter.update(gyro, t) != Status::kOk) return 26;
    if (g_segmenter.segment_ready()) (void)gyro_bias.add_segment(g_segmenter.take_segment());
  }
  Real kappa = 0;
  (void)steps::fit_weinberg_kappa(Span<const steps::WeinbergSample>(g_strides, strides),
                                  Span<steps::KappaCandidate>(g_kappa_scratch, 16), &kappa);
  for (int i = 0; i < 12; ++i) {
    const Real a = Real(0.5) * static_cast<Real>(i);
    g_poses[i] = Vec3{std::cos(a) * Real(9.8), std::sin(a) * Real(9.8) * Real(0.6), Real(9.8) * Real(0.8) * std::cos(Real(2) * a)};
  }
  imu::AccelCalibration cal;
  (void)imu::fit_accel_ellipsoid(Span<const Vec3>(g_poses, 12), imu::kStandardGravityMps2, &cal);
  (void)imu::fit_accel_diagonal(Span<const Vec3>(g_poses, 12), imu::kStandardGravityMps2, &cal);
  (void)imu::fit_accel_six_pose(Span<const Vec3>(g_poses, 12), imu::kStandardGravityMps2, &cal);
  *out = walker.position_m().x + kappa + cal.apply({1, 2, 3}).x;
  return 0;
}

}  // namespace

int main() {
  using namespace indoorfuse;
  Rng rng(7);
  ranging::PathLossModel model;
  const Vec2 anchors[3] = {{0, 0}, {Real(3.5), 0}, {Real(1.75), Real(4.6)}};
  const Vec2 truth{Real(1.2), Real(2.0)};

  trilateration::RangeObservation obs[3];
  for (int k = 0; k < 20; ++k) {
    const Timestamp t = Timestamp::from_us(k * 1000000LL);
    for (unsigned i = 0; i < 3; ++i) {
      const Real rssi = model.rssi_at_dbm((anchors[i] - truth).norm()) + rng.gaussian(0, 2);
      if (g_smoother.update(i, rssi, t) != Status::kOk) return 10;
    }
  }
  const Timestamp now = Timestamp::from_us(19000000LL);
  for (unsigned i = 0; i < 3; ++i) {
    rssi::SmoothedRssi s;
    if (g_smoother.smoothed(i, now, &s) != Status::kOk) return 11;
    const Real range = model.range_m(s.rssi_dbm);
    obs[i] = {anchors[i], range, model.range_variance_m2(range)};
  }
  trilateration::TrilaterationConfig config;
  config.gauss_newton = true;
  trilateration::TrilaterationResult fix;
  const Status st = trilaterate(config, Span<const trilateration::RangeObservation>(obs, 3), &fix);

  for (int i = 0; i < 41; ++i) {
    const Real d = Real(0.25) + Real(0.25) * static_cast<Real>(i);
    g_sweep[i] = {d, model.rssi_at_dbm(d) + rng.gaussian(0, 3)};
  }
  ranging::PathLossFit fit;
  if (ranging::fit_joint(Span<const ranging::RssiDistanceSample>(g_sweep, 41), &fit) !=
      Status::kOk) {
    return 12;
  }
  ranging::PathLossFit fit_gamma;
  if (ranging::fit_exponent(Span<const ranging::RssiDistanceSample>(g_sweep, 41), Real(-59),
                            &fit_gamma) != Status::kOk) {
    return 13;
  }
  if (ranging::compute_residuals(fit.model, Span<const ranging::RssiDistanceSample>(g_sweep, 41),
                                 Span<Real>(g_scratch, 41)) != Status::kOk) {
    return 14;
  }
  ErrorStats stats;
  if (summarize_in_place(Span<Real>(g_scratch, 41), &stats) != Status::kOk) return 15;

  trilateration::OmegaEstimator omega;
  Vec2 fixes[1] = {fix.position_m};
  Vec2 p75;
  if (trilateration::upper_quartiles(Span<const Vec2>(fixes, 1), Span<Real>(g_scratch, 1), &p75) ==
      Status::kOk) {
    (void)omega.add_experiment(p75);
  }
  Vec2 box;
  (void)omega.omega(&box);
  Real inertial = 0;
  const int inertial_status = run_inertial(rng, &inertial);
  if (inertial_status != 0) return inertial_status;
  volatile Real sink = inertial +
      fix.position_m.x + fit.model.exponent + stats.p75 + box.x + fit_gamma.model.exponent;
  (void)sink;
  return st == Status::kOk || st == Status::kNoIntersection ? 0 : 1;
}
