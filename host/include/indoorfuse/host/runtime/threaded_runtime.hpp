// The seed's two-task structure on a host (seed report section 5.1): a BLE thread and an IMU
// thread feed one engine behind a mutex, as the firmware's FreeRTOS tasks do with
// xSemaphoreTake / xSemaphoreGive.
//
// Events are stamped inside the lock from one monotonic clock, so whichever thread gets the
// lock first, the engine sees time in order. For tests and log replay the engine is used
// directly, single-threaded and deterministic.
#pragma once

#include <cstdint>
#include <functional>
#include <mutex>
#include <optional>

#include "indoorfuse/fusion/localizer.hpp"

namespace indoorfuse::host {

class ThreadedRuntime {
 public:
  using Clock = std::function<Timestamp()>;

  /// The engine must outlive the runtime. The default clock is std::chrono::steady_clock.
  explicit ThreadedRuntime(fusion::Localizer& engine, Clock clock = {});

  /// Thread-safe entry point: the event is stamped with the runtime's clock inside the lock
  /// (its own time is ignored) and given to Localizer::on_event; returns the engine's status.
  Status push(const fusion::Event& event);

  // Conveniences that build the event.
  Status push_accel(const Vec3& accel_body_mps2);
  Status push_gyro(const Vec3& gyro_body_rps);
  Status push_orientation(const Quaternion& ref_q_body);
  Status push_advert(std::size_t beacon_index, Real rssi_dbm);
  Status push_scan_end();

  /// The latest estimate, copied under the lock.
  fusion::Estimate latest() const;
  std::uint64_t estimates_published() const;
  std::uint64_t events_refused() const;

 private:
  fusion::Localizer& engine_;
  Clock clock_;
  mutable std::mutex mutex_;
  std::uint64_t published_ = 0;
  std::uint64_t refused_ = 0;
};

}  // namespace indoorfuse::host
