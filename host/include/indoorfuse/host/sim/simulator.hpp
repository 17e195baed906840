// Seeded, deterministic simulator of a walker carrying a BLE receiver with an IMU among fixed
// beacons; its output is an event log with ground truth, and the site file the engine is given.
// Every parameter, its default and why it was chosen are in docs/simulation.md.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "indoorfuse/host/io/event_log.hpp"
#include "indoorfuse/host/io/site.hpp"

namespace indoorfuse::host::sim {

struct RadioParams {
  double shadowing_sigma_db = 2.0;      ///< Position-correlated shadowing, per beacon.
  double shadowing_corr_m = 1.5;        ///< Its correlation length.
  double channel_sigma_db = 1.5;        ///< Frequency-selective offset per advertising channel.
  double channel_corr_m = 0.3;
  double fading_sigma_db = 1.0;         ///< Per-packet receiver noise (beside the Rician fade).
  double body_loss_db = 2.0;            ///< Loss when the walker's body is between (facing away).
  double sensitivity_dbm = -100.0;      ///< Packets below are lost.
  double miss_probability = 0.1;        ///< Packets lost for other reasons (collisions, CRC).
  double adv_interval_s = 0.1;          ///< Advertising interval ...
  double adv_delay_max_s = 0.01;        ///< ... plus the BLE random delay of 0-10 ms.
  double scan_interval_s = 0.04;        ///< Seed: 40 ms.
  double scan_window_s = 0.02;          ///< Seed: 20 ms.
  double scan_duration_s = 1.0;         ///< Seed: 1 s windows.
  double height_difference_m = 0.5;     ///< Beacon above the receiver (slant range).
  // A multi-floor building: the storeys' height and each floor slab's loss between a beacon and
  // the walker (a loss per slab, plus an offset per beacon fixed per run).
  double storey_m = 3.6;
  double floor_loss_db = 17.0;
  double floor_loss_sd_db = 3.0;
  /// A scanner with duplicate filtering (NimBLE's default, as the ESP32 receiver scans): each
  /// beacon reported at most once per scan (scan_duration_s), its first packet heard.
  bool duplicate_filter = false;
  // Radio structure the engine's single-slope Gaussian model does not have:
  double breakpoint_m = 5.0;            ///< Two-slope path loss: beyond this distance ...
  double far_exponent_extra = 0.5;      ///< ... the exponent grows by this much.
  double nlos_fraction = 0.10;          ///< Share of the floor where a beacon is obstructed ...
  double nlos_excess_db = 5.0;          ///< ... losing this much more (furniture, people) ...
  double nlos_corr_m = 2.0;             ///< ... in patches of about this size.
  double rician_k_db = 9.0;             ///< Multipath fading per packet: Rician, this K factor.
  double receiver_offset_db = 1.5;      ///< sd of this receiver's gain offset, per run.
};

struct WalkerParams {
  double cadence_spm = 110.0;     ///< Steps per minute (seed: 110 BPM metronome).
  double step_length_m = 0.7;     ///< Seed: tape marks every 0.7 m.
  double step_length_sd_m = 0.04; ///< Per-step variation.
  double kappa_true = 0.60;       ///< Weinberg kappa of this walker (the engine assumes 0.5309).
  double sway_mps2 = 0.4;         ///< Lateral sway amplitude at half the cadence.
  double turn_blend_m = 0.4;      ///< Heading turns over this path length at a corner.
  /// sd of the relative error of the length Weinberg's law would give from this step's
  /// vertical swing: the swing has noise of its own, not derived from the length.
  double step_model_noise = 0.07;
  double cadence_sd = 0.03;       ///< Relative sd of each step's period.
  double gait_harmonic = 0.2;     ///< Second harmonic in the vertical acceleration (ratio).
};

struct ImuParams {
  double accel_rate_hz = 125.0;       ///< BNO085 accelerometer (seed section 4.1).
  double gyro_rate_hz = 100.0;
  double quat_rate_hz = 100.0;        ///< Game rotation vector.
  double accel_noise_mps2 = 0.05;
  double accel_bias_mps2 = 0.03;      ///< Per-axis bias sd.
  double accel_scale_error = 0.005;   ///< Per-axis scale error sd.
  double gyro_noise_rps = 0.003;
  double gyro_bias_rps = 0.002;
  double yaw_drift_deg_per_min = 0.5; ///< BNO085 game rotation vector (Ceva datasheet).
  double initial_yaw_error_deg = 8.0; ///< sd of the device's misalignment at power-on.
  double quat_noise_rad = 0.002;
  double yaw_scale_error = 0.025;     ///< sd of the heading scale factor (gyro scale error).
  double yaw_wander_deg = 1.5;        ///< Slow heading error, not a bias, scale or drift ...
  double yaw_wander_corr_s = 20.0;    ///< ... correlated over this long.
  /// 0: a game rotation vector (its own yaw reference; the error above). Above 0: a rotation
  /// vector referenced to magnetic north (Android's TYPE_ROTATION_VECTOR): its yaw error is the
  /// gyro's pulled towards the building field's local deflection with this time constant (s),
  /// bounded by the field instead of growing; the wander is left out.
  double quat_mag_time_constant_s = 0.0;
  /// How the device is carried: "hand" (held in front, bobbing at the step frequency) or
  /// "pocket" (swinging with the leg at the stride frequency, half the step frequency).
  std::string carry = "hand";
  double device_pitch_deg = 25.0;     ///< Mean tilt of the device (hand: 25, pocket: 60).
  double device_roll_deg = 0.0;
  double tilt_sway_deg = 3.0;         ///< Amplitude of the tilt's swing while walking (pocket: 20).
  double quat_tilt_error_deg = 1.0;   ///< sd of the reported quaternion's slow tilt error ...
  double tilt_error_corr_s = 10.0;    ///< ... correlated over this long.
  // The magnetometer (off at rate 0): the Earth's field plus the building's (steel dipoles and
  // a smooth bend), measured in the true device frame with noise and a residual hard-iron
  // offset. The map's +y is magnetic north.
  double mag_rate_hz = 0.0;
  double mag_field_ut = 48.0;          ///< The Earth's field at the site ...
  double mag_dip_deg = 60.0;           ///< ... and its dip (positive: pointing down).
  double mag_noise_ut = 0.4;           ///< Per sample, per axis.
  double mag_hard_iron_ut = 0.5;       ///< sd of the calibration's residual offset per axis.
  double mag_dipoles_per_100m2 = 2.0;  ///< Steel (doors, radiators, cabinets) ...
  double mag_dipole_ut_at_1m = 40.0;   ///< ... each this strong on its axis at 1 m (median).
  double mag_smooth_ut = 2.0;          ///< The building's smooth bend of the field, per axis ...
  double mag_smooth_corr_m = 3.0;      ///< ... correlated over this distance.
  // The barometer (off at rate 0): the isothermal atmosphere at the walker's altitude, the
  // weather's slow drift (a random walk) and noise.
  double pressure_rate_hz = 0.0;
  double pressure_noise_hpa = 0.05;      ///< Per sample (a phone's barometer: 0.03-0.1).
  double pressure_drift_hpa_per_h = 0.5; ///< sd of the weather's change over an hour.
};

/// How the walk's calibration sweep (the one `best`'s site is fitted to in the demo) differs
/// from the walk: taken in another room, by a person whose body is in the way at some spots,
/// with another receiver (its own offset, radio.receiver_offset_db).
struct CalibrationParams {
  double exponent_sd = 0.2;     ///< sd of the sweep room's exponent minus the walk room's.
  double body_loss_share = 0.5; ///< Share of the sweep's spots with the body in the way.
};

struct Waypoint {
  double x_m = 0, y_m = 0;
  double pause_s = 0;  ///< Stand still here before walking on.
  int floor = 0;       ///< A leg between points of different floors is a staircase.
};

struct Scenario {
  std::string name;
  std::string kind = "walk";  ///< "walk" or "pathloss_sweep"
  Site site;                  ///< True beacons: positions and true radio.
  std::vector<Waypoint> path;
  int loops = 1;
  RadioParams radio;
  WalkerParams walker;
  ImuParams imu;
  /// What the engine's site file says of each beacon's radio: "true" copies the truth;
  /// otherwise this exponent for all beacons with the true RSSI at 1 m (the seed's set-up).
  std::string engine_exponent = "true";
  double engine_exponent_value = 1.6;
  /// sd of the error in the RSSI at 1 m the engine is told (calibration with another receiver,
  /// in another room); drawn per beacon and seed.
  double engine_p0_error_db = 0.0;
  /// sd per axis of the error in the beacon positions the engine is told (a tape survey).
  double engine_position_error_m = 0.1;
  /// Beacons whose mapped position is off by another sd than engine_position_error_m (beacon
  /// id to sd per axis, m): one beacon moved since the survey, the others where the tape says.
  std::map<std::string, double> engine_position_error_by_beacon_m;
  CalibrationParams calibration;
  /// A config object (docs/config.md) laid over every engine the demo runs on this scenario:
  /// what the simulated device needs the engine to know (e.g. an ENU-referenced quaternion).
  /// Empty: none.
  std::string engine_config_json;
  // pathloss_sweep: distances and readings per distance, per beacon.
  std::vector<double> sweep_distances_m;
  int sweep_readings = 50;
};

/// Loads a scenario: a file path, or a name looked up as scenarios/NAME.json under
/// `scenario_dir`. Throws InputError.
Scenario load_scenario(const std::string& name_or_path, const std::string& scenario_dir);

struct SimulationOutput {
  std::vector<LogEvent> events;  ///< Time-ordered, with truth_pos and truth_step.
  Site engine_site;              ///< What the engine is told.
  double duration_s = 0;
  int true_steps = 0;
  double initial_heading_rad = 0;  ///< Walking direction at the start.
  std::vector<std::string> sweep_csv_rows;  ///< pathloss_sweep: beacon_id,distance_m,rssi_dbm,rssi_filtered_dbm
};

SimulationOutput simulate(const Scenario& scenario, std::uint64_t seed);

}  // namespace indoorfuse::host::sim
