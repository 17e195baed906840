#include "indoorfuse/host/serve/tracker.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cmath>
#include <nlohmann/json.hpp>

#include "indoorfuse/host/io/input_error.hpp"

namespace indoorfuse::host::serve {
namespace {

constexpr std::size_t kLatencyRing = 4096;
constexpr double kLogEveryS = 60;
/// Readings outside this range are not a BLE receiver's (dBm).
constexpr double kMinRssiDbm = -130, kMaxRssiDbm = 20;
constexpr std::size_t kMaxTopicBytes = 256;
/// Node calibration: samples kept per node, and a refit every kRefitEvery new ones.
constexpr std::size_t kNodeSamples = 600;
constexpr std::size_t kRefitEvery = 50;

std::vector<std::string> split_topic(const std::string& t) {
  std::vector<std::string> parts(1);
  for (char c : t) {
    if (c == '/') {
      parts.emplace_back();
    } else {
      parts.back() += c;
    }
  }
  return parts;
}

bool clean_segment(const std::string& s) {
  if (s.empty()) return false;
  for (char ch : s) {
    const auto c = static_cast<unsigned char>(ch);
    if (c < 0x20 || c == 0x7f || c == '+' || c == '#') return false;
  }
  return true;
}

/// Home Assistant object ids: [a-zA-Z0-9_-], the rest as '_'.
std::string safe_id(const std::string& id) {
  std::string out;
  for (char c : id) out += std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' ? c : '_';
  return out;
}

bool inside(const std::vector<Point2>& poly, double x, double y) {
  bool in = false;
  for (std::size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++) {
    const Point2 &a = poly[i], &b = poly[j];
    if ((a.y > y) != (b.y > y) && x < (b.x - a.x) * (y - a.y) / (b.y - a.y) + a.x) in = !in;
  }
  return in;
}

double percentile(std::vector<double> v, double f) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const double rank = f * static_cast<double>(v.size() - 1);
  const auto lo = static_cast<std::size_t>(rank);
  const double frac = rank - static_cast<double>(lo);
  return lo + 1 < v.size() ? v[lo] + frac * (v[lo + 1] - v[lo]) : v.back();
}

}  // namespace

struct Tracker::Device {
  std::string id;
  std::string name;
  std::string object_id;
  std::vector<Real> px, py, plw, pbias, pscale;  ///< Particle storage (particle-filter modes).
  std::vector<std::uint32_t> pscratch;           ///< The resampler's index scratch.
  std::unique_ptr<fusion::Localizer> engine;
  bool has_start = false;  ///< Restored: the engine starts at start_x, start_y.
  double start_x = 0, start_y = 0, start_var = 1;
  double t0 = 0;              ///< First reading's time: the window grid's origin.
  double window_end = 0;
  bool open = false;          ///< Readings since the last scan end.
  double last_t = -1e300;     ///< Last reading's time (message time).
  double last_seen_s = 0;     ///< Service clock of the last reading.
  double last_arrival_s = 0;
  std::string loudest_node;
  double loudest_rssi = -1e9;
  int heard = 0;
  bool discovered = false;
  std::string state;  ///< As published.
  std::string room_candidate;
  int room_count = 0;
  std::string room, floor;
  bool has_estimate = false;
  double x = 0, y = 0, cxx = 0, cxy = 0, cyy = 0;
  std::uint64_t updates = 0;
  int last_fixes = 0;
};

Tracker::Tracker(const ServeConfig& config) : config_(config) {
  engine_site_ = std::make_unique<EngineSite>(config_.site());
  // The engine settings are checked once, here, not on the first device.
  const std::size_t n = fusion::back_end_of(config_.engine.mode) == fusion::BackEnd::kPf ? config_.engine.pf.filter.particles : 0;
  const Status st = config_.engine.validate(n);
  if (st != Status::kOk) {
    throw InputError(config_.path, 0, std::string("the engine refuses the indoorfuse.engine settings: ") + to_string(st));
  }
  latencies_ms_.reserve(kLatencyRing);
  node_samples_.resize(config_.nodes.size());
  node_new_samples_.assign(config_.nodes.size(), 0);
}

