// The service's logic without the network: ESPresense messages in, one engine per device,
// Home Assistant / ESPresense-companion messages out. `serve` feeds it from MQTT; tests feed it
// directly. Specified in docs/serve.md.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "indoorfuse/fusion/localizer.hpp"
#include "indoorfuse/ranging/path_loss_fit.hpp"
#include "indoorfuse/host/runtime/replay.hpp"
#include "indoorfuse/host/serve/serve_config.hpp"

namespace indoorfuse::host::serve {

struct OutMessage {
  std::string topic;
  std::string payload;
  bool retain = false;
};

/// What a device's state is saved as on shutdown and restored from on start.
struct DeviceSnapshot {
  std::string id;
  std::string name;
  double x_m = 0, y_m = 0;
  double cov_xx = 0, cov_xy = 0, cov_yy = 0;
  std::string room, floor;
  double last_seen_unix_s = 0;
  std::uint64_t updates = 0;
};

/// Counters: every message in is accepted or rejected with one reason.
struct ServeMetrics {
  std::uint64_t messages_in = 0;
  std::uint64_t accepted = 0;
  std::map<std::string, std::uint64_t> rejected;
  std::uint64_t updates = 0;
  std::uint64_t node_readings = 0;
  std::uint64_t devices_created = 0;
  std::uint64_t devices_dropped = 0;
  std::uint64_t node_calibrations = 0;  ///< Path-loss refits from node-to-node readings.
};

class Tracker {
 public:
  /// Throws InputError when the engine refuses the config's engine settings.
  explicit Tracker(const ServeConfig& config);
  ~Tracker();
  Tracker(const Tracker&) = delete;
  Tracker& operator=(const Tracker&) = delete;

  /// One MQTT message received at `now_s` (seconds on the service's monotonic clock); the
  /// messages to publish are appended to `out`.
  void on_message(const std::string& topic, const std::string& payload, double now_s, std::vector<OutMessage>* out);

  /// Periodic work: fuses the open window of a device that went quiet, publishes `not_home`
  /// after `timeout`, drops devices after `away_timeout`, and the metrics every interval.
  void tick(double now_s, std::vector<OutMessage>* out);

  /// Fuses every open window now (a clean stop).
  void close_windows(double now_s, std::vector<OutMessage>* out);

  /// Metrics as published on metrics_topic().
  std::string metrics_json() const;
  const ServeMetrics& metrics() const { return metrics_; }
  std::size_t devices() const { return devices_.size(); }
  /// Node i's path loss as the engines use it now.
  const ranging::PathLossModel& node_model(std::size_t i) const { return engine_site_->info().beacons[i].model; }

  std::string status_topic() const;
  std::string metrics_topic() const;
  /// Topics `serve` subscribes to.
  std::vector<std::string> subscriptions() const;

  /// Every device's last estimate; `unix_now_s` is the wall clock matching `now_s`.
  std::vector<DeviceSnapshot> snapshot(double now_s, double unix_now_s) const;
  /// Devices seen within away_timeout come back with their last estimate: the engine restarts
  /// there on the next reading.
  void restore(const std::vector<DeviceSnapshot>& devices, double now_s, double unix_now_s);

  /// Rate-limited log sink (at most one line a minute per rejection reason).
  std::function<void(const std::string&)> log;

 private:
  struct Device;
  void reject(const std::string& reason, const std::string& detail, double now_s);
  Device* device_for(const std::string& id, const std::string& name, double now_s);
  /// Fuses the device's open window with a scan end at `at_s` (message time).
  void close_window(Device& d, double at_s, double now_s, std::vector<OutMessage>* out);
  void publish(Device& d, double now_s, std::vector<OutMessage>* out);
  std::string room_at(double x, double y, const std::string& floor_hint, std::string* floor) const;
  void calibrate_node(std::size_t receiver, std::size_t transmitter, double rssi, double now_s);

  ServeConfig config_;
  std::unique_ptr<EngineSite> engine_site_;
  std::map<std::string, std::unique_ptr<Device>> devices_;
  ServeMetrics metrics_;
  std::map<std::string, double> last_logged_;
  std::vector<double> latencies_ms_;  ///< Ring of the last updates' latencies.
  std::size_t latency_next_ = 0;
  double next_metrics_s_ = -1;
  /// Per node: node-to-node samples (distance, RSSI), the newest kNodeSamples, and how many
  /// arrived since its last fit.
  std::vector<std::vector<ranging::RssiDistanceSample>> node_samples_;
  std::vector<std::size_t> node_new_samples_;
};

}  // namespace indoorfuse::host::serve
