// Every member of LocalizerConfig under the name a config file gives it (docs/config.md:
// "pf.particles", "steps.kappa", ...), for code that must walk the whole config without the
// host's JSON: the binary engine settings of the site image (site_image.hpp). A host test keeps
// the names equal to the host's field table, so a new config member cannot be forgotten here.
//
// The visitor is any object with these members (templates are fine):
//   void real(const char* name, int index, Real& v);       // index: component of a vector
//   void real64(const char* name, int index, double& v);   // the filter design's rates
//   void flag(const char* name, int index, bool& v);
//   void integer(const char* name, int index, I& v);       // I: int, std::size_t, std::uint64_t
//   void duration(const char* name, int index, Duration& v);
//   void enumeration(const char* name, int index, E& v);   // E: an unsigned-char enum
#pragma once

#include "indoorfuse/fusion/localizer.hpp"

namespace indoorfuse::fusion {

template <class V>
void visit_config(LocalizerConfig& c, V& v) {
  v.enumeration("mode", 0, c.mode);
  v.enumeration("start", 0, c.start);
  v.real("start_m", 0, c.start_m.x);
  v.real("start_m", 1, c.start_m.y);
  v.real("start_var_m2", 0, c.start_var_m2);
  v.real("initial_heading_rad", 0, c.inertial.frame.initial_heading_rad);
  v.enumeration("orientation.alignment", 0, c.inertial.frame.alignment);
  v.real("gravity_mps2", 0, c.inertial.frame.gravity_mps2);
  v.real("gravity_mps2", 1, c.inertial.ahrs.gravity_mps2);
  v.flag("heights.use", 0, c.radio.use_heights);
  v.real("heights.device_m", 0, c.radio.device_height_m);
  v.real("imu.accel_bias_mps2", 0, c.inertial.accel_calibration.bias_mps2.x);
  v.real("imu.accel_bias_mps2", 1, c.inertial.accel_calibration.bias_mps2.y);
  v.real("imu.accel_bias_mps2", 2, c.inertial.accel_calibration.bias_mps2.z);
  for (int i = 0; i < 9; ++i) v.real("imu.accel_matrix", i, c.inertial.accel_calibration.matrix[i / 3][i % 3]);
  v.real("imu.gyro_bias_rps", 0, c.inertial.gyro_bias_rps.x);
  v.real("imu.gyro_bias_rps", 1, c.inertial.gyro_bias_rps.y);
  v.real("imu.gyro_bias_rps", 2, c.inertial.gyro_bias_rps.z);
  v.real("imu.accel_full_scale_mps2", 0, c.inertial.accel_full_scale_mps2);
  v.real("imu.gyro_full_scale_rps", 0, c.inertial.gyro_full_scale_rps);
  v.real("orientation.forward_yaw_offset_rad", 0, c.inertial.frame.forward_yaw_offset_rad);
  v.real("orientation.max_norm_error", 0, c.inertial.frame.max_norm_error);
  v.real("orientation.gap_s", 0, c.inertial.orientation_gap_s);
  v.real("orientation.ahrs_kp", 0, c.inertial.ahrs.kp);
  v.real("orientation.ahrs_ki", 0, c.inertial.ahrs.ki);
  v.real("orientation.ahrs_accel_rejection_mps2", 0, c.inertial.ahrs.accel_rejection_mps2);
  v.real("rssi.eta", 0, c.radio.rssi.eta);
  v.duration("rssi.stale_after_s", 0, c.radio.rssi.stale_after);
  v.real("rssi.min_dbm", 0, c.radio.rssi.min_rssi_dbm);
  v.real("rssi.max_dbm", 0, c.radio.rssi.max_rssi_dbm);
  v.real("rssi.sigma_db", 0, c.radio.default_sigma_db);
  v.real("rssi.sigma_scale", 0, c.radio.likelihood_sigma_scale);
  v.real("trilateration.max_condition_number", 0, c.trilateration.max_condition_number);
  v.flag("trilateration.check_intersections", 0, c.trilateration.check_intersections);
  v.real("trilateration.intersection_tolerance_m", 0, c.trilateration.intersection_tolerance_m);
  v.real("trilateration.intersection_sigmas", 0, c.trilateration.intersection_sigmas);
  v.real("trilateration.residual_gate_z", 0, c.trilateration.residual_gate_z);
  v.flag("trilateration.omega_m", 0, c.trilateration.use_omega);
  v.real("trilateration.omega_m", 0, c.trilateration.omega_m.x);
  v.real("trilateration.omega_m", 1, c.trilateration.omega_m.y);
  v.enumeration("trilateration.reference", 0, c.trilateration.reference);
  v.flag("trilateration.gauss_newton", 0, c.trilateration.gauss_newton);
  v.integer("trilateration.max_iterations", 0, c.trilateration.max_iterations);
  v.real("trilateration.tolerance_m", 0, c.trilateration.tolerance_m);
  v.real("trilateration.default_range_var_m2", 0, c.trilateration.default_range_var_m2);
  v.integer("steps.order", 0, c.inertial.steps.filter.order);
  v.real64("steps.cutoff_hz", 0, c.inertial.steps.filter.cutoff_hz);
  v.real64("steps.rate_hz", 0, c.inertial.steps.filter.rate_hz);
  v.flag("steps.prewarp", 0, c.inertial.steps.filter.prewarp);
  v.real("steps.min_swing_mps2", 0, c.inertial.steps.detector.min_swing_mps2);
  v.duration("steps.min_step_interval_s", 0, c.inertial.steps.detector.min_step_interval);
  v.real("steps.kappa", 0, c.inertial.steps.detector.weinberg_kappa);
  v.real("steps.gravity_tracking_s", 0, c.inertial.steps.gravity_tracking_s);
  v.real("steps.max_length_m", 0, c.inertial.max_step_length_m);
  v.real("steps.magnitude_min_swing_mps2", 0, c.inertial.magnitude_min_swing_mps2);
  v.real("steps.adaptive_fraction", 0, c.inertial.steps.detector.adaptive_fraction);
  v.real("steps.adaptive_floor_share", 0, c.inertial.steps.detector.adaptive_floor_share);
  v.real("steps.adaptive_window_s", 0, c.inertial.steps.detector.adaptive_window_s);
  v.real("pdr.step_var_m2", 0, c.pdr.step_var_m2);
  v.real("kf.q_m2", 0, c.kf.filter.process_noise_m2.a);
  v.real("kf.q_m2", 1, c.kf.filter.process_noise_m2.b);
  v.real("kf.q_m2", 2, c.kf.filter.process_noise_m2.c);
  v.real("kf.q_m2", 3, c.kf.filter.process_noise_m2.d);
  v.real("kf.r_m2", 0, c.kf.filter.measurement_noise_m2.a);
  v.real("kf.r_m2", 1, c.kf.filter.measurement_noise_m2.b);
  v.real("kf.r_m2", 2, c.kf.filter.measurement_noise_m2.c);
  v.real("kf.r_m2", 3, c.kf.filter.measurement_noise_m2.d);
  v.real("kf.p0_m2", 0, c.kf.filter.initial_variance_m2);
  v.real("kf.gate", 0, c.kf.filter.innovation_gate);
  v.flag("kf.noise_from_fix", 0, c.kf.noise_from_fix);
  v.real("kf.no_imu_walk_m_per_sqrt_s", 0, c.kf.no_imu_walk_m_per_sqrt_s);
  v.real("kf.fix_covariance_scale", 0, c.kf.fix_covariance_scale);
  v.real("kf.min_fix_var_m2", 0, c.kf.min_fix_var_m2);
  v.integer("pf.particles", 0, c.pf.filter.particles);
  v.integer("pf.seed", 0, c.pf.filter.seed);
  v.real("pf.init_radius_m", 0, c.pf.filter.init_radius_m);
  v.real("pf.step_length_sigma_m", 0, c.pf.filter.step_length_sigma_m);
  v.real("pf.heading_sigma_rad", 0, c.pf.filter.heading_sigma_rad);
  v.real("pf.position_sigma_m", 0, c.pf.filter.position_sigma_m);
  v.flag("pf.heading_bias", 0, c.pf.filter.estimate_heading_bias);
  v.real("pf.heading_bias_init_sigma_rad", 0, c.pf.filter.heading_bias_init_sigma_rad);
  v.real("pf.heading_bias_walk_rad", 0, c.pf.filter.heading_bias_walk_rad);
  v.real("pf.heading_bias_turn_walk", 0, c.pf.filter.heading_bias_turn_walk);
  v.real("pf.absolute_heading_turn_walk", 0, c.pf.absolute_heading_turn_walk);
  v.flag("pf.step_scale", 0, c.pf.filter.estimate_step_scale);
  v.real("pf.step_scale_init_sigma", 0, c.pf.filter.step_scale_init_sigma);
  v.real("pf.step_scale_walk", 0, c.pf.filter.step_scale_walk);
  v.enumeration("pf.resample", 0, c.pf.filter.resample);
  v.real("pf.ess_threshold", 0, c.pf.filter.ess_threshold);
  v.real("pf.degeneracy_log_likelihood", 0, c.pf.filter.degeneracy_log_likelihood);
  v.real("pf.recovery_radius_m", 0, c.pf.filter.recovery_radius_m);
  v.real("pf.fix_sigma_m", 0, c.pf.fix_sigma_m);
  v.flag("pf.tight", 0, c.pf.tight);
  v.flag("pf.site_bounds", 0, c.pf.site_bounds);
  v.flag("pf.site_walls", 0, c.pf.site_walls);
  v.real("pf.wall_penalty_nats", 0, c.pf.filter.wall_penalty_nats);
  v.real("pf.no_imu_walk_m_per_sqrt_s", 0, c.pf.no_imu_walk_m_per_sqrt_s);
  v.real("pf.rssi_outlier_cap_sigma", 0, c.pf.filter.rssi_outlier_cap_sigma);
  v.flag("radio.monitor", 0, c.pf.monitor.enabled);
  v.real("radio.bias_prior_sigma_db", 0, c.pf.monitor.bias_prior_sigma_db);
  v.real("radio.bias_walk_db_per_sqrt_s", 0, c.pf.monitor.bias_walk_db_per_sqrt_s);
  v.real("radio.gate_z", 0, c.pf.monitor.gate_z);
  v.real("radio.shadowing_corr_m", 0, c.pf.monitor.shadowing_corr_m);
  v.flag("magnetic.enabled", 0, c.inertial.magnetic.enabled);
  v.real("magnetic.time_constant_s", 0, c.inertial.magnetic.time_constant_s);
  v.real("magnetic.field_tolerance", 0, c.inertial.magnetic.field_tolerance);
  v.real("magnetic.dip_tolerance_rad", 0, c.inertial.magnetic.dip_tolerance_rad);
  v.real("magnetic.innovation_gate_rad", 0, c.inertial.magnetic.innovation_gate_rad);
  v.real("magnetic.reference_s", 0, c.inertial.magnetic.reference_s);
  v.real("magnetic.relearn_s", 0, c.inertial.magnetic.relearn_s);
  v.real("magnetic.anchor_s", 0, c.inertial.magnetic.anchor_s);
  v.real("magnetic.max_drift_rate_rps", 0, c.inertial.magnetic.max_drift_rate_rps);
  v.real("magnetic.field_ut", 0, c.inertial.magnetic.field_ut);
  v.real("magnetic.dip_rad", 0, c.inertial.magnetic.dip_rad);
  v.real("rooms.switch_margin", 0, c.rooms.switch_margin);
  v.real("rooms.min_probability", 0, c.rooms.min_probability);
  v.real("floors.height_m", 0, c.floors.floor_height_m);
  v.real("floors.smoothing_s", 0, c.floors.smoothing_s);
  v.real("floors.switch_fraction", 0, c.floors.switch_fraction);
  v.real("floors.level_tracking_s", 0, c.floors.level_tracking_s);
  v.integer("floors.start", 0, c.floors.start_floor);
  v.real("floors.beacon_loss_db", 0, c.floors.beacon_loss_db);
  v.real("floors.beacon_loss_extra_db", 0, c.floors.beacon_loss_extra_db);
  v.real("radio.shadowing_max_inflation", 0, c.pf.monitor.shadowing_max_inflation);
  v.real("radio.anchor_prior_sigma_m", 0, c.pf.monitor.anchor_prior_sigma_m);
  v.real("radio.shadowing_repeat_corr", 0, c.pf.monitor.shadowing_repeat_corr);
  v.flag("walkable.walls", 0, c.walkable.walls);
  v.real("walkable.wall_margin_m", 0, c.walkable.wall_margin_m);
  v.real("walkable.room_snap_m", 0, c.walkable.room_snap_m);
}

}  // namespace indoorfuse::fusion
