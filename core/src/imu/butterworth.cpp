#include "indoorfuse/imu/butterworth.hpp"

#include <cmath>
#include <complex>

namespace indoorfuse::imu {
namespace {
constexpr double kPiD = 3.14159265358979323846;
}

Status ButterworthConfig::validate() const {
  if (order < 1 || order > kMaxButterworthOrder) return Status::kInvalidConfig;
  if (!std::isfinite(cutoff_hz) || !std::isfinite(rate_hz)) return Status::kInvalidConfig;
  if (!(rate_hz > 0) || !(cutoff_hz > 0) || !(cutoff_hz < rate_hz / 2)) {
    return Status::kInvalidConfig;
  }
  // Below 1e-4 of the rate the numerator (wc / fs)^order underflows float at order 8 and the
  // filter passes nothing.
  if (!(cutoff_hz >= kMinRelativeCutoff * rate_hz)) return Status::kInvalidConfig;
  return Status::kOk;
}

Status design_butterworth_lowpass(const ButterworthConfig& config, ButterworthDesign* design) {
  if (config.validate() != Status::kOk) return Status::kInvalidConfig;
  const int n = config.order;
  const double fs2 = 2.0 * config.rate_hz;
  const double wc = config.prewarp ? fs2 * std::tan(kPiD * config.cutoff_hz / config.rate_hz)
                                   : 2.0 * kPiD * config.cutoff_hz;
  ButterworthDesign d;
  d.order = n;
  // Conjugate pole pairs k = 0 .. n/2 - 1 (upper half of the left half plane), then the real
  // pole for odd n.
  for (int k = 0; k < n / 2; ++k) {
    const double angle = kPiD * (2.0 * k + n + 1.0) / (2.0 * n);
    const std::complex<double> s = wc * std::complex<double>(std::cos(angle), std::sin(angle));
    const std::complex<double> z = (fs2 + s) / (fs2 - s);
    Biquad q;
    q.a1 = -2.0 * z.real();
    q.a2 = std::norm(z);
    const double gain = (1.0 + q.a1 + q.a2) / 4.0;  // unit gain at z = 1
    q.b0 = gain;
    q.b1 = 2.0 * gain;
    q.b2 = gain;
    d.sos[d.sections++] = q;
  }
  if (n % 2 == 1) {
    const double z = (fs2 - wc) / (fs2 + wc);
    Biquad q;
    q.a1 = -z;
    q.a2 = 0;
    const double gain = (1.0 - z) / 2.0;
    q.b0 = gain;
    q.b1 = gain;
    q.b2 = 0;
    d.sos[d.sections++] = q;
  }
  // Direct form: multiply the section polynomials.
  d.b[0] = 1;
  d.a[0] = 1;
  int degree = 0;
  for (std::size_t i = 0; i < d.sections; ++i) {
    const Biquad& q = d.sos[i];
    const double nb[3] = {q.b0, q.b1, q.b2};
    const double na[3] = {1.0, q.a1, q.a2};
    double b[kMaxButterworthOrder + 1]{};
    double a[kMaxButterworthOrder + 1]{};
    for (int p = 0; p <= degree; ++p) {
      for (int k = 0; k < 3 && p + k <= kMaxButterworthOrder; ++k) {
        b[p + k] += d.b[p] * nb[k];
        a[p + k] += d.a[p] * na[k];
      }
    }
    degree += 2;
    for (int p = 0; p <= kMaxButterworthOrder; ++p) {
      d.b[p] = b[p];
      d.a[p] = a[p];
    }
  }
  for (int p = n + 1; p <= kMaxButterworthOrder; ++p) {
    d.b[p] = 0;
    d.a[p] = 0;
  }
  *design = d;
  return Status::kOk;
}

double magnitude_response(const ButterworthDesign& design, double frequency_hz, double rate_hz) {
  const double w = 2.0 * kPiD * frequency_hz / rate_hz;
  const std::complex<double> z1 = std::polar(1.0, -w);  // z^-1
  std::complex<double> h(1.0, 0.0);
  for (std::size_t i = 0; i < design.sections; ++i) {
    const Biquad& q = design.sos[i];
    const std::complex<double> num = q.b0 + z1 * (q.b1 + z1 * q.b2);
    const std::complex<double> den = 1.0 + z1 * (q.a1 + z1 * q.a2);
    h *= num / den;
  }
  return std::abs(h);
}

}  // namespace indoorfuse::imu
