#include "indoorfuse/host/serve/serve_config.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <limits>
#include <nlohmann/json.hpp>
#include <set>

#include "indoorfuse/host/io/input_error.hpp"
#include "indoorfuse/host/io/json_reader.hpp"
#include "indoorfuse/host/io/localizer_config.hpp"

namespace indoorfuse::host::serve {
namespace {

/// Reads typed values out of YAML nodes, naming the file and line on a wrong type.
class Reader {
 public:
  explicit Reader(std::string path) : path_(std::move(path)) {}

  [[noreturn]] void fail(const YAML::Node& n, const std::string& why) const {
    const YAML::Mark m = n.Mark();
    throw InputError(path_, m.is_null() ? 0 : static_cast<std::size_t>(m.line) + 1, why);
  }

  std::string str(const YAML::Node& n, const std::string& what) const {
    if (!n.IsScalar()) fail(n, what + " must be a string");
    return n.Scalar();
  }
  double number(const YAML::Node& n, const std::string& what) const {
    if (!n.IsScalar()) fail(n, what + " must be a number");
    try {
      std::size_t used = 0;
      const double v = std::stod(n.Scalar(), &used);
      if (used != n.Scalar().size() || !std::isfinite(v)) fail(n, what + " must be a finite number, got '" + n.Scalar() + "'");
      return v;
    } catch (const std::logic_error&) {
      fail(n, what + " must be a number, got '" + n.Scalar() + "'");
    }
  }
  bool boolean(const YAML::Node& n, const std::string& what) const {
    bool b = false;
    if (!n.IsScalar() || !YAML::convert<bool>::decode(n, b)) fail(n, what + " must be true or false");
    return b;
  }
  /// A duration: seconds as a number, or "30s", "5m", "2h", "1d".
  double seconds(const YAML::Node& n, const std::string& what) const {
    if (!n.IsScalar()) fail(n, what + " must be a duration");
    std::string s = n.Scalar();
    double unit = 1;
    if (!s.empty() && std::isalpha(static_cast<unsigned char>(s.back()))) {
      const char u = s.back();
      unit = u == 's' ? 1 : u == 'm' ? 60 : u == 'h' ? 3600 : u == 'd' ? 86400 : 0;
      if (unit == 0) fail(n, what + ": unknown unit in '" + s + "' (s, m, h, d)");
      s.pop_back();
    }
    YAML::Node copy(s);
    const double v = number(copy, what) * unit;
    if (!(v > 0)) fail(n, what + " must be positive");
    return v;
  }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

/// The keys of a map that this reader does not use, as warnings.
void warn_unused(const YAML::Node& map, const std::set<std::string>& used, const std::string& where,
                 const Reader& r, std::vector<std::string>* warnings) {
  if (!map.IsMap()) return;
  for (const auto& kv : map) {
    const std::string key = kv.first.Scalar();
    if (used.count(key)) continue;
    const YAML::Mark m = kv.first.Mark();
    warnings->push_back(r.path() + ":" + std::to_string(m.line + 1) + ": `" + where + key +
                        "` is not used by indoorfuse serve (kept, ignored)");
  }
}

nlohmann::json to_json(const YAML::Node& n) {
  if (n.IsMap()) {
    nlohmann::json j = nlohmann::json::object();
    for (const auto& kv : n) j[kv.first.Scalar()] = to_json(kv.second);
    return j;
  }
  if (n.IsSequence()) {
    nlohmann::json j = nlohmann::json::array();
    for (const auto& v : n) j.push_back(to_json(v));
    return j;
  }
  if (n.IsNull()) return nullptr;
  const std::string& s = n.Scalar();
  if (n.Tag() != "!") {  // unquoted: a number or a boolean when it reads as one
    bool b = false;
    if (YAML::convert<bool>::decode(n, b) && (s == "true" || s == "false")) return b;
    try {
      std::size_t used = 0;
      const long long i = std::stoll(s, &used);
      if (used == s.size()) return i;
      const double d = std::stod(s, &used);
      if (used == s.size()) return d;
    } catch (const std::logic_error&) {
    }
  }
  return s;
}

std::vector<DevicePattern> patterns(const YAML::Node& list, const char* what, const Reader& r) {
  std::vector<DevicePattern> out;
  if (!list) return out;
  if (!list.IsSequence()) r.fail(list, std::string(what) + " must be a list");
  for (const YAML::Node& d : list) {
    if (!d.IsMap()) r.fail(d, std::string(what) + " entries are maps with `id` and/or `name`");
    DevicePattern p;
    if (d["id"]) p.id = r.str(d["id"], std::string(what) + ".id");
    if (d["name"]) p.name = r.str(d["name"], std::string(what) + ".name");
    if (p.id.empty() && p.name.empty()) r.fail(d, std::string(what) + " entry without `id` or `name`");
    out.push_back(p);
  }
  return out;
}

void read_mqtt(const YAML::Node& m, const Reader& r, MqttSettings* s, std::vector<std::string>* warnings) {
  if (!m) return;
  if (!m.IsMap()) r.fail(m, "`mqtt` must be a map");
  const auto opt_str = [&](const char* key, std::string* out) {
    if (m[key] && !m[key].IsNull()) *out = r.str(m[key], std::string("mqtt.") + key);
  };
  opt_str("host", &s->host);
  if (m["port"] && !m["port"].IsNull()) {
    const double p = r.number(m["port"], "mqtt.port");
    if (p < 1 || p > 65535 || p != std::floor(p)) r.fail(m["port"], "mqtt.port must be 1..65535");
    s->port = static_cast<int>(p);
  }
  if (m["ssl"] && !m["ssl"].IsNull()) s->ssl = r.boolean(m["ssl"], "mqtt.ssl");
  opt_str("username", &s->username);
  opt_str("user", &s->username);
  opt_str("password", &s->password);
  opt_str("pass", &s->password);
  opt_str("client_id", &s->client_id);
  opt_str("discovery_topic", &s->discovery_topic);
  warn_unused(m, {"host", "port", "ssl", "username", "user", "password", "pass", "client_id", "discovery_topic"},
              "mqtt.", r, warnings);
}

void read_indoorfuse(const YAML::Node& x, const Reader& r, ServeConfig* c) {
  if (!x) return;
  if (!x.IsMap()) r.fail(x, "`indoorfuse` must be a map");
  const std::string base = std::filesystem::path(r.path()).parent_path().string();
  if (const YAML::Node e = x["engine"]) {
    if (e.IsScalar()) {
      const std::filesystem::path p = std::filesystem::path(base) / e.Scalar();
      c->engine = load_localizer_config(p.string(), fusion::Mode::kKf);
    } else if (e.IsMap()) {
      const nlohmann::json j = to_json(e);
      fusion::LocalizerConfig cfg = fusion::LocalizerConfig::preset(fusion::Mode::kKf);
      if (j.contains("mode")) {
        fusion::Mode m = fusion::Mode::kKf;
        if (!j["mode"].is_string() || fusion::parse_mode(j["mode"].get<std::string>().c_str(), &m) != Status::kOk) {
          r.fail(e["mode"], "indoorfuse.engine.mode: lsq, pdr, kf, pf, seed-kf, seed-pf or best");
        }
        cfg = fusion::LocalizerConfig::preset(m);
      }
      apply_config_json(j, r.path() + " (indoorfuse.engine)", &cfg);
      c->engine = cfg;
    } else {
      r.fail(e, "indoorfuse.engine is a map of engine settings or the path of an engine JSON file");
    }
  }
  const auto opt_str = [&](const char* key, std::string* out) {
    if (x[key]) *out = r.str(x[key], std::string("indoorfuse.") + key);
  };
  opt_str("input_prefix", &c->input_prefix);
  opt_str("output_prefix", &c->output_prefix);
  opt_str("unique_id_prefix", &c->unique_id_prefix);
  if (x["state_file"]) {
    const std::string s = r.str(x["state_file"], "indoorfuse.state_file");
    c->state_file = std::filesystem::path(s).is_absolute() ? s : (std::filesystem::path(base) / s).string();
  }
  if (x["window_s"]) {
    c->window_s = r.number(x["window_s"], "indoorfuse.window_s");
    if (!(c->window_s >= 0.05 && c->window_s <= 60)) r.fail(x["window_s"], "indoorfuse.window_s must be 0.05..60");
  }
  if (x["max_devices"]) {
    const double v = r.number(x["max_devices"], "indoorfuse.max_devices");
    if (!(v >= 1 && v <= 1e6)) r.fail(x["max_devices"], "indoorfuse.max_devices must be 1..1000000");
    c->max_devices = static_cast<std::size_t>(v);
  }
  if (x["metrics_interval_s"]) {
    c->metrics_interval_s = r.number(x["metrics_interval_s"], "indoorfuse.metrics_interval_s");
    if (!(c->metrics_interval_s > 0)) r.fail(x["metrics_interval_s"], "indoorfuse.metrics_interval_s must be positive");
  }
  if (x["node_calibration"]) c->node_calibration = r.boolean(x["node_calibration"], "indoorfuse.node_calibration");
  if (x["room_hold_updates"]) {
    const double v = r.number(x["room_hold_updates"], "indoorfuse.room_hold_updates");
    if (!(v >= 1 && v <= 100)) r.fail(x["room_hold_updates"], "indoorfuse.room_hold_updates must be 1..100");
    c->room_hold_updates = static_cast<int>(v);
  }
  if (const YAML::Node pl = x["path_loss"]) {
    if (pl["rssi_at_1m_dbm"]) c->default_rssi_at_1m_dbm = r.number(pl["rssi_at_1m_dbm"], "indoorfuse.path_loss.rssi_at_1m_dbm");
    if (pl["path_loss_exponent"]) c->default_path_loss_exponent = r.number(pl["path_loss_exponent"], "indoorfuse.path_loss.path_loss_exponent");
    if (pl["shadowing_sigma_db"]) c->default_shadowing_sigma_db = r.number(pl["shadowing_sigma_db"], "indoorfuse.path_loss.shadowing_sigma_db");
    if (!(c->default_path_loss_exponent > 0)) r.fail(pl, "indoorfuse.path_loss.path_loss_exponent must be positive");
  }
  if (const YAML::Node m = x["mqtt"]) {
    if (m["ca_file"]) c->mqtt.ca_file = r.str(m["ca_file"], "indoorfuse.mqtt.ca_file");
    if (m["cert_file"]) c->mqtt.cert_file = r.str(m["cert_file"], "indoorfuse.mqtt.cert_file");
    if (m["key_file"]) c->mqtt.key_file = r.str(m["key_file"], "indoorfuse.mqtt.key_file");
    if (m["keepalive_s"]) c->mqtt.keepalive_s = static_cast<int>(r.number(m["keepalive_s"], "indoorfuse.mqtt.keepalive_s"));
    for (std::string* f : {&c->mqtt.ca_file, &c->mqtt.cert_file, &c->mqtt.key_file}) {
      if (!f->empty() && std::filesystem::path(*f).is_relative()) *f = (std::filesystem::path(base) / *f).string();
    }
  }
  if (const YAML::Node nodes = x["nodes"]) {
    if (!nodes.IsMap()) r.fail(nodes, "indoorfuse.nodes is a map of node id to path loss");
    for (const auto& kv : nodes) {
      const std::string id = kv.first.Scalar();
      const std::size_t i = c->find_node(id);
      if (i == ServeConfig::npos) r.fail(kv.first, "indoorfuse.nodes: no node `" + id + "` in `nodes`");
      Node& n = c->nodes[i];
      const YAML::Node& v = kv.second;
      if (v["rssi_at_1m_dbm"]) n.rssi_at_1m_dbm = r.number(v["rssi_at_1m_dbm"], "rssi_at_1m_dbm");
      if (v["path_loss_exponent"]) n.path_loss_exponent = r.number(v["path_loss_exponent"], "path_loss_exponent");
      if (v["shadowing_sigma_db"]) n.shadowing_sigma_db = r.number(v["shadowing_sigma_db"], "shadowing_sigma_db");
    }
  }
  warn_unused(x,
              {"engine", "input_prefix", "output_prefix", "unique_id_prefix", "state_file", "window_s", "max_devices",
               "metrics_interval_s", "node_calibration", "room_hold_updates", "path_loss", "mqtt", "nodes"},
              "indoorfuse.", r, &c->warnings);
}

}  // namespace

bool glob_match(const std::string& p, const std::string& s) {
  std::size_t pi = 0, si = 0, star = std::string::npos, mark = 0;
  while (si < s.size()) {
    if (pi < p.size() && (p[pi] == '?' || p[pi] == s[si])) {
      ++pi;
      ++si;
    } else if (pi < p.size() && p[pi] == '*') {
      star = pi++;
      mark = si;
    } else if (star != std::string::npos) {
      pi = star + 1;
      si = ++mark;
    } else {
      return false;
    }
  }
  while (pi < p.size() && p[pi] == '*') ++pi;
  return pi == p.size();
}

std::string node_slug(const std::string& name) {
  std::string out;
  bool gap = false;
  for (char c : name) {
    const auto ch = static_cast<unsigned char>(c);
    if (std::isalnum(ch) || ch == '-') {
      if (gap && !out.empty()) out += '_';
      gap = false;
      out += static_cast<char>(std::tolower(ch));
    } else {
      gap = true;
    }
  }
  return out;
}

std::size_t ServeConfig::find_node(const std::string& id) const {
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    if (nodes[i].id == id) return i;
  }
  return npos;
}

Site ServeConfig::site() const {
  Site s;
  s.path = path;
  for (const Node& n : nodes) {
    SiteBeacon b;
    b.id = n.id;
    b.x_m = n.x;
    b.y_m = n.y;
    b.z_m = n.z;
    b.rssi_at_1m_dbm = n.rssi_at_1m_dbm.value_or(default_rssi_at_1m_dbm);
    b.path_loss_exponent = n.path_loss_exponent.value_or(default_path_loss_exponent);
    if (n.shadowing_sigma_db) {
      b.shadowing_sigma_db = n.shadowing_sigma_db;
    } else if (default_shadowing_sigma_db) {
      b.shadowing_sigma_db = default_shadowing_sigma_db;
    }
    s.beacons.push_back(b);
  }
  for (const Floor& f : floors) {
    if (!f.has_bounds) continue;
    if (!s.bounds) {
      s.bounds = SiteBounds{f.min_x, f.min_y, f.max_x, f.max_y};
    } else {
      s.bounds->min_x_m = std::min(s.bounds->min_x_m, f.min_x);
      s.bounds->min_y_m = std::min(s.bounds->min_y_m, f.min_y);
      s.bounds->max_x_m = std::max(s.bounds->max_x_m, f.max_x);
      s.bounds->max_y_m = std::max(s.bounds->max_y_m, f.max_y);
    }
  }
  // Rooms, numbered by floor: the floors' order in the file, 0 first.
  for (std::size_t k = 0; k < floors.size(); ++k) {
    for (const Room& r : floors[k].rooms) {
      SiteRoom room;
      room.name = r.name;
      room.floor = static_cast<int>(k);
      for (const Point2& p : r.polygon) room.polygon.push_back({p.x, p.y});
      if (room.polygon.size() >= 3) s.rooms.push_back(std::move(room));
    }
  }
  return s;
}

ServeConfig load_serve_config(const std::string& path, const std::string& engine_config) {
  ServeConfig c;
  c.path = path;
  c.engine = fusion::LocalizerConfig::preset(fusion::Mode::kKf);
  const Reader r(path);
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::BadFile&) {
    throw InputError(path, 0, "cannot read file");
  } catch (const YAML::ParserException& e) {
    throw InputError(path, static_cast<std::size_t>(e.mark.line) + 1, "malformed YAML: " + e.msg);
  }
  if (!root.IsMap()) throw InputError(path, 0, "expected a YAML map (an ESPresense-companion config.yaml)");
  read_mqtt(root["mqtt"], r, &c.mqtt, &c.warnings);
  if (root["timeout"]) c.timeout_s = r.seconds(root["timeout"], "timeout");
  if (root["away_timeout"]) c.away_timeout_s = r.seconds(root["away_timeout"], "away_timeout");
  if (c.away_timeout_s < c.timeout_s) r.fail(root["away_timeout"], "away_timeout must be at least timeout");

