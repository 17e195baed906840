// Position Kalman filter of the seed report (section 5.2, eq. 37-45).
//
// State x = (x, y) in ENU metres, F = I, B = I. Each detected step is the control
// u = (L cos psi, L sin psi) (eq. 40-42); each valid trilateration fix is the measurement
// z with H = I (eq. 43-44). Prediction: x <- x + u, P <- P + Q. Update:
//   K = P (P + R)^-1,  x <- x + K (z - x),
//   P <- (I - K) P (I - K)^T + K R K^T         (Joseph form: stays symmetric positive definite
//                                              under round-off, unlike eq. 39's (I - K) P)
// The seed's best tuning (Table 10) is Q = 0.01 I, R = 200 I, started at the true start with
// P0 = 0.01 I (eq. 45).
#pragma once

#include "indoorfuse/base/matrix.hpp"
#include "indoorfuse/base/real.hpp"
#include "indoorfuse/base/status.hpp"

namespace indoorfuse::fusion {

struct KalmanConfig {
  Mat2 process_noise_m2 = Mat2::diagonal(Real(0.01), Real(0.01));   ///< Q per step.
  Mat2 measurement_noise_m2 = Mat2::diagonal(Real(200), Real(200)); ///< R per fix.
  Real initial_variance_m2 = Real(0.01);                             ///< nu_0 of eq. 45.
  /// Fixes whose normalised innovation squared exceeds this are refused (kRejectedByGate);
  /// infinite (the seed: no gate) by default.
  Real innovation_gate = kRealInfinity;

  [[nodiscard]] Status validate() const;
};

struct KalmanDiagnostics {
  Vec2 innovation_m;
  Real normalised_innovation_sq = 0;  ///< nu^T S^-1 nu.
  bool rejected = false;
};

class KalmanFilter {
 public:
  explicit KalmanFilter(const KalmanConfig& config = {});

  /// x0 = start, P0 = nu_0 I (eq. 45).
  void reset(Vec2 start_m);
  /// Step prediction (eq. 38) with u = displacement_m.
  [[nodiscard]] Status predict(Vec2 displacement_m);
  /// Prediction with a process noise of its own (a random walk over an elapsed time);
  /// kInvalidArgument for a q that is not symmetric positive semi-definite.
  [[nodiscard]] Status predict(Vec2 displacement_m, const Mat2& process_noise_m2);
  /// Fix update (eq. 39) with z = fix_m and R from the config.
  [[nodiscard]] Status update(Vec2 fix_m);
  /// Fix update with a per-fix measurement covariance.
  [[nodiscard]] Status update(Vec2 fix_m, const Mat2& measurement_noise_m2);

  Vec2 state_m() const { return x_; }
  /// Moves the state (the covariance stays): the estimate projection onto a constraint, such as
  /// walkable space.
  void set_state(Vec2 x_m) { x_ = x_m; }
  const Mat2& covariance_m2() const { return p_; }
  const KalmanDiagnostics& diagnostics() const { return diag_; }
  const KalmanConfig& config() const { return config_; }

 private:
  KalmanConfig config_;
  bool config_ok_;
  Vec2 x_;
  Mat2 p_;
  KalmanDiagnostics diag_;
};

}  // namespace indoorfuse::fusion
