#include "indoorfuse/imu/sos_filter.hpp"

namespace indoorfuse::imu {

SosFilter::SosFilter(const ButterworthDesign& design) : sections_(design.sections) {
  for (std::size_t i = 0; i < sections_; ++i) {
    const Biquad& q = design.sos[i];
    Section& s = sections_data_[i];
    s.a1 = static_cast<Real>(q.a1);
    s.a2 = static_cast<Real>(q.a2);
    // Re-derive the numerator from the rounded denominator so that each section's DC gain,
    // (b0 + b1 + b2) / (1 + a1 + a2), is 1 in Real arithmetic too, not just in double.
    const double b_sum = q.b0 + q.b1 + q.b2;
    const Real dc = Real(1) + s.a1 + s.a2;
    s.b0 = static_cast<Real>(q.b0 / b_sum) * dc;
    s.b1 = static_cast<Real>(q.b1 / b_sum) * dc;
    s.b2 = static_cast<Real>(q.b2 / b_sum) * dc;
  }
}

Real SosFilter::process(Real x) {
  if (!is_finite(x)) return x;
  Real v = x;
  for (std::size_t i = 0; i < sections_; ++i) {
    Section& s = sections_data_[i];
    const Real y = s.b0 * v + s.s1;
    s.s1 = s.b1 * v - s.a1 * y + s.s2;
    s.s2 = s.b2 * v - s.a2 * y;
    v = y;
  }
  return v;
}

void SosFilter::reset() {
  for (std::size_t i = 0; i < sections_; ++i) {
    sections_data_[i].s1 = 0;
    sections_data_[i].s2 = 0;
  }
}

void SosFilter::reset_to(Real x) {
  // With y = x at steady state (unit DC gain per section): s2 = (b2 - a2) x and
  // s1 = (b1 - a1) x + s2.
  for (std::size_t i = 0; i < sections_; ++i) {
    Section& s = sections_data_[i];
    s.s2 = (s.b2 - s.a2) * x;
    s.s1 = (s.b1 - s.a1) * x + s.s2;
  }
}

}  // namespace indoorfuse::imu
