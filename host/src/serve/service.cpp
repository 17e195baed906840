#include "indoorfuse/host/serve/service.hpp"

#include <mosquitto.h>
#include <sqlite3.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <thread>

#include "indoorfuse/host/io/event_log.hpp"
#include "indoorfuse/host/io/input_error.hpp"

namespace indoorfuse::host::serve {
namespace {

double unix_now() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

/// libmosquitto's library state, once per process.
struct MosquittoLibrary {
  MosquittoLibrary() { mosquitto_lib_init(); }
  ~MosquittoLibrary() { mosquitto_lib_cleanup(); }
};
void init_library() { static MosquittoLibrary lib; }

/// A libmosquitto client driven by loop() from one thread: callbacks run inside loop().
class MqttClient {
 public:
  MqttClient(const MqttSettings& s, const std::string& client_id, const std::string& source) : settings_(s) {
    init_library();
    m_ = mosquitto_new(client_id.c_str(), true, this);
    if (!m_) throw std::runtime_error("cannot create an MQTT client");
    mosquitto_int_option(m_, MOSQ_OPT_TCP_NODELAY, 1);  // a position is one small packet: no Nagle delay
    if (!s.username.empty() &&
        mosquitto_username_pw_set(m_, s.username.c_str(), s.password.empty() ? nullptr : s.password.c_str()) != MOSQ_ERR_SUCCESS) {
      throw InputError(source, 0, "mqtt: cannot use this username / password");
    }
    if (s.ssl) {
      const char* ca = s.ca_file.empty() ? nullptr : s.ca_file.c_str();
      const char* capath = s.ca_file.empty() ? "/etc/ssl/certs" : nullptr;
      const int rc = mosquitto_tls_set(m_, ca, capath, s.cert_file.empty() ? nullptr : s.cert_file.c_str(),
                                       s.key_file.empty() ? nullptr : s.key_file.c_str(), nullptr);
      if (rc != MOSQ_ERR_SUCCESS) {
        throw InputError(source, 0, std::string("mqtt TLS files: ") + mosquitto_strerror(rc) + " (ca_file " + s.ca_file +
                                        ", cert_file " + s.cert_file + ", key_file " + s.key_file + ")");
      }
    }
    mosquitto_connect_callback_set(m_, [](mosquitto*, void* self, int rc) { static_cast<MqttClient*>(self)->connected(rc); });
    mosquitto_disconnect_callback_set(m_, [](mosquitto*, void* self, int) { static_cast<MqttClient*>(self)->connected_ = false; });
    mosquitto_message_callback_set(m_, [](mosquitto*, void* self, const mosquitto_message* msg) {
      auto* c = static_cast<MqttClient*>(self);
      if (c->on_message) {
        c->on_message(msg->topic ? msg->topic : "",
                      std::string(static_cast<const char*>(msg->payload), static_cast<std::size_t>(std::max(0, msg->payloadlen))));
      }
    });
    mosquitto_publish_callback_set(m_, [](mosquitto*, void* self, int) { ++static_cast<MqttClient*>(self)->acked_; });
  }
  ~MqttClient() { mosquitto_destroy(m_); }
  MqttClient(const MqttClient&) = delete;
  MqttClient& operator=(const MqttClient&) = delete;

  void will(const std::string& topic, const std::string& payload) {
    mosquitto_will_set(m_, topic.c_str(), static_cast<int>(payload.size()), payload.data(), 1, true);
  }
  /// First connection attempt; false (and the reason in `error`) when the broker is not there.
  bool connect(std::string* error) {
    const int rc = mosquitto_connect(m_, settings_.host.c_str(), settings_.port, settings_.keepalive_s);
    if (rc != MOSQ_ERR_SUCCESS) {
      *error = rc == MOSQ_ERR_ERRNO ? std::strerror(errno) : mosquitto_strerror(rc);
      return false;
    }
    return true;
  }
  bool reconnect() { return mosquitto_reconnect(m_) == MOSQ_ERR_SUCCESS; }
  /// One round of network I/O (callbacks run here); false when the connection is down.
  bool loop(int timeout_ms) { return mosquitto_loop(m_, timeout_ms, 1) == MOSQ_ERR_SUCCESS; }
  bool publish(const std::string& topic, const std::string& payload, int qos, bool retain) {
    const int rc = mosquitto_publish(m_, nullptr, topic.c_str(), static_cast<int>(payload.size()), payload.data(), qos, retain);
    if (rc == MOSQ_ERR_SUCCESS) ++sent_;
    return rc == MOSQ_ERR_SUCCESS;
  }
  void subscribe(const std::string& topic, int qos) { mosquitto_subscribe(m_, nullptr, topic.c_str(), qos); }
  void disconnect() { mosquitto_disconnect(m_); }
  bool is_connected() const { return connected_; }
  bool want_write() { return mosquitto_want_write(m_); }
  std::uint64_t sent() const { return sent_; }
  std::uint64_t acked() const { return acked_; }
  int last_connack() const { return last_connack_; }

