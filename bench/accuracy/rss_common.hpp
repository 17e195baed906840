// What the RSS-only protocols share (kolakowski_protocol.cpp, position_annotated_protocol.cpp):
// Fixed receivers, one moving tag: the geometry of trilateration with the roles swapped.
//
// Shared protocol pieces:
//  * calibration: per anchor, log-distance path loss (P0, gamma, sigma) fitted to RSSI against
//    the slant distance to the true tag position; anchors with fewer than 30 readings or an
//    implausible fit (gamma outside 0.5-6) take the fit pooled over all anchors;
//  * frames: readings grouped by time (points: one row of the source) or into 1 s windows
//    (tracks), RSSI averaged per anchor, truth averaged over the frame's readings;
//  * snapshot estimators, scored on the frames: linear LSQ (seed eq. 5) and Gauss-Newton
//    (eq. 6-7) on horizontal ranges (slant range and known heights), weighted centroid when
//    fewer than 3 anchors are heard or the solver refuses;
//  * tracking, the engine itself replayed over the readings with no IMU and every estimate
//    scored: the kf preset (random walk 0.7 m/sqrt(s), Gauss-Newton fixes with their
//    covariance) as "RSSI-only KF", the pf preset with the tight RSSI likelihood as "RSSI-only
//    PF" (same random walk, site bounds), and best;
//  * CRLB per frame at the true position, from the fitted sigma and exponent and the number of
//    readings of each anchor in the frame: sqrt(trace(J^-1)), J = sum k_i (b_i / sigma_i)^2
//    g_i g_i^T, b_i = 10 gamma_i / ln 10, g_i = (p - a_i) / d_i^2 (d_i slant). Readings in one
//    window are correlated, so the bound is optimistic; it is a floor, not a target.

#pragma once

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <optional>
#include <sstream>

#include "indoorfuse/fusion/kalman_filter.hpp"
#include "indoorfuse/fusion/particle_filter.hpp"
#include "indoorfuse/host/import/importers.hpp"
#include "indoorfuse/host/eval/beacon_fits.hpp"
#include "indoorfuse/host/eval/crlb.hpp"
#include "indoorfuse/host/eval/radio_map.hpp"
#include "indoorfuse/host/eval/scoring.hpp"
#include "indoorfuse/host/eval/truth.hpp"
#include "indoorfuse/host/runtime/replay.hpp"
#include "indoorfuse/host/eval/report.hpp"
#include "indoorfuse/ranging/path_loss_fit.hpp"
#include "indoorfuse/ranging/slant_range.hpp"
#include "indoorfuse/trilateration/trilaterator.hpp"

#include "accuracy_protocols.hpp"
#include "rss_protocols.hpp"

