// A vector with compile-time capacity and in-object storage: no heap, ever.
//
// push_back() reports a full vector through its return value instead of growing; the caller
// turns that into Status::kCapacityExceeded.
#pragma once

#include <cstddef>

#include "indoorfuse/base/span.hpp"

namespace indoorfuse {

template <typename T, std::size_t Capacity>
class FixedVector {
  static_assert(Capacity > 0, "FixedVector needs a positive capacity");

 public:
  static constexpr std::size_t kCapacity = Capacity;

  constexpr FixedVector() = default;

  /// Appends a copy of value; returns false (and changes nothing) when full.
  [[nodiscard]] constexpr bool push_back(const T& value) {
    if (size_ == Capacity) return false;
    items_[size_++] = value;
    return true;
  }
  constexpr void pop_back() {
    if (size_ > 0) --size_;
  }
  constexpr void clear() { size_ = 0; }
  /// Shrinks to n elements (n <= size()); larger n is ignored.
  constexpr void truncate(std::size_t n) {
    if (n < size_) size_ = n;
  }

  constexpr std::size_t size() const { return size_; }
  static constexpr std::size_t capacity() { return Capacity; }
  constexpr bool empty() const { return size_ == 0; }
  constexpr bool full() const { return size_ == Capacity; }

  constexpr T& operator[](std::size_t i) { return items_[i]; }
  constexpr const T& operator[](std::size_t i) const { return items_[i]; }
  constexpr T* data() { return items_; }
  constexpr const T* data() const { return items_; }
  constexpr T* begin() { return items_; }
  constexpr T* end() { return items_ + size_; }
  constexpr const T* begin() const { return items_; }
  constexpr const T* end() const { return items_ + size_; }
  constexpr T& back() { return items_[size_ - 1]; }
  constexpr const T& back() const { return items_[size_ - 1]; }

  constexpr Span<T> span() { return Span<T>(items_, size_); }
  constexpr Span<const T> span() const { return Span<const T>(items_, size_); }

 private:
  T items_[Capacity]{};
  std::size_t size_ = 0;
};

}  // namespace indoorfuse
