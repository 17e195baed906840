#include "indoorfuse/host/import/floor_map.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>

#include "indoorfuse/host/io/input_error.hpp"

namespace indoorfuse::host {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

json read_json(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path, 0, "cannot open");
  std::stringstream ss;
  ss << in.rdbuf();
  json doc = json::parse(ss.str(), nullptr, /*allow_exceptions=*/false);
  if (doc.is_discarded()) throw InputError(path, 0, "not valid JSON");
  return doc;
}

using Ring = std::vector<std::array<double, 2>>;

/// The rings of a Polygon (coordinates: rings of [lon, lat]) or MultiPolygon (polygons of rings).
void collect_rings(const json& geometry, const std::string& path, std::vector<Ring>* rings) {
  if (!geometry.is_object() || !geometry.contains("type") || !geometry.contains("coordinates")) {
    throw InputError(path, 0, "a feature without a geometry type and coordinates");
  }
  const std::string type = geometry["type"].is_string() ? geometry["type"].get<std::string>() : "";
  auto ring_of = [&](const json& r) {
    if (!r.is_array()) throw InputError(path, 0, type + ": a ring that is not an array");
    Ring ring;
    for (const json& p : r) {
      if (!p.is_array() || p.size() < 2 || !p[0].is_number() || !p[1].is_number()) {
        throw InputError(path, 0, type + ": a position that is not [longitude, latitude]");
      }
      const double lon = p[0].get<double>(), lat = p[1].get<double>();
      if (!std::isfinite(lon) || !std::isfinite(lat)) throw InputError(path, 0, type + ": a non-finite position");
      ring.push_back({lon, lat});
    }
    if (ring.size() >= 2) rings->push_back(std::move(ring));
  };
  const json& c = geometry["coordinates"];
  if (!c.is_array()) throw InputError(path, 0, type + ": coordinates are not an array");
  if (type == "Polygon") {
    for (const json& r : c) ring_of(r);
  } else if (type == "MultiPolygon") {
    for (const json& poly : c) {
      if (!poly.is_array()) throw InputError(path, 0, "MultiPolygon: a polygon that is not an array");
      for (const json& r : poly) ring_of(r);
    }
  } else if (type == "LineString") {
    ring_of(c);
  }
  // Points and other geometries carry no walls.
}

}  // namespace

FloorMap load_ilc_floor_map(const std::string& geojson_path, const std::string& floor_info_path) {
  const json info = read_json(floor_info_path);
  if (!info.contains("map_info") || !info["map_info"].is_object() || !info["map_info"].contains("width") ||
      !info["map_info"].contains("height") || !info["map_info"]["width"].is_number() ||
      !info["map_info"]["height"].is_number()) {
    throw InputError(floor_info_path, 0, "expected {\"map_info\": {\"width\": metres, \"height\": metres}}");
  }
  const double width = info["map_info"]["width"].get<double>(), height = info["map_info"]["height"].get<double>();
  if (!(width > 0) || !(height > 0) || !std::isfinite(width) || !std::isfinite(height)) {
    throw InputError(floor_info_path, 0, "map_info width and height must be positive");
  }
  const json doc = read_json(geojson_path);
  if (!doc.is_object() || !doc.contains("features") || !doc["features"].is_array()) {
    throw InputError(geojson_path, 0, "expected a GeoJSON FeatureCollection with a \"features\" array");
  }
  std::vector<Ring> rings;
  for (const json& f : doc["features"]) {
    if (!f.is_object() || !f.contains("geometry") || f["geometry"].is_null()) continue;
    collect_rings(f["geometry"], geojson_path, &rings);
  }
  if (rings.empty()) throw InputError(geojson_path, 0, "no polygon in the floor plan");
  double lon0 = std::numeric_limits<double>::infinity(), lat0 = lon0, lon1 = -lon0, lat1 = -lon0;
  for (const Ring& r : rings) {
    for (const auto& p : r) {
      lon0 = std::min(lon0, p[0]);
      lon1 = std::max(lon1, p[0]);
      lat0 = std::min(lat0, p[1]);
      lat1 = std::max(lat1, p[1]);
    }
  }
  if (!(lon1 > lon0) || !(lat1 > lat0)) throw InputError(geojson_path, 0, "the floor plan spans no area");
  FloorMap map;
  map.bounds = {0, 0, width, height};
  map.polygons = rings.size();
  const double sx = width / (lon1 - lon0), sy = height / (lat1 - lat0);
  for (const Ring& r : rings) {
    for (std::size_t k = 1; k < r.size(); ++k) {
      SiteWall w;
      w.x1_m = (r[k - 1][0] - lon0) * sx;
      w.y1_m = (r[k - 1][1] - lat0) * sy;
      w.x2_m = (r[k][0] - lon0) * sx;
      w.y2_m = (r[k][1] - lat0) * sy;
      if (w.x1_m == w.x2_m && w.y1_m == w.y2_m) continue;  // a repeated vertex
      map.walls.push_back(w);
    }
  }
  return map;
}

bool find_ilc_floor_map(const std::string& path_file, std::string* geojson_path, std::string* floor_info_path) {
  const fs::path floor = fs::path(path_file).parent_path().parent_path();
  const fs::path g = floor / "geojson_map.json", i = floor / "floor_info.json";
  std::error_code ec;
  if (!fs::is_regular_file(g, ec) || !fs::is_regular_file(i, ec)) return false;
  *geojson_path = g.string();
  *floor_info_path = i.string();
  return true;
}

}  // namespace indoorfuse::host
