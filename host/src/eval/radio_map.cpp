#include "indoorfuse/host/eval/radio_map.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <unordered_map>

#include "indoorfuse/base/fast_math.hpp"
#include "indoorfuse/fusion/particle_filter.hpp"
#include "indoorfuse/host/eval/beacon_fits.hpp"

namespace indoorfuse::host {
namespace {

/// One beacon's readings gathered per map cell: where they were (mean position), how many,
/// their mean residual and the sum of squares about it.
struct Bin {
  double x = 0, y = 0;
  double n = 0;
  double mean = 0;
  double ss = 0;
};

/// One field's bins on square buckets of side `size`: a kernel cut at that radius visits the
/// 3 x 3 buckets about a point, so a large survey costs what the bins near each point cost.
class Buckets {
 public:
  Buckets(const std::vector<Bin>& bins, double size) {
    double x1 = 0, y1 = 0;
    for (std::size_t i = 0; i < bins.size(); ++i) {
      x0_ = i == 0 ? bins[i].x : std::min(x0_, bins[i].x);
      y0_ = i == 0 ? bins[i].y : std::min(y0_, bins[i].y);
      x1 = i == 0 ? bins[i].x : std::max(x1, bins[i].x);
      y1 = i == 0 ? bins[i].y : std::max(y1, bins[i].y);
    }
    // Buckets no smaller than the cut, and not many more than the bins.
    size_ = size;
    const double area = std::max(1.0, (x1 - x0_) * (y1 - y0_));
    size_ = std::max(size_, std::sqrt(area / static_cast<double>(4 * bins.size() + 16)));
    cols_ = static_cast<std::int64_t>((x1 - x0_) / size_) + 1;
    rows_ = static_cast<std::int64_t>((y1 - y0_) / size_) + 1;
    std::vector<std::uint32_t> count(static_cast<std::size_t>(cols_ * rows_) + 1, 0);
    for (const Bin& b : bins) ++count[bucket(b.x, b.y) + 1];
    for (std::size_t k = 1; k < count.size(); ++k) count[k] += count[k - 1];
    first_ = count;
    items_.resize(bins.size());
    for (std::size_t i = 0; i < bins.size(); ++i)
      items_[count[bucket(bins[i].x, bins[i].y)]++] = static_cast<std::uint32_t>(i);
  }
  /// visit(j) for every bin in the buckets about (x, y) (a superset of those within `size`).
  template <class Visit>
  void near(double x, double y, Visit&& visit) const {
    const std::int64_t cx = static_cast<std::int64_t>(std::floor((x - x0_) / size_));
    const std::int64_t cy = static_cast<std::int64_t>(std::floor((y - y0_) / size_));
    for (std::int64_t r = std::max<std::int64_t>(0, cy - 1); r <= std::min(rows_ - 1, cy + 1);
         ++r) {
      for (std::int64_t c = std::max<std::int64_t>(0, cx - 1); c <= std::min(cols_ - 1, cx + 1);
           ++c) {
        const std::size_t k = static_cast<std::size_t>(r * cols_ + c);
        for (std::uint32_t i = first_[k]; i < first_[k + 1]; ++i) visit(items_[i]);
      }
    }
  }

