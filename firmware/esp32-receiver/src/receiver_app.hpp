// The ESP32 receiver's logic, free of Arduino and FreeRTOS so that it is compiled and tested
// on the host with fakes (tests/firmware/receiver_app_test.cpp).
//
// Two tasks share one engine, as in the seed (section 5.1): the BLE task scans a window (seed:
// interval 40 ms, window 20 ms, 1 s) and then, holding the lock, feeds the adverts of the
// configured beacons and the end of the window; the IMU task drains the IMU (BNO085 game
// rotation vector + accelerometer, seed Algorithm 4) and feeds each sample under the lock.
// Every event is stamped from the one clock inside the lock, so the engine sees time in order
// whichever task runs. Optionally every event is also written to storage in the host's event-log
// format (docs/event-log.md), so a field run can be replayed with `indoorfuse run`.
#pragma once

#include <cstddef>
#include <cstdint>

#include "indoorfuse/base/capacity.hpp"
#include "indoorfuse/base/quaternion.hpp"
#include "indoorfuse/base/time.hpp"
#include "indoorfuse/base/vec3.hpp"
#include "indoorfuse/fusion/localizer.hpp"

namespace indoorfuse::firmware {

// --- hardware interfaces (implemented by the Arduino glue in main.cpp, and by test fakes) ---

class Clock {
 public:
  virtual ~Clock() = default;
  virtual Timestamp now() = 0;
};

class Lock {
 public:
  virtual ~Lock() = default;
  virtual void lock() = 0;
  virtual void unlock() = 0;
};

struct ScanResult {
  char id[40] = {};  ///< The advertised service UUID (or name) that identifies the beacon.
  float rssi_dbm = 0;
};

class BleScanner {
 public:
  virtual ~BleScanner() = default;
  /// Scans one window and returns up to `capacity` results; blocks for the window.
  virtual std::size_t scan_window(ScanResult* out, std::size_t capacity) = 0;
};

struct ImuReading {
  enum class Kind : unsigned char { kAccel, kGyro, kQuaternion } kind = Kind::kAccel;
  Vec3 vector;     ///< accel m/s^2 or gyro rad/s, body frame
  Quaternion q;    ///< game rotation vector
};

class Imu {
 public:
  virtual ~Imu() = default;
  /// The next available reading, if any (non-blocking).
  virtual bool read(ImuReading* out) = 0;
};

class Storage {
 public:
  virtual ~Storage() = default;
  virtual bool write(const char* data, std::size_t size) = 0;
};

// --- the application ---

struct ReceiverConfig {
  /// Identifiers of the beacons, in the order of the engine's site (index = position): the
  /// caller's table (constant data), as long as the site's.
  const char* const* beacon_ids = nullptr;
  std::size_t beacon_count = 0;
  std::size_t max_results_per_window = 128;
};

struct ReceiverStats {
  std::uint32_t windows = 0;
  std::uint32_t adverts_used = 0;
  std::uint32_t adverts_ignored = 0;  ///< Not a configured beacon.
  std::uint32_t imu_samples = 0;
  std::uint32_t refused = 0;          ///< Events the engine refused.
  std::uint32_t log_errors = 0;
};

class ReceiverApp {
 public:
  /// storage may be null (no SD log).
  ReceiverApp(const ReceiverConfig& config, fusion::Localizer& engine, Lock& lock, Clock& clock,
              Storage* storage);

  /// One iteration of the BLE task: scan a window, then feed it.
  void ble_task_iteration(BleScanner& scanner);
  /// One iteration of the IMU task: feed every reading available now. Returns how many.
  std::size_t imu_task_iteration(Imu& imu);

  /// The latest estimate, copied under the lock; false before the first.
  bool latest(fusion::Estimate* out);
  /// "t_s,x_m,y_m,status" line for the serial port; returns the length written.
  static int format_estimate(const fusion::Estimate& e, char* buffer, std::size_t size);

  ReceiverStats stats();

 private:
  int beacon_index(const char* id) const;
  void log_line(const char* line, int length);
  void log_event(const char* type, Timestamp t, const char* a, const float* values, int count);

  ReceiverConfig config_;
  fusion::Localizer& engine_;
  Lock& lock_;
  Clock& clock_;
  Storage* storage_;
  bool header_written_ = false;
  ReceiverStats stats_;
  ScanResult results_[128];
};

}  // namespace indoorfuse::firmware
