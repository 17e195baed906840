#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>

#include "indoorfuse/fusion/wall_map.hpp"
#include "indoorfuse/host/io/input_error.hpp"
#include "indoorfuse/host/io/json_reader.hpp"
#include "indoorfuse/host/io/localizer_config.hpp"
#include "indoorfuse/host/sim/simulator.hpp"

namespace indoorfuse::host::sim {
namespace {

using nlohmann::json;

void read_numbers(const json& obj, const std::string& source, const std::string& section,
                  std::initializer_list<std::pair<const char*, double*>> fields) {
  if (!obj.is_object()) throw InputError(source, 0, "scenario " + section + " must be an object");
  std::set<std::string> known;
  for (const auto& [key, out] : fields) {
    known.insert(key);
    if (!obj.contains(key)) continue;
    if (!finite_number(obj[key], out)) {
      throw InputError(source, 0, "scenario " + section + "." + key + " must be a finite number");
    }
  }
  for (auto it = obj.begin(); it != obj.end(); ++it) {
    if (!known.count(it.key()))
      throw InputError(source, 0, "scenario " + section + ": unknown key '" + it.key() + "'");
  }
}

}  // namespace

Scenario load_scenario(const std::string& name_or_path, const std::string& scenario_dir) {
  std::string path = name_or_path;
  if (name_or_path.find('/') == std::string::npos &&
      name_or_path.find(".json") == std::string::npos) {
    path = scenario_dir + "/" + name_or_path + ".json";
  }
  if (!std::ifstream(path))
    throw InputError(path, 0, "cannot open scenario (a name looks in " + scenario_dir + ")");
  const json j = read_json_file(path);
  if (!j.is_object() || !j.contains("site"))
    throw InputError(path, 0, "scenario needs a \"site\" object");
  const std::string unknown = first_unknown_key(
      j, {"name", "description", "kind", "site", "engine_exponent", "engine_p0_error_db",
          "engine_position_error_m", "engine_position_error_by_beacon_m", "path", "loops", "sweep",
          "radio", "walker", "imu", "calibration", "engine_config"});
  if (!unknown.empty()) throw InputError(path, 0, "scenario: unknown key '" + unknown + "'");
  Scenario sc;
  sc.name = j.value("name", name_or_path);
  sc.kind = j.value("kind", std::string("walk"));
  if (sc.kind != "walk" && sc.kind != "pathloss_sweep") {
    throw InputError(path, 0, "scenario kind must be \"walk\" or \"pathloss_sweep\"");
  }
  sc.site = parse_site_text(j["site"].dump(), path + " (site)");
  for (const SiteBeacon& b : sc.site.beacons) {
    if (!b.rssi_at_1m_dbm || !b.path_loss_exponent) {
      throw InputError(
          path, 0,
          "scenario beacon '" + b.id + "' needs its true rssi_at_1m_dbm and path_loss_exponent");
    }
  }
  if (j.contains("engine_exponent")) {
    const json& e = j["engine_exponent"];
    if (e.is_string() && e.get<std::string>() == "true") {
      sc.engine_exponent = "true";
    } else if (e.is_number()) {
      sc.engine_exponent = "fixed";
      sc.engine_exponent_value = e.get<double>();
    } else {
      throw InputError(path, 0, "engine_exponent must be \"true\" or a number");
    }
  }
  if (j.contains("engine_p0_error_db")) {
    if (!j["engine_p0_error_db"].is_number())
      throw InputError(path, 0, "engine_p0_error_db must be a number");
    sc.engine_p0_error_db = j["engine_p0_error_db"].get<double>();
  }
  if (j.contains("engine_position_error_m")) {
    if (!finite_number(j["engine_position_error_m"], &sc.engine_position_error_m)) {
      throw InputError(path, 0, "engine_position_error_m must be a finite number");
    }
  }
  if (j.contains("engine_position_error_by_beacon_m")) {
    const json& by = j["engine_position_error_by_beacon_m"];
    if (!by.is_object())
      throw InputError(path, 0,
                       "engine_position_error_by_beacon_m must be an object {beacon id: sd in m}");
    for (auto it = by.begin(); it != by.end(); ++it) {
      double sd = 0;
      if (!finite_number(it.value(), &sd) || !(sd >= 0 && sd <= 100)) {
        throw InputError(
            path, 0,
            "engine_position_error_by_beacon_m: '" + it.key() + "' needs a number in [0, 100] m");
      }
      if (sc.site.find(it.key()) >= sc.site.beacons.size()) {
        throw InputError(
            path, 0, "engine_position_error_by_beacon_m: no beacon '" + it.key() + "' in the site");
      }
      sc.engine_position_error_by_beacon_m[it.key()] = sd;
    }
  }
  if (j.contains("engine_config")) {
    if (!j["engine_config"].is_object())
      throw InputError(path, 0, "engine_config must be a config object (docs/config.md)");
    // Refused here, naming the key, rather than at the demo's first run.
    fusion::LocalizerConfig probe = fusion::LocalizerConfig::preset(fusion::Mode::kBest);
    apply_config_json(j["engine_config"], path + " (engine_config)", &probe);
    sc.engine_config_json = j["engine_config"].dump();
  }
  if (j.contains("calibration")) {
    read_numbers(j["calibration"], path, "calibration",
                 {{"exponent_sd", &sc.calibration.exponent_sd},
                  {"body_loss_share", &sc.calibration.body_loss_share}});
  }
  if (sc.kind == "walk") {
    if (!j.contains("path") || !j["path"].is_array() || j["path"].size() < 2) {
      throw InputError(path, 0,
                       "a walk scenario needs a \"path\" of two or more [x, y] or [x, y, pause_s]");
    }
    for (const json& p : j["path"]) {
      if (!p.is_array() || p.size() < 2 || p.size() > 4) {
        throw InputError(path, 0,
                         "each path point must be [x_m, y_m], [x_m, y_m, pause_s] or [x_m, y_m, "
                         "pause_s, floor]");
      }
      for (const json& v : p) {
        if (!v.is_number()) throw InputError(path, 0, "path points must be numbers");
      }
      if (p.size() == 4 && (!p[3].is_number_integer() || std::abs(p[3].get<long long>()) > 100)) {
        throw InputError(path, 0, "a path point's floor must be an integer in [-100, 100]");
      }
      sc.path.push_back({p[0].get<double>(), p[1].get<double>(),
                         p.size() >= 3 ? p[2].get<double>() : 0.0,
                         p.size() == 4 ? p[3].get<int>() : 0});
    }
    sc.loops = j.value("loops", 1);
    if (sc.loops < 1) throw InputError(path, 0, "loops must be >= 1");
  } else {
    if (!j.contains("sweep"))
      throw InputError(path, 0, "a pathloss_sweep scenario needs \"sweep\"");
    const json& s = j["sweep"];
    if (!s.is_object() || !first_unknown_key(s, {"distances_m", "readings"}).empty()) {
      throw InputError(path, 0, "scenario sweep: an object of distances_m and readings");
    }
    if (!s.contains("distances_m") || !s["distances_m"].is_array()) {
      throw InputError(path, 0, "sweep.distances_m must be an array");
    }
    for (const json& d : s["distances_m"]) {
      if (!d.is_number() || !(d.get<double>() > 0))
        throw InputError(path, 0, "sweep distances must be > 0");
      sc.sweep_distances_m.push_back(d.get<double>());
    }
    sc.sweep_readings = s.value("readings", 50);
  }
  RadioParams& r = sc.radio;
  if (j.contains("radio")) {
    json radio = j["radio"];
    if (radio.is_object() && radio.contains("duplicate_filter")) {
      if (!radio["duplicate_filter"].is_boolean()) {
        throw InputError(path, 0, "scenario radio.duplicate_filter must be true or false");
      }
      r.duplicate_filter = radio["duplicate_filter"].get<bool>();
      radio.erase("duplicate_filter");
    }
    read_numbers(radio, path, "radio",
                 {{"shadowing_sigma_db", &r.shadowing_sigma_db},
                  {"shadowing_corr_m", &r.shadowing_corr_m},
                  {"channel_sigma_db", &r.channel_sigma_db},
                  {"channel_corr_m", &r.channel_corr_m},
                  {"fading_sigma_db", &r.fading_sigma_db},
                  {"body_loss_db", &r.body_loss_db},
                  {"sensitivity_dbm", &r.sensitivity_dbm},
                  {"miss_probability", &r.miss_probability},
                  {"adv_interval_s", &r.adv_interval_s},
                  {"adv_delay_max_s", &r.adv_delay_max_s},
                  {"scan_interval_s", &r.scan_interval_s},
                  {"scan_window_s", &r.scan_window_s},
                  {"scan_duration_s", &r.scan_duration_s},
                  {"height_difference_m", &r.height_difference_m},
                  {"breakpoint_m", &r.breakpoint_m},
                  {"far_exponent_extra", &r.far_exponent_extra},
                  {"nlos_fraction", &r.nlos_fraction},
                  {"nlos_excess_db", &r.nlos_excess_db},
                  {"nlos_corr_m", &r.nlos_corr_m},
                  {"rician_k_db", &r.rician_k_db},
                  {"receiver_offset_db", &r.receiver_offset_db},
                  {"storey_m", &r.storey_m},
                  {"floor_loss_db", &r.floor_loss_db},
                  {"floor_loss_sd_db", &r.floor_loss_sd_db}});
  }
  WalkerParams& w = sc.walker;
  if (j.contains("walker")) {
    read_numbers(j["walker"], path, "walker",
                 {{"cadence_spm", &w.cadence_spm},
                  {"step_length_m", &w.step_length_m},
                  {"step_length_sd_m", &w.step_length_sd_m},
                  {"kappa_true", &w.kappa_true},
                  {"sway_mps2", &w.sway_mps2},
                  {"turn_blend_m", &w.turn_blend_m},
                  {"step_model_noise", &w.step_model_noise},
                  {"cadence_sd", &w.cadence_sd},
                  {"gait_harmonic", &w.gait_harmonic}});
  }
  ImuParams& m = sc.imu;
  if (j.contains("imu")) {
    json imu = j["imu"];
    if (imu.is_object() && imu.contains("carry")) {
      if (!imu["carry"].is_string() || (imu["carry"] != "hand" && imu["carry"] != "pocket")) {
        throw InputError(path, 0, "scenario imu.carry must be \"hand\" or \"pocket\"");
      }
      m.carry = imu["carry"].get<std::string>();
      if (m.carry == "pocket") {  // a pocket's defaults; the file may still set them
        m.device_pitch_deg = 60;
        m.tilt_sway_deg = 20;
      }
      imu.erase("carry");
    }
    read_numbers(imu, path, "imu",
                 {{"accel_rate_hz", &m.accel_rate_hz},
                  {"gyro_rate_hz", &m.gyro_rate_hz},
                  {"quat_rate_hz", &m.quat_rate_hz},
                  {"accel_noise_mps2", &m.accel_noise_mps2},
                  {"accel_bias_mps2", &m.accel_bias_mps2},
                  {"accel_scale_error", &m.accel_scale_error},
                  {"gyro_noise_rps", &m.gyro_noise_rps},
                  {"gyro_bias_rps", &m.gyro_bias_rps},
                  {"yaw_drift_deg_per_min", &m.yaw_drift_deg_per_min},
                  {"initial_yaw_error_deg", &m.initial_yaw_error_deg},
                  {"quat_noise_rad", &m.quat_noise_rad},
                  {"yaw_scale_error", &m.yaw_scale_error},
                  {"yaw_wander_deg", &m.yaw_wander_deg},
                  {"yaw_wander_corr_s", &m.yaw_wander_corr_s},
                  {"quat_mag_time_constant_s", &m.quat_mag_time_constant_s},
                  {"device_pitch_deg", &m.device_pitch_deg},
                  {"device_roll_deg", &m.device_roll_deg},
                  {"tilt_sway_deg", &m.tilt_sway_deg},
                  {"quat_tilt_error_deg", &m.quat_tilt_error_deg},
                  {"tilt_error_corr_s", &m.tilt_error_corr_s},
                  {"mag_rate_hz", &m.mag_rate_hz},
                  {"mag_field_ut", &m.mag_field_ut},
                  {"mag_dip_deg", &m.mag_dip_deg},
                  {"mag_noise_ut", &m.mag_noise_ut},
                  {"mag_hard_iron_ut", &m.mag_hard_iron_ut},
                  {"mag_dipoles_per_100m2", &m.mag_dipoles_per_100m2},
                  {"mag_dipole_ut_at_1m", &m.mag_dipole_ut_at_1m},
                  {"mag_smooth_ut", &m.mag_smooth_ut},
                  {"mag_smooth_corr_m", &m.mag_smooth_corr_m},
                  {"pressure_rate_hz", &m.pressure_rate_hz},
                  {"pressure_noise_hpa", &m.pressure_noise_hpa},
                  {"pressure_drift_hpa_per_h", &m.pressure_drift_hpa_per_h}});
  }
  // Each bound names the parameter, so that a user sees which one to mend. The upper bounds
  // keep a simulation to a size a host can hold (at most 20 km walked: ~5 million events).
  auto need = [&](bool ok, const char* what) {
    if (!ok) throw InputError(path, 0, std::string("scenario parameter out of range: ") + what);
  };
  auto within = [](double v, double lo, double hi) { return v >= lo && v <= hi; };  // false for NaN
  need(within(r.scan_interval_s, 1e-3, 10.24) && r.scan_window_s > 0 &&
           r.scan_window_s <= r.scan_interval_s,
       "radio.scan_interval_s in [0.001, 10.24] s and 0 < scan_window_s <= scan_interval_s");
  need(within(r.adv_interval_s, 0.02, 10.24) && within(r.adv_delay_max_s, 0, 1),
       "radio.adv_interval_s in [0.02, 10.24] s, adv_delay_max_s in [0, 1] s");
  need(within(r.scan_duration_s, 0.01, 60), "radio.scan_duration_s in [0.01, 60] s");
  need(r.shadowing_sigma_db >= 0 && r.channel_sigma_db >= 0 && r.fading_sigma_db >= 0 &&
           r.body_loss_db >= 0,
       "radio sigmas and body_loss_db >= 0");
  need(r.shadowing_corr_m > 0 && r.channel_corr_m > 0, "radio correlation lengths > 0");
  need(within(r.miss_probability, 0, 1), "radio.miss_probability in [0, 1]");
  need(within(r.breakpoint_m, 0.1, 1000) && within(r.far_exponent_extra, 0, 5),
       "radio.breakpoint_m in [0.1, 1000] m, far_exponent_extra in [0, 5]");
  need(within(r.nlos_fraction, 0, 1) && within(r.nlos_excess_db, 0, 60) &&
           within(r.nlos_corr_m, 0.01, 1000),
       "radio.nlos_fraction in [0, 1], nlos_excess_db in [0, 60], nlos_corr_m in [0.01, 1000]");
  need(within(r.rician_k_db, -30, 40) && within(r.receiver_offset_db, 0, 30),
       "radio.rician_k_db in [-30, 40] dB, receiver_offset_db in [0, 30] dB");
  need(within(sc.engine_position_error_m, 0, 100), "engine_position_error_m in [0, 100] m");
  need(within(sc.calibration.exponent_sd, 0, 2) && within(sc.calibration.body_loss_share, 0, 1),
       "calibration.exponent_sd in [0, 2], body_loss_share in [0, 1]");
  need(within(w.cadence_spm, 20, 300), "walker.cadence_spm in [20, 300]");
  need(within(w.step_length_m, 0.05, 3) && w.step_length_sd_m >= 0,
       "walker.step_length_m in [0.05, 3] m, sd >= 0");
  need(w.kappa_true > 0 && w.sway_mps2 >= 0 && w.turn_blend_m >= 0,
       "walker.kappa_true > 0, sway and turn blend >= 0");
  need(within(w.step_model_noise, 0, 0.5) && within(w.cadence_sd, 0, 0.3) &&
           within(w.gait_harmonic, 0, 1),
       "walker.step_model_noise in [0, 0.5], cadence_sd in [0, 0.3], gait_harmonic in [0, 1]");
  need(within(m.yaw_wander_deg, 0, 90) && within(m.yaw_wander_corr_s, 0.1, 1e5) &&
           within(m.quat_tilt_error_deg, 0, 30) && within(m.tilt_error_corr_s, 0.1, 1e5),
       "imu.yaw_wander_deg in [0, 90], quat_tilt_error_deg in [0, 30], their correlation times in "
       "[0.1, 1e5] s");
  need(within(m.device_pitch_deg, -80, 80) && within(m.device_roll_deg, -80, 80) &&
           within(m.tilt_sway_deg, 0, 45),
       "imu.device_pitch_deg and device_roll_deg in [-80, 80], tilt_sway_deg in [0, 45]");
  for (double rate : {m.accel_rate_hz, m.gyro_rate_hz, m.quat_rate_hz}) {
    need(within(rate, 1, 10000), "imu rates in [1, 10000] Hz");
  }
  need(m.quat_mag_time_constant_s == 0 || within(m.quat_mag_time_constant_s, 0.05, 1e4),
       "imu.quat_mag_time_constant_s 0 (game rotation vector) or in [0.05, 1e4] s");
  need(m.mag_rate_hz == 0 || within(m.mag_rate_hz, 1, 1000),
       "imu.mag_rate_hz 0 (none) or in [1, 1000] Hz");
  need(m.pressure_rate_hz == 0 || within(m.pressure_rate_hz, 0.1, 200),
       "imu.pressure_rate_hz 0 (none) or in [0.1, 200] Hz");
  need(within(m.pressure_noise_hpa, 0, 10) && within(m.pressure_drift_hpa_per_h, 0, 50),
       "imu.pressure_noise_hpa in [0, 10], pressure_drift_hpa_per_h in [0, 50]");
  need(within(r.storey_m, 1, 20) && within(r.floor_loss_db, 0, 100) &&
           within(r.floor_loss_sd_db, 0, 30),
       "radio.storey_m in [1, 20] m, floor_loss_db in [0, 100], floor_loss_sd_db in [0, 30]");
  need(within(m.mag_field_ut, 1, 200) && within(m.mag_dip_deg, -90, 90) &&
           within(m.mag_noise_ut, 0, 50) && within(m.mag_hard_iron_ut, 0, 50) &&
           within(m.mag_dipoles_per_100m2, 0, 100) && within(m.mag_dipole_ut_at_1m, 0, 1000) &&
           within(m.mag_smooth_ut, 0, 100) && within(m.mag_smooth_corr_m, 0.1, 1000),
       "imu.mag_field_ut in [1, 200] uT, mag_dip_deg in [-90, 90], mag noise, offsets and "
       "disturbances >= 0 "
       "and bounded, mag_smooth_corr_m in [0.1, 1000] m");
  need(m.accel_noise_mps2 >= 0 && m.accel_bias_mps2 >= 0 && m.accel_scale_error >= 0 &&
           m.gyro_noise_rps >= 0 && m.gyro_bias_rps >= 0 && m.yaw_drift_deg_per_min >= 0 &&
           m.initial_yaw_error_deg >= 0 && m.quat_noise_rad >= 0 && m.yaw_scale_error >= 0,
       "imu noise, bias and error sigmas >= 0");
  if (sc.kind == "walk") {
    double length = 0, pause = 0;
    for (std::size_t k = 0; k < sc.path.size(); ++k) {
      need(std::isfinite(sc.path[k].x_m) && std::isfinite(sc.path[k].y_m) &&
               within(sc.path[k].pause_s, 0, 3600),
           "path points finite, pauses in [0, 3600] s");
      pause += sc.path[k].pause_s;
      if (k > 0)
        length +=
            std::hypot(sc.path[k].x_m - sc.path[k - 1].x_m, sc.path[k].y_m - sc.path[k - 1].y_m);
    }
    need(length * sc.loops <= 20000 && pause * sc.loops <= 86400,
         "path length x loops <= 20 km, pauses <= 24 h");
    // Walls block walking as well as radio: a path leg (and the leg back to the start when the
    // walk loops) that goes through a wall is a scenario error, not a walk.
    const std::size_t legs =
        sc.path.size() < 2 ? 0 : (sc.loops > 1 ? sc.path.size() : sc.path.size() - 1);
    for (std::size_t k = 0; k < legs; ++k) {
      const Waypoint& a = sc.path[k];
      const Waypoint& b = sc.path[(k + 1) % sc.path.size()];
      for (const SiteWall& wall : sc.site.walls) {
        if (wall.floor && *wall.floor != a.floor && *wall.floor != b.floor)
          continue;  // another floor's
        const bool through =
            fusion::segments_cross({static_cast<Real>(a.x_m), static_cast<Real>(a.y_m)},
                                   {static_cast<Real>(b.x_m), static_cast<Real>(b.y_m)},
                                   {static_cast<Real>(wall.x1_m), static_cast<Real>(wall.y1_m)},
                                   {static_cast<Real>(wall.x2_m), static_cast<Real>(wall.y2_m)});
        if (through) {
          throw InputError(
              path, 0,
              "path leg " + std::to_string(k + 1) + " (point " + std::to_string(k + 1) + " to " +
                  std::to_string((k + 1) % sc.path.size() + 1) +
                  ") goes through a wall: walls block walking, so a walk between rooms goes "
                  "through a door (a gap between wall segments)");
        }
      }
    }
  } else {
    need(sc.sweep_readings >= 1 && sc.sweep_readings <= 100000, "sweep.readings in [1, 100000]");
    need(sc.sweep_distances_m.size() <= 10000, "at most 10000 sweep distances");
  }
  return sc;
}

}  // namespace indoorfuse::host::sim
