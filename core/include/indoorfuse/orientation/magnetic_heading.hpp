// A heading aid from the magnetometer that is used only while the field looks undisturbed.
//
// The gyro (or a game rotation vector, which has no magnetometer in it) carries the heading
// between steps, and its yaw drifts without bound: a bias of 0.01 rad/s turns a straight walk
// by 34 degrees in a minute. The Earth's field does not drift, but indoors steel and wiring bend
// it, so the aid works on the field rotated into the estimated ENU frame (via the current
// orientation, so the device's own turns cancel out) and measures only one thing there: how far
// the frame's yaw has drifted since an anchor. If the estimated frame has turned by d about z
// relative to the true one, a fixed field appears turned by +d, so
//   d = wrap(theta(t) - theta_anchor),   theta = atan2(B_north, B_east) in the estimated frame,
// and the step heading is corrected to heading - d_hat. d_hat and its rate come from a critically
// damped second-order loop of time constant time_constant_s over the accepted samples (a gyro
// bias drifts the heading at a constant rate, which the loop follows without lag; disturbances
// are local and short), and the rate (at most max_drift_rate_rps) carries the drift on through
// refused samples.
//
// A sample is accepted when the field looks like the site's: its magnitude within
// field_tolerance (relative) and its dip within dip_tolerance_rad of the reference, and the drift
// it implies within innovation_gate_rad of d_hat (the gyro is good over seconds, so a sudden
// swing of the field's direction is a disturbance, not drift). The reference is the site's
// (field_ut, dip_rad) when field_ut > 0; otherwise it is learned: an exponential average of
// magnitude and dip over the first reference_s of samples, then over accepted samples only, and
// learned anew when nothing has been accepted for relearn_s (a reference learned next to a
// disturbance accepts nothing). The anchor is the circular mean of the field's direction, less
// the drift so far, over the first anchor_s of accepted samples (d = 0 at the first anchor, so
// the aid keeps the heading the walk started with: the configured initial heading, or the
// rotation vector's own; a later anchor keeps the drift already estimated). Needs a calibrated magnetometer (hard iron
// removed, as Android's calibrated field and the BNO085's are): a device-fixed offset turns with
// the device and fails the gates while the device turns.
#pragma once

#include <cstdint>

#include "indoorfuse/base/real.hpp"
#include "indoorfuse/base/status.hpp"
#include "indoorfuse/base/time.hpp"
#include "indoorfuse/base/vec3.hpp"

namespace indoorfuse::orientation {

struct MagneticHeadingConfig {
  bool enabled = true;
  Real time_constant_s = Real(120);
  Real field_tolerance = Real(0.15);      ///< |B| within this share of the reference.
  Real dip_tolerance_rad = Real(0.12);    ///< About 7 degrees.
  Real innovation_gate_rad = Real(0.35);  ///< 20 degrees from the current drift estimate.
  Real reference_s = Real(5);             ///< Learning the reference (when field_ut is 0).
  Real relearn_s = Real(60);              ///< Nothing accepted for this long: learn it anew.
  Real anchor_s = Real(1);
  Real max_drift_rate_rps = Real(0.02);   ///< The loop's drift rate is clamped to this.
  Real field_ut = 0;  ///< The site's field magnitude [uT]; 0: learned from the walk.
  Real dip_rad = 0;   ///< The site's dip (positive: the field points down), with field_ut.
  [[nodiscard]] Status validate() const;
};

class MagneticHeadingAid {
 public:
  explicit MagneticHeadingAid(const MagneticHeadingConfig& config = {});

  /// One magnetometer sample already rotated into the estimated ENU frame [uT].
  /// kNonFiniteInput, kTimeNotMonotonic refuse it (state untouched); kOk otherwise, whether or
  /// not it was accepted as undisturbed.
  [[nodiscard]] Status update(Timestamp t, const Vec3& field_enu_ut);

  /// The estimated yaw drift of the frame since the anchor (0 until anchored) [rad].
  Real drift_rad() const { return drift_rad_; }
  Real drift_rate_rps() const { return drift_rate_rps_; }
  bool anchored() const { return anchored_; }
  std::uint32_t accepted() const { return accepted_; }
  std::uint32_t refused() const { return refused_; }
  /// Times the learned reference was given up and learned anew.
  std::uint32_t relearned() const { return relearned_; }
  /// The reference the samples are compared with (learned or the site's).
  Real reference_field_ut() const { return ref_field_ut_; }
  Real reference_dip_rad() const { return ref_dip_rad_; }

 private:
  MagneticHeadingConfig config_;
  bool started_ = false;
  Timestamp first_t_;
  Timestamp last_t_;
  Timestamp last_accepted_t_;
  bool reference_ready_ = false;
  Real ref_field_ut_ = 0;
  Real ref_dip_rad_ = 0;
  // Anchoring: the sum of unit directions over the first anchor_s of accepted samples.
  bool anchoring_ = false;
  bool anchored_ = false;
  Timestamp anchor_start_;
  Real anchor_c_ = 0;
  Real anchor_s_ = 0;
  Real anchor_rad_ = 0;
  Real drift_rad_ = 0;
  Real drift_rate_rps_ = 0;
  std::uint32_t accepted_ = 0;
  std::uint32_t refused_ = 0;
  std::uint32_t relearned_ = 0;
};

}  // namespace indoorfuse::orientation
