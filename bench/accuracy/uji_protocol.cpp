// Path-loss trilateration and the fingerprint baseline on the UJI BLE library zone.
#include "accuracy_protocols.hpp"
#include "indoorfuse/fusion/inertial_front_end.hpp"
#include "indoorfuse/host/eval/beacon_fits.hpp"
#include "indoorfuse/host/eval/radio_map.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>

#include "indoorfuse/fusion/localizer.hpp"
#include "indoorfuse/fusion/particle_filter.hpp"
#include "indoorfuse/host/io/csv.hpp"
#include "indoorfuse/host/import/importers.hpp"
#include "indoorfuse/host/eval/imu_calibration.hpp"
#include "indoorfuse/host/io/imu_logs.hpp"
#include "indoorfuse/host/io/input_error.hpp"
#include "indoorfuse/host/runtime/replay.hpp"
#include "indoorfuse/host/eval/report.hpp"
#include "indoorfuse/host/eval/step_counting.hpp"
#include "indoorfuse/orientation/mahony_ahrs.hpp"
#include "indoorfuse/ranging/path_loss_fit.hpp"
#include "indoorfuse/steps/step_detector.hpp"
#include "indoorfuse/steps/weinberg_calibration.hpp"
#include "indoorfuse/trilateration/trilaterator.hpp"

