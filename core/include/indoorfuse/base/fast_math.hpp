// Cheap exp and log2 for the particle filter's inner loops.
//
// exp(x) = 2^(x log2 e): the nearest integer goes into the float exponent, the remaining
// fraction through a degree-5 least-squares fit of 2^f on [-0.5, 0.5] (relative error ~1e-7
// before float round-off).
// log2(x) = exponent + log2(mantissa), the mantissa through a degree-6 (or, coarse, degree-4) fit of log2(1 + m)
// (absolute error ~3e-6). Coefficients: numpy lstsq on 2000 Chebyshev nodes. Both are for float; a double build uses <cmath>.
// These replace libm calls that cost 20-40 instructions each on a Cortex-M4F.
#pragma once

#include <cmath>
#include <cstdint>
#include <cstring>
#include <type_traits>

#include "indoorfuse/base/real.hpp"

namespace indoorfuse {

namespace detail {
inline float bits_to_float(std::uint32_t u) {
  float f;
  std::memcpy(&f, &u, sizeof f);
  return f;
}
inline std::uint32_t float_to_bits(float f) {
  std::uint32_t u;
  std::memcpy(&u, &f, sizeof u);
  return u;
}
}  // namespace detail

/// e^x for x in [-87, 88]; smaller x gives 0.
inline float fast_exp(float x) {
  if (x < -87.0f) return 0.0f;
  if (x > 88.0f) x = 88.0f;
  const float t = x * 1.44269504088896341f;  // log2(e)
  // Round to the nearest integer by the 1.5 * 2^23 trick (no libm, no rounding instruction
  // needed), leaving a fraction in [-0.5, 0.5].
  constexpr float kRound = 12582912.0f;
  const float rounded = (t + kRound) - kRound;
  const float f = t - rounded;
  const auto e = static_cast<std::int32_t>(rounded);
  // 2^f on [-0.5, 0.5], degree-5 least-squares fit (relative error 8e-8).
  const float p =
      1.00000007f +
      f * (0.69314695f + f * (0.24022122f + f * (0.05550743f + f * (0.00967546f + f * 0.0013267f))));
  return detail::bits_to_float(detail::float_to_bits(p) + (static_cast<std::uint32_t>(e) << 23));
}

namespace detail {
/// 2^t for t in [-125, 0]: the nearest integer of t into the exponent, the fraction in
/// [-0.5, 0.5] through a degree-4 fit (relative error 3e-6).
inline float exp2_nonpositive_unguarded(float t) {
  constexpr float kRound = 12582912.0f;  // 1.5 * 2^23: adding it rounds to an integer
  const float rounded = (t + kRound) - kRound;
  const float f = t - rounded;
  const auto e = static_cast<std::int32_t>(rounded);
  const float p = 0.99999919f + f * (0.69312197f + f * (0.24024981f + f * (0.05591704f + f * 0.00956051f)));
  return bits_to_float(float_to_bits(p) + (static_cast<std::uint32_t>(e) << 23));
}
}  // namespace detail

/// 2^t for t <= 0 (0 below -125), for callers that fold log2(e) into their own constants.
inline float fast_exp2_nonpositive(float t) { return t < -125.0f ? 0.0f : detail::exp2_nonpositive_unguarded(t); }

/// e^x for x <= 0, for particle weights: no upper clamp and a degree-4 polynomial (relative
/// error 3e-6, far below what a weight needs).
inline float fast_exp_nonpositive(float x) {
  return x < -87.0f ? 0.0f : detail::exp2_nonpositive_unguarded(x * 1.44269504088896341f);
}

/// log2(x) for normal positive x.
inline float fast_log2(float x) {
  const std::uint32_t u = detail::float_to_bits(x);
  const auto exponent = static_cast<float>(static_cast<std::int32_t>((u >> 23) & 0xFF) - 127);
  const float m = detail::bits_to_float((u & 0x007FFFFFu) | 0x3F800000u) - 1.0f;  // in [0, 1)
  const float p =
      m * (1.44253478f +
           m * (-0.71803359f +
                m * (0.45715812f + m * (-0.27734165f + m * (0.12147295f + m * -0.02579235f)))));
  return exponent + p;
}

/// log2(x) for normal positive x to 1.2e-4 (degree-4 fit of log2(1 + m)): for the RSSI
/// likelihood, where 1.2e-4 in log2 is under 1e-3 dB of predicted RSSI against metres of
/// shadowing.
inline float fast_log2_coarse(float x) {
  const std::uint32_t u = detail::float_to_bits(x);
  const auto exponent = static_cast<float>(static_cast<std::int32_t>((u >> 23) & 0xFF) - 127);
  const float m = detail::bits_to_float((u & 0x007FFFFFu) | 0x3F800000u) - 1.0f;  // in [0, 1)
  const float p = m * (1.43863745f + m * (-0.67773913f + m * (0.32187144f + m * -0.0828558f)));
  return exponent + p;
}

/// sin and cos of any x with |x| < 4e5 (2^16 turns), no
/// libm and no branch on the angle: x is reduced by the nearest whole turn to [-pi, pi], a
/// quarter of it (|q| <= pi/4) goes through the Taylor polynomials of sin (to q^9) and cos (to
/// q^8), whose remainders are under 2e-8, and two double-angle steps give the full angle
/// (absolute error ~3e-7 in float; tested against libm).
inline void fast_sincos(float x, float* s, float* c) {
  constexpr float kRound = 12582912.0f;
  const float turns = x * 0.159154943091895336f;  // 1 / (2 pi)
  const float whole = (turns + kRound) - kRound;
  // 2 pi in three parts (Cody-Waite): the head has 8 significant bits, so whole * head is exact
  // for any whole turn count below 2^16 and the reduction loses no digits of x.
  const float r = ((x - whole * 6.28125f) - whole * 1.93530717e-3f) - whole * 1.02531317e-11f;
  const float q = r * 0.25f;
  const float q2 = q * q;
  const float sq = q * (1.0f - q2 * (1.0f / 6 - q2 * (1.0f / 120 - q2 * (1.0f / 5040 - q2 * (1.0f / 362880)))));
  const float cq = 1.0f - q2 * (0.5f - q2 * (1.0f / 24 - q2 * (1.0f / 720 - q2 * (1.0f / 40320))));
  const float s2 = 2.0f * sq * cq;  // the half angle
  const float c2 = 1.0f - 2.0f * sq * sq;
  *s = 2.0f * s2 * c2;
  *c = 1.0f - 2.0f * s2 * s2;
}

inline void fast_sincos(double x, double* s, double* c) {
  *s = std::sin(x);
  *c = std::cos(x);
}

inline double fast_exp(double x) { return std::exp(x); }
inline double fast_exp_nonpositive(double x) { return std::exp(x); }
inline double fast_exp2_nonpositive(double t) { return std::exp2(t); }
inline double fast_log2(double x) { return std::log2(x); }
inline double fast_log2_coarse(double x) { return std::log2(x); }

}  // namespace indoorfuse
