// Eight particles as one value: the particle filter's host loops written on GCC/Clang vector
// types, so that they run in SIMD registers whatever the auto-vectoriser makes of them (two
// SSE registers per value in the portable x86-64 build, one AVX register with
// -DINDOORFUSE_HOST_SIMD=avx2). Every operation is lane-wise and the same arithmetic as the
// scalar form, so a lane computes what the scalar code computes for its particle.
//
// Values of these types stay inside the core (the compilers' -Wpsabi note is off for it, see
// cmake/warnings.cmake). Not used on a Cortex-M (INDOORFUSE_PF_SCALAR): its FPU is scalar and the
// plain loops are the shortest code there.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <type_traits>

#include "indoorfuse/base/fast_math.hpp"
#include "indoorfuse/base/real.hpp"
#include "indoorfuse/base/rng.hpp"
#include "particle_filter_internal.hpp"

#if !INDOORFUSE_PF_SCALAR

namespace indoorfuse::fusion::detail::lanes {

/// Lanes of one vector: as many floats as the target's SIMD registers hold (8 with AVX, 4 with
/// SSE2, NEON and the rest; a wider GCC vector than the target has is lowered lane by lane for
/// some operations, comparisons among them).
#if defined(__AVX__)
constexpr std::size_t kN = 32 / sizeof(Real) >= 4 ? 32 / sizeof(Real) : 4;
#else
constexpr std::size_t kN = 16 / sizeof(Real) >= 4 ? 16 / sizeof(Real) : 4;
#endif

using RealV = Real __attribute__((vector_size(kN * sizeof(Real))));
using U32V = std::uint32_t __attribute__((vector_size(kN * sizeof(std::uint32_t))));
using I32V = std::int32_t __attribute__((vector_size(kN * sizeof(std::int32_t))));
/// What a comparison of two RealV gives: all ones in a lane where it holds.
using MaskV = decltype(RealV{} < RealV{});

inline RealV load(const Real* p) {
  RealV v;
  std::memcpy(&v, p, sizeof v);
  return v;
}
inline void store(Real* p, const RealV& v) { std::memcpy(p, &v, sizeof v); }

/// The first `n` lanes from p, the others 0 (a partial block).
inline RealV load_partial(const Real* p, std::size_t n) {
  Real tmp[kN] = {};
  for (std::size_t l = 0; l < n; ++l) tmp[l] = p[l];
  return load(tmp);
}
inline void store_partial(Real* p, const RealV& v, std::size_t n) {
  Real tmp[kN];
  store(tmp, v);
  for (std::size_t l = 0; l < n; ++l) p[l] = tmp[l];
}

/// `n` (<= kN) lanes from p: a whole vector when n == kN.
inline RealV load_n(const Real* p, std::size_t n) { return n == kN ? load(p) : load_partial(p, n); }
inline void store_n(Real* p, const RealV& v, std::size_t n) {
  if (n == kN) {
    store(p, v);
  } else {
    store_partial(p, v, n);
  }
}

/// x in every lane: ones times x (exact for every x, -0 and NaN included, where RealV{} + x
/// would turn -0 into +0); the compiler makes it one broadcast.
inline RealV splat(Real x) { return (RealV{} + Real(1)) * x; }

/// v in its first `n` lanes, 0 in the others.
inline RealV first_lanes(const RealV& v, std::size_t n) {
  RealV r{};
  for (std::size_t l = 0; l < n; ++l) r[l] = v[l];
  return r;
}

inline RealV to_real(const I32V& v) { return __builtin_convertvector(v, RealV); }

/// v in its first `n` lanes, `fill` in the others.
inline RealV first_lanes_or(const RealV& v, std::size_t n, Real fill) {
  RealV r = splat(fill);
  for (std::size_t l = 0; l < n; ++l) r[l] = v[l];
  return r;
}

/// a > b ? a : b lane-wise. On x86 it is one maxps, whose definition this is (the second
/// operand where either is NaN or they are equal); GCC does not always find it for the
/// ternary when the result is then read as integer bits (log2's exponent).
inline RealV max(const RealV& a, const RealV& b) {
#if defined(__SSE__) && !defined(__AVX__) && \
    !(defined(INDOORFUSE_REAL_DOUBLE) && INDOORFUSE_REAL_DOUBLE)
  static_assert(kN == 4, "one SSE register");
  return __builtin_ia32_maxps(a, b);
#elif defined(__AVX__) && !(defined(INDOORFUSE_REAL_DOUBLE) && INDOORFUSE_REAL_DOUBLE)
  static_assert(kN == 8, "one AVX register");
  return __builtin_ia32_maxps256(a, b);
#else
  return a > b ? a : b;
#endif
}

/// a < b ? a : b lane-wise: one minps on x86 (the second operand where either is NaN or they
/// are equal), as max above.
inline RealV min(const RealV& a, const RealV& b) {
#if defined(__SSE__) && !defined(__AVX__) && \
    !(defined(INDOORFUSE_REAL_DOUBLE) && INDOORFUSE_REAL_DOUBLE)
  static_assert(kN == 4, "one SSE register");
  return __builtin_ia32_minps(a, b);
#elif defined(__AVX__) && !(defined(INDOORFUSE_REAL_DOUBLE) && INDOORFUSE_REAL_DOUBLE)
  static_assert(kN == 8, "one AVX register");
  return __builtin_ia32_minps256(a, b);
#else
  return a < b ? a : b;
#endif
}

/// Whether any lane of a mask is set: its bytes as 64-bit words ORed (no lane-by-lane
/// extraction or comparison).
inline bool any(const MaskV& m) {
  constexpr std::size_t kWords = sizeof(MaskV) / sizeof(std::uint64_t);
  std::uint64_t w[kWords];
  std::memcpy(w, &m, sizeof w);
  std::uint64_t o = 0;
  for (std::size_t k = 0; k < kWords; ++k) o |= w[k];
  return o != 0;
}

/// The two nibble-sum variates of one draw per lane (irwin_hall_pair, lane-wise): each the sum
/// of four 4-bit nibbles, centred and scaled to unit variance.
inline void nibble_pair(const U32V& u, Real scale, RealV* lo, RealV* hi) {
  const U32V pairs = (u & 0x0F0F0F0Fu) + ((u >> 4) & 0x0F0F0F0Fu);
  const U32V quads = (pairs & 0x00FF00FFu) + ((pairs >> 8) & 0x00FF00FFu);
  *lo = to_real(__builtin_convertvector(quads & 0xFFFFu, I32V) - 30) * scale;
  *hi = to_real(__builtin_convertvector(quads >> 16, I32V) - 30) * scale;
}

/// kN xoshiro128+ streams as four vectors of state words (a slice of RngLanes' layout).
struct RngV {
  U32V s0, s1, s2, s3;
  U32V next() { return xoshiro128plus_step(s0, s1, s2, s3); }
};

/// fast_log2_coarse lane-wise (for a double build, std::log2 per lane, as the scalar form).
inline RealV log2_coarse(const RealV& x) {
  if constexpr (std::is_same_v<Real, float>) {
    U32V u;
    std::memcpy(&u, &x, sizeof u);
    const RealV exponent = to_real(__builtin_convertvector((u >> 23) & 0xFFu, I32V) - 127);
    const U32V mb = (u & 0x007FFFFFu) | 0x3F800000u;
    RealV m;
    std::memcpy(&m, &mb, sizeof m);
    m -= Real(1);
    const RealV p = m * (Real(1.43863745f) + m * (Real(-0.67773913f) +
                                                  m * (Real(0.32187144f) + m * Real(-0.0828558f))));
    return exponent + p;
  } else {
    RealV r;
    for (std::size_t l = 0; l < kN; ++l) r[l] = fast_log2_coarse(x[l]);
    return r;
  }
}

/// p * 2^k for the whole numbers k in `rounded` (float lanes): k added to p's exponent bits, as
/// the scalar exp functions do (p near 1, k in the normal range).
inline RealV times_pow2(const RealV& p, const RealV& rounded) {
  U32V bits;
  std::memcpy(&bits, &p, sizeof bits);
  bits += __builtin_convertvector(__builtin_convertvector(rounded, I32V), U32V) << 23;
  RealV r;
  std::memcpy(&r, &bits, sizeof r);
  return r;
}

/// fast_exp_nonpositive lane-wise: e^x for x <= 0, 0 below -87.
inline RealV exp_nonpositive(const RealV& x) {
  if constexpr (std::is_same_v<Real, float>) {
    const RealV t = x * Real(1.44269504088896341f);
    constexpr Real kRound = Real(12582912.0);
    // A lane below -87 is zeroed at the end; its argument is clamped first so that the
    // integer conversion stays in range (-130 is below every argument that is kept).
    const RealV tc = t < Real(-130) ? splat(Real(-130)) : t;
    const RealV rounded = (tc + kRound) - kRound;
    const RealV f = tc - rounded;
    const RealV p = Real(0.99999919f) +
                    f * (Real(0.69312197f) +
                         f * (Real(0.24024981f) + f * (Real(0.05591704f) + f * Real(0.00956051f))));
    return x < Real(-87) ? RealV{} : times_pow2(p, rounded);
  } else {
    RealV r;
    for (std::size_t l = 0; l < kN; ++l) r[l] = fast_exp_nonpositive(x[l]);
    return r;
  }
}

/// fast_exp lane-wise: e^x for x in [-87, 88] (88 above), 0 below -87.
inline RealV exp(const RealV& x) {
  if constexpr (std::is_same_v<Real, float>) {
    const RealV xc = x > Real(88) ? splat(Real(88)) : (x < Real(-88) ? splat(Real(-88)) : x);
    const RealV t = xc * Real(1.44269504088896341f);
    constexpr Real kRound = Real(12582912.0);
    const RealV rounded = (t + kRound) - kRound;
    const RealV f = t - rounded;
    const RealV p =
        Real(1.00000007f) +
        f * (Real(0.69314695f) +
             f * (Real(0.24022122f) +
                  f * (Real(0.05550743f) + f * (Real(0.00967546f) + f * Real(0.0013267f)))));
    return x < Real(-87) ? RealV{} : times_pow2(p, rounded);
  } else {
    RealV r;
    for (std::size_t l = 0; l < kN; ++l) r[l] = fast_exp(x[l]);
    return r;
  }
}

}  // namespace indoorfuse::fusion::detail::lanes

#endif  // !INDOORFUSE_PF_SCALAR
