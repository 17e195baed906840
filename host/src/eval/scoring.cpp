#include "indoorfuse/host/eval/scoring.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "indoorfuse/host/eval/report.hpp"
#include "indoorfuse/host/eval/truth.hpp"
#include "indoorfuse/host/runtime/replay.hpp"

namespace indoorfuse::host {

TrackErrors score_track(const std::vector<TrackPoint>& track, const EventLog& truth_log,
                        std::size_t max_points) {
  const TruthTrack truth = TruthTrack::of(truth_log);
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

RoomScore score_rooms(const std::vector<TrackPoint>& track, const EventLog& truth, const Site& site,
                      const std::vector<RoomAdvert>* adverts) {
  RoomScore out;
  if (site.rooms.empty()) return out;
  const EngineSite engine_site(site);
  const fusion::SiteInfo& info = engine_site.info();
  const TruthTrack tt = TruthTrack::of(truth.events);
  // On a multi-floor site the truth's room is looked up on the truth's floor (its truth_floor
  // events; floor 0 before the first), the point estimate's on its own floor.
  std::vector<std::pair<double, int>> truth_floors;
  for (const LogEvent& e : truth.events) {
    if (e.type == EventType::kTruthFloor) truth_floors.emplace_back(e.t_s, static_cast<int>(std::lround(e.v[0])));
  }
  std::stable_sort(truth_floors.begin(), truth_floors.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  std::size_t next_floor = 0;
  int truth_floor = 0;
  int at_floor = 0;  // the floor room_at looks on
  auto room_at = [&](double x, double y) {
    const fusion::RoomGrid* grid = fusion::room_grid_of(info.rooms, info.room_grids, at_floor);
    const std::uint8_t r = grid != nullptr ? grid->at({static_cast<Real>(x), static_cast<Real>(y)}) : fusion::kNoRoom;
    return r == fusion::kNoRoom ? -1 : static_cast<int>(r);
  };
  std::size_t hits = 0, raw_hits = 0, flaps = 0, raw_flaps = 0, truth_changes = 0;
  std::size_t base_hits = 0, base_flaps = 0, next_advert = 0, window_start = 0;
  int last_base = -2;
  int last = -2, last_raw = -2, last_truth = -2;
  bool seen_room = false;
  double t0 = 0, t1 = 0;
  for (const TrackPoint& p : track) {
    if (!is_position_estimate(p.status)) continue;
    double tx = 0, ty = 0;
    if (!tt.at(p.t_s, &tx, &ty)) continue;
    while (next_floor < truth_floors.size() && truth_floors[next_floor].first <= p.t_s) {
      truth_floor = truth_floors[next_floor++].second;
    }
    at_floor = truth_floor;
    const int want = room_at(tx, ty);
    at_floor = p.has_floor ? p.floor : truth_floor;
    const int raw = room_at(p.x_m, p.y_m);
    at_floor = truth_floor;
    if (out.n == 0) t0 = p.t_s;
    t1 = p.t_s;
    ++out.n;
    hits += p.room == want ? 1 : 0;
    raw_hits += raw == want ? 1 : 0;
    // Flaps count from the first published room (before it, the tracker is undecided).
    if (last >= 0 || (last == -1 && seen_room)) {
      if (p.room != last) ++flaps;
    }
    seen_room = seen_room || p.room >= 0;
    if (last_raw != -2 && raw != last_raw) ++raw_flaps;
    if (last_truth != -2 && want != last_truth) ++truth_changes;
    last = p.room;
    last_raw = raw;
    last_truth = want;
    if (adverts) {
      // The strongest advert in (t - 1 s, t].
      while (next_advert < adverts->size() && (*adverts)[next_advert].t_s <= p.t_s) ++next_advert;
      while (window_start < next_advert && (*adverts)[window_start].t_s <= p.t_s - 1.0) ++window_start;
      int base = -1;
      double best = -1e300;
      for (std::size_t k = window_start; k < next_advert; ++k) {
        const RoomAdvert& a = (*adverts)[k];
        if (a.rssi_dbm > best && a.beacon < site.beacons.size()) {
          best = a.rssi_dbm;
          at_floor = site.beacons[a.beacon].floor;  // the strongest beacon's room, on its floor
          base = room_at(site.beacons[a.beacon].x_m, site.beacons[a.beacon].y_m);
        }
      }
      ++out.baseline_n;
      base_hits += base == want ? 1 : 0;
      if (last_base != -2 && base != last_base) ++base_flaps;
      last_base = base;
    }
  }
  if (out.n == 0) return out;
  out.minutes = (t1 - t0) / 60.0;
  const double n = static_cast<double>(out.n);
  out.accuracy_pct = 100.0 * static_cast<double>(hits) / n;
  out.raw_accuracy_pct = 100.0 * static_cast<double>(raw_hits) / n;
  if (out.minutes > 0) {
    out.flaps_per_min = static_cast<double>(flaps) / out.minutes;
    out.raw_flaps_per_min = static_cast<double>(raw_flaps) / out.minutes;
    out.truth_changes_per_min = static_cast<double>(truth_changes) / out.minutes;
    out.baseline_flaps_per_min = static_cast<double>(base_flaps) / out.minutes;
  }
  if (out.baseline_n > 0) out.baseline_accuracy_pct = 100.0 * static_cast<double>(base_hits) / static_cast<double>(out.baseline_n);
  return out;
}

FloorScore score_floors(const std::vector<TrackPoint>& track, const EventLog& truth, const Site& site,
                        const std::vector<RoomAdvert>* adverts) {
  FloorScore out;
  std::vector<std::pair<double, int>> floors;  // truth_floor events in time order
  for (const LogEvent& e : truth.events) {
    if (e.type == EventType::kTruthFloor) floors.emplace_back(e.t_s, static_cast<int>(std::lround(e.v[0])));
  }
  if (floors.empty()) return out;
  std::stable_sort(floors.begin(), floors.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  std::size_t k = 0, next_advert = 0, window_start = 0, hits = 0, base_hits = 0, changes = 0, truth_changes = 0;
  int last = 0, last_truth = 0;
  double t0 = 0, t1 = 0;
  for (const TrackPoint& p : track) {
    if (!is_position_estimate(p.status) || !p.has_floor || p.t_s < floors.front().first) continue;
    while (k + 1 < floors.size() && floors[k + 1].first <= p.t_s) ++k;
    const int want = floors[k].second;
    if (out.n == 0) t0 = p.t_s;
    if (out.n > 0 && p.floor != last) ++changes;
    if (out.n > 0 && want != last_truth) ++truth_changes;
    t1 = p.t_s;
    ++out.n;
    hits += p.floor == want ? 1 : 0;
    last = p.floor;
    last_truth = want;
    if (adverts) {
      while (next_advert < adverts->size() && (*adverts)[next_advert].t_s <= p.t_s) ++next_advert;
      while (window_start < next_advert && (*adverts)[window_start].t_s <= p.t_s - 1.0) ++window_start;
      double best = -1e300;
      int base = 0;
      bool heard = false;
      for (std::size_t a = window_start; a < next_advert; ++a) {
        const RoomAdvert& ad = (*adverts)[a];
        if (ad.rssi_dbm > best && ad.beacon < site.beacons.size()) {
          best = ad.rssi_dbm;
          base = site.beacons[ad.beacon].floor;
          heard = true;
        }
      }
      ++out.baseline_n;
      base_hits += heard && base == want ? 1 : 0;
    }
  }
  if (out.n == 0) return out;
  out.accuracy_pct = 100.0 * static_cast<double>(hits) / static_cast<double>(out.n);
  const double minutes = (t1 - t0) / 60.0;
  if (minutes > 0) {
    out.changes_per_min = static_cast<double>(changes) / minutes;
    out.truth_changes_per_min = static_cast<double>(truth_changes) / minutes;
  }
  if (out.baseline_n > 0) out.baseline_accuracy_pct = 100.0 * static_cast<double>(base_hits) / static_cast<double>(out.baseline_n);
  return out;
}

}  // namespace indoorfuse::host
