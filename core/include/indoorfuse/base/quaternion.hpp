// Unit quaternions for orientation (seed report section 4.2, eq. 23-32).
//
// Hamilton convention, scalar first: q = w + x i + y j + z k with i^2 = j^2 = k^2 = ijk = -1.
// A quaternion named `a_q_b` rotates vectors from frame b into frame a:
//   v_a = a_q_b (x) (0, v_b) (x) conj(a_q_b)            (seed eq. 29-30)
// and composes as a_q_c = a_q_b (x) b_q_c. The seed's eq. 26 writes the rotation of a frame
// (negated axis), which is the conjugate of the vector rotation used here.
#pragma once

#include <cmath>

#include "indoorfuse/base/real.hpp"
#include "indoorfuse/base/vec3.hpp"

namespace indoorfuse {

struct Quaternion {
  Real w = 1;
  Real x = 0;
  Real y = 0;
  Real z = 0;

  static constexpr Quaternion identity() { return {1, 0, 0, 0}; }

  /// Rotation by angle_rad about a unit axis (right-hand rule).
  static Quaternion from_axis_angle(const Vec3& unit_axis, Real angle_rad) {
    const Real s = std::sin(angle_rad * Real(0.5));
    return {std::cos(angle_rad * Real(0.5)), unit_axis.x * s, unit_axis.y * s, unit_axis.z * s};
  }

  /// Rotation about +z (yaw) only.
  static Quaternion from_yaw(Real yaw_rad) { return from_axis_angle({0, 0, 1}, yaw_rad); }

  /// Hamilton product (seed eq. 25).
  constexpr Quaternion operator*(const Quaternion& b) const {
    return {w * b.w - x * b.x - y * b.y - z * b.z, w * b.x + x * b.w + y * b.z - z * b.y,
            w * b.y - x * b.z + y * b.w + z * b.x, w * b.z + x * b.y - y * b.x + z * b.w};
  }

  constexpr Quaternion conjugate() const { return {w, -x, -y, -z}; }  // seed eq. 24
  constexpr Real squared_norm() const { return w * w + x * x + y * y + z * z; }
  Real norm() const { return std::sqrt(squared_norm()); }
  bool finite() const { return is_finite(w) && is_finite(x) && is_finite(y) && is_finite(z); }

  /// Unit-norm copy; the identity for a zero quaternion.
  Quaternion normalized() const {
    const Real n = norm();
    if (!(n > Real(0))) return identity();
    const Real inv = Real(1) / n;
    return {w * inv, x * inv, y * inv, z * inv};
  }

  /// q (x) (0, v) (x) q*, expanded (seed eq. 29) without forming the pure quaternion.
  constexpr Vec3 rotate(const Vec3& v) const {
    // t = 2 (u x v), v' = v + w t + u x t, with u the vector part.
    const Vec3 u{x, y, z};
    const Vec3 t = u.cross(v) * Real(2);
    return v + t * w + u.cross(t);
  }

  /// Yaw of the rotation: the heading of the body x axis in the target frame, measured
  /// anticlockwise from +x (seed eq. 32), in (-pi, pi].
  Real yaw_rad() const {
    return std::atan2(Real(2) * (w * z + x * y), Real(1) - Real(2) * (y * y + z * z));
  }
};

/// Wraps an angle to [0, 2 pi), the range of the seed's heading (Algorithm 4 lines 21-25).
inline Real wrap_two_pi(Real angle_rad) {
  const Real two_pi = Real(2) * kPi;
  Real a = std::fmod(angle_rad, two_pi);
  if (a < Real(0)) a += two_pi;
  if (a >= two_pi) a -= two_pi;  // fmod of a value just below 0 can round up to 2 pi
  return a;
}

/// Wraps an angle to (-pi, pi].
inline Real wrap_pi(Real angle_rad) {
  Real a = wrap_two_pi(angle_rad);
  if (a > kPi) a -= Real(2) * kPi;
  return a;
}

}  // namespace indoorfuse
