// Streaming cascade of second-order sections in transposed direct form II, in Real.
#pragma once

#include <cstddef>

#include "indoorfuse/base/real.hpp"
#include "indoorfuse/base/status.hpp"
#include "indoorfuse/imu/butterworth.hpp"

namespace indoorfuse::imu {

class SosFilter {
 public:
  SosFilter() = default;
  /// Takes the sections of a design (coefficients rounded to Real); state starts at zero.
  explicit SosFilter(const ButterworthDesign& design);

  /// Filters one sample. Non-finite input is refused by the caller's stage; here it would
  /// poison the state, so it is passed through unfiltered and the state is left alone.
  Real process(Real x);

  /// Zero state.
  void reset();
  /// State of a filter that has seen the constant x forever (no start-up transient).
  void reset_to(Real x);

  std::size_t sections() const { return sections_; }

 private:
  struct Section {
    Real b0 = 1, b1 = 0, b2 = 0, a1 = 0, a2 = 0;
    Real s1 = 0, s2 = 0;
  };
  Section sections_data_[kMaxSections];
  std::size_t sections_ = 0;
};

}  // namespace indoorfuse::imu