  std::function<void()> on_connect;
  std::function<void(const std::string&, const std::string&)> on_message;

 private:
  void connected(int rc) {
    last_connack_ = rc;
    connected_ = rc == 0;
    if (connected_ && on_connect) on_connect();
  }

  MqttSettings settings_;
  mosquitto* m_ = nullptr;
  bool connected_ = false;
  int last_connack_ = -1;
  std::uint64_t sent_ = 0, acked_ = 0;
};

class Db {
 public:
  Db(const std::string& path, int flags) : path_(path) {
    if (sqlite3_open_v2(path.c_str(), &db_, flags, nullptr) != SQLITE_OK) {
      const std::string why = db_ ? sqlite3_errmsg(db_) : "cannot open";
      sqlite3_close(db_);
      throw InputError(path, 0, "state file: " + why);
    }
  }
  ~Db() { sqlite3_close(db_); }
  void exec(const std::string& sql) {
    char* err = nullptr;
    if (sqlite3_exec(db_, sql.c_str(), nullptr, nullptr, &err) != SQLITE_OK) {
      const std::string why = err ? err : "error";
      sqlite3_free(err);
      throw InputError(path_, 0, "state file: " + why);
    }
  }
  sqlite3* get() { return db_; }
  [[noreturn]] void fail() { throw InputError(path_, 0, std::string("state file: ") + sqlite3_errmsg(db_)); }

