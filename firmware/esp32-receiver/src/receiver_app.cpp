#include "receiver_app.hpp"

#include <cstdio>
#include <cstring>

namespace indoorfuse::firmware {
namespace {

/// RAII holder for the app's lock (xSemaphoreTake / xSemaphoreGive on the device).
class Held {
 public:
  explicit Held(Lock& l) : l_(l) { l_.lock(); }
  ~Held() { l_.unlock(); }
  Held(const Held&) = delete;
  Held& operator=(const Held&) = delete;

 private:
  Lock& l_;
};

}  // namespace

ReceiverApp::ReceiverApp(const ReceiverConfig& config, fusion::Localizer& engine, Lock& lock,
                         Clock& clock, Storage* storage)
    : config_(config), engine_(engine), lock_(lock), clock_(clock), storage_(storage) {
  if (config_.max_results_per_window > 128) config_.max_results_per_window = 128;
}

int ReceiverApp::beacon_index(const char* id) const {
  for (std::size_t i = 0; i < config_.beacon_count; ++i) {
    if (config_.beacon_ids && config_.beacon_ids[i] && std::strcmp(config_.beacon_ids[i], id) == 0) return static_cast<int>(i);
  }
  return -1;
}

void ReceiverApp::log_line(const char* line, int length) {
  if (!storage_ || length <= 0) return;
  if (!header_written_) {
    // A new log starts with the header; a log that holds a run already gets a boot marker.
    static const char kHeader[] = "# indoorfuse event log v1\nt_s,type,v1,v2,v3,v4\n";
    static const char kBoot[] = "# boot\n";
    const bool fresh = storage_->empty();
    const char* first = fresh ? kHeader : kBoot;
    const std::size_t n = fresh ? sizeof kHeader - 1 : sizeof kBoot - 1;
    std::memcpy(log_buffer_ + log_used_, first, n);
    log_used_ += n;
    header_written_ = true;
  }
  const auto len = static_cast<std::size_t>(length);
  if (log_used_ + len > kLogBufferBytes) {
    ++stats_.log_dropped;
    ++dropped_pending_;
    return;
  }
  std::memcpy(log_buffer_ + log_used_, line, len);
  log_used_ += len;
}

void ReceiverApp::flush_log() {
  if (!storage_) return;
  Held held(lock_);
  if (log_used_ > 0 && !storage_->write(log_buffer_, log_used_)) ++stats_.log_errors;
  log_used_ = 0;
  if (dropped_pending_ > 0) {
    char note[48];
    const int n = std::snprintf(note, sizeof note, "# dropped %lu events\n", static_cast<unsigned long>(dropped_pending_));
    if (!storage_->write(note, static_cast<std::size_t>(n))) ++stats_.log_errors;
    dropped_pending_ = 0;
  }
  if (!storage_->flush()) ++stats_.log_errors;
  ++stats_.log_flushes;
}

void ReceiverApp::log_event(const char* type, Timestamp t, const char* id, const float* v, int count) {
  if (!storage_) return;
  char line[160];
  const long long us = static_cast<long long>(t.us());
  int n = std::snprintf(line, sizeof line, "%lld.%06lld,%s", us / 1000000, us % 1000000, type);
  int fields = 0;
  if (id) {
    n += std::snprintf(line + n, sizeof line - static_cast<std::size_t>(n), ",%s", id);
    ++fields;
  }
  for (int i = 0; i < count; ++i, ++fields) {
    n += std::snprintf(line + n, sizeof line - static_cast<std::size_t>(n), ",%.9g", static_cast<double>(v[i]));  // exact for float
  }
  for (; fields < 4; ++fields) n += std::snprintf(line + n, sizeof line - static_cast<std::size_t>(n), ",");
  n += std::snprintf(line + n, sizeof line - static_cast<std::size_t>(n), "\n");
  log_line(line, n);
}

void ReceiverApp::ble_task_iteration(BleScanner& scanner) {
  const std::size_t n = scanner.scan_window(results_, config_.max_results_per_window);
  Held held(lock_);
  ++stats_.windows;
  for (std::size_t i = 0; i < n; ++i) {
    results_[i].id[sizeof results_[i].id - 1] = '\0';
    const int index = beacon_index(results_[i].id);
    if (index < 0) {
      ++stats_.adverts_ignored;
      continue;
    }
    const Timestamp t = clock_.now();
    if (engine_.on_event(fusion::Event::advert(t, static_cast<std::uint32_t>(index), results_[i].rssi_dbm)) != Status::kOk) {
      ++stats_.refused;
      continue;
    }
    ++stats_.adverts_used;
    log_event("advert", t, results_[i].id, &results_[i].rssi_dbm, 1);
  }
  const Timestamp t = clock_.now();
  if (engine_.on_event(fusion::Event::scan_end(t)) == Status::kOk) {
    log_event("scan_end", t, nullptr, nullptr, 0);
  } else {
    ++stats_.refused;
  }
}

std::size_t ReceiverApp::imu_task_iteration(Imu& imu) {
  std::size_t count = 0;
  ImuReading r;
  while (imu.read(&r)) {
    Held held(lock_);
    const Timestamp t = clock_.now();
    float v[4] = {0, 0, 0, 0};
    const char* type = "accel";
    fusion::Event event = fusion::Event::accel(t, r.vector);
    switch (r.kind) {
      case ImuReading::Kind::kAccel:
        v[0] = r.vector.x, v[1] = r.vector.y, v[2] = r.vector.z;
        break;
      case ImuReading::Kind::kGyro:
        event = fusion::Event::gyro(t, r.vector);
        type = "gyro";
        v[0] = r.vector.x, v[1] = r.vector.y, v[2] = r.vector.z;
        break;
      case ImuReading::Kind::kQuaternion:
        event = fusion::Event::orientation(t, r.q);
        type = "quat";
        v[0] = r.q.w, v[1] = r.q.x, v[2] = r.q.y, v[3] = r.q.z;
        break;
    }
    const Status st = engine_.on_event(event);
    ++count;
    ++stats_.imu_samples;
    if (st != Status::kOk) {
      ++stats_.refused;
      continue;
    }
    log_event(type, t, nullptr, v, r.kind == ImuReading::Kind::kQuaternion ? 4 : 3);
  }
  return count;
}

bool ReceiverApp::latest(fusion::Estimate* out) {
  Held held(lock_);
  *out = engine_.estimate();
  return engine_.diagnostics().events > 0;
}

int ReceiverApp::format_estimate(const fusion::Estimate& e, char* buffer, std::size_t size) {
  return std::snprintf(buffer, size, "%.3f,%.3f,%.3f,%s\n", e.t.seconds(), static_cast<double>(e.x_m),
                       static_cast<double>(e.y_m), to_string(e.status));
}

ReceiverStats ReceiverApp::stats() {
  Held held(lock_);
  return stats_;
}

}  // namespace indoorfuse::firmware