  if (const YAML::Node floors = root["floors"]) {
    if (!floors.IsSequence()) r.fail(floors, "`floors` must be a list");
    for (const YAML::Node& f : floors) {
      Floor fl;
      if (!f["id"]) r.fail(f, "a floor needs an `id`");
      fl.id = r.str(f["id"], "floors[].id");
      if (f["name"]) fl.name = r.str(f["name"], "floors[].name");
      if (const YAML::Node b = f["bounds"]) {
        if (!b.IsSequence() || b.size() != 2 || !b[0].IsSequence() || !b[1].IsSequence() || b[0].size() < 2 ||
            b[1].size() < 2) {
          r.fail(b, "floors[].bounds is [[x, y, z], [x, y, z]]");
        }
        fl.has_bounds = true;
        fl.min_x = r.number(b[0][0], "bounds");
        fl.min_y = r.number(b[0][1], "bounds");
        fl.max_x = r.number(b[1][0], "bounds");
        fl.max_y = r.number(b[1][1], "bounds");
        if (b[0].size() > 2) fl.min_z = r.number(b[0][2], "bounds");
        if (b[1].size() > 2) fl.max_z = r.number(b[1][2], "bounds");
        if (!(fl.max_x > fl.min_x && fl.max_y > fl.min_y)) r.fail(b, "floors[].bounds: the second corner must be above the first");
      }
      if (const YAML::Node rooms = f["rooms"]) {
        if (!rooms.IsSequence()) r.fail(rooms, "floors[].rooms must be a list");
        for (const YAML::Node& rm : rooms) {
          Room room;
          if (!rm["name"]) r.fail(rm, "a room needs a `name`");
          room.name = r.str(rm["name"], "rooms[].name");
          const YAML::Node pts = rm["points"];
          if (!pts || !pts.IsSequence() || pts.size() < 3) r.fail(rm, "room `" + room.name + "` needs `points`: at least 3 [x, y]");
          for (const YAML::Node& p : pts) {
            if (!p.IsSequence() || p.size() < 2) r.fail(p, "a room point is [x, y]");
            room.polygon.push_back({r.number(p[0], "x"), r.number(p[1], "y")});
          }
          warn_unused(rm, {"name", "points"}, "floors[].rooms[].", r, &c.warnings);
          fl.rooms.push_back(std::move(room));
        }
      }
      warn_unused(f, {"id", "name", "bounds", "rooms"}, "floors[].", r, &c.warnings);
      c.floors.push_back(std::move(fl));
    }
  }
  if (const YAML::Node nodes = root["nodes"]) {
    if (!nodes.IsSequence()) r.fail(nodes, "`nodes` must be a list");
    for (const YAML::Node& n : nodes) {
      Node node;
      if (!n["name"] && !n["id"]) r.fail(n, "a node needs a `name` or an `id`");
      if (n["name"]) node.name = r.str(n["name"], "nodes[].name");
      node.id = n["id"] ? r.str(n["id"], "nodes[].id") : node_slug(node.name);
      if (node.id.empty()) r.fail(n, "node `" + node.name + "` has no usable id");
      if (c.find_node(node.id) != ServeConfig::npos) r.fail(n, "two nodes with the id `" + node.id + "`");
      const YAML::Node p = n["point"];
      if (!p || !p.IsSequence() || p.size() < 2) r.fail(n, "node `" + node.id + "` needs `point`: [x, y, z]");
      node.x = r.number(p[0], "point");
      node.y = r.number(p[1], "point");
      if (p.size() > 2) node.z = r.number(p[2], "point");
      if (const YAML::Node fl = n["floors"]) {
        if (!fl.IsSequence()) r.fail(fl, "nodes[].floors must be a list");
        for (const YAML::Node& f : fl) node.floors.push_back(r.str(f, "nodes[].floors[]"));
      }
      warn_unused(n, {"name", "id", "point", "floors"}, "nodes[].", r, &c.warnings);
      c.nodes.push_back(std::move(node));
    }
  }
  if (c.nodes.size() < 3) throw InputError(path, 0, "`nodes` lists " + std::to_string(c.nodes.size()) + " nodes; positioning needs at least 3");
  c.devices = patterns(root["devices"], "devices", r);
  c.exclude_devices = patterns(root["exclude_devices"], "exclude_devices", r);
  read_indoorfuse(root["indoorfuse"], r, &c);
  if (!engine_config.empty()) c.engine = load_localizer_config(engine_config, fusion::Mode::kKf);
  warn_unused(root,
              {"mqtt", "timeout", "away_timeout", "floors", "nodes", "devices", "exclude_devices", "indoorfuse"}, "", r,
              &c.warnings);
  return c;
}

}  // namespace indoorfuse::host::serve
