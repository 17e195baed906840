// The simulator's own models (private to host/src/sim/): random variates, the shadowing field,
// the walker (route, gait, pose) and the IMU and radio that observe it. None of them is the
// engine's model: the simulator is an adversary, not a mirror (docs/simulation.md).
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <vector>

#include "indoorfuse/base/rng.hpp"
#include "indoorfuse/host/io/event_log.hpp"
#include "indoorfuse/host/sim/simulator.hpp"

namespace indoorfuse::host::sim::model {

constexpr double kG = 9.80665;
constexpr double kPiD = 3.14159265358979323846;

/// Deterministic normal variates in double (the core Rng draws in Real).
class Random {
 public:
  explicit Random(std::uint64_t seed) : rng_(seed) {}
  double uniform() {
    const std::uint64_t hi = rng_.next_u32(), lo = rng_.next_u32();
    return static_cast<double>((hi << 21) ^ lo) / 9007199254740992.0;  // 2^53
  }
  double gaussian() {
    double u = 0, v = 0, s = 0;
    do {
      u = 2 * uniform() - 1;
      v = 2 * uniform() - 1;
      s = u * u + v * v;
    } while (s >= 1 || s == 0);
    return u * std::sqrt(-2 * std::log(s) / s);
  }
  double gaussian(double sd) { return sd * gaussian(); }

 private:
  Rng rng_;
};

/// A stationary Gaussian random field over the plane with squared-exponential correlation of
/// length `corr_m`: the spectral (random-cosine) method with 64 components. Position-correlated
/// like real shadowing, so revisiting a spot sees the same value.
class ShadowField {
 public:
  ShadowField(Random& r, double sigma, double corr_m) : sigma_(sigma) {
    for (auto& c : comps_) {
      c.kx = r.gaussian() / corr_m;
      c.ky = r.gaussian() / corr_m;
      c.phase = 2 * kPiD * r.uniform();
    }
  }
  double at(double x, double y) const {
    double s = 0;
    for (const auto& c : comps_) s += std::cos(c.kx * x + c.ky * y + c.phase);
    return sigma_ * std::sqrt(2.0 / static_cast<double>(comps_.size())) * s;
  }

 private:
  struct Comp {
    double kx, ky, phase;
  };
  double sigma_;
  std::array<Comp, 64> comps_{};
};

/// A unit quaternion in double (the simulator's own, apart from the engine's Real one):
/// `a * b` applies b first; rotate() takes a vector from the body frame into the world.
struct QuatD {
  double w = 1, x = 0, y = 0, z = 0;
  static QuatD axis_angle(double ax, double ay, double az, double angle) {
    const double s = std::sin(angle / 2);
    return {std::cos(angle / 2), ax * s, ay * s, az * s};
  }
  QuatD operator*(const QuatD& b) const {
    return {w * b.w - x * b.x - y * b.y - z * b.z, w * b.x + x * b.w + y * b.z - z * b.y,
            w * b.y - x * b.z + y * b.w + z * b.x, w * b.z + x * b.y - y * b.x + z * b.w};
  }
  QuatD conjugate() const { return {w, -x, -y, -z}; }
  void rotate(const double v[3], double out[3]) const {
    const QuatD p = (*this) * QuatD{0, v[0], v[1], v[2]} * conjugate();
    out[0] = p.x;
    out[1] = p.y;
    out[2] = p.z;
  }
};

/// A stationary Gaussian process in time (a ShadowField along one axis): slow sensor errors.
class SlowError {
 public:
  SlowError(Random& r, double sigma, double corr_s) : field_(r, sigma, corr_s) {}
  double at(double t) const { return field_.at(t, 0); }

