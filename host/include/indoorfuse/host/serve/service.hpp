// `indoorfuse serve` and `indoorfuse publish` over a real MQTT broker (libmosquitto), with the
// device states kept in SQLite across restarts. Specified in docs/serve.md.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "indoorfuse/host/serve/serve_config.hpp"
#include "indoorfuse/host/serve/tracker.hpp"

namespace indoorfuse::host::serve {

struct ServeOptions {
  std::string config;
  std::string engine_config;
  std::string state_file;   ///< Overrides indoorfuse.state_file when set.
  double duration_s = 0;    ///< > 0: stop cleanly after this long (demos, tests).
  bool print_positions = false;
};

/// Runs until `stop` becomes true (the CLI sets it on SIGTERM / SIGINT) or the duration ends.
/// Returns 0 after a clean stop; throws InputError for a bad config or state file.
int run_service(const ServeOptions& options, const std::atomic<bool>& stop);

struct PublishOptions {
  std::string log;
  std::string config;
  std::string device = "indoorfuse-sim";
  double speed = 1;   ///< 1: real time; 10: ten times faster; 0: as fast as the broker takes them.
  int qos = 1;
};

/// Publishes the adverts of an event log as ESPresense device messages (each node = the
/// advert's beacon id); returns the number published.
std::size_t run_publish(const PublishOptions& options, const std::atomic<bool>& stop);

/// The SQLite snapshot of the device table.
void save_snapshot(const std::string& path, const std::vector<DeviceSnapshot>& devices);
std::vector<DeviceSnapshot> load_snapshot(const std::string& path);

}  // namespace indoorfuse::host::serve
