// Open-loop PDR on the ILC 2.0 sample paths.
#include "accuracy_protocols.hpp"

#include <memory>
#include <string>

#include "indoorfuse/fusion/particle_filter.hpp"
#include "indoorfuse/host/import/floor_map.hpp"
#include "indoorfuse/fusion/inertial_front_end.hpp"
#include "indoorfuse/host/eval/beacon_fits.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <optional>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "indoorfuse/fusion/localizer.hpp"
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

/// ILC 2.0 protocol: open-loop PDR from the first waypoint, heading from the rotation vector,
/// Weinberg kappa calibrated leave-one-trace-out; errors at every later waypoint, pooled.
void ilc_protocol(const std::string& dir, std::vector<AccuracyRow>* rows) {
  struct StepRec {
    double t, swing, heading;
  };
  struct Trace {
    std::vector<StepRec> steps;
    std::vector<std::array<double, 3>> waypoints;  // t, x, y
    std::string source;
  };
  std::vector<Trace> traces;
  for (const ImportedRecording& r : import_dataset("ilc2020", dir)) {
    Trace tr;
    tr.source = r.source;
    // The engine's inertial front end: Android's rotation vector is referenced to ENU, and the
    // phone is held flat with its top (body +y) towards the walking direction.
    fusion::InertialFrontEndConfig front;
    front.steps.filter.prewarp = true;
    front.steps.filter.rate_hz = accel_rate_hz(r.events).value_or(50);
    front.frame.alignment = orientation::FrameAlignment::kReferenceIsEnu;
    front.frame.forward_yaw_offset_rad = kPi / 2;
    fusion::InertialFrontEnd inertial(front);
    for (const LogEvent& e : r.events) {
      if (e.type == EventType::kTruthPos) tr.waypoints.push_back({e.t_s, e.v[0], e.v[1]});
      const auto event = to_engine_event(e, r.source, [](const std::string&, std::uint32_t*) { return false; });
      if (!event) continue;
      if (const fusion::OrientationSample* o = event->as_orientation()) (void)inertial.on_orientation(event->t(), o->ref_q_body);
      const fusion::AccelSample* a = event->as_accel();
      bool step = false;
      fusion::Step st;
      if (!a || inertial.on_accel(event->t(), a->accel_body_mps2, &step, &st) != Status::kOk || !step) continue;
      const steps::StepEvent& s = inertial.last_step_event();
      tr.steps.push_back({s.t.seconds(), static_cast<double>(s.peak_mps2 - s.trough_mps2), static_cast<double>(st.heading_rad)});
    }
    if (tr.waypoints.size() >= 2) traces.push_back(std::move(tr));
  }
  if (traces.size() < 2) return;
  std::vector<Real> raw_errors, rotated_errors, map_errors, no_map_errors;
  std::size_t map_walls = 0;
  bool have_map = true;
  // Each trace's Weinberg samples (seed eq. 36 with each step = path length / steps) and its
  // own kappa, for the pooled fit of the others and the spread between them.
  std::vector<std::vector<steps::WeinbergSample>> trace_samples(traces.size());
  std::vector<Real> trace_kappa(traces.size(), Real(0));
  for (std::size_t j = 0; j < traces.size(); ++j) {
    const Trace& o = traces[j];
    double length = 0;
    for (std::size_t k = 1; k < o.waypoints.size(); ++k) {
      length += std::hypot(o.waypoints[k][1] - o.waypoints[k - 1][1], o.waypoints[k][2] - o.waypoints[k - 1][2]);
    }
    std::vector<const StepRec*> inside;
    for (const StepRec& s : o.steps) {
      if (s.t >= o.waypoints.front()[0] && s.t <= o.waypoints.back()[0]) inside.push_back(&s);
    }
    for (const StepRec* s : inside) {
      trace_samples[j].push_back({static_cast<Real>(length / static_cast<double>(inside.size())),
                                  static_cast<Real>(s->swing)});
    }
    std::vector<steps::KappaCandidate> scratch(trace_samples[j].size());
    (void)steps::fit_weinberg_kappa(
        Span<const steps::WeinbergSample>(trace_samples[j].data(), trace_samples[j].size()),
        Span<steps::KappaCandidate>(scratch.data(), scratch.size()), &trace_kappa[j]);
  }
  for (std::size_t i = 0; i < traces.size(); ++i) {
    // kappa from the other traces only, and how much their own kappas disagree.
    std::vector<steps::WeinbergSample> samples;
    std::vector<Real> other_kappas;
    for (std::size_t j = 0; j < traces.size(); ++j) {
      if (j == i) continue;
      samples.insert(samples.end(), trace_samples[j].begin(), trace_samples[j].end());
      if (trace_kappa[j] > 0) other_kappas.push_back(trace_kappa[j]);
    }
    std::vector<steps::KappaCandidate> scratch(samples.size());
    Real kappa = Real(0.5309);
    (void)steps::fit_weinberg_kappa(
        Span<const steps::WeinbergSample>(samples.data(), samples.size()),
        Span<steps::KappaCandidate>(scratch.data(), scratch.size()), &kappa);
    const std::optional<Real> scale_sigma = calibrated_step_scale_sigma(other_kappas);
    const Trace& tr = traces[i];
    // Open-loop PDR from the first waypoint; position at each later waypoint's time.
    double x = tr.waypoints[0][1], y = tr.waypoints[0][2];
    std::size_t s = 0;
    std::vector<std::array<double, 4>> pairs;  // pdr dx, dy, truth dx, dy (from the start)
    for (std::size_t k = 1; k < tr.waypoints.size(); ++k) {
      while (s < tr.steps.size() && tr.steps[s].t <= tr.waypoints[k][0]) {
        if (tr.steps[s].t > tr.waypoints[0][0]) {
          const double len = static_cast<double>(
              steps::weinberg_length_m(static_cast<Real>(tr.steps[s].swing), kappa));
          x += len * std::cos(tr.steps[s].heading);
          y += len * std::sin(tr.steps[s].heading);
        }
        ++s;
      }
      pairs.push_back({x - tr.waypoints[0][1], y - tr.waypoints[0][2],
                       tr.waypoints[k][1] - tr.waypoints[0][1],
                       tr.waypoints[k][2] - tr.waypoints[0][2]});
    }
    double cross = 0, dot = 0;
    for (const auto& p : pairs) {
      raw_errors.push_back(static_cast<Real>(std::hypot(p[0] - p[2], p[1] - p[3])));
      cross += p[0] * p[3] - p[1] * p[2];
      dot += p[0] * p[2] + p[1] * p[3];
    }
    // The best constant rotation of this trace about its start (an oracle: it uses the truth).
    const double th = std::atan2(cross, dot), c = std::cos(th), sn = std::sin(th);
    for (const auto& p : pairs) {
      rotated_errors.push_back(
          static_cast<Real>(std::hypot(c * p[0] - sn * p[1] - p[2], sn * p[0] + c * p[1] - p[3])));
    }
    // The same steps through `best`'s particle filter (heading-bias and step-scale states, 5000
    // particles, seed 1), with the floor plan's walls and without: map matching.
    std::string geojson, floor_info;
    if (!find_ilc_floor_map(tr.source, &geojson, &floor_info)) {
      have_map = false;
      continue;
    }
    Site site;
    site.path = geojson;
    const FloorMap fm = load_ilc_floor_map(geojson, floor_info);
    site.walls = fm.walls;
    site.bounds = fm.bounds;
    map_walls = fm.walls.size();
    const EngineSite engine_site(site);
    for (const bool with_map : {true, false}) {
      // best's filter as the engine runs it on this heading (the rotation vector: magnetic north).
      fusion::LocalizerConfig best = detail::best_preset();
      best.inertial.frame.alignment = orientation::FrameAlignment::kReferenceIsEnu;
      fusion::ParticleFilterConfig pc = best.effective_pf().filter;
      pc.particles = 5000;
      pc.seed = 1;
      // The step-scale prior as uncertain as the calibration traces disagree (decision 0018).
      if (scale_sigma) pc.step_scale_init_sigma = *scale_sigma;
      auto storage = std::make_unique<fusion::ParticleStorage<5000>>();
      fusion::ParticleFilter pf(pc, storage->buffers());
      if (with_map) pf.set_walls(engine_site.info().walls);
      (void)pf.reset({static_cast<Real>(tr.waypoints[0][1]), static_cast<Real>(tr.waypoints[0][2])});
      std::size_t si = 0;
      for (std::size_t k = 1; k < tr.waypoints.size(); ++k) {
        for (; si < tr.steps.size() && tr.steps[si].t <= tr.waypoints[k][0]; ++si) {
          if (tr.steps[si].t <= tr.waypoints[0][0]) continue;
          (void)pf.predict_step(steps::weinberg_length_m(static_cast<Real>(tr.steps[si].swing), kappa),
                                static_cast<Real>(tr.steps[si].heading));
        }
        const Vec2 m = pf.estimate().mean_m;
        (with_map ? map_errors : no_map_errors)
            .push_back(static_cast<Real>(std::hypot(static_cast<double>(m.x) - tr.waypoints[k][1],
                                                    static_cast<double>(m.y) - tr.waypoints[k][2])));
      }
    }
  }
  const ErrorStats raw = summarize(raw_errors), rot = summarize(rotated_errors);
  const int n = static_cast<int>(raw.n);
  const char* proto =
      "open-loop PDR from the first waypoint, rotation-vector heading, kappa leave-one-trace-out";
  rows->push_back({"ilc2020-sample", proto, "mean error at later waypoints, raw heading", "m",
                   static_cast<double>(raw.mean), 6.84, "lower", n});
  rows->push_back({"ilc2020-sample", proto, "p75 error at later waypoints, raw heading", "m",
                   static_cast<double>(raw.p75), 9.79, "lower", n});
  rows->push_back({"ilc2020-sample", proto, "mean error, best constant rotation per trace (oracle)",
                   "m", static_cast<double>(rot.mean), 5.76, "lower", n});
  rows->push_back({"ilc2020-sample", proto, "p75 error, best constant rotation per trace (oracle)",
                   "m", static_cast<double>(rot.p75), 8.97, "lower", n});
  if (!have_map || map_errors.empty()) return;
  const ErrorStats with = summarize(map_errors), without = summarize(no_map_errors);
  const std::string pf_proto = "best's particle filter on the same steps from the first waypoint (5000 particles, "
                               "heading-bias and step-scale states), kappa leave-one-trace-out; the floor plan "
                               "(geojson_map.json, " + std::to_string(map_walls) + " walls) or none";
  rows->push_back({"ilc2020-sample", pf_proto, "mean error at later waypoints, PDR with the floor map", "m",
                   static_cast<double>(with.mean), std::nullopt, "lower", n});
  rows->push_back({"ilc2020-sample", pf_proto, "p75 error at later waypoints, PDR with the floor map", "m",
                   static_cast<double>(with.p75), std::nullopt, "lower", n});
  rows->push_back({"ilc2020-sample", pf_proto, "mean error at later waypoints, the same filter without the map", "m",
                   static_cast<double>(without.mean), std::nullopt, "lower", n});
  rows->push_back({"ilc2020-sample", pf_proto, "p75 error at later waypoints, the same filter without the map", "m",
                   static_cast<double>(without.p75), std::nullopt, "lower", n});
}

}  // namespace indoorfuse::host::detail
