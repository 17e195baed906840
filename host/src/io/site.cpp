#include "indoorfuse/host/io/site.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <set>

#include "indoorfuse/host/io/finite_output.hpp"
#include "indoorfuse/host/io/input_error.hpp"
#include "indoorfuse/host/io/json_reader.hpp"
#include "indoorfuse/host/io/output_file.hpp"

namespace indoorfuse::host {
namespace {

using nlohmann::json;

/// nlohmann/json keeps no positions after parsing, so semantic errors point at the line where
/// the offending beacon's id appears (found by searching the text), or at line 1.
class SiteParser {
 public:
  SiteParser(std::string path, std::string text) : path_(std::move(path)), text_(std::move(text)) {}

  Site parse() {
    const json doc = parse_json_text(text_, path_);
    if (!doc.is_object()) fail(1, "expected a JSON object with a \"beacons\" array");
    if (!doc.contains("beacons") || !doc["beacons"].is_array()) {
      fail(1, "expected a \"beacons\" array");
    }
    const std::string unknown = first_unknown_key(
        doc, {"beacons", "bounds", "walls", "rooms", "floors", "radio_map", "name", "description"});
    if (!unknown.empty())
      fail(line_near("\"" + unknown + "\"", 0), "unknown key \"" + unknown + "\"");
    Site site;
    site.path = path_;
    std::set<std::string> seen;
    for (const json& b : doc["beacons"]) {
      if (!b.is_object()) fail(line_near("\"beacons\"", 0), "each beacon must be a JSON object");
      SiteBeacon beacon;
      // Beacons appear in file order, so the next "id" key is this beacon's.
      const std::size_t line = line_near("\"id\"", search_from_);
      beacon.id = id_of(b, line);
      const std::string unknown_key = first_unknown_key(
          b, {"id", "x_m", "y_m", "z_m", "floor", "rssi_at_1m_dbm", "path_loss_exponent",
              "shadowing_sigma_db", "calibration", "position_sigma_m"});
      if (!unknown_key.empty())
        fail(line, "beacon '" + beacon.id + "': unknown key \"" + unknown_key + "\"");
      beacon.x_m = number(b, "x_m", line);
      beacon.y_m = number(b, "y_m", line);
      beacon.z_m = optional_number(b, "z_m", line);
      beacon.rssi_at_1m_dbm = optional_number(b, "rssi_at_1m_dbm", line);
      beacon.path_loss_exponent = optional_number(b, "path_loss_exponent", line);
      beacon.shadowing_sigma_db = optional_number(b, "shadowing_sigma_db", line);
      beacon.position_sigma_m = optional_number(b, "position_sigma_m", line);
      if (beacon.position_sigma_m && !(*beacon.position_sigma_m >= 0)) {
        fail(line, "beacon '" + beacon.id +
                       "': position_sigma_m must be >= 0 (metres, the survey's sd per axis)");
      }
      if (b.contains("floor")) {
        if (!b["floor"].is_number_integer() || b["floor"].get<long long>() < -128 ||
            b["floor"].get<long long>() > 127) {
          fail(line, "beacon '" + beacon.id + "': \"floor\" must be an integer in [-128, 127]");
        }
        beacon.floor = b["floor"].get<int>();
      }
      if (b.contains("calibration")) apply_calibration_file(b["calibration"], line, &beacon);
      if (beacon.path_loss_exponent && !(*beacon.path_loss_exponent > 0)) {
        fail(line, "beacon '" + beacon.id + "': path_loss_exponent must be > 0");
      }
      if (!seen.insert(beacon.id).second) fail(line, "duplicate beacon id '" + beacon.id + "'");
      site.beacons.push_back(beacon);
    }
    if (doc.contains("bounds")) {
      const json& b = doc["bounds"];
      const std::size_t line = line_near("\"bounds\"", 0);
      if (!b.is_object()) fail(line, "\"bounds\" must be an object");
      SiteBounds bounds{number(b, "min_x_m", line), number(b, "min_y_m", line),
                        number(b, "max_x_m", line), number(b, "max_y_m", line)};
      if (!(bounds.min_x_m < bounds.max_x_m) || !(bounds.min_y_m < bounds.max_y_m)) {
        fail(line, "\"bounds\" must have min < max on both axes");
      }
      site.bounds = bounds;
    }
    if (doc.contains("walls")) {
      const json& walls = doc["walls"];
      const std::size_t line = line_near("\"walls\"", 0);
      if (!walls.is_array()) fail(line, "\"walls\" must be an array");
      for (const json& w : walls) {
        if (!w.is_object()) fail(line, "each wall must be an object");
        SiteWall wall{number(w, "x1_m", line),           number(w, "y1_m", line),
                      number(w, "x2_m", line),           number(w, "y2_m", line),
                      number(w, "attenuation_db", line), std::nullopt};
        if (wall.attenuation_db < 0) fail(line, "wall attenuation_db must be >= 0");
        if (w.contains("floor")) {
          if (!w["floor"].is_number_integer() || w["floor"].get<long long>() < -128 ||
              w["floor"].get<long long>() > 127) {
            fail(line, "a wall's \"floor\" must be an integer in [-128, 127]");
          }
          wall.floor = w["floor"].get<int>();
        }
        site.walls.push_back(wall);
      }
    }
    if (doc.contains("rooms")) {
      const json& rooms = doc["rooms"];
      const std::size_t line = line_near("\"rooms\"", 0);
      if (!rooms.is_array()) fail(line, "\"rooms\" must be an array");
      std::set<std::string> names;
      for (const json& r : rooms) {
        if (!r.is_object()) fail(line, "each room must be an object");
        const std::string bad = first_unknown_key(r, {"name", "polygon", "floor"});
        if (!bad.empty())
          fail(line_near("\"" + bad + "\"", line), "unknown room key \"" + bad + "\"");
        SiteRoom room;
        if (!r.contains("name") || !r["name"].is_string() || r["name"].get<std::string>().empty()) {
          fail(line, "each room needs a non-empty \"name\"");
        }
        room.name = r["name"].get<std::string>();
        if (!names.insert(room.name).second) fail(line, "duplicate room name '" + room.name + "'");
        if (r.contains("floor")) {
          if (!r["floor"].is_number_integer())
            fail(line, "room '" + room.name + "': \"floor\" must be an integer");
          room.floor = r["floor"].get<int>();
        }
        if (!r.contains("polygon") || !r["polygon"].is_array() || r["polygon"].size() < 3) {
          fail(line, "room '" + room.name +
                         "': \"polygon\" must be an array of at least 3 [x_m, y_m] points");
        }
        for (const json& p : r["polygon"]) {
          if (!p.is_array() || p.size() != 2 || !p[0].is_number() || !p[1].is_number() ||
              !std::isfinite(p[0].get<double>()) || !std::isfinite(p[1].get<double>())) {
            fail(line, "room '" + room.name + "': each polygon point must be [x_m, y_m], finite");
          }
          room.polygon.push_back({p[0].get<double>(), p[1].get<double>()});
        }
        site.rooms.push_back(std::move(room));
      }
      if (site.rooms.size() > 254) fail(line, "more than 254 rooms");
    }
    if (doc.contains("floors")) {
      const json& floors = doc["floors"];
      const std::size_t line = line_near("\"floors\"", 0);
      if (!floors.is_array()) fail(line, "\"floors\" must be an array");
      std::set<int> ids;
      for (const json& f : floors) {
        if (!f.is_object()) fail(line, "each floor must be an object");
        const std::string bad = first_unknown_key(f, {"id", "name"});
        if (!bad.empty()) fail(line, "unknown floor key \"" + bad + "\"");
        if (!f.contains("id") || !f["id"].is_number_integer() || f["id"].get<long long>() < -128 ||
            f["id"].get<long long>() > 127) {
          fail(line, "each floor needs an integer \"id\" in [-128, 127]");
        }
        SiteFloor floor;
        floor.id = f["id"].get<int>();
        if (f.contains("name")) {
          if (!f["name"].is_string())
            fail(line, "floor " + std::to_string(floor.id) + ": \"name\" must be a string");
          floor.name = f["name"].get<std::string>();
        }
        if (!ids.insert(floor.id).second)
          fail(line, "duplicate floor id " + std::to_string(floor.id));
        site.floors.push_back(floor);
      }
    }
    {
      int lo = 0, hi = 0;
      site.floor_range(&lo, &hi);
      if (hi - lo >= 32)
        fail(1, "the floors span more than 32 storeys (" + std::to_string(lo) + " to " +
                    std::to_string(hi) + ")");
    }
    if (doc.contains("radio_map")) parse_radio_map(doc["radio_map"], &site);
    // A floor plan alone (walls, no beacons) is a site for dead reckoning with map matching.
    if (site.beacons.empty() && site.walls.empty()) fail(1, "the \"beacons\" array is empty");
    return site;
  }

