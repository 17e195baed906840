#include "indoorfuse/host/runtime/replay.hpp"

#include <stdexcept>

#include "indoorfuse/host/eval/truth.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <vector>

#include "indoorfuse/host/io/csv.hpp"
#include "indoorfuse/host/io/input_error.hpp"
#include "indoorfuse/host/eval/report.hpp"

namespace indoorfuse::host {

namespace {

/// The map over index->walls (empty: an empty map), its index and clearance in index's arrays.
template <class Index>
fusion::WallMap build_wall_map(const std::string& path, Index* index) {
  if (index->walls.empty()) return fusion::WallMap();
  const Span<const fusion::WallSegment> walls(index->walls.data(), index->walls.size());
  fusion::WallGrid grid;
  std::size_t items = 0;
  // A site file's walls are finite (load_site checks), and a grid of 2 m cells over a
  // building is small; a site kilometres wide is refused here rather than allocated.
  constexpr std::size_t kMaxCells = std::size_t{1} << 24;
  if (fusion::wall_index_size(walls, static_cast<Real>(kWallCellM), kMaxCells, &grid, &items) != Status::kOk) {
    throw std::runtime_error(path + ": the walls span too large an area for the wall index (" +
                             std::to_string(kMaxCells) + " cells of " + std::to_string(kWallCellM) + " m)");
  }
  index->cell_first.assign(grid.cells() + 1, 0);
  index->cell_items.assign(items, 0);
  (void)fusion::build_wall_index(walls, grid, Span<std::uint32_t>(index->cell_first.data(), index->cell_first.size()),
                                 Span<std::uint32_t>(index->cell_items.data(), index->cell_items.size()));
  fusion::WallMap map(walls, grid, Span<const std::uint32_t>(index->cell_first.data(), index->cell_first.size()),
                      Span<const std::uint32_t>(index->cell_items.data(), index->cell_items.size()));
  // The clearance shortcut (one byte per 25 cm cell) for a site of up to 2^24 such cells (about
  // 1 km square); a larger one runs without it: every move is searched in the index, exactly.
  fusion::WallClearance clearance;
  clearance.origin_m = grid.origin_m;
  fusion::wall_clearance_size(grid, &clearance.cols, &clearance.rows);
  const std::size_t clearance_cells = static_cast<std::size_t>(clearance.cols) * clearance.rows;
  if (clearance_cells < kMaxCells) {
    index->clearance.assign(clearance_cells, 0);
    if (map.build_clearance(Span<std::uint8_t>(index->clearance.data(), index->clearance.size())) == Status::kOk) {
      clearance.clearance_cm = Span<const std::uint8_t>(index->clearance.data(), index->clearance.size());
      map.set_clearance(clearance);
    }
  }
  return map;
}

}  // namespace

EngineSite::EngineSite(const Site& site) : beacons_(site.beacons.size()) {
  for (std::size_t i = 0; i < site.beacons.size(); ++i) {
    const SiteBeacon& b = site.beacons[i];
    beacons_[i].position_m = {static_cast<Real>(b.x_m), static_cast<Real>(b.y_m)};
    uncalibrated_ = uncalibrated_ || !b.rssi_at_1m_dbm || !b.path_loss_exponent;
    beacons_[i].model = {static_cast<Real>(b.rssi_at_1m_dbm.value_or(-59)),
                         static_cast<Real>(b.path_loss_exponent.value_or(2)),
                         static_cast<Real>(b.shadowing_sigma_db.value_or(0))};
    beacons_[i].height_m = static_cast<Real>(b.z_m.value_or(0));
    beacons_[i].floor = b.floor;
    beacons_[i].position_sigma_m = b.position_sigma_m ? static_cast<Real>(*b.position_sigma_m) : Real(-1);
  }
  if (site.multi_floor()) {
    info_.has_floors = true;
    int lo = 0, hi = 0;
    site.floor_range(&lo, &hi);
    info_.min_floor = lo;
    info_.max_floor = hi;
  }
  info_.beacons = Span<const fusion::BeaconInfo>(beacons_.data(), beacons_.size());
  if (site.bounds) {
    info_.has_bounds = true;
    info_.bounds_min_m = {static_cast<Real>(site.bounds->min_x_m), static_cast<Real>(site.bounds->min_y_m)};
    info_.bounds_max_m = {static_cast<Real>(site.bounds->max_x_m), static_cast<Real>(site.bounds->max_y_m)};
  }
  if (!site.walls.empty()) {
    // A multi-floor site whose walls say their floor: one map per floor (its walls and those
    // of every floor); otherwise one map for all.
    bool wall_floors = false;
    for (const SiteWall& w : site.walls) wall_floors = wall_floors || w.floor.has_value();
    const bool per_floor = wall_floors && info_.has_floors;
    const std::size_t n = per_floor ? static_cast<std::size_t>(info_.max_floor - info_.min_floor + 1) : 1;
    for (std::size_t k = 0; k < n; ++k) {
      auto index = std::make_unique<WallIndex>();
      const int floor = info_.min_floor + static_cast<int>(k);
      for (const SiteWall& w : site.walls) {
        if (per_floor && w.floor && *w.floor != floor) continue;
        index->walls.push_back({{static_cast<Real>(w.x1_m), static_cast<Real>(w.y1_m)},
                                {static_cast<Real>(w.x2_m), static_cast<Real>(w.y2_m)}});
      }
      wall_maps_.push_back(build_wall_map(site.path, index.get()));
      wall_indexes_.push_back(std::move(index));
    }
    info_.walls = wall_maps_.data();
    info_.wall_maps = n;
  }
  if (!site.rooms.empty()) {
    std::vector<fusion::RoomPolygon> polygons;
    for (const SiteRoom& r : site.rooms) {
      for (const auto& p : r.polygon) room_vertices_.push_back({static_cast<Real>(p[0]), static_cast<Real>(p[1])});
    }
    std::size_t at = 0;
    for (const SiteRoom& r : site.rooms) {
      polygons.push_back({Span<const Vec2>(room_vertices_.data() + at, r.polygon.size()), r.floor});
      at += r.polygon.size();
    }
    const Span<const fusion::RoomPolygon> view(polygons.data(), polygons.size());
    constexpr std::size_t kMaxCells = std::size_t{1} << 26;
    fusion::RoomGrid box;
    if (fusion::room_grid_size(view, kMaxCells, &box) != Status::kOk) {
      throw std::runtime_error(site.path + ": the rooms span too large an area for the room raster");
    }
    // A multi-floor site: one raster per floor, so rooms of different floors that overlap in
    // x, y are told apart by the walker's floor (each particle's, in the particle filter).
    int lo = 0, hi = 0;
    site.floor_range(&lo, &hi);
    const bool per_floor = site.multi_floor();
    const std::size_t n = per_floor ? static_cast<std::size_t>(hi - lo + 1) : 1;
    room_cells_.assign(n, std::vector<std::uint8_t>(static_cast<std::size_t>(box.cols) * box.rows, fusion::kNoRoom));
    room_grids_.assign(n, box);
    for (std::size_t k = 0; k < n; ++k) {
      const std::int32_t floor = lo + static_cast<std::int32_t>(k);
      (void)fusion::rasterise_rooms(view, Span<std::uint8_t>(room_cells_[k].data(), room_cells_[k].size()),
                                    &room_grids_[k], per_floor ? &floor : nullptr);
    }
    info_.rooms = room_grids_.data();
    info_.room_grids = n;
  }
  if (site.radio_map && site.radio_map->use) {
    // The survey's readings against the site's calibration (where a beacon has one).
    std::vector<Vec2> positions;
    std::vector<std::optional<ranging::PathLossModel>> models;
    for (std::size_t i = 0; i < site.beacons.size(); ++i) {
      const SiteBeacon& b = site.beacons[i];
      positions.push_back(beacons_[i].position_m);
      if (b.rssi_at_1m_dbm && b.path_loss_exponent) {
        models.emplace_back(beacons_[i].model);
      } else {
        models.emplace_back(std::nullopt);
      }
    }
    std::vector<TrainingReading> readings;
    for (const SiteSurveyPoint& p : site.radio_map->points) {
      for (const auto& [b, rssi] : p.rssi) readings.push_back({p.x_m, p.y_m, b, rssi});
    }
    RadioMapOptions options;
    options.cell_m = site.radio_map->cell_m;
    options.bandwidth_m = site.radio_map->bandwidth_m;
    options.prior_weight = site.radio_map->prior_weight;
    try {
      radio_map_ = std::make_unique<BuiltRadioMap>(build_radio_map(
          positions, models, readings, info_.bounds_min_m, info_.bounds_max_m, options));
    } catch (const std::invalid_argument& e) {
      throw std::runtime_error(site.path + ": " + e.what());
    }
    for (std::size_t i = 0; i < beacons_.size(); ++i) {
      const std::int32_t f = radio_map_->field_of_beacon[i];
      beacons_[i].map_field = f;
      if (f >= 0) beacons_[i].map_sigma_db = static_cast<Real>(radio_map_->sigma_db[static_cast<std::size_t>(f)]);
    }
    info_.radio_map = &radio_map_->map;
  }
}

namespace {

/// The replay itself, over any source of events: `next()` gives a pointer to the next event
/// (valid until the following call) or null at the end; `total` (for the progress callback)
/// may be 0 when unknown.
template <typename Next>
ReplayResult replay_events(Next&& next, std::size_t total, const std::string& path,
                           std::optional<double> rate_hz, const TruthTrack& truth, const Site& site,
                           fusion::LocalizerConfig config, const ReplayOptions& options) {
  ReplayResult result;
  std::map<std::string, std::uint32_t, std::less<>> index;
  for (std::size_t i = 0; i < site.beacons.size(); ++i) index[site.beacons[i].id] = static_cast<std::uint32_t>(i);
  const auto beacon_index = [&index](const std::string& id, std::uint32_t* out) {
    const auto it = index.find(id);
    if (it == index.end()) return false;
    *out = it->second;
    return true;
  };

  // The accelerometer rate sets the step filter's rate.
  if (options.rate_from_log && rate_hz) config.inertial.steps.filter.rate_hz = *rate_hz;
  if (options.start_from_truth && !truth.empty()) {
    config.start_m = {static_cast<Real>(truth.x(0)), static_cast<Real>(truth.y(0))};
    for (std::size_t i = 1; i < truth.size(); ++i) {
      const double dx = truth.x(i) - truth.x(0), dy = truth.y(i) - truth.y(0);
      if (dx * dx + dy * dy > 0.25) {  // direction of the first half metre walked
        config.inertial.frame.initial_heading_rad = static_cast<Real>(std::atan2(dy, dx));
        break;
      }
    }
  }
  if (options.seed) config.pf.filter.seed = *options.seed;
  if (options.particles) config.pf.filter.particles = *options.particles;
  if (config.pf.filter.particles > kMaxReplayParticles) {
    throw InputError(path, 0, "replay runs at most " + std::to_string(kMaxReplayParticles) +
                                  " particles; the config asks for " + std::to_string(config.pf.filter.particles));
  }
  result.config = config;

  // Particle storage sized to this run (the core takes caller-owned buffers of any capacity).
  const std::size_t n = std::max<std::size_t>(1, config.pf.filter.particles);
  std::vector<Real> x(n), y(n), log_weight(n), heading_bias(n), step_scale(n);
  std::vector<std::int8_t> floor(n);
  std::vector<std::uint32_t> resample_scratch(n);
  const fusion::ParticleBuffers buffers{x.data(), y.data(), log_weight.data(), heading_bias.data(), step_scale.data(), n,
                                        floor.data(), resample_scratch.data()};
  const EngineSite engine_site(site);
  if (const BuiltRadioMap* m = engine_site.radio_map()) {
    result.radio_map = ReplayResult::RadioMapSummary{m->map.fields, m->readings, m->bandwidth_m, m->prior_weight,
                                                     m->cv_rmse_db};
  }
  auto engine = std::make_unique<fusion::Localizer>(config, engine_site.info(), buffers);
  if (engine->init_status() != Status::kOk) {
    throw InputError(path, 0, std::string("the engine refuses this configuration: ") +
                                  to_string(engine->init_status()));
  }
  double compute_us = 0;
  const std::size_t progress_every = std::max<std::size_t>(1, total / 100);
  std::size_t done = 0;
  while (const LogEvent* e = next()) {
    if (options.progress && total && ++done % progress_every == 0) {
      options.progress(static_cast<double>(done) / static_cast<double>(total));
    }
    const std::optional<fusion::Event> event = to_engine_event(*e, path, beacon_index);
    if (!event) continue;
    const auto t0 = std::chrono::steady_clock::now();
    const Status st = engine->on_event(*event);
    const auto t1 = std::chrono::steady_clock::now();
    if (st != Status::kOk) {
      ++result.refused_events;
      continue;
    }
    if (engine->updated()) {
      compute_us += std::chrono::duration<double, std::micro>(t1 - t0).count();
      ++result.updates;
      const fusion::Estimate& est = engine->estimate();
      result.track.push_back({est.t.seconds(), static_cast<double>(est.x_m), static_cast<double>(est.y_m),
                              static_cast<double>(est.covariance_m2.a), static_cast<double>(est.covariance_m2.b),
                              static_cast<double>(est.covariance_m2.d), est.status, est.source,
                              est.room == fusion::kNoRoom ? -1 : static_cast<int>(est.room),
                              static_cast<double>(est.room_probability), est.has_floor,
                              static_cast<int>(est.floor)});
      if (options.on_update) options.on_update(*engine);
    }
  }
  result.compute_us_per_update = result.updates ? compute_us / static_cast<double>(result.updates) : 0;
  return result;
}

}  // namespace

ReplayResult replay(const EventLog& log, const Site& site, fusion::LocalizerConfig config,
                    const ReplayOptions& options) {
  std::size_t i = 0;
  const auto next = [&]() -> const LogEvent* { return i < log.events.size() ? &log.events[i++] : nullptr; };
  return replay_events(next, log.events.size(), log.path, accel_rate_hz(log.events),
                       options.start_from_truth ? TruthTrack::of(log) : TruthTrack{}, site, config, options);
}

LogScan scan_event_log(const std::string& path) {
  LogScan scan;
  EventLogReader reader(path);
  reader.values_only_for({EventType::kTruthPos, EventType::kTruthStep, EventType::kTruthFloor});  // the others: times
  AccelRateEstimator rate;
  LogEvent e;
  while (reader.next(&e)) {
    ++scan.events;
    if (e.type == EventType::kAccel) rate.add(e.t_s);
    if (e.type == EventType::kTruthPos || e.type == EventType::kTruthStep || e.type == EventType::kTruthFloor) {
      scan.truth.events.push_back(e);
    }
  }
  scan.truth.path = path;
  scan.truth.boots = reader.boots();
  scan.truth.dropped_events = reader.dropped_events();
  scan.accel_rate_hz = rate.rate_hz();
  return scan;
}

ReplayResult replay_file(const std::string& path, const LogScan& scan, const Site& site,
                         fusion::LocalizerConfig config, const ReplayOptions& options) {
  EventLogReader reader(path);
  LogEvent e;
  const auto next = [&]() -> const LogEvent* { return reader.next(&e) ? &e : nullptr; };
  return replay_events(next, scan.events, path, scan.accel_rate_hz,
                       options.start_from_truth ? TruthTrack::of(scan.truth) : TruthTrack{}, site, config, options);
}

std::optional<double> peak_rss_mib() {
  std::ifstream status("/proc/self/status");
  std::string line;
  while (std::getline(status, line)) {
    if (line.rfind("VmHWM:", 0) == 0) {
      char* end = nullptr;
      const double kib = std::strtod(line.c_str() + 6, &end);
      if (end != line.c_str() + 6) return kib / 1024.0;
    }
  }
  return std::nullopt;
}

}  // namespace indoorfuse::host
