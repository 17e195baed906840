// Replaying an event log through the engine, and scoring tracks against ground truth.
#pragma once

#include <nlohmann/json.hpp>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "indoorfuse/base/error_stats.hpp"
#include "indoorfuse/fusion/localizer.hpp"
#include "indoorfuse/host/event_log.hpp"
#include "indoorfuse/host/localizer_config.hpp"
#include "indoorfuse/host/site.hpp"

namespace indoorfuse::host {

/// The engine's view of a site, owning the beacon table that fusion::SiteInfo points at:
/// beacon index = position in Site::beacons. Beacons without a calibration get RSSI(1 m) =
/// -59 dBm and gamma = 2 (and uncalibrated() is true). Not copyable: info() points into it.
class EngineSite {
 public:
  explicit EngineSite(const Site& site);
  EngineSite(const EngineSite&) = delete;
  EngineSite& operator=(const EngineSite&) = delete;
  const fusion::SiteInfo& info() const { return info_; }
  bool uncalibrated() const { return uncalibrated_; }

 private:
  std::vector<fusion::BeaconInfo> beacons_;
  fusion::SiteInfo info_;
  bool uncalibrated_ = false;
};

struct TrackPoint {
  double t_s = 0;
  double x_m = 0;
  double y_m = 0;
  double cov_xx = 0, cov_xy = 0, cov_yy = 0;
  Status status = Status::kOk;
  fusion::EstimateSource source = fusion::EstimateSource::kNone;
};

/// What replay adds to a config. The config owns every engine parameter; `particles` and `seed`
/// override config.pf's only when set (a CLI flag that was given).
struct ReplayOptions {
  std::optional<std::size_t> particles;  ///< 1..kMaxReplayParticles.
  std::optional<std::uint64_t> seed;
  /// Start at the first truth position and heading when the log has truth (the seed starts its
  /// filters at the true start, eq. 45).
  bool start_from_truth = true;
  /// Set the step filter's rate from the log's accelerometer rate (else keep the config's).
  bool rate_from_log = true;
  /// Called with the fraction done (0..1) every ~1 % of the events, when set.
  std::function<void(double)> progress;
};

constexpr std::size_t kMaxReplayParticles = kMaxValidatedParticles;

struct ReplayResult {
  std::vector<TrackPoint> track;
  double compute_us_per_update = 0;
  std::size_t updates = 0;
  std::size_t refused_events = 0;
  fusion::LocalizerConfig config;  ///< As run (start, rates filled in).
};

/// Throws InputError for adverts naming beacons that the site does not have, more particles
/// than kMaxReplayParticles, or a config the engine refuses.
ReplayResult replay(const EventLog& log, const Site& site, fusion::LocalizerConfig config,
                    const ReplayOptions& options);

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

/// Track CSV: `t_s,x_m,y_m,status,source,cov_xx_m2,cov_xy_m2,cov_yy_m2`.
void write_track_csv(const std::string& path, const std::vector<TrackPoint>& track);
/// Reads `t_s,x_m,y_m` and, optionally, `status` (rows whose status is not a position estimate's
/// are kept with status no_data and not scored).
std::vector<TrackPoint> read_track_csv(const std::string& path);

}  // namespace indoorfuse::host
