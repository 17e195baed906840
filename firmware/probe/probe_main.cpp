// Cortex-M4F probe: exercises every core component so that the linker keeps all of them, and
// returns a value derived from their results so that nothing is optimised away. It is a link
// test, not a behaviour test (the behaviour is tested on the host in both precisions).
#include "indoorfuse/base/error_stats.hpp"
#include "indoorfuse/base/fixed_vector.hpp"
#include "indoorfuse/base/rng.hpp"
#include "indoorfuse/base/time.hpp"
#include "indoorfuse/ranging/path_loss.hpp"
#include "indoorfuse/ranging/path_loss_fit.hpp"
#include "indoorfuse/rssi/rssi_smoother.hpp"
#include "indoorfuse/trilateration/trilaterator.hpp"

namespace {

using indoorfuse::Real;

indoorfuse::rssi::RssiSmoother g_smoother;
indoorfuse::ranging::RssiDistanceSample g_sweep[41];
Real g_scratch[64];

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
  volatile Real sink =
      fix.position_m.x + fit.model.exponent + stats.p75 + box.x + fit_gamma.model.exponent;
  (void)sink;
  return st == Status::kOk || st == Status::kNoIntersection ? 0 : 1;
}
