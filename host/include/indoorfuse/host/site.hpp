// Site files: where the beacons are and what is known of their radio.
//
// JSON object with a "beacons" array; each beacon has "id" (string or integer, unique),
// "x_m", "y_m", optional "z_m", and optionally its calibration "rssi_at_1m_dbm" and
// "path_loss_exponent". Optional "bounds": {"min_x_m", "min_y_m", "max_x_m", "max_y_m"}.
// Specified in docs/site-format.md.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

namespace indoorfuse::host {

struct SiteBeacon {
  std::string id;
  double x_m = 0;
  double y_m = 0;
  std::optional<double> z_m;
  std::optional<double> rssi_at_1m_dbm;
  std::optional<double> path_loss_exponent;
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

  /// Index of the beacon with this id, or npos.
  std::size_t find(const std::string& id) const;
  static constexpr std::size_t npos = static_cast<std::size_t>(-1);
};

/// Loads and validates a site file; throws InputError with file:line on any problem
/// (malformed JSON, missing or non-numeric fields, non-finite values, duplicate ids, more
/// beacons than the core's capacity).
Site load_site(const std::string& path);

}  // namespace indoorfuse::host
