// `indoorfuse serve`'s configuration: an ESPresense-companion config.yaml read unchanged, plus
// an optional `indoorfuse:` section (or --engine-config) for what is indoorfuse's own.
// Specified in docs/serve.md.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "indoorfuse/fusion/localizer.hpp"
#include "indoorfuse/host/io/site.hpp"

namespace indoorfuse::host::serve {

struct MqttSettings {
  std::string host = "localhost";
  int port = 1883;
  bool ssl = false;
  std::string username;
  std::string password;
  std::string client_id = "indoorfuse";
  std::string discovery_topic = "homeassistant";
  // indoorfuse.mqtt: TLS files (the companion's section has only `ssl`).
  std::string ca_file;    ///< Empty with ssl: the system's CA folder /etc/ssl/certs.
  std::string cert_file;  ///< Client certificate (optional, with key_file).
  std::string key_file;
  int keepalive_s = 30;
};

struct Point2 {
  double x = 0, y = 0;
};

struct Room {
  std::string name;
  std::vector<Point2> polygon;
};

struct Floor {
  std::string id;
  std::string name;
  bool has_bounds = false;
  double min_x = 0, min_y = 0, min_z = 0, max_x = 0, max_y = 0, max_z = 0;
  std::vector<Room> rooms;
};

struct Node {
  std::string id;    ///< Topic id: the config's `id`, else the name in lower case, non-alphanumerics as '_'.
  std::string name;
  double x = 0, y = 0, z = 0;
  std::vector<std::string> floors;
  /// indoorfuse.nodes.<id>: path loss of this receiver (else indoorfuse.path_loss).
  std::optional<double> rssi_at_1m_dbm, path_loss_exponent, shadowing_sigma_db;
};

/// A `devices` / `exclude_devices` entry: glob patterns (`*`, `?`) on the id and/or the name.
struct DevicePattern {
  std::string id;
  std::string name;
};

struct ServeConfig {
  std::string path;
  MqttSettings mqtt;
  std::vector<Floor> floors;
  std::vector<Node> nodes;
  std::vector<DevicePattern> devices;          ///< Empty: every device.
  std::vector<DevicePattern> exclude_devices;
  double timeout_s = 30;        ///< No reading for this long: the device is stale (state `not_home`).
  double away_timeout_s = 120;  ///< No reading for this long: the device is dropped.

  // indoorfuse: section.
  fusion::LocalizerConfig engine;  ///< Default: the kf preset (RSSI only, a few KB per device).
  std::string input_prefix = "espresense";             ///< Subscribes to <input_prefix>/devices/#, /rooms/#.
  std::string output_prefix = "espresense/companion";  ///< State and attribute topics.
  std::string unique_id_prefix = "indoorfuse";         ///< Home Assistant unique_id prefix.
  double window_s = 1;          ///< A device's readings are fused once per window.
  std::size_t max_devices = 2000;
  double metrics_interval_s = 10;
  std::string state_file;       ///< SQLite snapshot (empty: none).
  bool node_calibration = false;
  int room_hold_updates = 2;    ///< A new room is published after this many updates in it.
  double default_rssi_at_1m_dbm = -59;
  double default_path_loss_exponent = 2;
  std::optional<double> default_shadowing_sigma_db;

  /// One per key read but not used, in file order ("config.yaml: `gps` is not used ...").
  std::vector<std::string> warnings;

  /// The nodes as the engine's site (beacon i = nodes[i]); bounds: the floors' union.
  Site site() const;
  /// Index of the node with this topic id, or npos.
  std::size_t find_node(const std::string& id) const;
  static constexpr std::size_t npos = static_cast<std::size_t>(-1);
};

/// Reads config.yaml; `engine_config` (a JSON file as `run --config` takes) overrides the
/// section's engine settings. Throws InputError with file:line on malformed YAML, a wrong type
/// or an invalid value.
ServeConfig load_serve_config(const std::string& path, const std::string& engine_config = "");

/// Glob match with `*` and `?`, case-sensitive.
bool glob_match(const std::string& pattern, const std::string& text);

/// A node name as ESPresense spells it in topics: lower case, runs of other characters as '_'.
std::string node_slug(const std::string& name);

}  // namespace indoorfuse::host::serve
