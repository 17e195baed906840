#include "indoorfuse/host/io/event_log.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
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
  std::string_view name;
  int numbers;  // numeric fields used after the type (advert: id + 1 number)
};

constexpr TypeInfo kTypes[] = {{EventType::kAccel, "accel", 3},
                               {EventType::kGyro, "gyro", 3},
                               {EventType::kQuat, "quat", 4},
                               {EventType::kAdvert, "advert", 1},
                               {EventType::kScanEnd, "scan_end", 0},
                               {EventType::kTruthPos, "truth_pos", 2},
                               {EventType::kTruthStep, "truth_step", 1},
                               {EventType::kPressure, "pressure", 1},
                               {EventType::kTruthFloor, "truth_floor", 1},
                               {EventType::kMagnetometer, "magnetometer", 3}};

const TypeInfo* find_type(std::string_view name) {
  for (const TypeInfo& t : kTypes) {
    if (name == t.name) return &t;
  }
  return nullptr;
}

std::string format_number(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.9g", v);
  return buf;
}

}  // namespace

const char* to_string(EventType type) {
  for (const TypeInfo& t : kTypes) {
    if (t.type == type) return t.name.data();  // (the literals are NUL-terminated)
  }
  return "unknown";
}

bool EventLog::has_truth_floor() const {
  return std::any_of(events.begin(), events.end(),
                     [](const LogEvent& e) { return e.type == EventType::kTruthFloor; });
}

bool EventLog::has_truth() const {
  return std::any_of(events.begin(), events.end(),
                     [](const LogEvent& e) { return e.type == EventType::kTruthPos; });
}

EventLogReader::EventLogReader(const std::string& path)
    : path_(path), in_(path, std::ios::binary), buf_(1 << 16) {
  if (!in_) throw InputError(path, 0, "cannot open file");
  std::string_view line;
  if (!next_line(&line))
    throw InputError(path, 1, std::string("empty file: expected '") + kEventLogMagic + "'");
  ++line_no_;
  if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
  if (line != kEventLogMagic) {
    throw InputError(path, 1, std::string("expected the first line '") + kEventLogMagic + "'");
  }
  if (!next_line(&line)) throw InputError(path, 2, "expected the header 't_s,type,v1,v2,v3,v4'");
  ++line_no_;
  if (split_fields(line) != std::vector<std::string>{"t_s", "type", "v1", "v2", "v3", "v4"}) {
    throw InputError(path, line_no_, "expected the header 't_s,type,v1,v2,v3,v4'");
  }
}

bool EventLogReader::next_line(std::string_view* line) {
  while (true) {
    const char* const begin = buf_.data() + pos_;
    const void* const nl = std::memchr(begin, '\n', len_ - pos_);
    if (nl != nullptr) {
      const char* const at = static_cast<const char*>(nl);
      *line = std::string_view(begin, static_cast<std::size_t>(at - begin));
      pos_ += line->size() + 1;
      return true;
    }
    if (eof_) {
      if (pos_ == len_) return false;
      *line = std::string_view(begin, len_ - pos_);  // the last line, without a '\n'
      pos_ = len_;
      return true;
    }
    // The unfinished line to the front, the buffer doubled if it alone fills it, a block more.
    std::memmove(buf_.data(), begin, len_ - pos_);
    len_ -= pos_;
    pos_ = 0;
    if (len_ == buf_.size()) buf_.resize(buf_.size() * 2);
    const std::streamsize got =
        in_.rdbuf()->sgetn(buf_.data() + len_, static_cast<std::streamsize>(buf_.size() - len_));
    if (got <= 0) {
      eof_ = true;
    } else {
      len_ += static_cast<std::size_t>(got);
    }
  }
}

void EventLogReader::comment(std::string_view text) {
  while (!text.empty() && (text.back() == '\r' || text.back() == ' ' || text.back() == '\t'))
    text.remove_suffix(1);
  if (text == "# boot" || text.substr(0, 7) == "# boot ") {
    // The receiver restarted and appended: its times start again from 0 and are joined after
    // the last event before the marker (the restart itself counts as no time).
    ++boots_;
    if (any_) offset_s_ = last_t_;
  } else if (text.substr(0, 10) == "# dropped ") {
    const std::string count(text.substr(10));
    char* end = nullptr;
    const unsigned long long n = std::strtoull(count.c_str(), &end, 10);
    if (end != count.c_str() && n < 1000000000ULL) dropped_ += static_cast<std::size_t>(n);
  }
}

void EventLogReader::values_only_for(std::initializer_list<EventType> types) {
  values_mask_ = 0;
  for (EventType t : types) values_mask_ |= 1u << static_cast<unsigned>(t);
}

