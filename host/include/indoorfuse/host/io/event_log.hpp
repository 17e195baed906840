// The event log: one time-ordered format for the simulator, the firmware's SD card, importers
// and replay. Specified in docs/event-log.md.
//
//   # indoorfuse event log v1
//   t_s,type,v1,v2,v3,v4
//   0.000000,quat,1,0,0,0
//   0.000100,accel,0.01,-0.02,9.81,
//   0.012000,advert,b1,-67,,
//   1.000000,scan_end,,,,
//   0.500000,truth_pos,1.25,0.00,,
//   0.545000,truth_step,0.70,,,
#pragma once

#include <cstddef>
#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

#include "indoorfuse/base/quaternion.hpp"
#include "indoorfuse/base/vec3.hpp"
#include "indoorfuse/fusion/event.hpp"
#include "indoorfuse/host/io/site.hpp"

namespace indoorfuse::host {

constexpr const char* kEventLogMagic = "# indoorfuse event log v1";

enum class EventType { kAccel, kGyro, kQuat, kAdvert, kScanEnd, kTruthPos, kTruthStep };

/// "accel", "gyro", "quat", "advert", "scan_end", "truth_pos", "truth_step".
const char* to_string(EventType type);

struct LogEvent {
  double t_s = 0;
  EventType type = EventType::kAccel;
  double v[4] = {0, 0, 0, 0};  ///< accel/gyro: x y z; quat: w x y z; advert: rssi in v[0];
                               ///< truth_pos: x y; truth_step: length
  std::string beacon_id;       ///< advert only
  std::size_t line = 0;        ///< where it was read (0 when made in memory)
};

/// An event made in memory (line 0): values in v1..v4 order.
LogEvent make_event(double t_s, EventType type, double v1 = 0, double v2 = 0, double v3 = 0, double v4 = 0);
/// An advert from `beacon_id` at t_s.
LogEvent make_advert(double t_s, const std::string& beacon_id, double rssi_dbm);

struct EventLog {
  std::string path;
  std::size_t boots = 0;           ///< "# boot" markers: the recorder restarted (times joined).
  std::size_t dropped_events = 0;  ///< Summed "# dropped N events" notes of the recorder.
  std::vector<LogEvent> events;

  bool has_truth() const;
};

/// The engine's event for a log line: accel, gyro, quat and scan_end convert as they are; an
/// advert needs its beacon's index in the site (`beacon_index`, called only for adverts, returns
/// false for a beacon the site does not list, and the InputError names the line). Ground truth
/// (truth_pos, truth_step) is not an engine event: std::nullopt.
template <typename BeaconIndex>
std::optional<fusion::Event> to_engine_event(const LogEvent& e, const std::string& path, BeaconIndex&& beacon_index);

/// The mean accelerometer rate of `events`: (n - 1) / (last - first) over the accel events,
/// or, when the clock jumps (intervals over 10x the median and over 0.5 s), intervals per second
/// over the segments between the jumps; nullopt with fewer than two or no time between them.
std::optional<double> accel_rate_hz(const std::vector<LogEvent>& events);

/// Times a log may hold: |t_s| <= 1e12 s (the engine's microsecond clock reaches 9.2e12).
inline constexpr double kMaxLogTimeS = 1e12;

/// Reads a log; throws InputError with file:line on a missing magic line or header, an unknown
/// type, a wrong field count, non-finite numbers, a time beyond kMaxLogTimeS, an empty beacon
/// id, or time going backwards.
EventLog read_event_log(const std::string& path);

/// Writes events (time order is the caller's; write_event_log sorts stably by time first).
void write_event_log(std::ostream& out, std::vector<LogEvent> events);
void write_event_log_file(const std::string& path, const std::vector<LogEvent>& events);

[[noreturn]] void throw_unknown_beacon(const std::string& path, const LogEvent& e);

template <typename BeaconIndex>
std::optional<fusion::Event> to_engine_event(const LogEvent& e, const std::string& path, BeaconIndex&& beacon_index) {
  const Timestamp t = Timestamp::from_seconds(e.t_s);
  const auto r = [&](int i) { return static_cast<Real>(e.v[i]); };
  switch (e.type) {
    case EventType::kAccel: return fusion::Event::accel(t, {r(0), r(1), r(2)});
    case EventType::kGyro: return fusion::Event::gyro(t, {r(0), r(1), r(2)});
    case EventType::kQuat: return fusion::Event::orientation(t, {r(0), r(1), r(2), r(3)});
    case EventType::kAdvert: {
      std::uint32_t index = 0;
      if (!beacon_index(e.beacon_id, &index)) throw_unknown_beacon(path, e);
      return fusion::Event::advert(t, index, r(0));
    }
    case EventType::kScanEnd: return fusion::Event::scan_end(t);
    case EventType::kTruthPos:
    case EventType::kTruthStep: break;
  }
  return std::nullopt;
}

}  // namespace indoorfuse::host
