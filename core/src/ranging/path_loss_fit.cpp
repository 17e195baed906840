#include "indoorfuse/ranging/path_loss_fit.hpp"

#include <cmath>

#include "indoorfuse/base/compensated_sum.hpp"

namespace indoorfuse::ranging {
namespace {

Status check_samples(Span<const RssiDistanceSample> samples) {
  if (samples.empty()) return Status::kInsufficientData;
  for (const RssiDistanceSample& s : samples) {
    if (!is_finite(s.distance_m) || !is_finite(s.rssi_dbm)) return Status::kNonFiniteInput;
    if (!(s.distance_m > Real(0))) return Status::kInvalidArgument;
  }
  return Status::kOk;
}

Real log_distance(Real distance_m) { return Real(10) * std::log10(distance_m); }

/// Residual sum of squares, mean and standard deviation of the residuals of a model.
void residual_summary(const PathLossModel& model, Span<const RssiDistanceSample> samples, Real* rss,
                      Real* stddev) {
  CompensatedSum sum;
  CompensatedSum sum_sq;
  for (const RssiDistanceSample& s : samples) {
    const Real e = s.rssi_dbm - model.rssi_at_dbm(s.distance_m);
    sum.add(e);
    sum_sq.add(e * e);
  }
  const auto n = static_cast<Real>(samples.size());
  const Real mean = sum.value() / n;
  *rss = sum_sq.value();
  const Real var = samples.size() > 1 ? (sum_sq.value() - n * mean * mean) / (n - Real(1)) : 0;
  *stddev = std::sqrt(var > Real(0) ? var : Real(0));
}

}  // namespace

Status fit_exponent(Span<const RssiDistanceSample> samples, Real rssi_at_1m_dbm, PathLossFit* fit) {
  if (!is_finite(rssi_at_1m_dbm)) return Status::kNonFiniteInput;
  const Status st = check_samples(samples);
  if (st != Status::kOk) return st;

  CompensatedSum sxx;
  CompensatedSum sxy;
  for (const RssiDistanceSample& s : samples) {
    const Real x = log_distance(s.distance_m);
    sxx.add(x * x);
    sxy.add(x * (rssi_at_1m_dbm - s.rssi_dbm));
  }
  if (!(sxx.value() > Real(0))) return Status::kInsufficientData;
  const Real gamma = sxy.value() / sxx.value();
  if (!(gamma > Real(0))) return Status::kInsufficientData;

  PathLossFit out;
  out.model.rssi_at_1m_dbm = rssi_at_1m_dbm;
  out.model.exponent = gamma;
  out.n = samples.size();
  Real rss = 0;
  residual_summary(out.model, samples, &rss, &out.model.shadowing_sigma_db);
  out.residual_rms_db = std::sqrt(rss / static_cast<Real>(out.n));
  if (out.n > 1) {
    out.exponent_stderr = std::sqrt(rss / static_cast<Real>(out.n - 1) / sxx.value());
  }
  *fit = out;
  return Status::kOk;
}

Status fit_joint(Span<const RssiDistanceSample> samples, PathLossFit* fit) {
  const Status st = check_samples(samples);
  if (st != Status::kOk) return st;
  if (samples.size() < 3) return Status::kInsufficientData;

  // Centred (two-pass) sums: the raw normal equations lose most of float's precision when the
  // x values cluster far from zero.
  CompensatedSum sum_x;
  CompensatedSum sum_r;
  for (const RssiDistanceSample& s : samples) {
    sum_x.add(log_distance(s.distance_m));
    sum_r.add(s.rssi_dbm);
  }
  const auto n = static_cast<Real>(samples.size());
  const Real mean_x = sum_x.value() / n;
  const Real mean_r = sum_r.value() / n;
  CompensatedSum sxx;
  CompensatedSum sxr;
  for (const RssiDistanceSample& s : samples) {
    const Real dx = log_distance(s.distance_m) - mean_x;
    sxx.add(dx * dx);
    sxr.add(dx * (s.rssi_dbm - mean_r));
  }
  // Distinct distances: the spread of x must be well above round-off.
  if (!(sxx.value() > n * Real(1e-6))) return Status::kInsufficientData;
  const Real slope = sxr.value() / sxx.value();
  const Real gamma = -slope;
  if (!(gamma > Real(0))) return Status::kInsufficientData;

  PathLossFit out;
  out.model.exponent = gamma;
  out.model.rssi_at_1m_dbm = mean_r - slope * mean_x;
  out.n = samples.size();
  Real rss = 0;
  residual_summary(out.model, samples, &rss, &out.model.shadowing_sigma_db);
  out.residual_rms_db = std::sqrt(rss / n);
  const Real s2 = rss / (n - Real(2));
  out.exponent_stderr = std::sqrt(s2 / sxx.value());
  out.rssi_at_1m_stderr_db = std::sqrt(s2 * (Real(1) / n + mean_x * mean_x / sxx.value()));
  *fit = out;
  return Status::kOk;
}

Status compute_residuals(const PathLossModel& model, Span<const RssiDistanceSample> samples,
                         Span<Real> residuals_db) {
  if (residuals_db.size() != samples.size()) return Status::kInvalidArgument;
  const Status st = check_samples(samples);
  if (st != Status::kOk) return st;
  for (std::size_t i = 0; i < samples.size(); ++i) {
    residuals_db[i] = samples[i].rssi_dbm - model.rssi_at_dbm(samples[i].distance_m);
  }
  return Status::kOk;
}

}  // namespace indoorfuse::ranging
