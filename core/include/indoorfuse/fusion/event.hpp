// What the engine consumes: one timestamped event type for every sensor.
//
// An Event is a tagged union (heap-free, trivially copyable, 40 bytes with float, 48 with
// double): its kind says which payload is live, and the accessors return nullptr for any other,
// so a reader cannot take a gyro sample for an accelerometer one. Units and frames are in the
// field names:
//   accel        accel_body_mps2  specific force in the body frame, gravity included [m/s^2]
//   gyro         gyro_body_rps    angular rate in the body frame [rad/s]
//   orientation  ref_q_body       unit quaternion rotating body vectors into the sensor's
//                                 reference frame (the BNO085's game rotation vector)
//   advert       beacon_index     index into SiteInfo::beacons; rssi_dbm the received power
//   scan_end     (no payload)     the end of a BLE scan window: the radio is evaluated here
//   pressure     pressure_hpa     barometric pressure [hPa]
//   magnetometer field_body_ut    the calibrated magnetic field in the body frame [uT]
// Localizer::on_event is the one place where an event is dispatched; replay, the threaded
// runtime, the device image and the ESP32 receiver all build Events and call it.
#pragma once

#include <cstdint>

#include "indoorfuse/base/quaternion.hpp"
#include "indoorfuse/base/real.hpp"
#include "indoorfuse/base/time.hpp"
#include "indoorfuse/base/vec3.hpp"

namespace indoorfuse::fusion {

enum class EventKind : unsigned char { kAccel, kGyro, kOrientation, kAdvert, kScanEnd, kPressure, kMagnetometer };

/// "accel", "gyro", "orientation", "advert", "scan_end", "pressure", "magnetometer".
const char* to_string(EventKind kind);

struct AccelSample {
  Vec3 accel_body_mps2;
};
struct GyroSample {
  Vec3 gyro_body_rps;
};
struct OrientationSample {
  Quaternion ref_q_body;
};
struct AdvertSample {
  std::uint32_t beacon_index = 0;
  Real rssi_dbm = 0;
};
struct PressureSample {
  Real pressure_hpa = 0;  ///< Barometric pressure (hPa = mbar).
};
struct MagnetometerSample {
  Vec3 field_body_ut;
};

class Event {
 public:
  static Event accel(Timestamp t, const Vec3& accel_body_mps2) {
    Event e(t, EventKind::kAccel);
    e.payload_.accel.accel_body_mps2 = accel_body_mps2;
    return e;
  }
  static Event gyro(Timestamp t, const Vec3& gyro_body_rps) {
    Event e(t, EventKind::kGyro);
    e.payload_.gyro.gyro_body_rps = gyro_body_rps;
    return e;
  }
  static Event orientation(Timestamp t, const Quaternion& ref_q_body) {
    Event e(t, EventKind::kOrientation);
    e.payload_.orientation.ref_q_body = ref_q_body;
    return e;
  }
  static Event advert(Timestamp t, std::uint32_t beacon_index, Real rssi_dbm) {
    Event e(t, EventKind::kAdvert);
    e.payload_.advert.beacon_index = beacon_index;
    e.payload_.advert.rssi_dbm = rssi_dbm;
    return e;
  }
  static Event scan_end(Timestamp t) { return Event(t, EventKind::kScanEnd); }
  static Event pressure(Timestamp t, Real pressure_hpa) {
    Event e(t, EventKind::kPressure);
    e.payload_.pressure.pressure_hpa = pressure_hpa;
    return e;
  }

  static Event magnetometer(Timestamp t, const Vec3& field_body_ut) {
    Event e(t, EventKind::kMagnetometer);
    e.payload_.magnetometer.field_body_ut = field_body_ut;
    return e;
  }

  Timestamp t() const { return t_; }
  /// The same event at another time (a runtime stamping events from its own clock).
  Event at(Timestamp t) const {
    Event e = *this;
    e.t_ = t;
    return e;
  }
  EventKind kind() const { return kind_; }

  /// The payload when the event is of that kind, else nullptr.
  const AccelSample* as_accel() const { return kind_ == EventKind::kAccel ? &payload_.accel : nullptr; }
  const GyroSample* as_gyro() const { return kind_ == EventKind::kGyro ? &payload_.gyro : nullptr; }
  const OrientationSample* as_orientation() const {
    return kind_ == EventKind::kOrientation ? &payload_.orientation : nullptr;
  }
  const AdvertSample* as_advert() const { return kind_ == EventKind::kAdvert ? &payload_.advert : nullptr; }
  const PressureSample* as_pressure() const { return kind_ == EventKind::kPressure ? &payload_.pressure : nullptr; }
  const MagnetometerSample* as_magnetometer() const {
    return kind_ == EventKind::kMagnetometer ? &payload_.magnetometer : nullptr;
  }

 private:
  Event(Timestamp t, EventKind kind) : t_(t), kind_(kind) {}

  union Payload {
    Payload() : accel() {}
    AccelSample accel;
    GyroSample gyro;
    OrientationSample orientation;
    AdvertSample advert;
    PressureSample pressure;
    MagnetometerSample magnetometer;
  };

  Timestamp t_;
  EventKind kind_;
  Payload payload_;
};

}  // namespace indoorfuse::fusion
