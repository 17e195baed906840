// The engine's composed configuration as JSON, for the host tools.
//
// A config file names a mode and overrides any of its preset's fields, by component:
//   {"mode": "best", "start_m": [0, 0], "initial_heading_rad": 0,
//    "rssi": {"eta": 0.2, "stale_after_s": 5},
//    "trilateration": {"max_condition_number": 1000, "check_intersections": true,
//                      "omega_m": [6, 5], "reference": "mean", "gauss_newton": false},
//    "steps": {"order": 4, "cutoff_hz": 3, "rate_hz": 125, "prewarp": true,
//              "min_swing_mps2": 1, "min_step_interval_s": 0.3, "kappa": 0.5309,
//              "magnitude_min_swing_mps2": 2},
//    "kf": {"q_m2": 0.01, "r_m2": 200, "p0_m2": 0.01, "gate": null, "fix_covariance_scale": 1},
//    "pf": {"particles": 5000, "seed": 1, "init_radius_m": 1, "step_length_sigma_m": 0.1,
//           "heading_sigma_rad": 0.1, "position_sigma_m": 0, "heading_bias": false,
//           "step_scale": false, "resample": "ess", "ess_threshold": 0.5,
//           "fix_sigma_m": 20, "tight": false, "site_bounds": false}}
// Unknown keys are refused (a typo would otherwise silently keep a default).
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "indoorfuse/fusion/localizer.hpp"

namespace indoorfuse::host {

/// Applies the JSON object `j` (from `source`, for messages) over `config`. Throws InputError
/// naming the key on unknown keys or wrong types.
void apply_config_json(const nlohmann::json& j, const std::string& source,
                       fusion::LocalizerConfig* config);

/// Loads a config file: the preset of its "mode" (or `default_mode`), then its overrides.
fusion::LocalizerConfig load_localizer_config(const std::string& path, fusion::Mode default_mode);

/// The config as JSON in the same shape (every field written).
nlohmann::json config_to_json(const fusion::LocalizerConfig& config);

}  // namespace indoorfuse::host
