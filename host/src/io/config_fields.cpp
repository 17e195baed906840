// The field table of the engine config: one row per JSON key, with its type, its meaning and
// how it reads and writes the fusion::LocalizerConfig (docs/config.md is generated from it).
#include <functional>
#include <vector>

#include "config_json.hpp"
#include "indoorfuse/host/io/localizer_config.hpp"

namespace indoorfuse::host {
namespace {

using namespace config_json;  // NOLINT(google-build-using-namespace): this file's vocabulary
using fusion::LocalizerConfig;

using Getter = std::function<json(const LocalizerConfig&)>;
using Setter = std::function<void(const json&, const std::string& source, const std::string& where, LocalizerConfig*)>;

ConfigField field(const char* section, const char* key, const char* type, const char* doc, Getter get, Setter set) {
  return ConfigField{section, key, type, doc, std::move(get), std::move(set)};
}

// Typed rows: `ref` gives the member a row reads and writes.
template <typename Ref>
ConfigField real(const char* section, const char* key, const char* doc, Ref ref) {
  return field(section, key, "number", doc,
               [ref](const LocalizerConfig& c) { return real_json(ref(const_cast<LocalizerConfig&>(c))); },
               [ref](const json& v, const std::string& s, const std::string& w, LocalizerConfig* c) {
                 ref(*c) = static_cast<Real>(number(v, s, w));
               });
}
template <typename Ref>
ConfigField hertz(const char* section, const char* key, const char* doc, Ref ref) {  // double members
  return field(section, key, "number", doc,
               [ref](const LocalizerConfig& c) { return json(ref(const_cast<LocalizerConfig&>(c))); },
               [ref](const json& v, const std::string& s, const std::string& w, LocalizerConfig* c) {
                 ref(*c) = number(v, s, w);
               });
}
template <typename Ref>
ConfigField seconds(const char* section, const char* key, const char* doc, Ref ref) {
  return field(section, key, "number (s)", doc,
               [ref](const LocalizerConfig& c) { return json(ref(const_cast<LocalizerConfig&>(c)).seconds()); },
               [ref](const json& v, const std::string& s, const std::string& w, LocalizerConfig* c) {
                 const double sec = number(v, s, w);
                 if (!(std::fabs(sec) < 1e9)) fail(s, w, "must be under 1e9 s");
                 ref(*c) = Duration::from_seconds(sec);
               });
}
template <typename Ref>
ConfigField boolean(const char* section, const char* key, const char* doc, Ref ref) {
  return field(section, key, "true/false", doc,
               [ref](const LocalizerConfig& c) { return json(ref(const_cast<LocalizerConfig&>(c))); },
               [ref](const json& v, const std::string& s, const std::string& w, LocalizerConfig* c) {
                 if (!v.is_boolean()) fail(s, w, "must be true or false");
                 ref(*c) = v.get<bool>();
               });
}
template <typename Ref>
ConfigField integer(const char* section, const char* key, const char* doc, Ref ref) {
  return field(section, key, "integer", doc,
               [ref](const LocalizerConfig& c) { return json(ref(const_cast<LocalizerConfig&>(c))); },
               [ref](const json& v, const std::string& s, const std::string& w, LocalizerConfig* c) {
                 if (!v.is_number_integer() || v.get<long long>() < -1000000 || v.get<long long>() > 1000000) {
                   fail(s, w, "must be an integer");
                 }
                 ref(*c) = v.get<int>();
               });
}
template <typename Ref>
ConfigField unsigned_integer(const char* section, const char* key, const char* doc, Ref ref) {
  using T = std::remove_reference_t<decltype(ref(std::declval<LocalizerConfig&>()))>;
  return field(section, key, "non-negative integer", doc,
               [ref](const LocalizerConfig& c) { return json(ref(const_cast<LocalizerConfig&>(c))); },
               [ref](const json& v, const std::string& s, const std::string& w, LocalizerConfig* c) {
                 if (!v.is_number_unsigned()) fail(s, w, "must be a non-negative integer");
                 ref(*c) = v.get<T>();
               });
}
template <typename Ref>
ConfigField vec2(const char* section, const char* key, const char* doc, Ref ref) {
  return field(section, key, "[x, y]", doc,
               [ref](const LocalizerConfig& c) {
                 const Vec2 v = ref(const_cast<LocalizerConfig&>(c));
                 return json{real_json(v.x), real_json(v.y)};
               },
               [ref](const json& v, const std::string& s, const std::string& w, LocalizerConfig* c) {
                 if (!v.is_array() || v.size() != 2) fail(s, w, "must be an array of two numbers");
                 ref(*c) = {static_cast<Real>(number(v[0], s, w)), static_cast<Real>(number(v[1], s, w))};
               });
}
template <typename Ref>
ConfigField vec3(const char* section, const char* key, const char* doc, Ref ref) {
  return field(section, key, "[x, y, z]", doc,
               [ref](const LocalizerConfig& c) { return vec3_json(ref(const_cast<LocalizerConfig&>(c))); },
               [ref](const json& v, const std::string& s, const std::string& w, LocalizerConfig* c) {
                 ref(*c) = vec3_of(v, s, w);
               });
}

std::vector<ConfigField> make_fields() {
  using C = LocalizerConfig;
  std::vector<ConfigField> f;
  // root
  f.push_back(field("", "mode", "string", "Preset the file starts from: lsq, pdr, kf, pf, seed-kf, seed-pf or best.",
                    [](const C& c) { return json(fusion::to_string(c.mode)); },
                    [](const json& v, const std::string& s, const std::string& w, C* c) {
                      fusion::Mode m;
                      if (!v.is_string() || fusion::parse_mode(v.get<std::string>().c_str(), &m) != Status::kOk) {
                        fail(s, w, "unknown mode " + v.dump());
                      }
                      c->mode = m;
                    }));
  f.push_back(field("", "start", "string",
                    "Where the engine starts: known (at start_m), first_fix (at the radio's first accepted fix; "
                    "nothing before), unknown (the particle cloud over the site's bounds; else as first_fix). "
                    "pdr needs known.",
                    [](const C& c) { return json(fusion::to_string(c.start)); },
                    [](const json& v, const std::string& s, const std::string& w, C* c) {
                      fusion::StartPolicy p;
                      if (!v.is_string() || fusion::parse_start(v.get<std::string>().c_str(), &p) != Status::kOk) {
                        fail(s, w, "must be \"known\", \"first_fix\" or \"unknown\"");
                      }
                      c->start = p;
                    }));
  f.push_back(vec2("", "start_m", "Start position [m] with start known (`run --start truth` sets it from the log's truth).",
                   [](C& c) -> Vec2& { return c.start_m; }));
  f.push_back(real("", "start_var_m2", "Variance of x and y at the start [m^2] (lsq, pdr, pf; kf: kf.p0_m2).",
                   [](C& c) -> Real& { return c.start_var_m2; }));
  f.push_back(real("", "initial_heading_rad", "Heading of the device's x axis at start [rad, anticlockwise from east].",
                   [](C& c) -> Real& { return c.inertial.frame.initial_heading_rad; }));
  f.push_back(field("", "gravity_mps2", "number", "Gravity used by the ENU frame and the AHRS [m/s^2].",
                    [](const C& c) { return real_json(c.inertial.frame.gravity_mps2); },
                    [](const json& v, const std::string& s, const std::string& w, C* c) {
                      c->inertial.frame.gravity_mps2 = c->inertial.ahrs.gravity_mps2 = static_cast<Real>(number(v, s, w));
                    }));
  // heights
  f.push_back(boolean("heights", "use", "Beacons' heights count: ranges are slant ranges, fixes use the horizontal ones.",
                      [](C& c) -> bool& { return c.radio.use_heights; }));
  f.push_back(real("heights", "device_m", "Height the device is carried at [m].", [](C& c) -> Real& { return c.radio.device_height_m; }));
  // imu
  f.push_back(vec3("imu", "accel_bias_mps2", "Accelerometer bias b of a = S (a_raw - b) [m/s^2] (calibrate accel).",
                   [](C& c) -> Vec3& { return c.inertial.accel_calibration.bias_mps2; }));
  f.push_back(field("imu", "accel_matrix", "3x3 rows", "Accelerometer scale matrix S, row-major (calibrate accel).",
                    [](const C& c) { return matrix3_json(c.inertial.accel_calibration.matrix); },
                    [](const json& v, const std::string& s, const std::string& w, C* c) {
                      matrix3_of(v, s, w, c->inertial.accel_calibration.matrix);
                    }));
  f.push_back(vec3("imu", "gyro_bias_rps", "Gyroscope bias subtracted from every sample [rad/s] (calibrate gyro).",
                   [](C& c) -> Vec3& { return c.inertial.gyro_bias_rps; }));
  f.push_back(real("imu", "accel_full_scale_mps2", "Raw accelerometer samples beyond this on any axis are refused [m/s^2].",
                   [](C& c) -> Real& { return c.inertial.accel_full_scale_mps2; }));
  f.push_back(real("imu", "gyro_full_scale_rps", "Raw gyroscope samples beyond this on any axis are refused [rad/s].",
                   [](C& c) -> Real& { return c.inertial.gyro_full_scale_rps; }));
  // orientation
  f.push_back(field("orientation", "alignment", "\"yaw\", \"attitude\" or \"enu\"",
                    "How the quaternion's reference becomes east-north-up: turned to initial_heading_rad (yaw), the "
                    "whole first attitude (attitude, the seed's), or already ENU (enu: Android's rotation vector).",
                    [](const C& c) {
                      switch (c.inertial.frame.alignment) {
                        case orientation::FrameAlignment::kInitialAttitude: return json("attitude");
                        case orientation::FrameAlignment::kReferenceIsEnu: return json("enu");
                        default: return json("yaw");
                      }
                    },
                    [](const json& v, const std::string& s, const std::string& w, C* c) {
                      if (v == "yaw") {
                        c->inertial.frame.alignment = orientation::FrameAlignment::kYawOnly;
                      } else if (v == "attitude") {
                        c->inertial.frame.alignment = orientation::FrameAlignment::kInitialAttitude;
                      } else if (v == "enu") {
                        c->inertial.frame.alignment = orientation::FrameAlignment::kReferenceIsEnu;
                      } else {
                        fail(s, w, "must be \"yaw\", \"attitude\" or \"enu\"");
                      }
                    }));
  f.push_back(real("orientation", "forward_yaw_offset_rad", "Yaw of the walking direction from the device's x axis [rad].",
                   [](C& c) -> Real& { return c.inertial.frame.forward_yaw_offset_rad; }));
  f.push_back(real("orientation", "max_norm_error", "Quaternions whose norm is off by more than this are refused.",
                   [](C& c) -> Real& { return c.inertial.frame.max_norm_error; }));
  f.push_back(real("orientation", "gap_s",
                   "After this long without a good quaternion, the gyro carries the orientation until one returns [s].",
                   [](C& c) -> Real& { return c.inertial.orientation_gap_s; }));
  f.push_back(real("orientation", "ahrs_kp", "Mahony AHRS proportional gain [rad/s] (no quaternion stream).",
                   [](C& c) -> Real& { return c.inertial.ahrs.kp; }));
  f.push_back(real("orientation", "ahrs_ki", "Mahony AHRS integral gain [rad/s^2].", [](C& c) -> Real& { return c.inertial.ahrs.ki; }));
  f.push_back(real("orientation", "ahrs_accel_rejection_mps2",
                   "The AHRS ignores the accelerometer when |a| - g exceeds this [m/s^2].",
                   [](C& c) -> Real& { return c.inertial.ahrs.accel_rejection_mps2; }));
  // rssi
  f.push_back(real("rssi", "eta", "EWMA weight of a new reading, (0, 1] (seed eq. 2).", [](C& c) -> Real& { return c.radio.rssi.eta; }));
  f.push_back(seconds("rssi", "stale_after_s", "A beacon silent this long is forgotten.",
                      [](C& c) -> Duration& { return c.radio.rssi.stale_after; }));
  f.push_back(real("rssi", "min_dbm", "Readings below this are refused [dBm].", [](C& c) -> Real& { return c.radio.rssi.min_rssi_dbm; }));
  f.push_back(real("rssi", "max_dbm", "Readings above this are refused [dBm].", [](C& c) -> Real& { return c.radio.rssi.max_rssi_dbm; }));
  f.push_back(real("rssi", "sigma_db", "Shadowing sigma for beacons whose calibration gives none [dB].",
                   [](C& c) -> Real& { return c.radio.default_sigma_db; }));
  f.push_back(real("rssi", "sigma_scale", "Tight PF likelihood sigma = beacon sigma x this (decision 0004).",
                   [](C& c) -> Real& { return c.radio.likelihood_sigma_scale; }));
  // trilateration
  f.push_back(real("trilateration", "max_condition_number", "Refuse fixes whose cond(A^T A) exceeds this (seed eq. 15).",
                   [](C& c) -> Real& { return c.trilateration.max_condition_number; }));
  f.push_back(boolean("trilateration", "check_intersections", "Pairwise circle checks (seed eq. 16).",
                      [](C& c) -> bool& { return c.trilateration.check_intersections; }));
  f.push_back(real("trilateration", "intersection_tolerance_m", "Slack of the eq. 16 check for round-off [m].",
                   [](C& c) -> Real& { return c.trilateration.intersection_tolerance_m; }));
  f.push_back(real("trilateration", "intersection_sigmas", "Slack of the eq. 16 check in range sigmas (0: as written).",
                   [](C& c) -> Real& { return c.trilateration.intersection_sigmas; }));
  f.push_back(real("trilateration", "residual_gate_z", "Chi-square residual gate at this normal quantile (0: off).",
                   [](C& c) -> Real& { return c.trilateration.residual_gate_z; }));
  f.push_back(field("trilateration", "omega_m", "[x, y] or null", "The Omega box |x| < x, |y| < y (seed eq. 18); null: off.",
                    [](const C& c) {
                      return c.trilateration.use_omega
                                 ? json{real_json(c.trilateration.omega_m.x), real_json(c.trilateration.omega_m.y)}
                                 : json(nullptr);
                    },
                    [](const json& v, const std::string& s, const std::string& w, C* c) {
                      if (v.is_null()) {
                        c->trilateration.use_omega = false;
                        return;
                      }
                      if (!v.is_array() || v.size() != 2) fail(s, w, "must be an array of two numbers or null");
                      c->trilateration.omega_m = {static_cast<Real>(number(v[0], s, w)), static_cast<Real>(number(v[1], s, w))};
                      c->trilateration.use_omega = true;
                    }));
  f.push_back(field("trilateration", "reference", "\"mean\" or \"last\"", "Linearisation reference (seed eq. 12: last).",
                    [](const C& c) {
                      return json(c.trilateration.reference == trilateration::LinearReference::kMean ? "mean" : "last");
                    },
                    [](const json& v, const std::string& s, const std::string& w, C* c) {
                      if (v == "mean") {
                        c->trilateration.reference = trilateration::LinearReference::kMean;
                      } else if (v == "last") {
                        c->trilateration.reference = trilateration::LinearReference::kLastBeacon;
                      } else {
                        fail(s, w, "must be \"mean\" or \"last\"");
                      }
                    }));
  f.push_back(boolean("trilateration", "gauss_newton", "Refine by weighted Gauss-Newton (seed eq. 6-7).",
                      [](C& c) -> bool& { return c.trilateration.gauss_newton; }));
  f.push_back(integer("trilateration", "max_iterations", "Gauss-Newton iteration limit.",
                      [](C& c) -> int& { return c.trilateration.max_iterations; }));
  f.push_back(real("trilateration", "tolerance_m", "Gauss-Newton stops when a step is shorter [m].",
                   [](C& c) -> Real& { return c.trilateration.tolerance_m; }));
  f.push_back(real("trilateration", "default_range_var_m2", "Range variance of observations that give none [m^2].",
                   [](C& c) -> Real& { return c.trilateration.default_range_var_m2; }));
  // steps
  f.push_back(integer("steps", "order", "Butterworth low-pass order (seed: 4).", [](C& c) -> int& { return c.inertial.steps.filter.order; }));
  f.push_back(hertz("steps", "cutoff_hz", "Low-pass cutoff [Hz] (seed: 3).", [](C& c) -> double& { return c.inertial.steps.filter.cutoff_hz; }));
  f.push_back(hertz("steps", "rate_hz", "Accelerometer rate [Hz] (replay sets it from the log).",
                    [](C& c) -> double& { return c.inertial.steps.filter.rate_hz; }));
  f.push_back(boolean("steps", "prewarp", "Bilinear prewarp: exact -3 dB at the cutoff (false: seed appendix A).",
                      [](C& c) -> bool& { return c.inertial.steps.filter.prewarp; }));
  f.push_back(real("steps", "min_swing_mps2", "Peak-to-trough swing of a step, Delta a [m/s^2].",
                   [](C& c) -> Real& { return c.inertial.steps.detector.min_swing_mps2; }));
  f.push_back(seconds("steps", "min_step_interval_s", "Shortest time between steps, Delta tau.",
                      [](C& c) -> Duration& { return c.inertial.steps.detector.min_step_interval; }));
  f.push_back(real("steps", "kappa", "Weinberg constant (seed eq. 35; calibrate weinberg).",
                   [](C& c) -> Real& { return c.inertial.steps.detector.weinberg_kappa; }));
  f.push_back(real("steps", "gravity_tracking_s", "Time constant of the vertical detector's gravity tracker [s].",
                   [](C& c) -> Real& { return c.inertial.steps.gravity_tracking_s; }));
  f.push_back(real("steps", "max_length_m", "A detected step longer than this is dropped and counted [m].",
                   [](C& c) -> Real& { return c.inertial.max_step_length_m; }));
  f.push_back(real("steps", "magnitude_min_swing_mps2", "Delta a of the |a| detector (no orientation, no gyro) [m/s^2].",
                   [](C& c) -> Real& { return c.inertial.magnitude_min_swing_mps2; }));
  f.push_back(real("steps", "adaptive_fraction",
                   "Adaptive swing: a step clears this share of the running swing (2 sqrt 2 x RMS), at most Delta a; 0 = fixed.",
                   [](C& c) -> Real& { return c.inertial.steps.detector.adaptive_fraction; }));
  f.push_back(real("steps", "adaptive_floor_share", "The adaptive threshold's lower limit, as a share of Delta a (0-1].",
                   [](C& c) -> Real& { return c.inertial.steps.detector.adaptive_floor_share; }));
  f.push_back(real("steps", "adaptive_window_s", "Time constant of the running RMS the adaptive threshold follows [s].",
                   [](C& c) -> Real& { return c.inertial.steps.detector.adaptive_window_s; }));
  // pdr
  f.push_back(real("pdr", "step_var_m2", "pdr: variance added to x and y at each step [m^2].",
                   [](C& c) -> Real& { return c.pdr.step_var_m2; }));
  // kf
  f.push_back(field("kf", "q_m2", "number", "Process noise Q = q I per step [m^2].",
                    [](const C& c) { return real_json(c.kf.filter.process_noise_m2.a); },
                    [](const json& v, const std::string& s, const std::string& w, C* c) {
                      const Real q = static_cast<Real>(number(v, s, w));
                      c->kf.filter.process_noise_m2 = Mat2::diagonal(q, q);
                    }));
  f.push_back(field("kf", "r_m2", "number", "Fix noise R = r I [m^2] when noise_from_fix is false.",
                    [](const C& c) { return real_json(c.kf.filter.measurement_noise_m2.a); },
                    [](const json& v, const std::string& s, const std::string& w, C* c) {
                      const Real r = static_cast<Real>(number(v, s, w));
                      c->kf.filter.measurement_noise_m2 = Mat2::diagonal(r, r);
                    }));
  f.push_back(real("kf", "p0_m2", "Initial variance [m^2] (seed eq. 45).", [](C& c) -> Real& { return c.kf.filter.initial_variance_m2; }));
  f.push_back(field("kf", "gate", "number or null", "Innovation gate, squared Mahalanobis (null: none).",
                    [](const C& c) { return real_json(c.kf.filter.innovation_gate); },
                    [](const json& v, const std::string& s, const std::string& w, C* c) {
                      c->kf.filter.innovation_gate = v.is_null() ? kRealInfinity : static_cast<Real>(number(v, s, w));
                    }));
  f.push_back(boolean("kf", "noise_from_fix", "R from each fix's covariance (kf) instead of r_m2 (seed-kf).",
                      [](C& c) -> bool& { return c.kf.noise_from_fix; }));
  f.push_back(real("kf", "no_imu_walk_m_per_sqrt_s", "Random walk per scan for a tag without accelerometer [m/sqrt(s)] (0: none).",
                   [](C& c) -> Real& { return c.kf.no_imu_walk_m_per_sqrt_s; }));
  f.push_back(real("kf", "fix_covariance_scale", "With noise_from_fix: R = the fix's covariance x this.",
                   [](C& c) -> Real& { return c.kf.fix_covariance_scale; }));
  f.push_back(real("kf", "min_fix_var_m2", "With noise_from_fix: floor of R's diagonal [m^2].", [](C& c) -> Real& { return c.kf.min_fix_var_m2; }));
  // pf
  f.push_back(unsigned_integer("pf", "particles", "Particles (run --particles overrides).",
                               [](C& c) -> std::size_t& { return c.pf.filter.particles; }));
  f.push_back(unsigned_integer("pf", "seed", "Random seed (run --seed overrides).", [](C& c) -> std::uint64_t& { return c.pf.filter.seed; }));
  f.push_back(real("pf", "init_radius_m", "Particles start uniform in a disc of this radius [m].",
                   [](C& c) -> Real& { return c.pf.filter.init_radius_m; }));
  f.push_back(real("pf", "step_length_sigma_m", "Per-step length noise [m].", [](C& c) -> Real& { return c.pf.filter.step_length_sigma_m; }));
  f.push_back(real("pf", "heading_sigma_rad", "Per-step heading noise [rad].", [](C& c) -> Real& { return c.pf.filter.heading_sigma_rad; }));
  f.push_back(real("pf", "position_sigma_m", "Per-step diffusion of x and y [m].", [](C& c) -> Real& { return c.pf.filter.position_sigma_m; }));
  f.push_back(boolean("pf", "heading_bias", "Estimate a heading-bias state per particle.",
                      [](C& c) -> bool& { return c.pf.filter.estimate_heading_bias; }));
  f.push_back(real("pf", "heading_bias_init_sigma_rad", "Its initial spread [rad].",
                   [](C& c) -> Real& { return c.pf.filter.heading_bias_init_sigma_rad; }));
  f.push_back(real("pf", "heading_bias_walk_rad", "Its random walk per step [rad].",
                   [](C& c) -> Real& { return c.pf.filter.heading_bias_walk_rad; }));
  f.push_back(real("pf", "heading_bias_turn_walk",
                   "... and per radian the heading turned since the last step (an integrated heading's scale error).",
                   [](C& c) -> Real& { return c.pf.filter.heading_bias_turn_walk; }));
  f.push_back(real("pf", "absolute_heading_turn_walk",
                   "The same for a heading referenced to magnetic north (orientation.alignment enu), used instead.",
                   [](C& c) -> Real& { return c.pf.absolute_heading_turn_walk; }));
  f.push_back(boolean("pf", "step_scale", "Estimate a step-length scale per particle.",
                      [](C& c) -> bool& { return c.pf.filter.estimate_step_scale; }));
  f.push_back(real("pf", "step_scale_init_sigma", "Its initial spread.", [](C& c) -> Real& { return c.pf.filter.step_scale_init_sigma; }));
  f.push_back(real("pf", "step_scale_walk", "Its random walk per step.", [](C& c) -> Real& { return c.pf.filter.step_scale_walk; }));
  f.push_back(field("pf", "resample", "\"ess\" or \"every\"", "Resample when ESS < threshold, or after every update (seed).",
                    [](const C& c) { return json(c.pf.filter.resample == fusion::ResamplePolicy::kEssBelow ? "ess" : "every"); },
                    [](const json& v, const std::string& s, const std::string& w, C* c) {
                      if (v == "ess") {
                        c->pf.filter.resample = fusion::ResamplePolicy::kEssBelow;
                      } else if (v == "every") {
                        c->pf.filter.resample = fusion::ResamplePolicy::kEveryUpdate;
                      } else {
                        fail(s, w, "must be \"ess\" or \"every\"");
                      }
                    }));
  f.push_back(real("pf", "ess_threshold", "ESS threshold, fraction of the particles.", [](C& c) -> Real& { return c.pf.filter.ess_threshold; }));
  f.push_back(real("pf", "degeneracy_log_likelihood", "Below this best log-likelihood the cloud is re-spread.",
                   [](C& c) -> Real& { return c.pf.filter.degeneracy_log_likelihood; }));
  f.push_back(real("pf", "recovery_radius_m", "Radius of that re-spread [m].", [](C& c) -> Real& { return c.pf.filter.recovery_radius_m; }));
  f.push_back(real("pf", "fix_sigma_m", "Loose coupling: sigma of a fix [m] (seed: 20).", [](C& c) -> Real& { return c.pf.fix_sigma_m; }));
  f.push_back(boolean("pf", "tight", "Likelihood on every heard beacon's RSSI instead of fixes.",
                      [](C& c) -> bool& { return c.pf.tight; }));
  f.push_back(boolean("pf", "site_bounds", "Particles stay inside the site's bounds.",
                      [](C& c) -> bool& { return c.pf.site_bounds; }));
  f.push_back(boolean("pf", "site_walls", "Particles' steps may not cross the site's walls.",
                      [](C& c) -> bool& { return c.pf.site_walls; }));
  f.push_back(real("pf", "wall_penalty_nats", "Log-weight a particle loses when its step crosses a wall.",
                   [](C& c) -> Real& { return c.pf.filter.wall_penalty_nats; }));
  f.push_back(real("pf", "no_imu_walk_m_per_sqrt_s", "Random walk per scan for a tag without accelerometer [m/sqrt(s)].",
                   [](C& c) -> Real& { return c.pf.no_imu_walk_m_per_sqrt_s; }));
  f.push_back(real("pf", "rssi_outlier_cap_sigma", "Tight residuals capped at this many sigma (0: off).",
                   [](C& c) -> Real& { return c.pf.filter.rssi_outlier_cap_sigma; }));
  // radio
  f.push_back(boolean("radio", "monitor", "Per-beacon offsets and the scan gate (decision 0003).",
                      [](C& c) -> bool& { return c.pf.monitor.enabled; }));
  f.push_back(real("radio", "bias_prior_sigma_db", "Offset prior of a newly heard beacon [dB].",
                   [](C& c) -> Real& { return c.pf.monitor.bias_prior_sigma_db; }));
  f.push_back(real("radio", "bias_walk_db_per_sqrt_s", "Random walk of each offset [dB/sqrt(s)].",
                   [](C& c) -> Real& { return c.pf.monitor.bias_walk_db_per_sqrt_s; }));
  f.push_back(real("radio", "gate_z", "Scan gate: chi-square quantile at this normal z (3.09: 99.9 %).",
                   [](C& c) -> Real& { return c.pf.monitor.gate_z; }));
  f.push_back(real("floors", "height_m", "One storey [m] (the barometric floor tracker, pressure events).",
                   [](C& c) -> Real& { return c.floors.floor_height_m; }));
  f.push_back(real("floors", "smoothing_s", "Time constant of the barometric altitude's average [s].",
                   [](C& c) -> Real& { return c.floors.smoothing_s; }));
  f.push_back(real("floors", "switch_fraction", "Of a storey from the floor's level, to change floor.",
                   [](C& c) -> Real& { return c.floors.switch_fraction; }));
  f.push_back(real("floors", "level_tracking_s", "The floor level's slow average while the floor holds [s].",
                   [](C& c) -> Real& { return c.floors.level_tracking_s; }));
  f.push_back(integer("floors", "start", "The floor the walk starts on.",
                      [](C& c) -> std::int32_t& { return c.floors.start_floor; }));
  f.push_back(real("floors", "beacon_loss_db", "A beacon one floor away is attenuated by this [dB] (multi-floor sites).",
                   [](C& c) -> Real& { return c.floors.beacon_loss_db; }));
  f.push_back(real("floors", "beacon_loss_extra_db", "... and by this for each further floor [dB].",
                   [](C& c) -> Real& { return c.floors.beacon_loss_extra_db; }));
  f.push_back(boolean("magnetic", "enabled",
                      "The magnetometer's heading aid (magnetometer events): corrects the heading's drift while the field "
                      "looks undisturbed.",
                      [](C& c) -> bool& { return c.inertial.magnetic.enabled; }));
  f.push_back(real("magnetic", "time_constant_s", "How fast the drift estimate follows the field [s].",
                   [](C& c) -> Real& { return c.inertial.magnetic.time_constant_s; }));
  f.push_back(real("magnetic", "field_tolerance", "A sample's |B| within this share of the reference, to be used.",
                   [](C& c) -> Real& { return c.inertial.magnetic.field_tolerance; }));
  f.push_back(real("magnetic", "dip_tolerance_rad", "... and its dip within this of the reference's [rad].",
                   [](C& c) -> Real& { return c.inertial.magnetic.dip_tolerance_rad; }));
  f.push_back(real("magnetic", "innovation_gate_rad", "... and the drift it implies within this of the estimate's [rad].",
                   [](C& c) -> Real& { return c.inertial.magnetic.innovation_gate_rad; }));
  f.push_back(real("magnetic", "reference_s", "Learning the reference field from the walk's first samples [s].",
                   [](C& c) -> Real& { return c.inertial.magnetic.reference_s; }));
  f.push_back(real("magnetic", "relearn_s", "Nothing accepted for this long: the learned reference is learned anew [s].",
                   [](C& c) -> Real& { return c.inertial.magnetic.relearn_s; }));
  f.push_back(real("magnetic", "anchor_s", "The field's direction averaged over this long as the anchor [s].",
                   [](C& c) -> Real& { return c.inertial.magnetic.anchor_s; }));
  f.push_back(real("magnetic", "max_drift_rate_rps", "The drift rate the aid may estimate at most [rad/s].",
                   [](C& c) -> Real& { return c.inertial.magnetic.max_drift_rate_rps; }));
  f.push_back(real("magnetic", "field_ut", "The site's field magnitude [uT] (0: learned from the walk).",
                   [](C& c) -> Real& { return c.inertial.magnetic.field_ut; }));
  f.push_back(real("magnetic", "dip_rad", "The site's dip, positive downwards [rad] (with field_ut).",
                   [](C& c) -> Real& { return c.inertial.magnetic.dip_rad; }));
  f.push_back(real("rooms", "switch_margin", "The published room changes when another leads it by this probability.",
                   [](C& c) -> Real& { return c.rooms.switch_margin; }));
  f.push_back(real("rooms", "min_probability", "... and holds at least this probability.",
                   [](C& c) -> Real& { return c.rooms.min_probability; }));
  f.push_back(real("radio", "shadowing_corr_m",
                   "Shadowing decorrelation distance in metres walked (the steps' lengths): readings of a beacon "
                   "taken within it of each other share their shadowing and count as less than independent "
                   "ones (0: off).",
                   [](C& c) -> Real& { return c.pf.monitor.shadowing_corr_m; }));
  f.push_back(real("radio", "shadowing_repeat_corr",
                   "Correlation of two readings of a beacon taken at the same spot, the shadowing's share of "
                   "their error (with shadowing_corr_m; 1: all of it).",
                   [](C& c) -> Real& { return c.pf.monitor.shadowing_repeat_corr; }));
  f.push_back(real("radio", "shadowing_max_inflation", "The most that decorrelation scales a reading's variance by.",
                   [](C& c) -> Real& { return c.pf.monitor.shadowing_max_inflation; }));
  f.push_back(real("radio", "anchor_prior_sigma_m",
                   "Prior sd of each beacon's mapped position [m]; above 0 each beacon's position is corrected online "
                   "with its offset (0: the map is exact).",
                   [](C& c) -> Real& { return c.pf.monitor.anchor_prior_sigma_m; }));
  f.push_back(boolean("walkable", "walls", "kf: a step does not take the estimate through a site wall (it slides along it).",
                      [](C& c) -> bool& { return c.walkable.walls; }));
  f.push_back(real("walkable", "wall_margin_m", "... stopping this far short of the wall [m].",
                   [](C& c) -> Real& { return c.walkable.wall_margin_m; }));
  f.push_back(real("walkable", "room_snap_m",
                   "lsq, kf: an estimate outside every room moves to the nearest room within this [m] (0: off).",
                   [](C& c) -> Real& { return c.walkable.room_snap_m; }));
  return f;
}

}  // namespace

const std::vector<ConfigField>& config_fields() {
  static const std::vector<ConfigField> fields = make_fields();
  return fields;
}

}  // namespace indoorfuse::host
