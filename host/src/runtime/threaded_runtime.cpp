#include "indoorfuse/host/runtime/threaded_runtime.hpp"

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

Status ThreadedRuntime::push(const fusion::Event& event) {
  std::lock_guard<std::mutex> lock(mutex_);
  const Status st = engine_.on_event(event.at(clock_()));
  if (st != Status::kOk) {
    ++refused_;
  } else if (engine_.updated()) {
    ++published_;
  }
  return st;
}

Status ThreadedRuntime::push_accel(const Vec3& a) { return push(fusion::Event::accel({}, a)); }
Status ThreadedRuntime::push_gyro(const Vec3& g) { return push(fusion::Event::gyro({}, g)); }
Status ThreadedRuntime::push_orientation(const Quaternion& q) { return push(fusion::Event::orientation({}, q)); }
Status ThreadedRuntime::push_advert(std::size_t beacon, Real rssi) {
  if (beacon > 0xFFFFFFFFu) beacon = 0xFFFFFFFFu;  // names no beacon; must not wrap onto one
  return push(fusion::Event::advert({}, static_cast<std::uint32_t>(beacon), rssi));
}
Status ThreadedRuntime::push_scan_end() { return push(fusion::Event::scan_end({})); }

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