 private:
  [[noreturn]] void fail(std::size_t line, const std::string& reason) const {
    throw InputError(path_, line, reason);
  }

  std::size_t line_near(const std::string& needle, std::size_t from) {
    const std::size_t pos = text_.find(needle, from);
    if (pos == std::string::npos) return 1;
    search_from_ = pos + needle.size();
    // Beacons are looked up in file order: count newlines from the last answer on, so a site
    // of n beacons costs O(size of the text), not O(n * size).
    if (pos < counted_to_) {
      counted_to_ = 0;
      counted_line_ = 1;
    }
    for (; counted_to_ < pos; ++counted_to_) {
      if (text_[counted_to_] == '\n') ++counted_line_;
    }
    return counted_line_;
  }

  /// `"calibration": "FILE"`: the output of `indoorfuse calibrate pathloss --json`, by path
  /// (relative to the site file); its model is the beacon's. Values written beside it in the
  /// site too are refused as ambiguous.
  void apply_calibration_file(const json& v, std::size_t line, SiteBeacon* beacon) {
    if (!v.is_string() || v.get<std::string>().empty())
      fail(line, "beacon '" + beacon->id + "': \"calibration\" must be a file path");
    if (beacon->rssi_at_1m_dbm || beacon->path_loss_exponent || beacon->shadowing_sigma_db) {
      fail(line, "beacon '" + beacon->id +
                     "': \"calibration\" and rssi_at_1m_dbm / path_loss_exponent / "
                     "shadowing_sigma_db: give one");
    }
    std::filesystem::path file = v.get<std::string>();
    if (file.is_relative()) file = std::filesystem::path(path_).parent_path() / file;
    const json cal = read_json_file(file.string());
    double p0 = 0, gamma = 0, sigma = 0;
    if (!cal.is_object() || !cal.contains("rssi_at_1m_dbm") || !cal.contains("gamma") ||
        !finite_number(cal["rssi_at_1m_dbm"], &p0) || !finite_number(cal["gamma"], &gamma) ||
        !(gamma > 0)) {
      throw InputError(
          file.string(), 0,
          "not the output of `indoorfuse calibrate pathloss --json` (needs gamma > 0 and "
          "rssi_at_1m_dbm), named by beacon '" +
              beacon->id + "' of " + path_);
    }
    beacon->rssi_at_1m_dbm = p0;
    beacon->path_loss_exponent = gamma;
    if (cal.contains("shadowing_sigma_db") && finite_number(cal["shadowing_sigma_db"], &sigma) &&
        sigma > 0) {
      beacon->shadowing_sigma_db = sigma;
    }
  }