 private:
  ShadowField field_;
};

/// The walked route as a polyline with cumulative lengths.
struct Route {
  std::vector<double> x, y, s;  // vertices and arc length at each
  std::vector<double> pause;    // pause at each vertex
  std::vector<double> floor;    // floor of each vertex (a leg between two floors is stairs)
  double length() const { return s.back(); }
  /// The floor at an arc length: fractional on a staircase, linear in the leg's length.
  double level_at(double arc) const {
    arc = std::clamp(arc, 0.0, length());
    std::size_t i = 1;
    while (i + 1 < s.size() && s[i] < arc) ++i;
    const double seg = s[i] - s[i - 1];
    const double f = seg > 0 ? (arc - s[i - 1]) / seg : 0;
    return floor[i - 1] + f * (floor[i] - floor[i - 1]);
  }
  bool multi_floor() const { return *std::min_element(floor.begin(), floor.end()) != *std::max_element(floor.begin(), floor.end()); }
  /// The vertices' bounding box.
  void box(double* lo, double* hi) const {
    lo[0] = *std::min_element(x.begin(), x.end());
    lo[1] = *std::min_element(y.begin(), y.end());
    hi[0] = *std::max_element(x.begin(), x.end());
    hi[1] = *std::max_element(y.begin(), y.end());
  }
  void at(double arc, double* px, double* py, double* heading, double blend) const {
    arc = std::clamp(arc, 0.0, length());
    std::size_t i = 1;
    while (i + 1 < s.size() && s[i] < arc) ++i;
    const double seg = s[i] - s[i - 1];
    const double f = seg > 0 ? (arc - s[i - 1]) / seg : 0;
    *px = x[i - 1] + f * (x[i] - x[i - 1]);
    *py = y[i - 1] + f * (y[i] - y[i - 1]);
    const double h = std::atan2(y[i] - y[i - 1], x[i] - x[i - 1]);
    *heading = h;
    // Smooth the turn: blend towards the next segment's heading near its start vertex.
    if (i + 1 < s.size() && s[i] - arc < blend / 2) {
      const double hn = std::atan2(y[i + 1] - y[i], x[i + 1] - x[i]);
      double dh = std::remainder(hn - h, 2 * kPiD);
      const double w = (blend / 2 - (s[i] - arc)) / blend;  // 0 .. 0.5
      *heading = h + dh * w;
    } else if (i > 1 && arc - s[i - 1] < blend / 2) {
      const double hp = std::atan2(y[i - 1] - y[i - 2], x[i - 1] - x[i - 2]);
      double dh = std::remainder(h - hp, 2 * kPiD);
      const double w = 0.5 + (arc - s[i - 1]) / blend;  // 0.5 .. 1
      *heading = hp + dh * w;
    }
  }
};



/// The walker's gait as a timeline of steps and pauses.
struct Step {
  double t0, t1;       // start and end time
  double s0, s1;       // arc length at start and end
  double length;       // s1 - s0
  double swing;        // vertical acceleration peak-to-trough of this step
};

/// A run of steps with no pause between them.
struct Bout {
  double t0, t1;
};


/// Where the walker is and what its gait does at a time.
struct Pose {
  double arc = 0, a_z = 0, a_fwd = 0, x = 0, y = 0, heading = 0;
  bool walking = false;
  double gait_level = 0;  ///< 0 standing .. 1 walking, ramped over half a second
  double step_phase = 0;  ///< Phase of the gait in cycles (steps), continuous within a bout
  double level = 0;       ///< The floor, fractional on stairs.
};

/// The walker of a scenario: its route, its gait timeline (step lengths drawn from `r` when
/// constructed) and its pose at any time.
class Walker {
 public:
  Walker(const Scenario& sc, Random& r);
  Pose pose_at(double t);
  /// Starts the pose look-up from the beginning (the look-up is faster in time order).
  void rewind() { cursor_ = 0; }
  double duration_s() const { return duration_; }
  double step_period_s() const { return step_period_; }
  const std::vector<Step>& steps() const { return steps_; }
  /// 0 while standing, 1 while walking, ramped over 0.5 s at each bout's start and end.
  double gait_level(double t) const;
  const Route& route() const { return route_; }

 private:
  const WalkerParams& w_;
  Route route_;
  std::vector<Step> steps_;
  std::vector<Bout> bouts_;
  double harmonic_phase_ = 0;
  double step_period_ = 0;
  double duration_ = 0;
  std::size_t cursor_ = 0;
};

Route make_route(const Scenario& sc);

/// The radio's physics shared by the walk and the calibration sweep (radio_model.cpp): the mean
/// received power of a beacon with RSSI `p0_dbm` at 1 m and near exponent `n` at distance
/// `d_m` under a two-slope law, and one packet's Rician multipath fade in dB.
double two_slope_rssi(const RadioParams& rad, double p0_dbm, double n, double d_m);
double rician_fade_db(const RadioParams& rad, Random& r);
/// The probability threshold of a standard normal: P(Z > z) = share.
double normal_upper_quantile(double share);

/// The accelerometer, device quaternion and gyroscope of a walk (walker.cpp's poses), with the
/// IMU's per-run errors drawn from `r` (imu_model.cpp).
void simulate_imu(const Scenario& sc, Walker& walker, Random& r, double start_heading_rad, std::vector<LogEvent>* ev);

/// The adverts the receiver hears and its scan ends (radio_model.cpp).
void simulate_radio(const Scenario& sc, Walker& walker, Random& r, std::vector<LogEvent>* ev);

}  // namespace indoorfuse::host::sim::model
