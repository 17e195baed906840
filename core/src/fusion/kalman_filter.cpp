#include "indoorfuse/fusion/kalman_filter.hpp"

namespace indoorfuse::fusion {
namespace {

bool finite(const Mat2& m) { return is_finite(m.a) && is_finite(m.b) && is_finite(m.c) && is_finite(m.d); }

/// Symmetric positive definite (2x2: positive diagonal and determinant).
bool spd(const Mat2& m) {
  return m.a > 0 && m.d > 0 && m.determinant() > 0 && m.b == m.c;
}

}  // namespace

Status KalmanConfig::validate() const {
  if (!finite(process_noise_m2) || !finite(measurement_noise_m2)) return Status::kInvalidConfig;
  if (!(process_noise_m2.a >= 0) || !(process_noise_m2.d >= 0) ||
      process_noise_m2.b != process_noise_m2.c ||
      process_noise_m2.determinant() < 0) {
    return Status::kInvalidConfig;
  }
  if (!spd(measurement_noise_m2)) return Status::kInvalidConfig;
  if (!is_finite(initial_variance_m2) || !(initial_variance_m2 > 0)) return Status::kInvalidConfig;
  if (!(innovation_gate > 0)) return Status::kInvalidConfig;
  return Status::kOk;
}

KalmanFilter::KalmanFilter(const KalmanConfig& config)
    : config_(config), config_ok_(config.validate() == Status::kOk) {
  reset({});
}

void KalmanFilter::reset(Vec2 start_m) {
  x_ = start_m;
  p_ = Mat2::diagonal(config_.initial_variance_m2, config_.initial_variance_m2);
  diag_ = KalmanDiagnostics{};
}

Status KalmanFilter::predict(Vec2 u) {
  if (!config_ok_) return Status::kInvalidConfig;
  if (!is_finite(u.x) || !is_finite(u.y)) return Status::kNonFiniteInput;
  x_ += u;                                      // F = B = I (eq. 41)
  p_ = (p_ + config_.process_noise_m2).symmetrised();  // F P F^T + Q
  return Status::kOk;
}

Status KalmanFilter::predict(Vec2 u, const Mat2& q) {
  if (!config_ok_) return Status::kInvalidConfig;
  if (!is_finite(u.x) || !is_finite(u.y) || !finite(q)) return Status::kNonFiniteInput;
  if (!(q.a >= 0) || !(q.d >= 0) || q.b != q.c || q.determinant() < 0) return Status::kInvalidArgument;
  x_ += u;
  p_ = (p_ + q).symmetrised();
  return Status::kOk;
}

Status KalmanFilter::update(Vec2 z) { return update(z, config_.measurement_noise_m2); }

Status KalmanFilter::update(Vec2 z, const Mat2& r) {
  if (!config_ok_) return Status::kInvalidConfig;
  if (!is_finite(z.x) || !is_finite(z.y) || !finite(r)) return Status::kNonFiniteInput;
  if (!spd(r)) return Status::kInvalidArgument;
  const Mat2 s = (p_ + r).symmetrised();  // H P H^T + R, H = I
  if (!(spd_condition_number(s) < Real(1) / (kRealEpsilon * Real(16)))) {
    return Status::kIllConditioned;
  }
  const Mat2 s_inv = s.inverse();
  const Vec2 nu = z - x_;
  diag_.innovation_m = nu;
  diag_.normalised_innovation_sq = nu.dot(s_inv * nu);
  diag_.rejected = !(diag_.normalised_innovation_sq <= config_.innovation_gate);
  if (diag_.rejected) return Status::kRejectedByGate;
  const Mat2 k = p_ * s_inv;  // P H^T S^-1
  x_ += k * nu;
  const Mat2 i_k = Mat2::identity() - k;
  p_ = (i_k * p_ * i_k.transposed() + k * r * k.transposed()).symmetrised();
  return Status::kOk;
}

}  // namespace indoorfuse::fusion