 private:
  std::size_t bucket(double x, double y) const {
    const auto c = std::min(cols_ - 1, static_cast<std::int64_t>((x - x0_) / size_));
    const auto r = std::min(rows_ - 1, static_cast<std::int64_t>((y - y0_) / size_));
    return static_cast<std::size_t>(r * cols_ + c);
  }
  double x0_ = 0, y0_ = 0, size_ = 1;
  std::int64_t cols_ = 1, rows_ = 1;
  std::vector<std::uint32_t> first_, items_;
};

/// Held-out bins per field in the cross-validation: every bin up to this many, else an even
/// subsample (each still predicted from all the others).
constexpr std::size_t kMaxHeldOutBins = 2000;

/// The kernel's weight at squared distance d2 for 1 / (2 h^2) = k: float precision is plenty
/// for a weight (the core's polynomial exp, relative error 1e-7; no libm call).
double kernel(double d2, double k) {
  return static_cast<double>(fast_exp(static_cast<Real>(-d2 * k)));
}

double path_loss_at(const ranging::PathLossModel& m, double dx, double dy) {
  const double d = std::max(0.1, std::hypot(dx, dy));  // the filter's floor (10 cm)
  return static_cast<double>(m.rssi_at_dbm(static_cast<Real>(d)));
}

// The candidates cross-validation chooses from: bandwidths from a cell to a room, prior weights
// from a fraction of a reading to dozens.
constexpr double kBandwidths[] = {0.5, 1, 1.5, 2, 3, 4, 6};
constexpr double kPriorWeights[] = {0.3, 1, 3, 10, 30};

}  // namespace

BuiltRadioMap build_radio_map(const std::vector<Vec2>& beacons,
                              const std::vector<std::optional<ranging::PathLossModel>>& models,
                              const std::vector<TrainingReading>& readings, Vec2 lo, Vec2 hi,
                              const RadioMapOptions& options) {
  if (models.size() != beacons.size())
    throw std::invalid_argument("radio map: one model slot per beacon");
  if (!(options.cell_m > 0) || !std::isfinite(options.cell_m)) {
    throw std::invalid_argument("radio map: cell_m must be a positive number");
  }
  if ((options.bandwidth_m && !(*options.bandwidth_m > 0 && std::isfinite(*options.bandwidth_m))) ||
      (options.prior_weight &&
       !(*options.prior_weight >= 0 && std::isfinite(*options.prior_weight)))) {
    throw std::invalid_argument("radio map: bandwidth_m must be > 0 and prior_weight >= 0");
  }
  if (!(hi.x > lo.x) || !(hi.y > lo.y) || !is_finite(lo.x) || !is_finite(lo.y) ||
      !is_finite(hi.x) || !is_finite(hi.y)) {
    throw std::invalid_argument("radio map: the map's box is empty (it takes the site's bounds)");
  }
  const double cell = options.cell_m;
  const double cols_d = std::ceil(static_cast<double>(hi.x - lo.x) / cell) + 1;
  const double rows_d = std::ceil(static_cast<double>(hi.y - lo.y) / cell) + 1;
  if (!(cols_d * rows_d <= static_cast<double>(options.max_nodes))) {
    throw std::invalid_argument("radio map: " + std::to_string(static_cast<long long>(cols_d)) +
                                " x " + std::to_string(static_cast<long long>(rows_d)) +
                                " nodes is more than the map takes (a larger cell_m?)");
  }
  const auto cols = static_cast<std::uint32_t>(cols_d), rows = static_cast<std::uint32_t>(rows_d);

  // The models the map corrects: the site's calibration, else a fit on the readings.
  std::vector<BeaconSample> samples;
  std::vector<std::size_t> count(beacons.size(), 0);
  for (const TrainingReading& r : readings) {
    if (!std::isfinite(r.x_m) || !std::isfinite(r.y_m) || !std::isfinite(r.rssi_dbm)) {
      throw std::invalid_argument("radio map: a training reading is not finite");
    }
    if (r.beacon >= beacons.size())
      throw std::invalid_argument("radio map: a reading names no site beacon");
    ++count[r.beacon];
    const double d = std::hypot(r.x_m - static_cast<double>(beacons[r.beacon].x),
                                r.y_m - static_cast<double>(beacons[r.beacon].y));
    samples.push_back(
        {r.beacon, {static_cast<Real>(std::max(0.5, d)), static_cast<Real>(r.rssi_dbm)}});
  }
  // Fitted only when some surveyed beacon has no calibration (the fits are used for those alone).
  bool needs_fit = false;
  for (std::size_t b = 0; b < beacons.size(); ++b)
    needs_fit = needs_fit || (count[b] > 0 && !models[b]);
  const BeaconFits fits =
      needs_fit ? fit_beacons(samples, beacons.size(), BeaconFitRule{}) : BeaconFits{};

  BuiltRadioMap out;
  out.field_of_beacon.assign(beacons.size(), -1);
  for (std::size_t b = 0; b < beacons.size(); ++b) {
    if (count[b] < options.min_readings) continue;
    out.field_of_beacon[b] = static_cast<std::int32_t>(out.beacon_of_field.size());
    out.beacon_of_field.push_back(b);
    out.prior.push_back(models[b] ? *models[b] : fits.models.at(b));
  }
  const std::size_t fields = out.beacon_of_field.size();
  if (fields > static_cast<std::size_t>(fusion::kMaxRadioMapField) + 1) {
    throw std::invalid_argument("radio map: more than " +
                                std::to_string(fusion::kMaxRadioMapField + 1) + " beacons mapped");
  }
  if (fields == 0) {
    throw std::invalid_argument("radio map: no beacon has " + std::to_string(options.min_readings) +
                                " training readings");
  }

  // Residuals binned per field on the map's cells.
  std::vector<std::vector<Bin>> bins(fields);
  {
    std::vector<std::unordered_map<std::uint64_t, std::size_t>> where(fields);
    for (const TrainingReading& r : readings) {
      const std::int32_t f = out.field_of_beacon[r.beacon];
      if (f < 0) continue;
      const auto fi = static_cast<std::size_t>(f);
      const Vec2 a = beacons[r.beacon];
      const double res = r.rssi_dbm - path_loss_at(out.prior[fi], r.x_m - static_cast<double>(a.x),
                                                   r.y_m - static_cast<double>(a.y));
      const double bx = std::floor((r.x_m - static_cast<double>(lo.x)) / cell);
      const double by = std::floor((r.y_m - static_cast<double>(lo.y)) / cell);
      if (!(std::fabs(bx) < 1e9 && std::fabs(by) < 1e9)) {
        throw std::invalid_argument(
            "radio map: a training reading lies more than a billion cells from the map");
      }
      const auto cx = static_cast<std::int64_t>(bx);
      const auto cy = static_cast<std::int64_t>(by);
      const std::uint64_t key =
          (static_cast<std::uint64_t>(cx) << 32) ^ static_cast<std::uint32_t>(cy);
      auto [it, fresh] = where[fi].emplace(key, bins[fi].size());
      if (fresh) bins[fi].push_back({});
      Bin& bin = bins[fi][it->second];
      // Welford's running mean and sum of squares.
      bin.n += 1;
      bin.x += (r.x_m - bin.x) / bin.n;
      bin.y += (r.y_m - bin.y) / bin.n;
      const double delta = res - bin.mean;
      bin.mean += delta / bin.n;
      bin.ss += delta * (res - bin.mean);
    }
  }
  out.readings = 0;
  for (const auto& fb : bins) {
    for (const Bin& b : fb) out.readings += static_cast<std::size_t>(b.n);
  }

  // Leave-one-cell-out: each bin predicted from the others, for every candidate pair.
  std::vector<double> hs, lambdas;
  if (options.bandwidth_m)
    hs.push_back(*options.bandwidth_m);
  else
    hs.assign(std::begin(kBandwidths), std::end(kBandwidths));
  if (options.prior_weight)
    lambdas.push_back(*options.prior_weight);
  else
    lambdas.assign(std::begin(kPriorWeights), std::end(kPriorWeights));
  const std::size_t nh = hs.size(), nl = lambdas.size();
  // sse[f][h][l]: the field's held-out squared error over its readings.
  std::vector<double> sse(fields * nh * nl, 0);
  std::vector<double> held_readings(fields, 0), sw(nh), swr(nh), inv_2h2(nh), cut2_h(nh);
  for (std::size_t k = 0; k < nh; ++k) {
    inv_2h2[k] = 0.5 / (hs[k] * hs[k]);
    cut2_h[k] = 16 * hs[k] * hs[k];
  }
  const double h_max = *std::max_element(hs.begin(), hs.end());
  for (std::size_t f = 0; f < fields; ++f) {
    const std::vector<Bin>& fb = bins[f];
    const Buckets buckets(fb, 4 * h_max);
    const std::size_t stride = (fb.size() + kMaxHeldOutBins - 1) / kMaxHeldOutBins;
    for (std::size_t i = 0; i < fb.size(); i += stride) {
      std::fill(sw.begin(), sw.end(), 0);
      std::fill(swr.begin(), swr.end(), 0);
      held_readings[f] += fb[i].n;
      buckets.near(fb[i].x, fb[i].y, [&](std::size_t j) {
        if (j == i) return;
        const double d2 =
            (fb[i].x - fb[j].x) * (fb[i].x - fb[j].x) + (fb[i].y - fb[j].y) * (fb[i].y - fb[j].y);
        for (std::size_t k = 0; k < nh; ++k) {
          if (d2 > cut2_h[k]) continue;  // the kernels are cut at 4 h
          const double w = fb[j].n * kernel(d2, inv_2h2[k]);
          sw[k] += w;
          swr[k] += w * fb[j].mean;
        }
      });
      for (std::size_t k = 0; k < nh; ++k) {
        for (std::size_t l = 0; l < nl; ++l) {
          const double pred = swr[k] / (lambdas[l] + sw[k]);
          const double e = fb[i].mean - pred;
          sse[(f * nh + k) * nl + l] += fb[i].n * e * e + fb[i].ss;
        }
      }
    }
  }
  std::size_t best_k = 0, best_l = 0;
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < nh; ++k) {
    for (std::size_t l = 0; l < nl; ++l) {
      double total = 0;
      for (std::size_t f = 0; f < fields; ++f) total += sse[(f * nh + k) * nl + l];
      if (total < best) {
        best = total;
        best_k = k;
        best_l = l;
      }
    }
  }
  out.bandwidth_m = hs[best_k];
  out.prior_weight = lambdas[best_l];
  double held = 0;
  for (double n : held_readings) held += n;
  out.cv_rmse_db = held > 0 ? std::sqrt(best / held) : 0;
  for (std::size_t f = 0; f < fields; ++f) {
    const double mse = sse[(f * nh + best_k) * nl + best_l] / std::max(1.0, held_readings[f]);
    out.sigma_db.push_back(std::max(1.0, std::sqrt(mse)));
  }

