#include "indoorfuse/host/runtime.hpp"

#include <chrono>

namespace indoorfuse::host {

ThreadedRuntime::ThreadedRuntime(fusion::Localizer& engine, Clock clock)
    : engine_(engine), clock_(std::move(clock)) {
  if (!clock_) {
    const auto origin = std::chrono::steady_clock::now();
    clock_ = [origin] {
      return Timestamp::from_us(std::chrono::duration_cast<std::chrono::microseconds>(
                                    std::chrono::steady_clock::now() - origin)
                                    .count());
    };
  }
}

template <typename F>
Status ThreadedRuntime::locked(F&& feed) {
  std::lock_guard<std::mutex> lock(mutex_);
  const Status st = feed(clock_());
  if (st != Status::kOk) {
    ++refused_;
  } else if (engine_.updated()) {
    ++published_;
  }
  return st;
}

Status ThreadedRuntime::push_accel(const Vec3& a) {
  return locked([&](Timestamp t) { return engine_.on_accel(t, a); });
}
Status ThreadedRuntime::push_gyro(const Vec3& g) {
  return locked([&](Timestamp t) { return engine_.on_gyro(t, g); });
}
Status ThreadedRuntime::push_orientation(const Quaternion& q) {
  return locked([&](Timestamp t) { return engine_.on_orientation(t, q); });
}
Status ThreadedRuntime::push_advert(std::size_t beacon, Real rssi) {
  return locked([&](Timestamp t) { return engine_.on_advert(t, beacon, rssi); });
}
Status ThreadedRuntime::push_scan_end() {
  return locked([&](Timestamp t) { return engine_.on_scan_end(t); });
}

fusion::Estimate ThreadedRuntime::latest() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return engine_.estimate();
}

std::uint64_t ThreadedRuntime::estimates_published() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return published_;
}

std::uint64_t ThreadedRuntime::events_refused() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return refused_;
}

}  // namespace indoorfuse::host