namespace indoorfuse::host::detail::rss_protocol {

constexpr double kWindowS = 1.0;

struct Anchor {
  Vec2 p;
  double z = 0;
  ranging::PathLossModel model;
};

struct Reading {
  double t = 0;
  std::size_t anchor = 0;
  double rssi = 0;
  Vec2 truth;
};

struct FrameObs {
  std::size_t anchor = 0;
  double rssi = 0;  ///< Mean over the frame.
  int count = 0;
};

struct Frame {
  double t = 0;  ///< Last reading's time.
  Vec2 truth;
  std::vector<FrameObs> obs;
};

inline std::string comment_value(const ImportedRecording& r, const std::string& key) {
  for (const std::string& c : r.comments) {
    if (c.rfind(key + " ", 0) == 0) return c.substr(key.size() + 1);
  }
  return {};
}

inline std::vector<Anchor> anchors_of(const Site& site) {
  std::vector<Anchor> out;
  for (const SiteBeacon& b : site.beacons) {
    out.push_back({{static_cast<Real>(b.x_m), static_cast<Real>(b.y_m)}, b.z_m.value_or(0), {}});
  }
  return out;
}

/// Readings whose time lies within the recording's truth (interpolated linearly).
inline std::vector<Reading> readings_of(const ImportedRecording& r) {
  const TruthTrack truth = TruthTrack::of(r.events);
  std::vector<Reading> out;
  for (const LogEvent& e : r.events) {
    if (e.type != EventType::kAdvert) continue;
    const std::size_t a = r.site.find(e.beacon_id);
    double x = 0, y = 0;
    if (a == Site::npos || !truth.at(e.t_s, &x, &y)) continue;
    out.push_back({e.t_s, a, e.v[0], {static_cast<Real>(x), static_cast<Real>(y)}});
  }
  return out;
}

/// window_s == 0: one frame per distinct reading time.
inline std::vector<Frame> frames_of(const std::vector<Reading>& readings, double window_s) {
  std::vector<Frame> out;
  std::size_t i = 0;
  while (i < readings.size()) {
    const double start = readings[i].t;
    std::size_t j = i;
    while (j < readings.size() &&
           (window_s > 0 ? readings[j].t < std::floor(start / window_s + 1) * window_s
                         : readings[j].t == start)) {
      ++j;
    }
    Frame f;
    std::map<std::size_t, FrameObs> per;
    double tx = 0, ty = 0;
    for (std::size_t k = i; k < j; ++k) {
      FrameObs& o = per[readings[k].anchor];
      o.anchor = readings[k].anchor;
      o.rssi += readings[k].rssi;
      ++o.count;
      tx += static_cast<double>(readings[k].truth.x);
      ty += static_cast<double>(readings[k].truth.y);
    }
    for (auto& [a, o] : per) {
      o.rssi /= o.count;
      f.obs.push_back(o);
    }
    f.t = readings[j - 1].t;
    f.truth = {static_cast<Real>(tx / static_cast<double>(j - i)),
               static_cast<Real>(ty / static_cast<double>(j - i))};
    out.push_back(std::move(f));
    i = j;
  }
  return out;
}

inline double slant_distance(const Anchor& a, Vec2 p, double tag_z) {
  const double dx = static_cast<double>(p.x - a.p.x), dy = static_cast<double>(p.y - a.p.y),
               dz = a.z - tag_z;
  return std::sqrt(dx * dx + dy * dy + dz * dz);
}

/// Per-anchor fits on the readings (models written into anchors); returns the pooled fit.
inline ranging::PathLossFit calibrate(const std::vector<const std::vector<Reading>*>& sets, double tag_z,
                               std::vector<Anchor>* anchors) {
  std::vector<BeaconSample> samples;
  for (const auto* set : sets) {
    for (const Reading& r : *set) {
      samples.push_back({r.anchor,
                         {static_cast<Real>(std::max(0.5, slant_distance((*anchors)[r.anchor], r.truth, tag_z))),
                          static_cast<Real>(r.rssi)}});
    }
  }
  BeaconFitRule rule;
  rule.fallback.shadowing_sigma_db = Real(6);
  const BeaconFits fits = fit_beacons(samples, anchors->size(), rule);
  for (std::size_t a = 0; a < anchors->size(); ++a) (*anchors)[a].model = fits.models[a];
  return fits.pooled;
}

struct Scores {
  std::vector<Real> lsq, gn, kf, pf, engine, crlb;
  std::vector<Real> engine_map;  ///< The engine with a radio map from a survey (when there is one).
  /// Static windows weighed once by the particle filter: path-loss and radio-map likelihoods.
  std::vector<Real> pf_model, pf_map;
  std::vector<double> engine_mahalanobis2;  ///< The engine's errors under its own covariance.
};

/// Weighted centroid of the heard anchors (weights 1 / range).
inline Vec2 centroid(const Frame& f, const std::vector<Anchor>& anchors) {
  Vec2 c{};
  Real w = 0;
  for (const FrameObs& o : f.obs) {
    const Anchor& a = anchors[o.anchor];
    const Real wi = Real(1) / std::max(Real(0.5), a.model.range_m(static_cast<Real>(o.rssi)));
    c += a.p * wi;
    w += wi;
  }
  return c * (Real(1) / w);
}

/// The site's extent: ranges beyond its diagonal are clamped to it and fixes outside it are
/// moved onto its edge (the role of the seed's Omega box, eq. 18).
struct Extent {
  bool known = false;
  Vec2 lo, hi;
  double diagonal_m = 50;
};

inline Extent extent_of(const Site& site) {
  Extent e;
  if (!site.bounds) return e;
  e.known = true;
  e.lo = {static_cast<Real>(site.bounds->min_x_m), static_cast<Real>(site.bounds->min_y_m)};
  e.hi = {static_cast<Real>(site.bounds->max_x_m), static_cast<Real>(site.bounds->max_y_m)};
  e.diagonal_m = static_cast<double>((e.hi - e.lo).norm());
  return e;
}

inline Vec2 clamp_to(const Extent& e, Vec2 p) {
  if (!e.known) return p;
  return {std::min(std::max(p.x, e.lo.x), e.hi.x), std::min(std::max(p.y, e.lo.y), e.hi.y)};
}

/// LSQ or Gauss-Newton fix; false (and the centroid) when it cannot be had.
inline bool fix(const Frame& f, const std::vector<Anchor>& anchors, double tag_z, const Extent& extent,
         bool gauss_newton, Vec2* out, Mat2* cov) {
  *out = centroid(f, anchors);
  if (f.obs.size() < 3) return false;
  std::vector<trilateration::RangeObservation> obs;
  for (const FrameObs& o : f.obs) {
    const Anchor& a = anchors[o.anchor];
    // The engine's slant-to-horizontal range (ranging/slant_range.hpp), clamped to the site.
    const Real slant = a.model.range_m(static_cast<Real>(o.rssi));
    const ranging::HorizontalRange h =
        ranging::horizontal_range(slant, a.model.range_variance_m2(slant), static_cast<Real>(a.z - tag_z));
    obs.push_back({a.p, std::min(h.range_m, static_cast<Real>(extent.diagonal_m)), h.range_var_m2});
  }
  trilateration::TrilaterationConfig tc;
  tc.check_intersections = false;
  tc.gauss_newton = gauss_newton;
  trilateration::TrilaterationResult res;
  if (trilateration::trilaterate(
          tc, Span<const trilateration::RangeObservation>(obs.data(), obs.size()), &res) !=
      Status::kOk) {
    return false;
  }
  *out = clamp_to(extent, res.position_m);
  *cov = res.covariance_m2;
  return true;
}

/// The CRLB at the frame's truth (host/eval/crlb.hpp); negative when singular.
inline double crlb(const Frame& f, const std::vector<Anchor>& anchors, double tag_z) {
  std::vector<CrlbAnchorTerm> terms;
  for (const FrameObs& o : f.obs) {
    const Anchor& a = anchors[o.anchor];
    terms.push_back({static_cast<double>(f.truth.x - a.p.x), static_cast<double>(f.truth.y - a.p.y),
                     slant_distance(a, f.truth, tag_z), static_cast<double>(a.model.exponent),
                     static_cast<double>(a.model.shadowing_sigma_db), static_cast<double>(o.count)});
  }
  return rssi_position_crlb_m(terms);
}

/// Scores one sequence of frames with the snapshot estimators (LSQ, Gauss-Newton) and the CRLB.
inline void score(const std::vector<Frame>& frames, const std::vector<Anchor>& anchors, double tag_z,
           const Site& site, Scores* s) {
  const Extent extent = extent_of(site);
  for (const Frame& f : frames) {
    Vec2 lsq, gn;
    Mat2 cov_lsq, cov_gn;
    (void)fix(f, anchors, tag_z, extent, false, &lsq, &cov_lsq);
    (void)fix(f, anchors, tag_z, extent, true, &gn, &cov_gn);
    s->lsq.push_back((lsq - f.truth).norm());
    s->gn.push_back((gn - f.truth).norm());
    const double bound = crlb(f, anchors, tag_z);
    if (bound > 0) s->crlb.push_back(static_cast<Real>(bound));
  }
}

/// Each window weighs a uniform 1,000-particle cloud over the site's bounds once, against each
/// receiver's model (with its height above the tag) or, for a receiver the map has, against the
/// radio map; the error of the cloud's mean. `map` null: the models alone.
inline void pf_window_errors(const std::vector<Frame>& frames, const std::vector<Anchor>& anchors, double tag_z,
                             const Site& site, const BuiltRadioMap* map, std::vector<Real>* errors) {
  const Extent extent = extent_of(site);
  if (!extent.known) return;
  constexpr std::size_t kParticles = 1000;  // 7,203 windows twice: a 20 x 17 m site at 0.6 m spacing
  auto storage = std::make_unique<fusion::ParticleStorage<kParticles>>();
  fusion::ParticleFilterConfig pc = detail::best_preset().pf.filter;
  pc.particles = kParticles;
  pc.seed = 2021;
  fusion::ParticleFilter pf(pc, storage->buffers());
  if (map != nullptr && pf.set_radio_map(&map->map) != Status::kOk) throw std::runtime_error("the radio map does not validate");
  for (const Frame& f : frames) {
    std::vector<fusion::BeaconRssi> heard;
    std::vector<std::int16_t> fields;
    for (const FrameObs& o : f.obs) {
      const Anchor& a = anchors[o.anchor];
      fusion::BeaconRssi r{a.p, static_cast<Real>(o.rssi), a.model, static_cast<Real>(a.z - tag_z)};
      const std::int32_t field = map != nullptr ? map->field_of_beacon[o.anchor] : -1;
      if (field >= 0) r.model.shadowing_sigma_db = static_cast<Real>(map->sigma_db[static_cast<std::size_t>(field)]);
      if (!(r.model.shadowing_sigma_db > 0)) r.model.shadowing_sigma_db = 4;
      heard.push_back(r);
      fields.push_back(static_cast<std::int16_t>(field));
    }
    if (heard.empty() || heard.size() > kMaxHeardBeacons) continue;
    (void)pf.reset_uniform(extent.lo, extent.hi);
    if (pf.update_rssi(Span<const fusion::BeaconRssi>(heard.data(), heard.size()), nullptr, nullptr, fields.data()) !=
        Status::kOk) {
      throw std::runtime_error("the particle filter refused a window");
    }
    errors->push_back((pf.estimate().mean_m - f.truth).norm());
  }
}

/// A radio map of the site's receivers surveyed by `survey` (every reading at its truth; the
/// bandwidth and prior weight cross-validated on the survey alone), over the site's bounds,
/// correcting each receiver's fitted model.
inline BuiltRadioMap survey_map(const std::vector<const std::vector<Reading>*>& survey,
                                const std::vector<Anchor>& anchors, const Site& site) {
  const Extent extent = extent_of(site);
  std::vector<Vec2> positions;
  std::vector<std::optional<ranging::PathLossModel>> models;
  for (const Anchor& a : anchors) {
    positions.push_back(a.p);
    models.emplace_back(a.model);
  }
  std::vector<TrainingReading> readings;
  for (const std::vector<Reading>* set : survey) {
    for (const Reading& r : *set) {
      readings.push_back({static_cast<double>(r.truth.x), static_cast<double>(r.truth.y), r.anchor, r.rssi});
    }
  }
  return build_radio_map(positions, models, readings, extent.lo, extent.hi, RadioMapOptions{});
}

/// The engine on the same readings, in a mode's preset with no IMU (its back end's random-walk
/// motion model) and heights, each receiver's fitted model in the site, started at its first
/// accepted fix (as `indoorfuse run` does by default: a radio-only track told where it starts
/// would score its first seconds on the truth); errors of every estimate against the
/// interpolated truth. The tracking rows are all the engine's: `best`, the kf back end (RSSI-only KF) and
/// the pf back end tightly coupled without the radio monitor (RSSI-only PF).
inline void engine_errors(const std::vector<Reading>& readings, const std::vector<Anchor>& anchors,
                   const Site& site, double tag_z, std::uint64_t seed, fusion::LocalizerConfig cfg,
                   std::vector<Real>* errors, std::vector<double>* mahalanobis2,
                   const std::vector<const std::vector<Reading>*>* survey = nullptr) {
  if (readings.empty()) return;
  EventLog log;
  std::vector<double> ends;
  for (const Reading& r : readings) {
    log.events.push_back(make_advert(r.t, site.beacons[r.anchor].id, r.rssi));
    log.events.push_back(make_event(r.t, EventType::kTruthPos, static_cast<double>(r.truth.x),
                                    static_cast<double>(r.truth.y)));
    if (ends.empty() || ends.back() != std::floor(r.t / kWindowS + 1) * kWindowS) {
      ends.push_back(std::floor(r.t / kWindowS + 1) * kWindowS);
    }
  }
  for (double t : ends) log.events.push_back(make_event(t, EventType::kScanEnd));
  std::stable_sort(log.events.begin(), log.events.end(),
                   [](const LogEvent& a, const LogEvent& b) { return a.t_s < b.t_s; });
  Site calibrated = site;
  for (std::size_t i = 0; i < anchors.size(); ++i) {
    calibrated.beacons[i].rssi_at_1m_dbm = static_cast<double>(anchors[i].model.rssi_at_1m_dbm);
    calibrated.beacons[i].path_loss_exponent = static_cast<double>(anchors[i].model.exponent);
    calibrated.beacons[i].shadowing_sigma_db =
        static_cast<double>(anchors[i].model.shadowing_sigma_db);
  }
  if (survey != nullptr) {
    // A radio map from the survey's readings, each its own spot (site radio_map; the bandwidth
    // and prior weight cross-validated on the survey alone).
    SiteRadioMap map;
    for (const std::vector<Reading>* set : *survey) {
      for (const Reading& r : *set) {
        map.points.push_back({static_cast<double>(r.truth.x), static_cast<double>(r.truth.y), {{r.anchor, r.rssi}}});
      }
    }
    calibrated.radio_map = std::move(map);
  }
  cfg.radio.use_heights = true;
  cfg.radio.device_height_m = static_cast<Real>(tag_z);
  ReplayOptions ro;
  ro.seed = seed;
  ro.start_from_truth = false;
  cfg.start = fusion::StartPolicy::kFirstFix;
  const TrackErrors scored = score_track(replay(log, calibrated, cfg, ro).track, log);
  for (double e : scored.sorted) errors->push_back(static_cast<Real>(e));
  if (mahalanobis2) mahalanobis2->insert(mahalanobis2->end(), scored.mahalanobis2.begin(), scored.mahalanobis2.end());
}

/// The three engine rows of a track: best, RSSI-only KF (kf back end), RSSI-only PF (pf back end,
/// tight, no radio monitor).
inline void engine_tracks(const std::vector<Reading>& readings, const std::vector<Anchor>& anchors, const Site& site,
                   double tag_z, std::uint64_t seed, Scores* s) {
  engine_errors(readings, anchors, site, tag_z, seed, detail::best_preset(), &s->engine,
                &s->engine_mahalanobis2);
  engine_errors(readings, anchors, site, tag_z, seed, fusion::LocalizerConfig::preset(fusion::Mode::kKf), &s->kf,
                nullptr);
  fusion::LocalizerConfig pf = fusion::LocalizerConfig::preset(fusion::Mode::kPf);
  pf.pf.tight = true;  // the likelihood on every heard beacon's RSSI, as the row always meant
  engine_errors(readings, anchors, site, tag_z, seed, pf, &s->pf, nullptr);
}

inline void add_rows(const std::string& dataset, const std::string& proto, const std::string& what,
              const Scores& s, bool tracking, std::vector<AccuracyRow>* rows) {
  auto add = [&](const std::string& method, const std::vector<Real>& v) {
    if (v.empty()) return;
    const ErrorStats st = summarize(v);
    const int n = static_cast<int>(st.n);
    rows->push_back({dataset, proto, what + ", " + method + " mean error", "m",
                     static_cast<double>(st.mean), std::nullopt, "lower", n});
    rows->push_back({dataset, proto, what + ", " + method + " p75 error", "m",
                     static_cast<double>(st.p75), std::nullopt, "lower", n});
  };
  add("LSQ", s.lsq);
  add("Gauss-Newton", s.gn);
  if (tracking) {
    add("RSSI-only KF", s.kf);
    add("RSSI-only PF", s.pf);
    add("engine (best, no IMU)", s.engine);
    add("engine (best, no IMU) with the radio map", s.engine_map);
    if (!s.engine_mahalanobis2.empty()) {
      // A calibrated 2-D Gaussian puts 39.35 % of the errors inside 1 sigma, 86.47 % inside 2.
      const Coverage c = coverage(s.engine_mahalanobis2);
      const int n = static_cast<int>(c.n);
      rows->push_back({dataset, proto, what + ", engine errors inside its 1-sigma ellipse", "%",
                       c.one_sigma_pct, 39.35, "higher", n});
      rows->push_back({dataset, proto, what + ", engine errors inside its 2-sigma ellipse", "%",
                       c.two_sigma_pct, 86.47, "higher", n});
    }
  }
  add("PF path-loss likelihood (one window, uniform cloud)", s.pf_model);
  add("PF fingerprint likelihood (one window, uniform cloud)", s.pf_map);
  if (!s.crlb.empty()) {
    const ErrorStats st = summarize(s.crlb);
    rows->push_back({dataset, proto, what + ", CRLB (fitted sigma and exponent) mean", "m",
                     static_cast<double>(st.mean), std::nullopt, "lower", static_cast<int>(st.n)});
  }
}

inline std::string model_summary(const ranging::PathLossFit& pooled, const std::vector<Anchor>& anchors) {
  double g = 0, sg = 0;
  for (const Anchor& a : anchors) {
    g += static_cast<double>(a.model.exponent);
    sg += static_cast<double>(a.model.shadowing_sigma_db);
  }
  char buf[200];
  std::snprintf(buf, sizeof buf,
                "pooled gamma %.2f sigma %.1f dB; per-anchor mean gamma %.2f sigma %.1f dB",
                static_cast<double>(pooled.model.exponent),
                static_cast<double>(pooled.model.shadowing_sigma_db),
                g / static_cast<double>(anchors.size()), sg / static_cast<double>(anchors.size()));
  return buf;
}

inline double parse_or(const std::string& s, double fallback) {
  if (s.empty()) return fallback;
  std::istringstream in(s);
  double v = fallback;
  in >> v;
  return v;
}

}  // namespace indoorfuse::host::detail::rss_protocol
