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
#include <fstream>
#include <initializer_list>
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

enum class EventType {
  kAccel,
  kGyro,
  kQuat,
  kAdvert,
  kScanEnd,
  kTruthPos,
  kTruthStep,
  kPressure,
  kTruthFloor,
  kMagnetometer
};

/// "accel", "gyro", "quat", "advert", "scan_end", "truth_pos", "truth_step", "pressure",
/// "truth_floor", "magnetometer".
const char* to_string(EventType type);

struct LogEvent {
  double t_s = 0;
  EventType type = EventType::kAccel;
  double v[4] = {0, 0, 0, 0};  ///< accel/gyro: x y z; quat: w x y z; advert: rssi in v[0];
                               ///< truth_pos: x y; truth_step: length; pressure: hPa;
                               ///< truth_floor: floor; magnetometer: x y z [uT]
  std::string beacon_id;       ///< advert only
  std::size_t line = 0;        ///< where it was read (0 when made in memory)
};

/// An event made in memory (line 0): values in v1..v4 order.
LogEvent make_event(double t_s, EventType type, double v1 = 0, double v2 = 0, double v3 = 0,
                    double v4 = 0);
/// An advert from `beacon_id` at t_s.
LogEvent make_advert(double t_s, const std::string& beacon_id, double rssi_dbm);

struct EventLog {
  std::string path;
  std::size_t boots = 0;           ///< "# boot" markers: the recorder restarted (times joined).
  std::size_t dropped_events = 0;  ///< Summed "# dropped N events" notes of the recorder.
  std::vector<LogEvent> events;

  bool has_truth() const;
  /// Whether it has truth_floor events (a floor to score against).
  bool has_truth_floor() const;
};

/// The engine's event for a log line: accel, gyro, quat, scan_end, pressure and magnetometer
/// convert as they are; an
/// advert needs its beacon's index in the site (`beacon_index`, called only for adverts, returns
/// false for a beacon the site does not list, and the InputError names the line). Ground truth
/// (truth_pos, truth_step, truth_floor) is not an engine event: std::nullopt.
template <typename BeaconIndex>
std::optional<fusion::Event> to_engine_event(const LogEvent& e, const std::string& path,
                                             BeaconIndex&& beacon_index);

/// The mean accelerometer rate of `events`: (n - 1) / (last - first) over the accel events,
/// or, when the clock jumps (intervals over 10x the median and over 0.5 s), intervals per second
/// over the segments between the jumps; nullopt with fewer than two or no time between them.
std::optional<double> accel_rate_hz(const std::vector<LogEvent>& events);

/// Times a log may hold: |t_s| <= 1e12 s (the engine's microsecond clock reaches 9.2e12).
inline constexpr double kMaxLogTimeS = 1e12;

/// A log read one event at a time, in memory that does not grow with the log: a line buffer,
/// fields as views into it, the advert's id in the caller's LogEvent (its storage reused).
/// The same checks and errors as read_event_log, which is this reader collecting its events.
class EventLogReader {
 public:
  /// Opens `path` and checks the magic line and header (InputError otherwise).
  explicit EventLogReader(const std::string& path);
  /// The next event into *e; false at the end of the log. InputError with file:line on a bad line.
  bool next(LogEvent* e);
  /// Parse the values (v1..v4, the advert's id) of these types only; the others come with
  /// their time and type alone, unchecked beyond that (a first pass that needs the times of
  /// some events and the values of others reads a log several times faster). Default: all.
  void values_only_for(std::initializer_list<EventType> types);
  const std::string& path() const { return path_; }
  std::size_t boots() const { return boots_; }
  std::size_t dropped_events() const { return dropped_; }

 private:
  void comment(std::string_view text);
  /// The next line (without its '\n') into *line, a view valid until the next call; false at
  /// the end. Lines are cut from a block buffer (constant memory, whatever the log's length).
  bool next_line(std::string_view* line);

  std::string path_;
  std::ifstream in_;
  std::vector<char> buf_;  ///< Read blocks; [pos_, len_) not yet returned.
  std::size_t pos_ = 0, len_ = 0;
  bool eof_ = false;
  std::string scratch_;  ///< Unquoted fields.
  std::size_t line_no_ = 0;
  std::size_t boots_ = 0;
  std::size_t dropped_ = 0;
  double last_t_ = -1e300;  ///< Of the last event, for the time order and "# boot".
  bool any_ = false;
  double offset_s_ = 0;         ///< After "# boot": the recorder's clock restarted at 0.
  unsigned values_mask_ = ~0u;  ///< Bit (1 << type): parse that type's values.
};

/// The accelerometer rate as accel_rate_hz computes it, fed one time at a time in constant
/// memory: the median interval (which finds the clock's jumps) is taken over the first
/// kMedianIntervals intervals, every later interval is classified as it comes.
class AccelRateEstimator {
 public:
  static constexpr std::size_t kMedianIntervals = 4096;
  void add(double t_s);
  std::optional<double> rate_hz() const;

 private:
  static void classify(double dt, double gap_s, std::size_t* intervals, double* covered);
  std::vector<double> first_;  ///< Up to kMedianIntervals + 1 times, then frozen.
  double gap_s_ = 0;           ///< Set when first_ is full.
  std::size_t count_ = 0;
  double t_first_ = 0, t_last_ = 0;
  std::size_t later_intervals_ = 0;  ///< Intervals after first_, within gap_s_.
  std::size_t later_all_ = 0;
  double later_covered_ = 0;
};

/// Reads a log; throws InputError with file:line on a missing magic line or header, an unknown
/// type, a wrong field count, non-finite numbers, a time beyond kMaxLogTimeS, an empty beacon
/// id, or time going backwards.
EventLog read_event_log(const std::string& path);

/// Writes events (time order is the caller's; write_event_log sorts stably by time first).
void write_event_log(std::ostream& out, std::vector<LogEvent> events);
void write_event_log_file(const std::string& path, const std::vector<LogEvent>& events);

[[noreturn]] void throw_unknown_beacon(const std::string& path, const LogEvent& e);

template <typename BeaconIndex>
std::optional<fusion::Event> to_engine_event(const LogEvent& e, const std::string& path,
                                             BeaconIndex&& beacon_index) {
  const Timestamp t = Timestamp::from_seconds(e.t_s);
  const auto r = [&](int i) { return static_cast<Real>(e.v[i]); };
  switch (e.type) {
    case EventType::kAccel:
      return fusion::Event::accel(t, {r(0), r(1), r(2)});
    case EventType::kGyro:
      return fusion::Event::gyro(t, {r(0), r(1), r(2)});
    case EventType::kQuat:
      return fusion::Event::orientation(t, {r(0), r(1), r(2), r(3)});
    case EventType::kAdvert: {
      std::uint32_t index = 0;
      if (!beacon_index(e.beacon_id, &index)) throw_unknown_beacon(path, e);
      return fusion::Event::advert(t, index, r(0));
    }
    case EventType::kScanEnd:
      return fusion::Event::scan_end(t);
    case EventType::kPressure:
      return fusion::Event::pressure(t, r(0));
    case EventType::kMagnetometer:
      return fusion::Event::magnetometer(t, Vec3{r(0), r(1), r(2)});
    case EventType::kTruthPos:
    case EventType::kTruthStep:
    case EventType::kTruthFloor:
      break;
  }
  return std::nullopt;
}

}  // namespace indoorfuse::host
