#include "indoorfuse/host/io/event_log.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "indoorfuse/host/io/csv.hpp"
#include "indoorfuse/host/io/finite_output.hpp"
#include "indoorfuse/host/io/input_error.hpp"
#include "indoorfuse/host/io/output_file.hpp"

namespace indoorfuse::host {
namespace {

struct TypeInfo {
  EventType type;
  const char* name;
  int numbers;  // numeric fields used after the type (advert: id + 1 number)
};

constexpr TypeInfo kTypes[] = {{EventType::kAccel, "accel", 3},       {EventType::kGyro, "gyro", 3},
                               {EventType::kQuat, "quat", 4},         {EventType::kAdvert, "advert", 1},
                               {EventType::kScanEnd, "scan_end", 0},  {EventType::kTruthPos, "truth_pos", 2},
                               {EventType::kTruthStep, "truth_step", 1}};


std::string format_number(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.9g", v);
  return buf;
}

}  // namespace

const char* to_string(EventType type) {
  for (const TypeInfo& t : kTypes) {
    if (t.type == type) return t.name;
  }
  return "unknown";
}

bool EventLog::has_truth() const {
  return std::any_of(events.begin(), events.end(),
                     [](const LogEvent& e) { return e.type == EventType::kTruthPos; });
}

EventLog read_event_log(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path, 0, "cannot open file");
  EventLog log;
  log.path = path;
  std::string line;
  std::size_t line_no = 0;
  if (!std::getline(in, line)) throw InputError(path, 1, std::string("empty file: expected '") + kEventLogMagic + "'");
  ++line_no;
  if (!line.empty() && line.back() == '\r') line.pop_back();
  if (line != kEventLogMagic) {
    throw InputError(path, 1, std::string("expected the first line '") + kEventLogMagic + "'");
  }
  if (!std::getline(in, line)) throw InputError(path, 2, "expected the header 't_s,type,v1,v2,v3,v4'");
  ++line_no;
  if (split_fields(line) != std::vector<std::string>{"t_s", "type", "v1", "v2", "v3", "v4"}) {
    throw InputError(path, line_no, "expected the header 't_s,type,v1,v2,v3,v4'");
  }
  double last_t = -1e300;
  double offset_s = 0;  // after "# boot": the recorder's clock restarted at 0
  while (std::getline(in, line)) {
    ++line_no;
    const auto first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos) continue;
    if (line[first] == '#') {
      std::string comment = line.substr(first);
      while (!comment.empty() && (comment.back() == '\r' || comment.back() == ' ' || comment.back() == '\t')) comment.pop_back();
      if (comment == "# boot" || comment.rfind("# boot ", 0) == 0) {
        // The receiver restarted and appended: its times start again from 0 and are joined
        // after the last event before the marker (the restart itself counts as no time).
        ++log.boots;
        if (!log.events.empty()) offset_s = log.events.back().t_s;
      } else if (line.compare(first, 10, "# dropped ") == 0) {
        char* end = nullptr;
        const unsigned long long n = std::strtoull(line.c_str() + first + 10, &end, 10);
        if (end != line.c_str() + first + 10 && n < 1000000000ULL) log.dropped_events += static_cast<std::size_t>(n);
      }
      continue;
    }
    bool unterminated = false;
    const std::vector<std::string> f = split_fields(line, ',', &unterminated, 6);
    if (unterminated) throw InputError(path, line_no, "a quoted field has no closing '\"'");
    if (f.size() != 6) {
      throw InputError(path, line_no, "expected 6 fields 't_s,type,v1,v2,v3,v4', found " +
                                          (f.size() > 6 ? std::string("more") : std::to_string(f.size())));
    }
    LogEvent e;
    e.line = line_no;
    e.t_s = offset_s + parse_finite(f[0], path, line_no, "t_s");
    // The engine's clock counts microseconds in 64 bits: 9.2e12 s. A time beyond 1e12 s
    // (31,700 years) is no recording's.
    if (!(std::fabs(e.t_s) <= kMaxLogTimeS)) {
      throw InputError(path, line_no, "t_s beyond +-1e12 s (the engine's clock; no recording spans it)");
    }
    const TypeInfo* info = nullptr;
    for (const TypeInfo& t : kTypes) {
      if (f[1] == t.name) info = &t;
    }
    if (!info) {
      throw InputError(path, line_no, "unknown event type '" + f[1] +
                                          "' (expected accel, gyro, quat, advert, scan_end, truth_pos, truth_step)");
    }
    e.type = info->type;
    std::size_t next = 2;
    if (e.type == EventType::kAdvert) {
      e.beacon_id = f[2];
      if (e.beacon_id.empty()) throw InputError(path, line_no, "advert without a beacon id in v1");
      next = 3;
    }
    for (int k = 0; k < info->numbers; ++k) {
      const std::string column = "v" + std::to_string(next - 1);
      e.v[k] = parse_finite(f[next], path, line_no, column);
      ++next;
    }
    for (std::size_t k = next; k < 6; ++k) {
      if (!f[k].empty()) {
        throw InputError(path, line_no, std::string("field v") + std::to_string(k - 1) + " must be empty for '" + info->name + "'");
      }
    }
    if (e.t_s < last_t) throw InputError(path, line_no, "time goes backwards");
    last_t = e.t_s;
    log.events.push_back(std::move(e));
  }
  return log;
}

