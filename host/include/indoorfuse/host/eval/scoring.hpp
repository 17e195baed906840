// Scoring tracks against ground truth: errors, their empirical CDF, and how well the
// estimates' covariances cover them.
#pragma once

#include <cstddef>
#include <nlohmann/json.hpp>
#include <vector>

#include "indoorfuse/base/error_stats.hpp"
#include "indoorfuse/host/io/event_log.hpp"
#include "indoorfuse/host/io/site.hpp"
#include "indoorfuse/host/io/track.hpp"

namespace indoorfuse::host {

struct TrackErrors {
  ErrorStats stats;            ///< Position error [m] over the scored points.
  std::vector<double> sorted;  ///< The errors, ascending (the empirical CDF).
  /// Each scored point's squared Mahalanobis distance under its own covariance (coverage()).
  std::vector<double> mahalanobis2;
};

/// Errors of the track's position estimates (is_position_estimate: ok, dead_reckoning,
/// outside_bounds) against the log's truth_pos, linearly
/// interpolated at each point's time; points outside the truth's time span are skipped.
/// At most the first `max_points` scorable points count (the seed report scores each test over
/// its first 200 paired measurements).
TrackErrors score_track(const std::vector<TrackPoint>& track, const EventLog& truth,
                        std::size_t max_points = static_cast<std::size_t>(-1));

/// Room output against the truth's room (the site's rooms; the truth position interpolated at
/// each scored estimate's time and looked up in the same raster the engine uses).
struct RoomScore {
  std::size_t n = 0;                  ///< Estimates scored.
  double accuracy_pct = 0;            ///< Published room == truth's room (outside = outside).
  double minutes = 0;                 ///< From the first to the last scored estimate.
  double flaps_per_min = 0;           ///< Changes of the published room.
  double truth_changes_per_min = 0;   ///< Changes of the truth's room (what a perfect output has).
  double raw_accuracy_pct = 0;        ///< The room of the point estimate, without the tracker.
  double raw_flaps_per_min = 0;
  /// The nearest-receiver baseline (what a room-presence system does without a filter): at each
  /// scored estimate's time, the room of the beacon heard strongest in the second before (no
  /// room when none was heard); only with `adverts`.
  std::size_t baseline_n = 0;
  double baseline_accuracy_pct = 0;
  double baseline_flaps_per_min = 0;
};
/// An advert as the baseline needs it: time, the beacon's index in the site, RSSI.
struct RoomAdvert {
  double t_s;
  std::size_t beacon;
  double rssi_dbm;
};
RoomScore score_rooms(const std::vector<TrackPoint>& track, const EventLog& truth, const Site& site,
                      const std::vector<RoomAdvert>* adverts = nullptr);

/// Floor output against the truth's floor (the log's truth_floor events: the last one at or
/// before each scored estimate's time), with the strongest beacon's floor as the baseline.
struct FloorScore {
  std::size_t n = 0;                 ///< Estimates scored (with a floor and a truth floor).
  double accuracy_pct = 0;           ///< Published floor == truth's floor.
  double changes_per_min = 0;        ///< Changes of the published floor.
  double truth_changes_per_min = 0;  ///< Changes of the truth's floor.
  std::size_t baseline_n = 0;
  double baseline_accuracy_pct = 0;  ///< The floor of the beacon heard strongest in the second before.
};
FloorScore score_floors(const std::vector<TrackPoint>& track, const EventLog& truth, const Site& site,
                        const std::vector<RoomAdvert>* adverts = nullptr);

/// Squared Mahalanobis distance of an error (ex, ey) under a covariance [[xx, xy], [xy, yy]];
/// infinity for a covariance that is not positive definite (an estimate that claims no
/// uncertainty covers nothing).
double mahalanobis2(double ex, double ey, double cov_xx, double cov_xy, double cov_yy);

/// How well estimates' covariances cover their errors: the share of errors inside the 1-sigma
/// and 2-sigma ellipses (squared Mahalanobis distance <= 1, <= 4). A calibrated 2-D Gaussian
/// gives 39.35 % and 86.47 % (1 - exp(-k^2 / 2)); less means overconfident.
struct Coverage {
  double one_sigma_pct = 0;
  double two_sigma_pct = 0;
  std::size_t n = 0;
};
Coverage coverage(const std::vector<double>& mahalanobis2_values);

/// The CDF as [[error_m, fraction], ...] at 21 evenly spaced fractions (0, 0.05, ..., 1).
nlohmann::json cdf_json(const std::vector<double>& sorted);

}  // namespace indoorfuse::host