  /// "radio_map": {"points": [{"x_m", "y_m", "rssi": {"<beacon id>": dBm, ...}}, ...],
  /// "use", "cell_m", "bandwidth_m", "prior_weight"}.
  void parse_radio_map(const json& m, Site* site) {
    const std::size_t line = line_near("\"radio_map\"", 0);
    if (!m.is_object()) fail(line, "\"radio_map\" must be an object");
    const std::string bad = first_unknown_key(m, {"points", "use", "cell_m", "bandwidth_m", "prior_weight"});
    if (!bad.empty()) fail(line, "unknown radio_map key \"" + bad + "\"");
    if (!site->bounds) fail(line, "a \"radio_map\" needs the site's \"bounds\" (the map covers them)");
    if (site->multi_floor()) fail(line, "a \"radio_map\" is one floor's survey: not on a multi-floor site");
    SiteRadioMap map;
    if (m.contains("use")) {
      if (!m["use"].is_boolean()) fail(line, "radio_map \"use\" must be true or false");
      map.use = m["use"].get<bool>();
    }
    if (m.contains("cell_m")) map.cell_m = number(m, "cell_m", line);
    if (!(map.cell_m > 0)) fail(line, "radio_map \"cell_m\" must be > 0");
    map.bandwidth_m = optional_number(m, "bandwidth_m", line);
    if (map.bandwidth_m && !(*map.bandwidth_m > 0)) fail(line, "radio_map \"bandwidth_m\" must be > 0");
    map.prior_weight = optional_number(m, "prior_weight", line);
    if (map.prior_weight && !(*map.prior_weight >= 0)) fail(line, "radio_map \"prior_weight\" must be >= 0");
    if (!m.contains("points") || !m["points"].is_array() || m["points"].empty()) {
      fail(line, "radio_map needs a non-empty \"points\" array");
    }
    std::size_t k = 0;
    for (const json& p : m["points"]) {
      const std::string where = "radio_map point " + std::to_string(k++);
      if (!p.is_object()) fail(line, where + " must be an object");
      const std::string pbad = first_unknown_key(p, {"x_m", "y_m", "rssi"});
      if (!pbad.empty()) fail(line, where + ": unknown key \"" + pbad + "\"");
      SiteSurveyPoint point;
      point.x_m = number(p, "x_m", line);
      point.y_m = number(p, "y_m", line);
      if (!p.contains("rssi") || !p["rssi"].is_object()) {
        fail(line, where + " needs an \"rssi\" object of beacon id: dBm");
      }
      for (const auto& [id, v] : p["rssi"].items()) {
        const std::size_t b = site->find(id);
        if (b == Site::npos) fail(line, where + ": no beacon '" + id + "' in the site");
        point.rssi.emplace_back(b, checked(v, "rssi", line));
      }
      map.points.push_back(std::move(point));
    }
    site->radio_map = std::move(map);
  }

