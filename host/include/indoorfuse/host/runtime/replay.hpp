// Replaying an event log through the engine.
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <memory>
#include <vector>

#include "indoorfuse/fusion/localizer.hpp"
#include "indoorfuse/host/eval/radio_map.hpp"
#include "indoorfuse/host/io/event_log.hpp"
#include "indoorfuse/host/io/localizer_config.hpp"
#include "indoorfuse/host/io/site.hpp"
#include "indoorfuse/host/io/track.hpp"

namespace indoorfuse::host {

/// The engine's view of a site, owning the beacon table that fusion::SiteInfo points at:
/// beacon index = position in Site::beacons. Beacons without a calibration get RSSI(1 m) =
/// -59 dBm and gamma = 2 (and uncalibrated() is true). The site's walls become the engine's wall
/// map (indexed on a grid of kWallCellM cells). Not copyable: info() points into it.
class EngineSite {
 public:
  explicit EngineSite(const Site& site);
  EngineSite(const EngineSite&) = delete;
  EngineSite& operator=(const EngineSite&) = delete;
  const fusion::SiteInfo& info() const { return info_; }
  bool uncalibrated() const { return uncalibrated_; }
  /// The radio map built from the site's survey (null: none, or "use": false).
  const BuiltRadioMap* radio_map() const { return radio_map_.get(); }
  /// Replaces beacon i's path loss (the engines using info() see it at their next reading).
  void set_model(std::size_t i, const ranging::PathLossModel& model) { beacons_.at(i).model = model; }

 private:
  std::vector<fusion::BeaconInfo> beacons_;
  /// A wall map and the arrays it points into (not moved once built).
  struct WallIndex {
    std::vector<fusion::WallSegment> walls;
    std::vector<std::uint32_t> cell_first, cell_items;
    std::vector<std::uint8_t> clearance;
  };
  /// One index for every floor, or one per floor of a multi-floor site whose walls have floors.
  std::vector<std::unique_ptr<WallIndex>> wall_indexes_;
  std::vector<fusion::WallMap> wall_maps_;
  std::vector<Vec2> room_vertices_;
  /// One raster per floor of a multi-floor site (one for every floor otherwise), same box.
  std::vector<std::vector<std::uint8_t>> room_cells_;
  std::vector<fusion::RoomGrid> room_grids_;
  /// The site's radio map when it has one in use (built from its survey at construction).
  std::unique_ptr<BuiltRadioMap> radio_map_;
  fusion::SiteInfo info_;
  bool uncalibrated_ = false;
};

/// The wall map's grid cell (m): larger than a step, so a step meets at most four cells.
constexpr double kWallCellM = 2.0;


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
  /// Called after each event that produced an estimate (the engine as it is then), when set:
  /// the report's particle snapshots.
  std::function<void(const fusion::Localizer&)> on_update;
};

constexpr std::size_t kMaxReplayParticles = kMaxValidatedParticles;

struct ReplayResult {
  std::vector<TrackPoint> track;
  double compute_us_per_update = 0;
  std::size_t updates = 0;
  std::size_t refused_events = 0;
  fusion::LocalizerConfig config;  ///< As run (start, rates filled in).
  /// The site's radio map as built for this run (none: no map in use).
  struct RadioMapSummary {
    std::size_t fields = 0, readings = 0;
    double bandwidth_m = 0, prior_weight = 0, cv_rmse_db = 0;
  };
  std::optional<RadioMapSummary> radio_map;
};

/// Throws InputError for adverts naming beacons that the site does not have, more particles
/// than kMaxReplayParticles, or a config the engine refuses.
ReplayResult replay(const EventLog& log, const Site& site, fusion::LocalizerConfig config,
                    const ReplayOptions& options);

/// What a first pass over a log file finds, in memory that grows with its truth only: the truth
/// events (truth_pos, truth_step: what scoring needs) with the log's path, boots and dropped
/// counts, the accelerometer rate (AccelRateEstimator) and the number of events.
struct LogScan {
  EventLog truth;
  std::optional<double> accel_rate_hz;
  std::size_t events = 0;
};

/// Reads `path` once without keeping its events (InputError as read_event_log).
LogScan scan_event_log(const std::string& path);

/// replay() of a log file read as it is fed (EventLogReader): memory does not grow with the
/// log's length, only with the track. `scan` is scan_event_log(path); the same track as
/// replay(read_event_log(path), ...).
ReplayResult replay_file(const std::string& path, const LogScan& scan, const Site& site,
                         fusion::LocalizerConfig config, const ReplayOptions& options);

/// This process's peak resident memory so far in MiB (VmHWM of /proc/self/status); nullopt
/// where the system does not say.
std::optional<double> peak_rss_mib();

}  // namespace indoorfuse::host