bool EventLogReader::next(LogEvent* e) {
  static const std::string kColumns[] = {"v1", "v2", "v3", "v4"};
  std::string_view line;
  while (next_line(&line)) {
    ++line_no_;
    const auto first = line.find_first_not_of(" \t\r");
    if (first == std::string_view::npos) continue;
    if (line[first] == '#') {
      comment(line.substr(first));
      continue;
    }
    bool unterminated = false;
    std::string_view f[7];
    // A pass that wants some types' values only splits the time and the type first (the rest
    // stays one field) and the whole line only for those types.
    bool whole = values_mask_ == ~0u;
    std::size_t fields = split_fields_into(line, f, whole ? 6 : 2, &scratch_, &unterminated);
    if (!whole && fields == 3) {
      const TypeInfo* t = find_type(f[1]);
      if (t != nullptr && (values_mask_ & (1u << static_cast<unsigned>(t->type)))) {
        fields = split_fields_into(line, f, 6, &scratch_, &unterminated);
        whole = true;
      }
    }
    if (unterminated) throw InputError(path_, line_no_, "a quoted field has no closing '\"'");
    if (whole ? fields != 6 : fields < 3) {
      throw InputError(path_, line_no_,
                       "expected 6 fields 't_s,type,v1,v2,v3,v4', found " +
                           (fields > 6 ? std::string("more") : std::to_string(fields)));
    }
    e->line = line_no_;
    e->t_s = offset_s_ + parse_finite(f[0], path_, line_no_, "t_s");
    // The engine's clock counts microseconds in 64 bits: 9.2e12 s. A time beyond 1e12 s
    // (31,700 years) is no recording's.
    if (!(std::fabs(e->t_s) <= kMaxLogTimeS)) {
      throw InputError(path_, line_no_,
                       "t_s beyond +-1e12 s (the engine's clock; no recording spans it)");
    }
    const TypeInfo* info = find_type(f[1]);
    if (!info) {
      throw InputError(
          path_, line_no_,
          "unknown event type '" + std::string(f[1]) +
              "' (expected accel, gyro, quat, advert, scan_end, truth_pos, truth_step)");
    }
    e->type = info->type;
    if (!(values_mask_ & (1u << static_cast<unsigned>(e->type)))) {
      for (double& v : e->v) v = 0;
      e->beacon_id.clear();
      if (e->t_s < last_t_) throw InputError(path_, line_no_, "time goes backwards");
      last_t_ = e->t_s;
      any_ = true;
      return true;
    }
    std::size_t next = 2;
    if (e->type == EventType::kAdvert) {
      e->beacon_id.assign(f[2].data(), f[2].size());
      if (e->beacon_id.empty())
        throw InputError(path_, line_no_, "advert without a beacon id in v1");
      next = 3;
    } else {
      e->beacon_id.clear();
    }
    for (int k = 0; k < 4; ++k) e->v[k] = 0;
    for (int k = 0; k < info->numbers; ++k) {
      e->v[k] = parse_finite(f[next], path_, line_no_, kColumns[next - 2]);
      ++next;
    }
    for (std::size_t k = next; k < 6; ++k) {
      if (!f[k].empty()) {
        throw InputError(path_, line_no_,
                         std::string("field v") + std::to_string(k - 1) + " must be empty for '" +
                             std::string(info->name) + "'");
      }
    }
    if (e->t_s < last_t_) throw InputError(path_, line_no_, "time goes backwards");
    last_t_ = e->t_s;
    any_ = true;
    return true;
  }
  return false;
}

EventLog read_event_log(const std::string& path) {
  EventLogReader reader(path);
  EventLog log;
  log.path = path;
  LogEvent e;
  while (reader.next(&e)) log.events.push_back(e);
  log.boots = reader.boots();
  log.dropped_events = reader.dropped_events();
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
  throw InputError(path, e.line,
                   "advert from beacon '" + e.beacon_id + "', which the site does not list");
}

// A clock that jumps (a device that slept, a log glued from two) leaves intervals far longer
// than the sampling period: the rate is taken over the segments between them, not over the
// whole span (which an hour's jump would turn into a rate the step filter cannot have).
void AccelRateEstimator::classify(double dt, double gap_s, std::size_t* intervals,
                                  double* covered) {
  if (dt > gap_s) return;
  *covered += dt;
  ++*intervals;
}

void AccelRateEstimator::add(double t_s) {
  if (count_ == 0) t_first_ = t_s;
  ++count_;
  if (first_.size() <= kMedianIntervals) {
    first_.push_back(t_s);
    if (first_.size() == kMedianIntervals + 1) {  // full: the median interval is fixed from now on
      std::vector<double> dt;
      for (std::size_t i = 1; i < first_.size(); ++i) dt.push_back(first_[i] - first_[i - 1]);
      std::nth_element(dt.begin(), dt.begin() + static_cast<std::ptrdiff_t>(dt.size() / 2),
                       dt.end());
      gap_s_ = std::max(10 * dt[dt.size() / 2], 0.5);  // no sampling period is half a second
    }
  } else {
    ++later_all_;
    classify(t_s - t_last_, gap_s_, &later_intervals_, &later_covered_);
  }
  t_last_ = t_s;
}

std::optional<double> AccelRateEstimator::rate_hz() const {
  if (count_ < 2 || !(t_last_ > t_first_)) return std::nullopt;
  std::vector<double> dt;
  dt.reserve(first_.size() - 1);
  for (std::size_t i = 1; i < first_.size(); ++i) dt.push_back(first_[i] - first_[i - 1]);
  double gap_s = gap_s_;
  if (first_.size() <= kMedianIntervals) {  // not full yet: the median of what there is
    std::vector<double> sorted = dt;
    std::nth_element(sorted.begin(),
                     sorted.begin() + static_cast<std::ptrdiff_t>(sorted.size() / 2), sorted.end());
    gap_s = std::max(10 * sorted[sorted.size() / 2], 0.5);
  }
  std::size_t intervals = later_intervals_;
  double covered = 0;
  for (double d : dt) classify(d, gap_s, &intervals, &covered);
  covered += later_covered_;
  if (intervals == dt.size() + later_all_)
    return static_cast<double>(count_ - 1) / (t_last_ - t_first_);
  if (intervals == 0 || !(covered > 0)) return std::nullopt;
  return static_cast<double>(intervals) / covered;
}

std::optional<double> accel_rate_hz(const std::vector<LogEvent>& events) {
  AccelRateEstimator rate;
  for (const LogEvent& e : events) {
    if (e.type == EventType::kAccel) rate.add(e.t_s);
  }
  return rate.rate_hz();
}

}  // namespace indoorfuse::host