  // The nodes: the model plus the kernel-weighted residual, kernels cut at 4 h.
  const double h = out.bandwidth_m, lambda = out.prior_weight, cut2 = 16 * h * h;
  out.nodes.resize(fields * cols * rows);
  for (std::size_t f = 0; f < fields; ++f) {
    const Vec2 a = beacons[out.beacon_of_field[f]];
    const std::vector<Bin>& fb = bins[f];
    const Buckets buckets(fb, 4 * h);
    for (std::uint32_t r = 0; r < rows; ++r) {
      const double y = static_cast<double>(lo.y) + cell * r;
      for (std::uint32_t c = 0; c < cols; ++c) {
        const double x = static_cast<double>(lo.x) + cell * c;
        double s = 0, sr = 0;
        buckets.near(x, y, [&](std::size_t j) {
          const Bin& b = fb[j];
          const double d2 = (x - b.x) * (x - b.x) + (y - b.y) * (y - b.y);
          if (d2 > cut2) return;
          const double w = b.n * kernel(d2, 0.5 / (h * h));
          s += w;
          sr += w * b.mean;
        });
        const double correction = lambda + s > 0 ? sr / (lambda + s) : 0;
        out.nodes[(f * rows + r) * cols + c] = static_cast<Real>(
            path_loss_at(out.prior[f], x - static_cast<double>(a.x), y - static_cast<double>(a.y)) +
            correction);
      }
    }
  }
  out.map.origin_m = lo;
  out.map.cell_m = static_cast<Real>(cell);
  out.map.cols = cols;
  out.map.rows = rows;
  out.map.fields = fields;
  out.map.mean_dbm = Span<const Real>(out.nodes.data(), out.nodes.size());
  return out;
}