namespace indoorfuse::host::detail {

/// UJI BLE library zone: per phone, per-beacon path loss fitted on campaign 2 (training),
/// Gauss-Newton trilateration of every campaign-3 fingerprint (test) from its detected beacons.
void uji_protocol(const std::string& dir, std::vector<AccuracyRow>* rows) {
  const auto dep = read_csv(dir + "/dep/lib.csv", {"id", "x", "y"});
  std::vector<Vec2> beacons;
  for (const CsvRow& r : dep.rows) {
    beacons.push_back({static_cast<Real>(parse_finite(r.fields[1], dep.path, r.line, "x")),
                       static_cast<Real>(parse_finite(r.fields[2], dep.path, r.line, "y"))});
  }
  const auto rss = read_number_table(dir + "/rss/lib_rss.csv");
  const auto crd = read_number_table(dir + "/rss/lib_crd.csv");
  const auto ids = read_number_table(dir + "/rss/lib_ids.csv");
  if (rss.size() != crd.size() || rss.size() != ids.size()) {
    throw InputError(dir + "/rss", 0,
                     "lib_rss, lib_crd and lib_ids must have the same number of rows");
  }
  const char* phones[] = {"", "Samsung A5", "BQ", "Samsung S6"};
  const double peer_p75[] = {0, 3.53, 1.96, 1.99};
  for (int phone = 1; phone <= 3; ++phone) {
    auto phone_of = [](double id) { return static_cast<int>(id / 10000000); };
    auto campaign_of = [](double id) { return static_cast<int>(id / 100000) % 10; };
    std::vector<BeaconSample> samples;
    for (std::size_t i = 0; i < rss.size(); ++i) {
      if (phone_of(ids[i][0]) != phone || campaign_of(ids[i][0]) != 2) continue;
      const Vec2 p{static_cast<Real>(crd[i][0]), static_cast<Real>(crd[i][1])};
      for (std::size_t b = 0; b < beacons.size() && b < rss[i].size(); ++b) {
        if (rss[i][b] >= 100) continue;  // not detected
        samples.push_back({b, {std::max(Real(0.5), (p - beacons[b]).norm()), static_cast<Real>(rss[i][b])}});
      }
    }
    const std::vector<ranging::PathLossModel> models = fit_beacons(samples, beacons.size(), BeaconFitRule{}).models;
    std::vector<Real> errors;
    trilateration::TrilaterationConfig tc;
    tc.gauss_newton = true;
    tc.check_intersections = false;
    // The protocol's fallback is for fewer than three beacons; every fix from three or more is
    // scored as the authors' estimator always gives one (with the residual gate, refused fixes
    // would take the centroid: docs/accuracy-notes.md).
    tc.residual_gate_z = 0;
    for (std::size_t i = 0; i < rss.size(); ++i) {
      if (phone_of(ids[i][0]) != phone || campaign_of(ids[i][0]) != 3) continue;
      const Vec2 truth{static_cast<Real>(crd[i][0]), static_cast<Real>(crd[i][1])};
      std::vector<trilateration::RangeObservation> obs;
      Vec2 centroid{};
      Real weight = 0;
      for (std::size_t b = 0; b < beacons.size() && b < rss[i].size(); ++b) {
        if (rss[i][b] >= 100) continue;
        const Real range = models[b].range_m(static_cast<Real>(rss[i][b]));
        obs.push_back({beacons[b], range, models[b].range_variance_m2(range)});
        const Real w = Real(1) / std::max(Real(0.5), range);
        centroid += beacons[b] * w;
        weight += w;
      }
      if (obs.empty()) continue;  // nothing heard: no estimate (as the peer)
      trilateration::TrilaterationResult res;
      Vec2 estimate = centroid * (Real(1) / weight);
      if (trilateration::trilaterate(
              tc, Span<const trilateration::RangeObservation>(obs.data(), obs.size()), &res) ==
          Status::kOk) {
        estimate = res.position_m;
      }
      errors.push_back((estimate - truth).norm());
    }
    const ErrorStats st = summarize(errors);
    const std::string proto =
        std::string("phone ") + phones[phone] +
        ": per-beacon path loss fitted on campaign 2, Gauss-Newton on campaign 3 "
        "(weighted centroid below 3 beacons)";
    rows->push_back({"uji-ble-rss", proto, std::string("mean error, ") + phones[phone], "m",
                     static_cast<double>(st.mean), std::nullopt, "lower", static_cast<int>(st.n)});
    rows->push_back({"uji-ble-rss", proto, std::string("p75 error, ") + phones[phone], "m",
                     static_cast<double>(st.p75), peer_p75[phone], "lower",
                     static_cast<int>(st.n)});
    // The radio map instead of the path-loss model: k-nearest-neighbour fingerprinting on the
    // same split (training campaign 2 as the map, campaign 3 scored), k = 3, Euclidean distance
    // in dBm with a beacon not heard read as -105 dBm, the mean of the k map positions.
    std::vector<std::size_t> map;
    for (std::size_t i = 0; i < rss.size(); ++i) {
      if (phone_of(ids[i][0]) == phone && campaign_of(ids[i][0]) == 2) map.push_back(i);
    }
    auto level = [&](std::size_t i, std::size_t b) {
      return b < rss[i].size() && rss[i][b] < 100 ? rss[i][b] : -105.0;
    };
    std::vector<Real> knn;
    constexpr std::size_t kNeighbours = 3;
    for (std::size_t i = 0; i < rss.size() && map.size() >= kNeighbours; ++i) {
      if (phone_of(ids[i][0]) != phone || campaign_of(ids[i][0]) != 3) continue;
      bool heard = false;
      for (std::size_t b = 0; b < beacons.size(); ++b) heard = heard || level(i, b) > -105.0;
      if (!heard) continue;  // as above: nothing heard, no estimate
      std::vector<std::pair<double, std::size_t>> d;
      for (std::size_t m : map) {
        double d2 = 0;
        for (std::size_t b = 0; b < beacons.size(); ++b) d2 += (level(i, b) - level(m, b)) * (level(i, b) - level(m, b));
        d.emplace_back(d2, m);
      }
      std::partial_sort(d.begin(), d.begin() + kNeighbours, d.end());
      double x = 0, y = 0;
      for (std::size_t k = 0; k < kNeighbours; ++k) {
        x += crd[d[k].second][0] / kNeighbours;
        y += crd[d[k].second][1] / kNeighbours;
      }
      knn.push_back(static_cast<Real>(std::hypot(x - crd[i][0], y - crd[i][1])));
    }
    // The particle filter's own likelihoods on the same split: each campaign-3 scan weighs a
    // cloud spread uniformly over the box of the training spots and the beacons (1 m margin),
    // once against the path-loss models above and once against the radio map built from
    // campaign 2 (host/eval/radio_map.hpp: its bandwidth and prior weight cross-validated on
    // campaign 2 alone). The estimate is the cloud's mean.
    {
      Vec2 lo = beacons[0], hi = beacons[0];
      std::vector<TrainingReading> readings;
      for (std::size_t i : map) {
        const Vec2 p{static_cast<Real>(crd[i][0]), static_cast<Real>(crd[i][1])};
        lo = {std::min(lo.x, p.x), std::min(lo.y, p.y)};
        hi = {std::max(hi.x, p.x), std::max(hi.y, p.y)};
        for (std::size_t b = 0; b < beacons.size() && b < rss[i].size(); ++b) {
          if (rss[i][b] < 100) readings.push_back({crd[i][0], crd[i][1], b, rss[i][b]});
        }
      }
      for (const Vec2& b : beacons) {
        lo = {std::min(lo.x, b.x), std::min(lo.y, b.y)};
        hi = {std::max(hi.x, b.x), std::max(hi.y, b.y)};
      }
      lo = lo - Vec2{1, 1};
      hi = hi + Vec2{1, 1};
      std::vector<std::optional<ranging::PathLossModel>> priors(models.begin(), models.end());
      const BuiltRadioMap radio_map = build_radio_map(beacons, priors, readings, lo, hi, RadioMapOptions{});
      constexpr std::size_t kParticles = 5000;
      auto storage = std::make_unique<fusion::ParticleStorage<kParticles>>();
      fusion::ParticleFilterConfig pc = detail::best_preset().pf.filter;
      pc.particles = kParticles;
      pc.seed = 2023;
      std::vector<Real> by_model, by_map;
      for (int use_map = 0; use_map < 2; ++use_map) {
        fusion::ParticleFilter pf(pc, storage->buffers());
        if (use_map && pf.set_radio_map(&radio_map.map) != Status::kOk) {
          throw std::runtime_error("uji: the radio map does not validate");
        }
        for (std::size_t i = 0; i < rss.size(); ++i) {
          if (phone_of(ids[i][0]) != phone || campaign_of(ids[i][0]) != 3) continue;
          std::vector<fusion::BeaconRssi> heard;
          std::vector<std::int16_t> fields;
          for (std::size_t b = 0; b < beacons.size() && b < rss[i].size(); ++b) {
            if (rss[i][b] >= 100) continue;
            fusion::BeaconRssi r{beacons[b], static_cast<Real>(rss[i][b]), models[b], 0};
            const std::int32_t f = use_map ? radio_map.field_of_beacon[b] : -1;
            if (f >= 0) r.model.shadowing_sigma_db = static_cast<Real>(radio_map.sigma_db[static_cast<std::size_t>(f)]);
            heard.push_back(r);
            fields.push_back(static_cast<std::int16_t>(f));
          }
          if (heard.empty() || heard.size() > kMaxHeardBeacons) continue;  // as above
          (void)pf.reset_uniform(lo, hi);
          if (pf.update_rssi(Span<const fusion::BeaconRssi>(heard.data(), heard.size()), nullptr, nullptr,
                             fields.data()) != Status::kOk) {
            throw std::runtime_error("uji: the particle filter refused a scan");
          }
          const Vec2 e = pf.estimate().mean_m;
          (use_map ? by_map : by_model)
              .push_back(static_cast<Real>(std::hypot(static_cast<double>(e.x) - crd[i][0], static_cast<double>(e.y) - crd[i][1])));
        }
      }
      char how[200];
      std::snprintf(how, sizeof how,
                    "phone %s: one scan of campaign 3 weighs a uniform 5,000-particle cloud; radio map from "
                    "campaign 2 (bandwidth %.1f m, prior weight %.1f, cross-validated on campaign 2)",
                    phones[phone], radio_map.bandwidth_m, radio_map.prior_weight);
      const ErrorStats pm = summarize(by_model), fm = summarize(by_map);
      rows->push_back({"uji-ble-rss", how, std::string("PF path-loss likelihood mean error, ") + phones[phone], "m",
                       static_cast<double>(pm.mean), std::nullopt, "lower", static_cast<int>(pm.n)});
      rows->push_back({"uji-ble-rss", how, std::string("PF path-loss likelihood p75 error, ") + phones[phone], "m",
                       static_cast<double>(pm.p75), peer_p75[phone], "lower", static_cast<int>(pm.n)});
      rows->push_back({"uji-ble-rss", how, std::string("PF fingerprint likelihood mean error, ") + phones[phone], "m",
                       static_cast<double>(fm.mean), std::nullopt, "lower", static_cast<int>(fm.n)});
      rows->push_back({"uji-ble-rss", how, std::string("PF fingerprint likelihood p75 error, ") + phones[phone], "m",
                       static_cast<double>(fm.p75), peer_p75[phone], "lower", static_cast<int>(fm.n)});
    }
    if (!knn.empty()) {
      const ErrorStats ks = summarize(knn);
      const std::string kproto = std::string("phone ") + phones[phone] +
                                 ": radio map = campaign 2, 3-nearest-neighbour fingerprints on campaign 3";
      rows->push_back({"uji-ble-rss", kproto, std::string("fingerprint kNN mean error, ") + phones[phone], "m",
                       static_cast<double>(ks.mean), std::nullopt, "lower", static_cast<int>(ks.n)});
      rows->push_back({"uji-ble-rss", kproto, std::string("fingerprint kNN p75 error, ") + phones[phone], "m",
                       static_cast<double>(ks.p75), peer_p75[phone], "lower", static_cast<int>(ks.n)});
    }
  }
}

}  // namespace indoorfuse::host::detail
