// Site files: where the beacons are and what is known of their radio.
//
// JSON object with a "beacons" array; each beacon has "id" (string or integer, unique),
// "x_m", "y_m", optional "z_m", and optionally its calibration "rssi_at_1m_dbm",
// "path_loss_exponent" and "shadowing_sigma_db". Optional "bounds": {"min_x_m", "min_y_m",
// "max_x_m", "max_y_m"}; optional "walls": [{"x1_m", "y1_m", "x2_m", "y2_m", "attenuation_db"}];
// optional "rooms": [{"name", "polygon": [[x_m, y_m], ...], "floor"}]; beacons' optional
// integer "floor" and "position_sigma_m" (the survey's sd, m); optional "floors": [{"id", "name"}];
// optional "radio_map": {"points": [{"x_m", "y_m", "rssi": {"<beacon id>": dBm}}], "use", "cell_m",
// "bandwidth_m", "prior_weight"} (decision 0020). Specified in docs/site-format.md.
#pragma once

#include <array>
#include <cstddef>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace indoorfuse::host {

struct SiteBeacon {
  std::string id;
  double x_m = 0;
  double y_m = 0;
  std::optional<double> z_m;
  std::optional<double> rssi_at_1m_dbm;
  std::optional<double> path_loss_exponent;
  std::optional<double> shadowing_sigma_db;
  int floor = 0;  ///< The storey it is on (a multi-floor site).
  /// How far (x_m, y_m) may be from where it hangs (sd per axis, m; decision 0019): the engine
  /// learns its position with that prior. None: the config's radio.anchor_prior_sigma_m.
  std::optional<double> position_sigma_m;
};

/// A floor of a multi-floor site.
struct SiteFloor {
  int id = 0;
  std::string name;
};

struct SiteWall {
  double x1_m = 0, y1_m = 0, x2_m = 0, y2_m = 0;
  double attenuation_db = 0;
  std::optional<int> floor;  ///< The floor it stands on; none: every floor.
};

/// A named room: its outline (vertices in order, closed implicitly) and floor.
struct SiteRoom {
  std::string name;
  int floor = 0;
  std::vector<std::array<double, 2>> polygon;
};

/// One surveyed spot of a radio map: where, and the RSSI of each beacon heard there.
struct SiteSurveyPoint {
  double x_m = 0, y_m = 0;
  std::vector<std::pair<std::size_t, double>> rssi;  ///< (beacon index in Site::beacons, dBm)
};

/// A radio map's survey and how to build it (host/eval/radio_map.hpp; docs/site-format.md).
struct SiteRadioMap {
  std::vector<SiteSurveyPoint> points;
  bool use = true;  ///< false: kept in the file, the path-loss model weighs every beacon.
  double cell_m = 0.5;
  std::optional<double> bandwidth_m;   ///< None: cross-validated on the points.
  std::optional<double> prior_weight;  ///< None: cross-validated on the points.
};

struct SiteBounds {
  double min_x_m = 0;
  double min_y_m = 0;
  double max_x_m = 0;
  double max_y_m = 0;
};

struct Site {
  std::string path;
  std::vector<SiteBeacon> beacons;
  std::optional<SiteBounds> bounds;
  std::vector<SiteWall> walls;
  std::vector<SiteRoom> rooms;
  std::vector<SiteFloor> floors;
  std::optional<SiteRadioMap> radio_map;

  /// Whether the site has more than one floor (listed, or among its beacons and rooms).
  bool multi_floor() const;
  /// The lowest and highest floor of the site (its listed floors, beacons and rooms).
  void floor_range(int* lo, int* hi) const;

  /// Index of the beacon with this id, or npos.
  std::size_t find(const std::string& id) const;
  static constexpr std::size_t npos = static_cast<std::size_t>(-1);
};

/// Loads and validates a site file; throws InputError with file:line on any problem
/// (malformed JSON, missing or non-numeric fields, non-finite values, duplicate ids, more
/// beacons than the core's capacity).
Site load_site(const std::string& path);

/// Parses site JSON text; `source` names it in messages.
Site parse_site_text(const std::string& text, const std::string& source);

/// The site as JSON in the format load_site reads.
std::string site_to_json(const Site& site);
void save_site(const std::string& path, const Site& site);

}  // namespace indoorfuse::host
