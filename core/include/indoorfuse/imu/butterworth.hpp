// Butterworth low-pass design by the bilinear transform, any order up to kMaxOrder, realised as
// cascaded second-order sections.
//
// The analog prototype's poles s_k = wc * exp(j pi (2k + N + 1) / (2N)) are mapped by
// z = (2 fs + s) / (2 fs - s). Two choices of the analog cutoff wc:
//  * seed (prewarp = false): wc = 2 pi fc, as the seed's appendix A derives it (Tustin's method
//    with alpha = wc * dt). The digital -3 dB point then lands slightly below fc, at
//    (fs / pi) atan(pi fc / fs);
//  * prewarp = true: wc = 2 fs tan(pi fc / fs), so the digital response is exactly -3 dB at fc
//    (what scipy.signal.butter(N, fc, fs=fs) returns).
// Each section has its zeros at z = -1 and unit gain at DC. Direct-form coefficients are also
// produced (the product of the sections) for comparison with other tools, but filtering uses
// the sections: rounded to float, a 4th-order direct form at fc/fs = 3/128 already moves the DC
// gain by about 1e-3.
//
// Design runs in double (once, at configuration time) whatever the core's Real is.
#pragma once

#include <cstddef>

#include "indoorfuse/base/status.hpp"

namespace indoorfuse::imu {

constexpr int kMaxButterworthOrder = 8;
constexpr std::size_t kMaxSections = (kMaxButterworthOrder + 1) / 2;

/// One second-order section, a0 = 1: H(z) = (b0 + b1 z^-1 + b2 z^-2) / (1 + a1 z^-1 + a2 z^-2).
struct Biquad {
  double b0 = 1, b1 = 0, b2 = 0;
  double a1 = 0, a2 = 0;
};

/// Smallest cutoff the design accepts, as a fraction of the sampling rate.
constexpr double kMinRelativeCutoff = 1e-4;

struct ButterworthConfig {
  int order = 4;
  double cutoff_hz = 3.0;  ///< Seed section 4.3: 3 Hz (Sung et al.).
  double rate_hz = 128.0;  ///< Seed: about 128 Hz measured.
  bool prewarp = false;    ///< false: the seed's appendix A; true: exact -3 dB at cutoff_hz.

  /// kInvalidConfig unless 1 <= order <= kMaxButterworthOrder and
  /// kMinRelativeCutoff * rate <= cutoff < rate / 2.
  [[nodiscard]] Status validate() const;
};

struct ButterworthDesign {
  int order = 0;
  std::size_t sections = 0;
  Biquad sos[kMaxSections];
  double b[kMaxButterworthOrder + 1]{};  ///< Direct form numerator, b[0..order].
  double a[kMaxButterworthOrder + 1]{};  ///< Direct form denominator, a[0] = 1.
};

[[nodiscard]] Status design_butterworth_lowpass(const ButterworthConfig& config,
                                                ButterworthDesign* design);

/// |H(e^{j 2 pi f / fs})| of the cascade.
double magnitude_response(const ButterworthDesign& design, double frequency_hz, double rate_hz);

}  // namespace indoorfuse::imu