SurveyFromLog survey_from_log(const EventLog& log, const Site& site, double max_gap_s) {
  SurveyFromLog out;
  std::vector<const LogEvent*> truth;
  for (const LogEvent& e : log.events) {
    if (e.type == EventType::kTruthPos) truth.push_back(&e);
  }
  std::unordered_map<std::string, std::size_t> index;
  for (std::size_t i = 0; i < site.beacons.size(); ++i) index.emplace(site.beacons[i].id, i);
  std::size_t k = 0;  // truth[k] is the last at or before the advert (events are in time order)
  for (const LogEvent& e : log.events) {
    if (e.type != EventType::kAdvert) continue;
    const auto it = index.find(e.beacon_id);
    if (it == index.end()) {
      ++out.unknown_beacon;
      continue;
    }
    while (k + 1 < truth.size() && truth[k + 1]->t_s <= e.t_s) ++k;
    if (truth.empty() || truth[k]->t_s > e.t_s || k + 1 >= truth.size() ||
        truth[k + 1]->t_s - truth[k]->t_s > max_gap_s) {
      ++out.without_truth;
      continue;
    }
    const LogEvent& a = *truth[k];
    const LogEvent& b = *truth[k + 1];
    const double f = b.t_s > a.t_s ? (e.t_s - a.t_s) / (b.t_s - a.t_s) : 0;
    out.points.push_back(
        {a.v[0] + f * (b.v[0] - a.v[0]), a.v[1] + f * (b.v[1] - a.v[1]), {{it->second, e.v[0]}}});
  }
  return out;
}

}  // namespace indoorfuse::host
