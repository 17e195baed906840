// Seeded, deterministic simulator of a walker carrying a BLE receiver with an IMU among fixed
// beacons; its output is an event log with ground truth, and the site file the engine is given.
// Every parameter, its default and why it was chosen are in docs/simulation.md.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "indoorfuse/host/io/event_log.hpp"
#include "indoorfuse/host/io/site.hpp"

namespace indoorfuse::host::sim {

struct RadioParams {
  double shadowing_sigma_db = 2.5;      ///< Position-correlated shadowing, per beacon.
  double shadowing_corr_m = 1.5;        ///< Its correlation length.
  double channel_sigma_db = 1.5;        ///< Frequency-selective offset per advertising channel.
  double channel_corr_m = 0.3;
  double fading_sigma_db = 2.0;         ///< Per-packet fast fading.
  double body_loss_db = 2.0;            ///< Loss when the walker's body is between (facing away).
  double sensitivity_dbm = -100.0;      ///< Packets below are lost.
  double miss_probability = 0.1;        ///< Packets lost for other reasons (collisions, CRC).
  double adv_interval_s = 0.1;          ///< Advertising interval ...
  double adv_delay_max_s = 0.01;        ///< ... plus the BLE random delay of 0-10 ms.
  double scan_interval_s = 0.04;        ///< Seed: 40 ms.
  double scan_window_s = 0.02;          ///< Seed: 20 ms.
  double scan_duration_s = 1.0;         ///< Seed: 1 s windows.
  double height_difference_m = 0.5;     ///< Beacon above the receiver (slant range).
  /// A scanner with duplicate filtering (NimBLE's default, as the ESP32 receiver scans): each
  /// beacon reported at most once per scan (scan_duration_s), its first packet heard.
  bool duplicate_filter = false;
};

struct WalkerParams {
  double cadence_spm = 110.0;     ///< Steps per minute (seed: 110 BPM metronome).
  double step_length_m = 0.7;     ///< Seed: tape marks every 0.7 m.
  double step_length_sd_m = 0.04; ///< Per-step variation.
  double kappa_true = 0.60;       ///< Weinberg kappa of this walker (the engine assumes 0.5309).
  double sway_mps2 = 0.4;         ///< Lateral sway amplitude at half the cadence.
  double turn_blend_m = 0.4;      ///< Heading turns over this path length at a corner.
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
};

struct Waypoint {
  double x_m = 0, y_m = 0;
  double pause_s = 0;  ///< Stand still here before walking on.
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
