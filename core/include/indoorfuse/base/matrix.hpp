// Small fixed-size linear algebra for the 2-D engine: Vec2 and the symmetric-friendly Mat2.
//
// The estimation problems of the core are two-dimensional (x, y in the ENU frame), so a full
// matrix library is not needed; the closed forms below are exact and allocation-free.
#pragma once

#include <cmath>

#include "indoorfuse/base/real.hpp"

namespace indoorfuse {

struct Vec2 {
  Real x = 0;
  Real y = 0;

  constexpr Vec2 operator+(Vec2 o) const { return {x + o.x, y + o.y}; }
  constexpr Vec2 operator-(Vec2 o) const { return {x - o.x, y - o.y}; }
  constexpr Vec2 operator*(Real s) const { return {x * s, y * s}; }
  constexpr Vec2& operator+=(Vec2 o) {
    x += o.x;
    y += o.y;
    return *this;
  }
  constexpr Real dot(Vec2 o) const { return x * o.x + y * o.y; }
  constexpr Real squared_norm() const { return x * x + y * y; }
  Real norm() const { return std::sqrt(squared_norm()); }
};

/// Row-major 2x2 matrix [[a, b], [c, d]].
struct Mat2 {
  Real a = 0;
  Real b = 0;
  Real c = 0;
  Real d = 0;

  static constexpr Mat2 identity() { return {1, 0, 0, 1}; }
  static constexpr Mat2 diagonal(Real p, Real q) { return {p, 0, 0, q}; }
  /// u v^T.
  static constexpr Mat2 outer(Vec2 u, Vec2 v) {
    return {u.x * v.x, u.x * v.y, u.y * v.x, u.y * v.y};
  }

  constexpr Mat2 operator+(const Mat2& o) const { return {a + o.a, b + o.b, c + o.c, d + o.d}; }
  constexpr Mat2 operator-(const Mat2& o) const { return {a - o.a, b - o.b, c - o.c, d - o.d}; }
  constexpr Mat2 operator*(Real s) const { return {a * s, b * s, c * s, d * s}; }
  constexpr Mat2& operator+=(const Mat2& o) {
    a += o.a;
    b += o.b;
    c += o.c;
    d += o.d;
    return *this;
  }
  constexpr Vec2 operator*(Vec2 v) const { return {a * v.x + b * v.y, c * v.x + d * v.y}; }
  constexpr Mat2 operator*(const Mat2& o) const {
    return {a * o.a + b * o.c, a * o.b + b * o.d, c * o.a + d * o.c, c * o.b + d * o.d};
  }
  constexpr Mat2 transposed() const { return {a, c, b, d}; }
  constexpr Real determinant() const { return a * d - b * c; }
  constexpr Real trace() const { return a + d; }

  /// Inverse; the caller checks conditioning first (a singular matrix yields inf/NaN).
  constexpr Mat2 inverse() const {
    const Real inv_det = Real(1) / determinant();
    return {d * inv_det, -b * inv_det, -c * inv_det, a * inv_det};
  }

  /// Symmetrised copy (M + M^T) / 2, used after updates that should preserve symmetry but
  /// accumulate round-off.
  constexpr Mat2 symmetrised() const {
    const Real off = (b + c) * Real(0.5);
    return {a, off, off, d};
  }
};

/// Eigenvalues of a symmetric 2x2 matrix [[a, b], [b, d]], ascending. Uses the numerically
/// stable half-trace / discriminant form.
inline void symmetric_eigenvalues(const Mat2& m, Real* lambda_min, Real* lambda_max) {
  const Real half_trace = (m.a + m.d) * Real(0.5);
  const Real half_diff = (m.a - m.d) * Real(0.5);
  const Real off = (m.b + m.c) * Real(0.5);
  const Real radius = std::sqrt(half_diff * half_diff + off * off);
  *lambda_max = half_trace + radius;
  // lambda_min = det / lambda_max avoids cancellation when the two are far apart.
  const Real det = m.a * m.d - off * off;
  *lambda_min = *lambda_max != Real(0) ? det / *lambda_max : half_trace - radius;
}

/// 2-norm condition number of a symmetric positive semi-definite 2x2 matrix:
/// lambda_max / lambda_min (seed eq. 15 uses it on A^T A). Infinite when singular.
inline Real spd_condition_number(const Mat2& m) {
  Real lo = 0;
  Real hi = 0;
  symmetric_eigenvalues(m, &lo, &hi);
  if (!(lo > Real(0)) || !(hi > Real(0))) return kRealInfinity;
  return hi / lo;
}

}  // namespace indoorfuse
