// The ESP32 receiver's logic, free of Arduino and FreeRTOS so that it is compiled and tested
// on the host with fakes (tests/firmware/receiver_app_test.cpp).
//
// Two tasks share one engine, as in the seed (section 5.1): the BLE task scans a window (seed:
// interval 40 ms, window 20 ms, 1 s) and then, holding the lock, feeds the adverts of the
// configured beacons and the end of the window; the IMU task drains the IMU (BNO085 game
// rotation vector + accelerometer, seed Algorithm 4) and feeds each sample under the lock.
// Every event is stamped from the one clock inside the lock, so the engine sees time in order
// whichever task runs. Optionally every event is also logged in the host's event-log format
// (docs/event-log.md), so a field run can be replayed with `indoorfuse run`: the tasks append
// lines to a bounded buffer under the lock, and flush_log() (the Arduino loop, every 250 ms)
// writes and flushes it to the card under the same lock. A full buffer drops events and says so
// in the log ("# dropped N events"); a log that already holds a run gets "# boot" and the new
// run after it, which the host's reader joins into one timeline.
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
  /// Pushes what was written to the medium.
  virtual bool flush() { return true; }
  /// True when the log holds nothing yet (a new card or file): the app writes the header;
  /// otherwise it appends "# boot" and carries on after the previous run.
  virtual bool empty() { return true; }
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
  std::uint32_t log_dropped = 0;      ///< Events not logged: the buffer was full.
  std::uint32_t log_flushes = 0;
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

  /// Writes the buffered log lines to storage and flushes it, under the lock (call it from one
  /// task, every 250 ms: at 125 Hz IMU + 100 Hz orientation + 1 Hz scans the log grows about
  /// 14 KB/s, a quarter of the buffer per second).
  void flush_log();

  static constexpr std::size_t kLogBufferBytes = 32768;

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
  char log_buffer_[kLogBufferBytes];
  std::size_t log_used_ = 0;
  std::uint32_t dropped_pending_ = 0;  ///< Dropped since the last flush (written as a note).
  ScanResult results_[128];
};

}  // namespace indoorfuse::firmware
