// Static accelerometer calibration (seed report section 4.1, eq. 19-21).
//
// Model: a_cal = S (a_raw - b), with b the zero-g bias and S a scale matrix (diagonal in seed
// eq. 19; full symmetric for the ellipsoid fit). Inputs are the mean readings of still poses
// (see StillSegmenter); every fit seeks |a_cal| = g in every pose.
//  * fit_accel_six_pose(): the textbook six-orientation method. For each axis the poses with
//    the largest and smallest reading on that axis must be aligned with +g and -g:
//    b_i = (a_i+ + a_i-) / 2, s_i = 2 g / (a_i+ - a_i-).
//  * fit_accel_diagonal(): bias and per-axis scale (6 parameters) by damped Gauss-Newton on
//    the residuals |S (a_k - b)| - g; any 6 or more well-spread poses.
//  * fit_accel_ellipsoid(): the general ellipsoid (bias + symmetric 3x3 matrix, 9 parameters)
//    by linear least squares on the quadric x^T M x + 2 u^T x = 1, as Magneto does (Li &
//    Griffiths, "Least squares ellipsoid specific fitting", GMP 2004); needs 9 or more poses.
// Fits run in double internally. Applying a calibration is the separate, cheap apply().
#pragma once

#include "indoorfuse/base/real.hpp"
#include "indoorfuse/base/span.hpp"
#include "indoorfuse/base/status.hpp"
#include "indoorfuse/base/vec3.hpp"

namespace indoorfuse::imu {

constexpr Real kStandardGravityMps2 = Real(9.80665);

struct AccelCalibration {
  Vec3 bias_mps2{};
  Real matrix[3][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};  ///< S, row-major.

  /// S (raw - bias) (seed eq. 20).
  Vec3 apply(const Vec3& raw_mps2) const {
    const Vec3 d = raw_mps2 - bias_mps2;
    return {matrix[0][0] * d.x + matrix[0][1] * d.y + matrix[0][2] * d.z,
            matrix[1][0] * d.x + matrix[1][1] * d.y + matrix[1][2] * d.z,
            matrix[2][0] * d.x + matrix[2][1] * d.y + matrix[2][2] * d.z};
  }
};

/// kInsufficientData when some axis has no pose aligned (within ~25 deg) with +g and -g.
[[nodiscard]] Status fit_accel_six_pose(Span<const Vec3> pose_means_mps2, Real gravity_mps2,
                                        AccelCalibration* calibration);

/// kInsufficientData for fewer than 6 poses, kIllConditioned when the poses do not span the
/// sphere well enough, kNotConverged if the iteration does not settle.
[[nodiscard]] Status fit_accel_diagonal(Span<const Vec3> pose_means_mps2, Real gravity_mps2,
                                        AccelCalibration* calibration);

/// kInsufficientData for fewer than 9 poses or a fitted quadric that is not an ellipsoid,
/// kIllConditioned when the poses leave the quadric undetermined.
[[nodiscard]] Status fit_accel_ellipsoid(Span<const Vec3> pose_means_mps2, Real gravity_mps2,
                                         AccelCalibration* calibration);

/// |a| - g (seed eq. 21): the linear acceleration of a still sensor, 0 when calibrated.
inline Real linear_acceleration_mps2(const Vec3& accel_mps2, Real gravity_mps2) {
  return accel_mps2.norm() - gravity_mps2;
}

}  // namespace indoorfuse::imu
