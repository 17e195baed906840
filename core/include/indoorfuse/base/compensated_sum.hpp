// Kahan-Babuska (Neumaier) compensated summation: long float sums (path-loss sweeps have tens of
// thousands of samples) keep close to double accuracy at the cost of a few extra adds.
#pragma once

#include "indoorfuse/base/real.hpp"

namespace indoorfuse {

class CompensatedSum {
 public:
  void add(Real x) {
    const Real t = sum_ + x;
    // Neumaier's variant: correct whichever operand lost low-order bits.
    if ((sum_ >= 0 ? sum_ : -sum_) >= (x >= 0 ? x : -x)) {
      compensation_ += (sum_ - t) + x;
    } else {
      compensation_ += (x - t) + sum_;
    }
    sum_ = t;
  }
  Real value() const { return sum_ + compensation_; }

 private:
  Real sum_ = 0;
  Real compensation_ = 0;
};

}  // namespace indoorfuse