 private:
  std::string path_;
  sqlite3* db_ = nullptr;
};

constexpr const char* kSchema =
    "CREATE TABLE IF NOT EXISTS meta (key TEXT PRIMARY KEY, value TEXT NOT NULL);"
    "CREATE TABLE IF NOT EXISTS devices (id TEXT PRIMARY KEY, name TEXT NOT NULL, x_m REAL NOT NULL, y_m REAL NOT NULL,"
    " cov_xx REAL NOT NULL, cov_xy REAL NOT NULL, cov_yy REAL NOT NULL, room TEXT NOT NULL, floor TEXT NOT NULL,"
    " last_seen_unix_s REAL NOT NULL, updates INTEGER NOT NULL);";

}  // namespace

void save_snapshot(const std::string& path, const std::vector<DeviceSnapshot>& devices) {
  Db db(path, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE);
  db.exec(kSchema);
  db.exec("BEGIN IMMEDIATE; DELETE FROM devices; INSERT OR REPLACE INTO meta VALUES ('schema', '1');");
  sqlite3_stmt* st = nullptr;
  if (sqlite3_prepare_v2(db.get(), "INSERT INTO devices VALUES (?,?,?,?,?,?,?,?,?,?,?)", -1, &st, nullptr) != SQLITE_OK) db.fail();
  for (const DeviceSnapshot& d : devices) {
    sqlite3_bind_text(st, 1, d.id.c_str(), -1, SQLITE_TRANSIENT);
    sqlite3_bind_text(st, 2, d.name.c_str(), -1, SQLITE_TRANSIENT);
    sqlite3_bind_double(st, 3, d.x_m);
    sqlite3_bind_double(st, 4, d.y_m);
    sqlite3_bind_double(st, 5, d.cov_xx);
    sqlite3_bind_double(st, 6, d.cov_xy);
    sqlite3_bind_double(st, 7, d.cov_yy);
    sqlite3_bind_text(st, 8, d.room.c_str(), -1, SQLITE_TRANSIENT);
    sqlite3_bind_text(st, 9, d.floor.c_str(), -1, SQLITE_TRANSIENT);
    sqlite3_bind_double(st, 10, d.last_seen_unix_s);
    sqlite3_bind_int64(st, 11, static_cast<sqlite3_int64>(d.updates));
    if (sqlite3_step(st) != SQLITE_DONE) {
      sqlite3_finalize(st);
      db.fail();
    }
    sqlite3_reset(st);
  }
  sqlite3_finalize(st);
  db.exec("COMMIT;");
}

std::vector<DeviceSnapshot> load_snapshot(const std::string& path) {
  std::vector<DeviceSnapshot> out;
  if (!std::filesystem::exists(path)) return out;
  Db db(path, SQLITE_OPEN_READONLY);
  sqlite3_stmt* st = nullptr;
  if (sqlite3_prepare_v2(db.get(),
                         "SELECT id, name, x_m, y_m, cov_xx, cov_xy, cov_yy, room, floor, last_seen_unix_s, updates FROM devices",
                         -1, &st, nullptr) != SQLITE_OK) {
    db.fail();
  }
  const auto text = [st](int i) {
    const unsigned char* t = sqlite3_column_text(st, i);
    return t ? std::string(reinterpret_cast<const char*>(t)) : std::string();
  };
  int rc = 0;
  while ((rc = sqlite3_step(st)) == SQLITE_ROW) {
    out.push_back({text(0), text(1), sqlite3_column_double(st, 2), sqlite3_column_double(st, 3), sqlite3_column_double(st, 4),
                   sqlite3_column_double(st, 5), sqlite3_column_double(st, 6), text(7), text(8),
                   sqlite3_column_double(st, 9), static_cast<std::uint64_t>(sqlite3_column_int64(st, 10))});
  }
  sqlite3_finalize(st);
  if (rc != SQLITE_DONE) db.fail();
  return out;
}

int run_service(const ServeOptions& opt, const std::atomic<bool>& stop) {
  const ServeConfig cfg = load_serve_config(opt.config, opt.engine_config);
  for (const std::string& w : cfg.warnings) std::fprintf(stderr, "indoorfuse serve: warning: %s\n", w.c_str());
  const std::string state_file = opt.state_file.empty() ? cfg.state_file : opt.state_file;
  Tracker tracker(cfg);
  tracker.log = [](const std::string& line) { std::fprintf(stderr, "indoorfuse serve: %s\n", line.c_str()); };
  const auto t_start = std::chrono::steady_clock::now();
  const auto now_s = [t_start] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count(); };
  if (!state_file.empty()) {
    const std::vector<DeviceSnapshot> snaps = load_snapshot(state_file);
    tracker.restore(snaps, now_s(), unix_now());
    std::fprintf(stderr, "indoorfuse serve: %zu of %zu saved device states restored from %s\n", tracker.devices(),
                 snaps.size(), state_file.c_str());
  }
  MqttClient client(cfg.mqtt, cfg.mqtt.client_id, cfg.path);
  client.will(tracker.status_topic(), "offline");
  std::vector<OutMessage> out;
  std::uint64_t publish_failures = 0;
  const auto flush = [&] {
    for (const OutMessage& m : out) {
      if (!client.publish(m.topic, m.payload, 0, m.retain)) ++publish_failures;
      if (opt.print_positions && m.topic.size() > 11 && m.topic.compare(m.topic.size() - 11, 11, "/attributes") == 0) {
        const nlohmann::json a = nlohmann::json::parse(m.payload, nullptr, false);
        if (!a.is_discarded()) {
          std::printf("t %8.1f s  %-20s x %6.2f  y %6.2f  room %-10s floor %-8s confidence %3d  %s\n", a.value("t_s", 0.0),
                      m.topic.substr(cfg.output_prefix.size() + 1, m.topic.size() - cfg.output_prefix.size() - 12).c_str(),
                      a.value("x", 0.0), a.value("y", 0.0), a["room"].is_string() ? a["room"].get<std::string>().c_str() : "-",
                      a["floor"].is_string() ? a["floor"].get<std::string>().c_str() : "-", a.value("confidence", 0),
                      a.value("status", "").c_str());
          std::fflush(stdout);
        }
      }
    }
    out.clear();
  };
  client.on_connect = [&] {
    for (const std::string& s : tracker.subscriptions()) client.subscribe(s, 1);
    client.publish(tracker.status_topic(), "online", 1, true);
    std::fprintf(stderr, "indoorfuse serve: connected to %s:%d, subscribed to %s/devices/+/+\n", cfg.mqtt.host.c_str(),
                 cfg.mqtt.port, cfg.input_prefix.c_str());
  };
  client.on_message = [&](const std::string& topic, const std::string& payload) {
    tracker.on_message(topic, payload, now_s(), &out);
    flush();
  };
  std::string error;
  double backoff_s = 0.5, next_try_s = 0;
  bool up = client.connect(&error);
  if (!up) {
    std::fprintf(stderr, "indoorfuse serve: cannot reach the broker %s:%d (%s); retrying\n", cfg.mqtt.host.c_str(),
                 cfg.mqtt.port, error.c_str());
    next_try_s = now_s() + backoff_s;
  }
  double next_tick = 0;
  bool was_connected = false;
  while (!stop.load() && !(opt.duration_s > 0 && now_s() >= opt.duration_s)) {
    if (up) {
      if (!client.loop(100)) {
        up = false;
        next_try_s = now_s() + backoff_s;
        std::fprintf(stderr, "indoorfuse serve: connection lost; reconnecting in %.1f s (device states kept)\n", backoff_s);
      }
    } else {
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
      if (now_s() >= next_try_s) {
        up = was_connected || client.last_connack() >= 0 ? client.reconnect() : client.connect(&error);
        if (!up) {
          backoff_s = std::min(30.0, backoff_s * 2);
          next_try_s = now_s() + backoff_s;
        }
      }
    }
    if (client.is_connected()) {
      was_connected = true;
      backoff_s = 0.5;
    } else if (up && client.last_connack() > 0) {
      throw InputError(cfg.path, 0, std::string("the broker refused the connection: ") +
                                        mosquitto_connack_string(client.last_connack()));
    }
    if (now_s() >= next_tick) {
      next_tick = now_s() + 0.1;
      tracker.tick(now_s(), &out);
      flush();
    }
  }
  // Clean stop: the last windows, offline, the metrics, then the snapshot.
  tracker.close_windows(now_s(), &out);
  flush();
  if (client.is_connected()) {
    client.publish(tracker.metrics_topic(), tracker.metrics_json(), 1, true);
    client.publish(tracker.status_topic(), "offline", 1, true);
    const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(2);
    while ((client.want_write() || client.acked() < 2) && std::chrono::steady_clock::now() < until) client.loop(50);
    client.disconnect();
    client.loop(50);
  }
  if (!state_file.empty()) {
    const std::vector<DeviceSnapshot> snaps = tracker.snapshot(now_s(), unix_now());
    save_snapshot(state_file, snaps);
    std::fprintf(stderr, "indoorfuse serve: %zu device states saved to %s\n", snaps.size(), state_file.c_str());
  }
  std::fprintf(stderr, "indoorfuse serve: stopped; %s%s\n", tracker.metrics_json().c_str(),
               publish_failures ? (" (" + std::to_string(publish_failures) + " publishes failed while disconnected)").c_str() : "");
  return 0;
}

