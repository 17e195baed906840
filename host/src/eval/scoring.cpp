#include "indoorfuse/host/eval/scoring.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "indoorfuse/host/eval/report.hpp"
#include "indoorfuse/host/eval/truth.hpp"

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

}  // namespace indoorfuse::host
