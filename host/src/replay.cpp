#include "indoorfuse/host/replay.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>

#include "indoorfuse/host/csv.hpp"
#include "indoorfuse/host/input_error.hpp"
#include "indoorfuse/host/report.hpp"

namespace indoorfuse::host {
namespace {

/// The truth positions as a time-sorted list.
struct TruthTrack {
  std::vector<double> t, x, y;
  bool at(double ts, double* px, double* py) const {
    if (t.empty() || ts < t.front() || ts > t.back()) return false;
    const auto it = std::lower_bound(t.begin(), t.end(), ts);
    const std::size_t i = static_cast<std::size_t>(it - t.begin());
    if (i == 0) {
      *px = x[0];
      *py = y[0];
      return true;
    }
    const double f = (ts - t[i - 1]) / std::max(1e-12, t[i] - t[i - 1]);
    *px = x[i - 1] + f * (x[i] - x[i - 1]);
    *py = y[i - 1] + f * (y[i] - y[i - 1]);
    return true;
  }
};

TruthTrack truth_of(const EventLog& log) {
  TruthTrack tt;
  for (const LogEvent& e : log.events) {
    if (e.type != EventType::kTruthPos) continue;
    tt.t.push_back(e.t_s);
    tt.x.push_back(e.v[0]);
    tt.y.push_back(e.v[1]);
  }
  return tt;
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
  }
  info_.beacons = Span<const fusion::BeaconInfo>(beacons_.data(), beacons_.size());
  if (site.bounds) {
    info_.has_bounds = true;
    info_.bounds_min_m = {static_cast<Real>(site.bounds->min_x_m), static_cast<Real>(site.bounds->min_y_m)};
    info_.bounds_max_m = {static_cast<Real>(site.bounds->max_x_m), static_cast<Real>(site.bounds->max_y_m)};
  }
}

ReplayResult replay(const EventLog& log, const Site& site, fusion::LocalizerConfig config,
                    const ReplayOptions& options) {
  ReplayResult result;
  std::map<std::string, std::uint32_t> index;
  for (std::size_t i = 0; i < site.beacons.size(); ++i) index[site.beacons[i].id] = static_cast<std::uint32_t>(i);
  const auto beacon_index = [&index](const std::string& id, std::uint32_t* out) {
    const auto it = index.find(id);
    if (it == index.end()) return false;
    *out = it->second;
    return true;
  };

  // The accelerometer rate sets the step filter's rate.
  double first_accel = -1, last_accel = -1;
  std::size_t n_accel = 0;
  for (const LogEvent& e : log.events) {
    if (e.type != EventType::kAccel) continue;
    if (first_accel < 0) first_accel = e.t_s;
    last_accel = e.t_s;
    ++n_accel;
  }
  if (options.rate_from_log && n_accel > 1 && last_accel > first_accel) {
    config.inertial.steps.filter.rate_hz = static_cast<double>(n_accel - 1) / (last_accel - first_accel);
  }
  if (options.start_from_truth) {
    const TruthTrack truth = truth_of(log);
    if (!truth.t.empty()) {
      config.start_m = {static_cast<Real>(truth.x[0]), static_cast<Real>(truth.y[0])};
      for (std::size_t i = 1; i < truth.t.size(); ++i) {
        const double dx = truth.x[i] - truth.x[0], dy = truth.y[i] - truth.y[0];
        if (dx * dx + dy * dy > 0.25) {  // direction of the first half metre walked
          config.inertial.frame.initial_heading_rad = static_cast<Real>(std::atan2(dy, dx));
          break;
        }
      }
    }
  }
  if (options.seed) config.pf.filter.seed = *options.seed;
  if (options.particles) config.pf.filter.particles = *options.particles;
  if (config.pf.filter.particles > kMaxReplayParticles) {
    throw InputError(log.path, 0, "replay runs at most " + std::to_string(kMaxReplayParticles) +
                                      " particles; the config asks for " + std::to_string(config.pf.filter.particles));
  }
  result.config = config;

  auto storage = std::make_unique<fusion::ParticleStorage<kMaxReplayParticles>>();
  const EngineSite engine_site(site);
  auto engine = std::make_unique<fusion::Localizer>(config, engine_site.info(), storage->buffers());
  if (engine->init_status() != Status::kOk) {
    throw InputError(log.path, 0, std::string("the engine refuses this configuration: ") +
                                      to_string(engine->init_status()));
  }
  double compute_us = 0;
  const std::size_t progress_every = std::max<std::size_t>(1, log.events.size() / 100);
  std::size_t done = 0;
  for (const LogEvent& e : log.events) {
    if (options.progress && ++done % progress_every == 0) {
      options.progress(static_cast<double>(done) / static_cast<double>(log.events.size()));
    }
    const std::optional<fusion::Event> event = to_engine_event(e, log.path, beacon_index);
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
                              static_cast<double>(est.covariance_m2.d), est.status, est.source});
    }
  }
  result.compute_us_per_update = result.updates ? compute_us / static_cast<double>(result.updates) : 0;
  return result;
}