void Tracker::calibrate_node(std::size_t rx, std::size_t tx, double rssi, double now_s) {
  const Node &a = config_.nodes[rx], &b = config_.nodes[tx];
  const double d = std::sqrt((a.x - b.x) * (a.x - b.x) + (a.y - b.y) * (a.y - b.y) + (a.z - b.z) * (a.z - b.z));
  if (!(d > 0.3) || rx == tx) return;
  std::vector<ranging::RssiDistanceSample>& v = node_samples_[rx];
  if (v.size() >= kNodeSamples) v.erase(v.begin());
  v.push_back({static_cast<Real>(d), static_cast<Real>(rssi)});
  if (++node_new_samples_[rx] < kRefitEvery) return;
  node_new_samples_[rx] = 0;
  // Two or more distances: P0 and gamma; one: gamma with the node's P0.
  bool distinct = false;
  for (const auto& s : v) distinct = distinct || std::fabs(static_cast<double>(s.distance_m - v.front().distance_m)) > 0.5;
  ranging::PathLossFit fit;
  const Span<const ranging::RssiDistanceSample> span(v.data(), v.size());
  const Status st = distinct ? ranging::fit_joint(span, &fit) : ranging::fit_exponent(span, node_model(rx).rssi_at_1m_dbm, &fit);
  const double g = static_cast<double>(fit.model.exponent), p0 = static_cast<double>(fit.model.rssi_at_1m_dbm);
  if (st != Status::kOk || !(g >= 1 && g <= 6) || !(p0 >= -100 && p0 <= -20)) {
    if (log) log("node calibration of " + a.id + ": no usable fit yet (" + std::to_string(v.size()) + " samples)");
    return;
  }
  ranging::PathLossModel m = fit.model;
  m.shadowing_sigma_db = std::max(Real(2), fit.model.shadowing_sigma_db);
  engine_site_->set_model(rx, m);
  ++metrics_.node_calibrations;
  if (log && now_s - last_logged_["node_calibration"] >= kLogEveryS) {
    last_logged_["node_calibration"] = now_s;
    char line[160];
    std::snprintf(line, sizeof line, "node calibration of %s: RSSI(1 m) %.1f dBm, gamma %.2f, sigma %.1f dB from %zu readings",
                  a.id.c_str(), p0, g, static_cast<double>(m.shadowing_sigma_db), v.size());
    log(line);
  }
}

Tracker::~Tracker() = default;

std::string Tracker::status_topic() const { return "indoorfuse/" + config_.mqtt.client_id + "/status"; }
std::string Tracker::metrics_topic() const { return "indoorfuse/" + config_.mqtt.client_id + "/metrics"; }

std::vector<std::string> Tracker::subscriptions() const {
  return {config_.input_prefix + "/devices/+/+", config_.input_prefix + "/rooms/+/status",
          config_.input_prefix + "/rooms/+/telemetry"};
}

void Tracker::reject(const std::string& reason, const std::string& detail, double now_s) {
  ++metrics_.rejected[reason];
  auto it = last_logged_.find(reason);
  if (log && (it == last_logged_.end() || now_s - it->second >= kLogEveryS)) {
    last_logged_[reason] = now_s;
    log("rejected (" + reason + "): " + detail + " [" + std::to_string(metrics_.rejected[reason]) +
        " so far; logged at most once a minute per reason]");
  }
}

Tracker::Device* Tracker::device_for(const std::string& id, const std::string& name, double now_s) {
  auto it = devices_.find(id);
  if (it != devices_.end()) {
    if (!name.empty()) it->second->name = name;
    return it->second.get();
  }
  if (devices_.size() >= config_.max_devices) return nullptr;
  auto d = std::make_unique<Device>();
  d->id = id;
  d->name = name;
  d->object_id = safe_id(config_.unique_id_prefix + "-" + id);
  d->last_seen_s = now_s;
  ++metrics_.devices_created;
  return devices_.emplace(id, std::move(d)).first->second.get();
}

