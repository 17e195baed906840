// The walker: the route of a scenario and a gait timeline along it (steps and pauses).
#include <algorithm>
#include <cmath>

#include "models.hpp"

namespace indoorfuse::host::sim::model {

Route make_route(const Scenario& sc) {
  Route r;
  for (int loop = 0; loop < sc.loops; ++loop) {
    for (std::size_t k = 0; k < sc.path.size(); ++k) {
      if (loop > 0 && k == 0) continue;  // a loop's first vertex is the previous loop's last
      r.x.push_back(sc.path[k].x_m);
      r.y.push_back(sc.path[k].y_m);
      r.pause.push_back(sc.path[k].pause_s);
      r.floor.push_back(static_cast<double>(sc.path[k].floor));
      const double d = r.s.empty() ? 0 : std::hypot(r.x.back() - r.x[r.x.size() - 2], r.y.back() - r.y[r.y.size() - 2]);
      r.s.push_back(r.s.empty() ? 0 : r.s.back() + d);
    }
  }
  return r;
}

Walker::Walker(const Scenario& sc, Random& r) : w_(sc.walker), route_(make_route(sc)), step_period_(60.0 / sc.walker.cadence_spm) {
  // Gait timeline: steps along the route, pausing at vertices that ask for it.
  double t = 0, s = 0;
  std::size_t next_vertex = 1;
  if (!route_.pause.empty() && route_.pause[0] > 0) t += route_.pause[0];
  harmonic_phase_ = 2 * kPiD * r.uniform();
  while (s < route_.length() - 1e-9) {
    double len = std::max(0.2, w_.step_length_m + r.gaussian(w_.step_length_sd_m));
    len = std::min(len, route_.length() - s);
    if (next_vertex < route_.s.size() && s + len >= route_.s[next_vertex] - 1e-9 && route_.pause[next_vertex] > 0) {
      len = route_.s[next_vertex] - s;  // stop at the vertex
    }
    // The swing follows the walker's own Weinberg law only on average: its own noise (how
    // hard this foot lands) is drawn apart from the length, so no length model recovers the
    // length from the swing exactly.
    const double model_error = std::clamp(r.gaussian(w_.step_model_noise), -0.5, 0.5);
    const double swing = std::pow(std::max(len * (1 + model_error), 0.05) / w_.kappa_true, 4);
    const double period = step_period_ * std::clamp(1 + r.gaussian(w_.cadence_sd), 0.7, 1.3);
    steps_.push_back({t, t + period, s, s + len, len, swing});
    if (!bouts_.empty() && bouts_.back().t1 == t) {
      bouts_.back().t1 = t + period;
    } else {
      bouts_.push_back({t, t + period});
    }
    t += period;
    s += len;
    while (next_vertex < route_.s.size() && route_.s[next_vertex] <= s + 1e-9) {
      t += route_.pause[next_vertex];
      ++next_vertex;
    }
  }
  duration_ = t + 1.0;
}

double Walker::gait_level(double t) const {
  // The last bout starting at or before t.
  auto it = std::upper_bound(bouts_.begin(), bouts_.end(), t, [](double v, const Bout& b) { return v < b.t0; });
  if (it == bouts_.begin()) return 0;
  const Bout& b = *(it - 1);
  constexpr double kRamp = 0.5;
  const double up = std::clamp((t - b.t0) / kRamp, 0.0, 1.0);
  const double down = std::clamp((b.t1 - t) / kRamp + 1.0, 0.0, 1.0);  // ramps down after the end
  const double v = std::min(up, down);
  return v * v * (3 - 2 * v);  // smoothstep
}

Pose Walker::pose_at(double tt) {
  Pose p;
  while (cursor_ + 1 < steps_.size() && steps_[cursor_].t1 <= tt) ++cursor_;
  while (cursor_ > 0 && steps_[cursor_].t0 > tt) --cursor_;
  if (!steps_.empty() && tt >= steps_.front().t0) {
    const Step& st = steps_[cursor_];
    if (tt >= st.t1) {
      p.arc = st.s1;
      // Standing: the gait's phase runs on while its level ramps down (no jump in the sway).
      p.step_phase = static_cast<double>(cursor_) + 1 + (tt - st.t1) / step_period_;
    } else {
      const double phase = (tt - st.t0) / (st.t1 - st.t0);
      // Smooth progress within the step; the vertical bounce is sin(2 pi phase) of half the
      // swing plus a second harmonic (a real gait's waveform is not a sine).
      p.arc = st.s0 + st.length * (phase - std::sin(2 * kPiD * phase) / (2 * kPiD));
      p.a_z = 0.5 * st.swing *
              (std::sin(2 * kPiD * phase) + w_.gait_harmonic * std::sin(4 * kPiD * phase + harmonic_phase_));
      p.a_fwd = 0.25 * st.swing * std::cos(2 * kPiD * phase);
      p.walking = true;
      p.step_phase = static_cast<double>(cursor_) + phase;
    }
  }
  p.gait_level = gait_level(tt);
  route_.at(p.arc, &p.x, &p.y, &p.heading, w_.turn_blend_m);
  p.level = route_.level_at(p.arc);
  return p;
}

}  // namespace indoorfuse::host::sim::model