TrackErrors score_track(const std::vector<TrackPoint>& track, const EventLog& truth_log,
                        std::size_t max_points) {
  const TruthTrack truth = truth_of(truth_log);
  TrackErrors out;
  std::vector<Real> errors;
  for (const TrackPoint& p : track) {
    if (errors.size() >= max_points) break;
    if (!is_position_estimate(p.status)) continue;
    double x = 0, y = 0;
    if (!truth.at(p.t_s, &x, &y)) continue;
    const double e = std::hypot(p.x_m - x, p.y_m - y);
    errors.push_back(static_cast<Real>(e));
    out.sorted.push_back(e);
    out.mahalanobis2.push_back(mahalanobis2(p.x_m - x, p.y_m - y, p.cov_xx, p.cov_xy, p.cov_yy));
  }
  std::sort(out.sorted.begin(), out.sorted.end());
  out.stats = summarize(errors);
  return out;
}

double mahalanobis2(double ex, double ey, double cov_xx, double cov_xy, double cov_yy) {
  const double det = cov_xx * cov_yy - cov_xy * cov_xy;
  if (!(det > 0) || !(cov_xx > 0)) return std::numeric_limits<double>::infinity();
  return (cov_yy * ex * ex - 2 * cov_xy * ex * ey + cov_xx * ey * ey) / det;
}

Coverage coverage(const std::vector<double>& m2) {
  Coverage c;
  c.n = m2.size();
  if (m2.empty()) return c;
  std::size_t one = 0, two = 0;
  for (double v : m2) {
    one += v <= 1;
    two += v <= 4;
  }
  c.one_sigma_pct = 100.0 * static_cast<double>(one) / static_cast<double>(m2.size());
  c.two_sigma_pct = 100.0 * static_cast<double>(two) / static_cast<double>(m2.size());
  return c;
}

nlohmann::json cdf_json(const std::vector<double>& sorted) {
  nlohmann::json cdf = nlohmann::json::array();
  if (sorted.empty()) return cdf;
  for (int k = 0; k <= 20; ++k) {
    const double f = k / 20.0;
    const double rank = f * static_cast<double>(sorted.size() - 1);
    const auto lo = static_cast<std::size_t>(rank);
    const double frac = rank - static_cast<double>(lo);
    const double v = lo + 1 < sorted.size() ? sorted[lo] + frac * (sorted[lo + 1] - sorted[lo]) : sorted.back();
    cdf.push_back({v, f});
  }
  return cdf;
}

void write_track_csv(const std::string& path, const std::vector<TrackPoint>& track) {
  std::ofstream out(path);
  if (!out) throw InputError(path, 0, "cannot write file");
  out << "t_s,x_m,y_m,status,source,cov_xx_m2,cov_xy_m2,cov_yy_m2\n";
  char line[256];
  for (const TrackPoint& p : track) {
    std::snprintf(line, sizeof line, "%.6f,%.6f,%.6f,%s,%s,%.6g,%.6g,%.6g\n", p.t_s, p.x_m, p.y_m,
                  to_string(p.status), fusion::to_string(p.source), p.cov_xx, p.cov_xy, p.cov_yy);
    out << line;
  }
}

std::vector<TrackPoint> read_track_csv(const std::string& path) {
  const CsvTable table = read_csv(path, {"t_s", "x_m", "y_m"}, {"status"});
  std::vector<TrackPoint> track;
  for (const CsvRow& row : table.rows) {
    TrackPoint p;
    p.t_s = parse_finite(row.fields[0], path, row.line, "t_s");
    p.x_m = parse_finite(row.fields[1], path, row.line, "x_m");
    p.y_m = parse_finite(row.fields[2], path, row.line, "y_m");
    if (table.present[3] && !row.fields[3].empty()) {
      // The statuses of a position estimate are kept; any other word is a refused fix.
      p.status = Status::kNoData;
      for (Status s : {Status::kOk, Status::kDeadReckoning, Status::kOutsideBounds, Status::kDegenerate}) {
        if (row.fields[3] == to_string(s)) p.status = s;
      }
    }
    track.push_back(p);
  }
  if (track.empty()) throw InputError(path, 0, "no track rows after the header");
  return track;
}

}  // namespace indoorfuse::host