void Tracker::on_message(const std::string& topic, const std::string& payload, double now_s,
                         std::vector<OutMessage>* out) {
  ++metrics_.messages_in;
  if (topic.size() > kMaxTopicBytes) return reject("bad_topic", "topic of " + std::to_string(topic.size()) + " bytes", now_s);
  const std::vector<std::string> parts = split_topic(topic);
  const std::vector<std::string> prefix = split_topic(config_.input_prefix);
  if (parts.size() != prefix.size() + 3 || !std::equal(prefix.begin(), prefix.end(), parts.begin()) ||
      !std::all_of(parts.begin(), parts.end(), clean_segment)) {
    return reject("bad_topic", topic, now_s);
  }
  const std::string& kind = parts[prefix.size()];
  if (kind == "rooms") {
    const std::string& node = parts[prefix.size() + 1];
    if (config_.find_node(node) == ServeConfig::npos) return reject("unknown_node", topic, now_s);
    ++metrics_.accepted;  // status and telemetry: the node is alive (nothing to fuse)
    return;
  }
  if (kind != "devices") return reject("bad_topic", topic, now_s);
  const std::string& device_id = parts[prefix.size() + 1];
  const std::string& node_id = parts[prefix.size() + 2];
  const nlohmann::json j = nlohmann::json::parse(payload, nullptr, false);
  if (j.is_discarded() || !j.is_object()) return reject("malformed_json", topic, now_s);
  if (!j.contains("id") || !j["id"].is_string() || j["id"].get<std::string>().empty()) {
    return reject("missing_id", topic, now_s);
  }
  if (!j.contains("rssi") || !j["rssi"].is_number()) return reject("bad_rssi", topic + ": no numeric rssi", now_s);
  double rssi = j["rssi"].get<double>();
  if (!std::isfinite(rssi) || rssi < kMinRssiDbm || rssi > kMaxRssiDbm) {
    return reject("bad_rssi", topic + ": rssi " + std::to_string(rssi), now_s);
  }
  const std::size_t node = config_.find_node(node_id);
  if (node == ServeConfig::npos) return reject("unknown_node", topic, now_s);
  if (device_id.rfind("node:", 0) == 0) {
    // One receiver hearing another: never a tracked device; with node_calibration, a sample of
    // the receiver's path loss at the known distance between the two.
    ++metrics_.node_readings;
    ++metrics_.accepted;
    const std::size_t tx = config_.find_node(device_id.substr(5));
    if (config_.node_calibration && tx != ServeConfig::npos) calibrate_node(node, tx, rssi, now_s);
    return;
  }
  const std::string name = j.contains("name") && j["name"].is_string() ? j["name"].get<std::string>() : "";
  for (const DevicePattern& p : config_.exclude_devices) {
    if ((!p.id.empty() && glob_match(p.id, device_id)) || (!p.name.empty() && !name.empty() && glob_match(p.name, name))) {
      return reject("excluded_device", device_id, now_s);
    }
  }
  if (!config_.devices.empty()) {
    bool tracked = false;
    for (const DevicePattern& p : config_.devices) {
      tracked = tracked || (!p.id.empty() && glob_match(p.id, device_id)) ||
                (!p.name.empty() && !name.empty() && glob_match(p.name, name));
    }
    if (!tracked) return reject("untracked_device", device_id, now_s);
  }
  // The reading's time: the publisher's (indoorfuse publish), else its arrival.
  double t = now_s;
  if (j.contains("indoorfuse_t_s")) {
    if (!j["indoorfuse_t_s"].is_number() || !(std::fabs(j["indoorfuse_t_s"].get<double>()) <= kMaxLogTimeS)) {
      return reject("bad_time", topic, now_s);  // (NaN, infinity and times no clock holds)
    }
    t = j["indoorfuse_t_s"].get<double>();
  }
  // A device's own reference power moves its readings onto the node's model.
  if (j.contains("rssi@1m") && j["rssi@1m"].is_number()) {
    const double ref = j["rssi@1m"].get<double>();
    if (std::isfinite(ref) && ref > kMinRssiDbm && ref < kMaxRssiDbm) {
      rssi -= ref - static_cast<double>(node_model(node).rssi_at_1m_dbm);  // as the engines use it now
    }
  }
  Device* d = device_for(device_id, name, now_s);
  if (!d) return reject("device_table_full", device_id + " (max_devices " + std::to_string(config_.max_devices) + ")", now_s);
  if (t < d->last_t) return reject("out_of_order", device_id + " at " + std::to_string(t), now_s);
  if (!d->engine) {
    fusion::LocalizerConfig cfg = config_.engine;
    if (d->has_start) {
      cfg.start = fusion::StartPolicy::kKnown;
      cfg.start_m = {static_cast<Real>(d->start_x), static_cast<Real>(d->start_y)};
      cfg.start_var_m2 = static_cast<Real>(d->start_var);
    } else if (cfg.start == fusion::StartPolicy::kKnown && fusion::back_end_of(cfg.mode) != fusion::BackEnd::kPdr) {
      // Nobody knows where a tag first heard is: it starts at its first fix (as `run` does by
      // default), not at the config's start_m blended into that fix.
      cfg.start = fusion::StartPolicy::kFirstFix;
    }
    fusion::ParticleBuffers buffers;
    if (fusion::back_end_of(cfg.mode) == fusion::BackEnd::kPf) {
      const std::size_t n = cfg.pf.filter.particles;
      for (auto* v : {&d->px, &d->py, &d->plw, &d->pbias, &d->pscale}) v->assign(n, Real(0));
      d->pscratch.assign(n, 0);
      buffers = {d->px.data(), d->py.data(), d->plw.data(), d->pbias.data(), d->pscale.data(), n, nullptr,
                 d->pscratch.data()};
    }
    d->engine = std::make_unique<fusion::Localizer>(cfg, engine_site_->info(), buffers);
    d->t0 = t;
    d->window_end = t + config_.window_s;
  }
  if (d->open && t >= d->window_end) close_window(*d, d->window_end, now_s, out);
  if (t >= d->window_end) {
    // The next window of the grid t0 + k * window that holds t.
    d->window_end = d->t0 + (std::floor((t - d->t0) / config_.window_s) + 1) * config_.window_s;
  }
  const Status st = d->engine->on_advert(Timestamp::from_seconds(t), node, static_cast<Real>(rssi));
  if (st != Status::kOk) return reject("engine_refused", device_id + ": " + to_string(st), now_s);
  d->open = true;
  d->last_t = t;
  d->last_seen_s = now_s;
  d->last_arrival_s = now_s;
  ++d->heard;
  if (rssi > d->loudest_rssi) {
    d->loudest_rssi = rssi;
    d->loudest_node = node_id;
  }
  ++metrics_.accepted;
}

