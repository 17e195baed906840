// 3-vectors for accelerometer, gyroscope and frame rotations.
#pragma once

#include <cmath>

#include "indoorfuse/base/real.hpp"

namespace indoorfuse {

struct Vec3 {
  Real x = 0;
  Real y = 0;
  Real z = 0;

  constexpr Vec3 operator+(const Vec3& o) const { return {x + o.x, y + o.y, z + o.z}; }
  constexpr Vec3 operator-(const Vec3& o) const { return {x - o.x, y - o.y, z - o.z}; }
  constexpr Vec3 operator*(Real s) const { return {x * s, y * s, z * s}; }
  constexpr Vec3& operator+=(const Vec3& o) {
    x += o.x;
    y += o.y;
    z += o.z;
    return *this;
  }
  constexpr Real dot(const Vec3& o) const { return x * o.x + y * o.y + z * o.z; }
  constexpr Vec3 cross(const Vec3& o) const {
    return {y * o.z - z * o.y, z * o.x - x * o.z, x * o.y - y * o.x};
  }
  constexpr Real squared_norm() const { return dot(*this); }
  Real norm() const { return std::sqrt(squared_norm()); }
  bool finite() const { return is_finite(x) && is_finite(y) && is_finite(z); }
  constexpr Real operator[](int i) const { return i == 0 ? x : (i == 1 ? y : z); }
};

}  // namespace indoorfuse