  std::string id_of(const json& b, std::size_t line) {
    if (!b.contains("id")) fail(line, "beacon without an \"id\"");
    const json& id = b["id"];
    if (id.is_string() && !id.get<std::string>().empty()) return id.get<std::string>();
    if (id.is_number_integer()) return std::to_string(id.get<long long>());
    fail(line, "beacon \"id\" must be a non-empty string or an integer");
  }

  double number(const json& obj, const std::string& key, std::size_t line) {
    if (!obj.contains(key)) fail(line, "missing number \"" + key + "\"");
    return checked(obj[key], key, line);
  }

  std::optional<double> optional_number(const json& obj, const std::string& key, std::size_t line) {
    if (!obj.contains(key) || obj[key].is_null()) return std::nullopt;
    return checked(obj[key], key, line);
  }

  double checked(const json& v, const std::string& key, std::size_t line) {
    if (!v.is_number()) fail(line, "\"" + key + "\" must be a number");
    double x = 0;
    if (!finite_number(v, &x)) fail(line, "\"" + key + "\" must be finite");
    return x;
  }

  std::string path_;
  std::string text_;
  std::size_t search_from_ = 0;
  std::size_t counted_to_ = 0;    ///< line_near: text_[0, counted_to_) has been counted,
  std::size_t counted_line_ = 1;  ///< and this is the line at counted_to_.
};

}  // namespace

std::size_t Site::find(const std::string& id) const {
  for (std::size_t i = 0; i < beacons.size(); ++i) {
    if (beacons[i].id == id) return i;
  }
  return npos;
}

std::string site_to_json(const Site& site) {
  json j;
  j["beacons"] = json::array();
  for (const SiteBeacon& b : site.beacons) {
    json o = {{"id", b.id}, {"x_m", b.x_m}, {"y_m", b.y_m}};
    if (b.z_m) o["z_m"] = *b.z_m;
    if (b.rssi_at_1m_dbm) o["rssi_at_1m_dbm"] = *b.rssi_at_1m_dbm;
    if (b.path_loss_exponent) o["path_loss_exponent"] = *b.path_loss_exponent;
    if (b.shadowing_sigma_db) o["shadowing_sigma_db"] = *b.shadowing_sigma_db;
    if (b.floor != 0) o["floor"] = b.floor;
    if (b.position_sigma_m) o["position_sigma_m"] = *b.position_sigma_m;
    j["beacons"].push_back(o);
  }
  if (site.bounds) {
    j["bounds"] = {{"min_x_m", site.bounds->min_x_m},
                   {"min_y_m", site.bounds->min_y_m},
                   {"max_x_m", site.bounds->max_x_m},
                   {"max_y_m", site.bounds->max_y_m}};
  }
  if (!site.walls.empty()) {
    j["walls"] = json::array();
    for (const SiteWall& w : site.walls) {
      j["walls"].push_back({{"x1_m", w.x1_m},
                            {"y1_m", w.y1_m},
                            {"x2_m", w.x2_m},
                            {"y2_m", w.y2_m},
                            {"attenuation_db", w.attenuation_db}});
      if (w.floor) j["walls"].back()["floor"] = *w.floor;
    }
  }
  if (!site.rooms.empty()) {
    j["rooms"] = json::array();
    for (const SiteRoom& r : site.rooms) {
      json poly = json::array();
      for (const auto& p : r.polygon) poly.push_back({p[0], p[1]});
      j["rooms"].push_back({{"name", r.name}, {"floor", r.floor}, {"polygon", poly}});
    }
  }
  if (!site.floors.empty()) {
    j["floors"] = json::array();
    for (const SiteFloor& f : site.floors) j["floors"].push_back({{"id", f.id}, {"name", f.name}});
  }
  if (site.radio_map) {
    const SiteRadioMap& m = *site.radio_map;
    json o = {{"use", m.use}, {"cell_m", m.cell_m}, {"points", json::array()}};
    if (m.bandwidth_m) o["bandwidth_m"] = *m.bandwidth_m;
    if (m.prior_weight) o["prior_weight"] = *m.prior_weight;
    for (const SiteSurveyPoint& p : m.points) {
      json rssi = json::object();
      for (const auto& [b, v] : p.rssi) rssi[site.beacons.at(b).id] = v;
      o["points"].push_back({{"x_m", p.x_m}, {"y_m", p.y_m}, {"rssi", rssi}});
    }
    j["radio_map"] = o;
  }
  return json_text(j) + "\n";
}

void Site::floor_range(int* lo, int* hi) const {
  bool any = false;
  auto take = [&](int f) {
    *lo = any ? std::min(*lo, f) : f;
    *hi = any ? std::max(*hi, f) : f;
    any = true;
  };
  for (const SiteFloor& f : floors) take(f.id);
  for (const SiteBeacon& b : beacons) take(b.floor);
  for (const SiteRoom& r : rooms) take(r.floor);
  for (const SiteWall& w : walls) {
    if (w.floor) take(*w.floor);
  }
  if (!any) *lo = *hi = 0;
}

bool Site::multi_floor() const {
  int lo = 0, hi = 0;
  floor_range(&lo, &hi);
  return hi > lo;
}

void save_site(const std::string& path, const Site& site) {
  OutputFile file(path);
  file.stream() << site_to_json(site);
  file.commit();
}

Site load_site(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path, 0, "cannot open file");
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (text.find_first_not_of(" \t\r\n") == std::string::npos) {
    throw InputError(path, 1, "empty file: expected a site JSON object");
  }
  return SiteParser(path, std::move(text)).parse();
}

Site parse_site_text(const std::string& text, const std::string& source) {
  return SiteParser(source, text).parse();
}

}  // namespace indoorfuse::host