std::size_t run_publish(const PublishOptions& opt, const std::atomic<bool>& stop) {
  const ServeConfig cfg = load_serve_config(opt.config);
  const EventLog log = read_event_log(opt.log);
  std::vector<const LogEvent*> adverts;
  for (const LogEvent& e : log.events) {
    if (e.type != EventType::kAdvert) continue;
    if (cfg.find_node(e.beacon_id) == ServeConfig::npos) {
      throw InputError(opt.log, 0, "advert from `" + e.beacon_id + "`, which is not a node of " + opt.config);
    }
    adverts.push_back(&e);
  }
  if (adverts.empty()) throw InputError(opt.log, 0, "no advert events to publish");
  MqttClient client(cfg.mqtt, cfg.mqtt.client_id + "-publish", cfg.path);
  std::string error;
  if (!client.connect(&error)) {
    throw std::runtime_error("cannot reach the broker " + cfg.mqtt.host + ":" + std::to_string(cfg.mqtt.port) + ": " + error);
  }
  const auto until_connected = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (!client.is_connected() && std::chrono::steady_clock::now() < until_connected) {
    client.loop(50);
    if (client.last_connack() > 0) {
      throw std::runtime_error(std::string("the broker refused the connection: ") + mosquitto_connack_string(client.last_connack()));
    }
  }
  if (!client.is_connected()) throw std::runtime_error("no answer from the broker " + cfg.mqtt.host);
  const auto wall0 = std::chrono::steady_clock::now();
  const double t0 = adverts.front()->t_s;
  std::size_t n = 0;
  for (const LogEvent* e : adverts) {
    if (stop.load()) break;
    if (opt.speed > 0) {
      const auto due = wall0 + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                   std::chrono::duration<double>((e->t_s - t0) / opt.speed));
      while (std::chrono::steady_clock::now() < due) client.loop(std::max(1, static_cast<int>(std::chrono::duration<double, std::milli>(due - std::chrono::steady_clock::now()).count())));
    }
    const nlohmann::json p = {{"id", opt.device}, {"rssi", e->v[0]}, {"indoorfuse_t_s", e->t_s}};
    while (!client.publish(cfg.input_prefix + "/devices/" + opt.device + "/" + e->beacon_id, p.dump(), opt.qos, false)) {
      if (!client.loop(50)) throw std::runtime_error("connection to the broker lost while publishing");
    }
    ++n;
    // Keep the in-flight window drained.
    while (opt.qos > 0 && client.sent() - client.acked() > 100) client.loop(5);
    if (opt.qos == 0 && n % 100 == 0) client.loop(0);
  }
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  while ((client.want_write() || (opt.qos > 0 && client.acked() < client.sent())) && std::chrono::steady_clock::now() < until) {
    client.loop(20);
  }
  client.disconnect();
  client.loop(20);
  return n;
}

}  // namespace indoorfuse::host::serve