void Tracker::close_window(Device& d, double at_s, double now_s, std::vector<OutMessage>* out) {
  const auto started = std::chrono::steady_clock::now();
  d.open = false;
  const Status st = d.engine->on_scan_end(Timestamp::from_seconds(at_s));
  d.last_fixes = d.heard;
  d.heard = 0;
  if (st != Status::kOk) {
    reject("engine_refused", d.id + ": scan end " + to_string(st), now_s);
  } else if (d.engine->updated() && (d.has_start || d.engine->diagnostics().fixes_ok > 0)) {
    // Published once the engine has placed the device: a first fix, or a restored state
    // (before that its estimate is only the configured start).
    publish(d, now_s, out);
    const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - started).count();
    if (latencies_ms_.size() < kLatencyRing) {
      latencies_ms_.push_back(ms);
    } else {
      latencies_ms_[latency_next_++ % kLatencyRing] = ms;
    }
  }
  d.loudest_rssi = -1e9;
}

std::string Tracker::room_at(double x, double y, const std::string& floor_hint, std::string* floor) const {
  std::vector<const Floor*> candidates;
  const std::size_t n = config_.find_node(floor_hint);
  if (n != ServeConfig::npos) {
    for (const std::string& id : config_.nodes[n].floors) {
      for (const Floor& f : config_.floors) {
        if (f.id == id) candidates.push_back(&f);
      }
    }
  }
  if (candidates.empty()) {
    for (const Floor& f : config_.floors) candidates.push_back(&f);
  }
  for (const Floor* f : candidates) {
    for (const Room& r : f->rooms) {
      if (inside(r.polygon, x, y)) {
        *floor = f->id;
        return r.name;
      }
    }
  }
  for (const Floor* f : candidates) {
    if (f->has_bounds && x >= f->min_x && x <= f->max_x && y >= f->min_y && y <= f->max_y) {
      *floor = f->id;
      return "";
    }
  }
  floor->clear();
  return "";
}

