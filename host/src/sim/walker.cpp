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
  while (s < route_.length() - 1e-9) {
    double len = std::max(0.2, w_.step_length_m + r.gaussian(w_.step_length_sd_m));
    len = std::min(len, route_.length() - s);
    if (next_vertex < route_.s.size() && s + len >= route_.s[next_vertex] - 1e-9 && route_.pause[next_vertex] > 0) {
      len = route_.s[next_vertex] - s;  // stop at the vertex
    }
    const double swing = std::pow(std::max(len, 0.05) / w_.kappa_true, 4);
    steps_.push_back({t, t + step_period_, s, s + len, len, swing});
    t += step_period_;
    s += len;
    while (next_vertex < route_.s.size() && route_.s[next_vertex] <= s + 1e-9) {
      t += route_.pause[next_vertex];
      ++next_vertex;
    }
  }
  duration_ = t + 1.0;
}

Pose Walker::pose_at(double tt) {
  Pose p;
  while (cursor_ + 1 < steps_.size() && steps_[cursor_].t1 <= tt) ++cursor_;
  while (cursor_ > 0 && steps_[cursor_].t0 > tt) --cursor_;
  if (!steps_.empty() && tt >= steps_.front().t0) {
    const Step& st = steps_[cursor_];
    if (tt >= st.t1) {
      p.arc = st.s1;
    } else {
      const double phase = (tt - st.t0) / step_period_;
      // Smooth progress within the step, vertical bounce sin(2 pi phase) of half the swing.
      p.arc = st.s0 + st.length * (phase - std::sin(2 * kPiD * phase) / (2 * kPiD));
      p.a_z = 0.5 * st.swing * std::sin(2 * kPiD * phase);
      p.a_fwd = 0.25 * st.swing * std::cos(2 * kPiD * phase);
      p.walking = true;
    }
  }
  route_.at(p.arc, &p.x, &p.y, &p.heading, w_.turn_blend_m);
  return p;
}

}  // namespace indoorfuse::host::sim::model
