// Floor maps as walls: the GeoJSON floor plans of the Microsoft Indoor Location Competition 2.0
// (`geojson_map.json` beside `floor_info.json`).
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "indoorfuse/host/io/site.hpp"

namespace indoorfuse::host {

struct FloorMap {
  std::vector<SiteWall> walls;  ///< Every polygon ring's edges, in metres.
  SiteBounds bounds;            ///< The floor's extent: 0..width x 0..height.
  std::size_t polygons = 0;     ///< Rings read (the outline's and every unit's).
};

/// Reads an ILC floor plan: a GeoJSON FeatureCollection in longitude / latitude whose features
/// are the floor's outline (a Polygon or MultiPolygon) and its units (shops, rooms: Polygons),
/// and `floor_info.json`'s `map_info.width` and `height` (metres). The plan's bounding box is
/// the floor's 0..width x 0..height, the frame of the waypoints (the competition's own
/// plotting maps it so; the files give no other transform). Each ring's edges become walls
/// (units are closed: a shop's entrance is not in the plan). Throws InputError naming the file.
FloorMap load_ilc_floor_map(const std::string& geojson_path, const std::string& floor_info_path);

/// The floor map beside an ILC path file (`<floor>/path_data_files/<id>.txt` ->
/// `<floor>/geojson_map.json`, `<floor>/floor_info.json`), if both are there.
bool find_ilc_floor_map(const std::string& path_file, std::string* geojson_path, std::string* floor_info_path);

}  // namespace indoorfuse::host