void Tracker::publish(Device& d, double now_s, std::vector<OutMessage>* out) {
  const fusion::Estimate& e = d.engine->estimate();
  d.has_estimate = true;
  d.x = static_cast<double>(e.x_m);
  d.y = static_cast<double>(e.y_m);
  d.cxx = static_cast<double>(e.covariance_m2.a);
  d.cxy = static_cast<double>(e.covariance_m2.b);
  d.cyy = static_cast<double>(e.covariance_m2.d);
  ++d.updates;
  ++metrics_.updates;
  // Room with hysteresis: a new room is published after room_hold_updates updates in it.
  std::string floor;
  const std::string room = room_at(d.x, d.y, d.loudest_node, &floor);
  if (room == d.room_candidate) {
    ++d.room_count;
  } else {
    d.room_candidate = room;
    d.room_count = 1;
  }
  if (d.updates == 1 || d.room_count >= config_.room_hold_updates) {
    d.room = room;
    d.floor = floor;
  }
  const std::string base = config_.output_prefix + "/" + d.id;
  if (!d.discovered) {
    d.discovered = true;
    nlohmann::json disc = {{"unique_id", d.object_id},
                           {"name", d.name.empty() ? d.id : d.name},
                           {"state_topic", base},
                           {"json_attributes_topic", base + "/attributes"},
                           {"availability_topic", status_topic()},
                           {"payload_available", "online"},
                           {"payload_not_available", "offline"},
                           {"source_type", "bluetooth_le"},
                           {"device", {{"identifiers", {d.object_id}}, {"name", d.name.empty() ? d.id : d.name},
                                       {"via_device", "indoorfuse"}}}};
    out->push_back({config_.mqtt.discovery_topic + "/device_tracker/" + d.object_id + "/config", disc.dump(), true});
  }
  const double sigma = std::sqrt(std::max(0.0, (d.cxx + d.cyy) / 2));
  nlohmann::json attr = {{"x", d.x},
                         {"y", d.y},
                         {"z", 0.0},
                         {"confidence", static_cast<int>(std::lround(100 * std::exp(-sigma / 3)))},
                         {"fixes", d.last_fixes},
                         {"room", d.room.empty() ? nlohmann::json(nullptr) : nlohmann::json(d.room)},
                         {"floor", d.floor.empty() ? nlohmann::json(nullptr) : nlohmann::json(d.floor)},
                         {"last_seen", d.last_t},
                         {"covariance_m2", {{"xx", d.cxx}, {"xy", d.cxy}, {"yy", d.cyy}}},
                         {"status", to_string(e.status)},
                         {"source", fusion::to_string(e.source)},
                         {"t_s", e.t.seconds()}};
  if (const auto* floor_obj = [&]() -> const Floor* {
        for (const Floor& f : config_.floors) {
          if (f.id == d.floor) return &f;
        }
        return nullptr;
      }()) {
    attr["z"] = floor_obj->min_z;
  }
  out->push_back({base + "/attributes", attr.dump(), true});
  const std::string state = !d.room.empty() ? d.room : !d.floor.empty() ? d.floor : "not_home";
  if (state != d.state) {
    d.state = state;
    out->push_back({base, state, true});
  }
  (void)now_s;
}