void write_event_log(std::ostream& out, std::vector<LogEvent> events) {
  for (const LogEvent& e : events) {  // all checked before the first line is written
    char at[64];
    std::snprintf(at, sizeof at, " of the %s event at t = %.6g s", to_string(e.type), e.t_s);
    require_finite(e.t_s, std::string("the time") + at, e.line);
    for (int k = 0; k < 4; ++k) require_finite(e.v[k], "v" + std::to_string(k + 1) + at, e.line);
  }
  std::stable_sort(events.begin(), events.end(),
                   [](const LogEvent& a, const LogEvent& b) { return a.t_s < b.t_s; });
  out << kEventLogMagic << "\nt_s,type,v1,v2,v3,v4\n";
  char t[32];
  for (const LogEvent& e : events) {
    std::snprintf(t, sizeof t, "%.6f", e.t_s);
    out << t << ',' << to_string(e.type);
    int numbers = 0;
    for (const TypeInfo& ti : kTypes) {
      if (ti.type == e.type) numbers = ti.numbers;
    }
    int used = 0;
    if (e.type == EventType::kAdvert) {
      out << ',' << quote_field(e.beacon_id);  // ids may hold commas or quotes (RFC 4180)
      ++used;
    }
    for (int k = 0; k < numbers; ++k, ++used) out << ',' << format_number(e.v[k]);
    for (; used < 4; ++used) out << ',';
    out << '\n';
  }
}

void write_event_log_file(const std::string& path, const std::vector<LogEvent>& events) {
  OutputFile file(path);
  write_event_log(file.stream(), events);
  file.commit();
}

LogEvent make_event(double t_s, EventType type, double v1, double v2, double v3, double v4) {
  LogEvent e;
  e.t_s = t_s;
  e.type = type;
  e.v[0] = v1;
  e.v[1] = v2;
  e.v[2] = v3;
  e.v[3] = v4;
  return e;
}

LogEvent make_advert(double t_s, const std::string& beacon_id, double rssi_dbm) {
  LogEvent e = make_event(t_s, EventType::kAdvert, rssi_dbm);
  e.beacon_id = beacon_id;
  return e;
}

void throw_unknown_beacon(const std::string& path, const LogEvent& e) {
  throw InputError(path, e.line, "advert from beacon '" + e.beacon_id + "', which the site does not list");
}

std::optional<double> accel_rate_hz(const std::vector<LogEvent>& events) {
  std::vector<double> t;
  for (const LogEvent& e : events) {
    if (e.type == EventType::kAccel) t.push_back(e.t_s);
  }
  if (t.size() < 2 || !(t.back() > t.front())) return std::nullopt;
  // A clock that jumps (a device that slept, a log glued from two) leaves intervals far longer
  // than the sampling period: the rate is taken over the segments between them, not over the
  // whole span (which an hour's jump would turn into a rate the step filter cannot have).
  std::vector<double> dt;
  dt.reserve(t.size() - 1);
  for (std::size_t i = 1; i < t.size(); ++i) dt.push_back(t[i] - t[i - 1]);
  std::vector<double> sorted = dt;
  std::nth_element(sorted.begin(), sorted.begin() + static_cast<std::ptrdiff_t>(sorted.size() / 2), sorted.end());
  const double median = sorted[sorted.size() / 2];
  const double gap = std::max(10 * median, 0.5);  // no sampling period is half a second
  double covered = 0;
  std::size_t intervals = 0;
  for (double d : dt) {
    if (d > gap) continue;
    covered += d;
    ++intervals;
  }
  if (intervals == dt.size()) return static_cast<double>(t.size() - 1) / (t.back() - t.front());
  if (intervals == 0 || !(covered > 0)) return std::nullopt;
  return static_cast<double>(intervals) / covered;
}

}  // namespace indoorfuse::host
