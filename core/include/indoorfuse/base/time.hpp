// Strong time types over signed 64-bit microseconds.
//
// A Timestamp is a point on the device's monotonic clock (its epoch is whatever the source
// defines, usually the start of the log); a Duration is the difference of two. Mixing them with
// bare integers does not compile, so a millisecond value cannot be passed where microseconds are
// expected. 2^63 us is about 292,000 years, so overflow is not a practical concern.
#pragma once

#include <cstdint>

namespace indoorfuse {

class Duration {
 public:
  constexpr Duration() = default;
  static constexpr Duration from_us(std::int64_t us) { return Duration(us); }
  static constexpr Duration from_ms(std::int64_t ms) { return Duration(ms * 1000); }
  /// Rounds to the nearest microsecond.
  /// Saturates at +-9.2e12 s (about 292,000 years, the microsecond counter's reach; NaN gives
  /// the upper end): a value beyond it is no time, and converting it would be undefined.
  static constexpr Duration from_seconds(double s) {
    constexpr double kReach = 9.2e12;
    if (!(s < kReach)) s = kReach;
    if (s < -kReach) s = -kReach;
    return Duration(static_cast<std::int64_t>(s * 1e6 + (s >= 0 ? 0.5 : -0.5)));
  }
  constexpr std::int64_t us() const { return us_; }
  constexpr double seconds() const { return static_cast<double>(us_) * 1e-6; }

  constexpr Duration operator+(Duration o) const { return Duration(us_ + o.us_); }
  constexpr Duration operator-(Duration o) const { return Duration(us_ - o.us_); }
  constexpr Duration operator-() const { return Duration(-us_); }
  constexpr bool operator==(Duration o) const { return us_ == o.us_; }
  constexpr bool operator!=(Duration o) const { return us_ != o.us_; }
  constexpr bool operator<(Duration o) const { return us_ < o.us_; }
  constexpr bool operator<=(Duration o) const { return us_ <= o.us_; }
  constexpr bool operator>(Duration o) const { return us_ > o.us_; }
  constexpr bool operator>=(Duration o) const { return us_ >= o.us_; }

 private:
  constexpr explicit Duration(std::int64_t us) : us_(us) {}
  std::int64_t us_ = 0;
};

class Timestamp {
 public:
  constexpr Timestamp() = default;
  static constexpr Timestamp from_us(std::int64_t us) { return Timestamp(us); }
  static constexpr Timestamp from_seconds(double s) {
    return Timestamp(Duration::from_seconds(s).us());
  }
  constexpr std::int64_t us() const { return us_; }
  constexpr double seconds() const { return static_cast<double>(us_) * 1e-6; }

  constexpr Timestamp operator+(Duration d) const { return Timestamp(us_ + d.us()); }
  constexpr Timestamp operator-(Duration d) const { return Timestamp(us_ - d.us()); }
  constexpr Duration operator-(Timestamp o) const { return Duration::from_us(us_ - o.us_); }
  constexpr bool operator==(Timestamp o) const { return us_ == o.us_; }
  constexpr bool operator!=(Timestamp o) const { return us_ != o.us_; }
  constexpr bool operator<(Timestamp o) const { return us_ < o.us_; }
  constexpr bool operator<=(Timestamp o) const { return us_ <= o.us_; }
  constexpr bool operator>(Timestamp o) const { return us_ > o.us_; }
  constexpr bool operator>=(Timestamp o) const { return us_ >= o.us_; }

 private:
  constexpr explicit Timestamp(std::int64_t us) : us_(us) {}
  std::int64_t us_ = 0;
};

}  // namespace indoorfuse