void Tracker::tick(double now_s, std::vector<OutMessage>* out) {
  for (auto it = devices_.begin(); it != devices_.end();) {
    Device& d = *it->second;
    // A device that went quiet: its open window is fused at its last reading (readings that
    // come later, at or after it, go on in the same grid).
    if (d.engine && d.open && now_s - d.last_arrival_s >= 2 * config_.window_s) close_window(d, d.last_t, now_s, out);
    if (now_s - d.last_seen_s >= config_.timeout_s && d.state != "not_home" && d.discovered) {
      d.state = "not_home";
      out->push_back({config_.output_prefix + "/" + d.id, "not_home", true});
    }
    if (now_s - d.last_seen_s >= config_.away_timeout_s) {
      ++metrics_.devices_dropped;
      it = devices_.erase(it);
    } else {
      ++it;
    }
  }
  if (next_metrics_s_ < 0) next_metrics_s_ = now_s + config_.metrics_interval_s;
  if (now_s >= next_metrics_s_) {
    next_metrics_s_ = now_s + config_.metrics_interval_s;
    out->push_back({metrics_topic(), metrics_json(), true});
  }
}

void Tracker::close_windows(double now_s, std::vector<OutMessage>* out) {
  for (auto& [id, d] : devices_) {
    if (d->engine && d->open) close_window(*d, d->last_t, now_s, out);
  }
}

std::string Tracker::metrics_json() const {
  std::uint64_t rejected = 0;
  for (const auto& [reason, n] : metrics_.rejected) rejected += n;
  nlohmann::json j = {{"messages_in", metrics_.messages_in},
                      {"accepted", metrics_.accepted},
                      {"rejected", rejected},
                      {"rejected_by_reason", metrics_.rejected},
                      {"node_readings", metrics_.node_readings},
                      {"updates", metrics_.updates},
                      {"devices_tracked", devices_.size()},
                      {"devices_created", metrics_.devices_created},
                      {"devices_dropped", metrics_.devices_dropped},
                      {"node_calibrations", metrics_.node_calibrations},
                      {"update_latency_ms", {{"p50", percentile(latencies_ms_, 0.5)}, {"p99", percentile(latencies_ms_, 0.99)},
                                             {"samples", latencies_ms_.size()}}}};
  return j.dump();
}

std::vector<DeviceSnapshot> Tracker::snapshot(double now_s, double unix_now_s) const {
  std::vector<DeviceSnapshot> out;
  for (const auto& [id, d] : devices_) {
    if (!d->has_estimate) continue;
    out.push_back({d->id, d->name, d->x, d->y, d->cxx, d->cxy, d->cyy, d->room, d->floor,
                   unix_now_s - (now_s - d->last_seen_s), d->updates});
  }
  return out;
}

void Tracker::restore(const std::vector<DeviceSnapshot>& snaps, double now_s, double unix_now_s) {
  for (const DeviceSnapshot& s : snaps) {
    const double age = unix_now_s - s.last_seen_unix_s;
    if (!(age < config_.away_timeout_s) || !std::isfinite(s.x_m) || !std::isfinite(s.y_m)) continue;
    Device* d = device_for(s.id, s.name, now_s - std::max(0.0, age));
    if (!d) break;
    d->has_start = true;
    d->start_x = s.x_m;
    d->start_y = s.y_m;
    d->start_var = std::clamp(std::max(s.cov_xx, s.cov_yy), 0.01, 100.0);
    d->has_estimate = true;
    d->x = s.x_m;
    d->y = s.y_m;
    d->cxx = s.cov_xx;
    d->cxy = s.cov_xy;
    d->cyy = s.cov_yy;
    d->room = s.room;
    d->room_candidate = s.room;
    d->floor = s.floor;
    d->updates = s.updates;
    d->discovered = false;
  }
}

}  // namespace indoorfuse::host::serve
