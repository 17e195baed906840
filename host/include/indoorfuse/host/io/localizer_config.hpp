// The engine's configuration as JSON, for the host tools.
//
// One field table (config_fields()) drives parsing, writing, the per-key validation message and
// the generated reference, docs/config.md (every key, its type, its value in best and seed-kf,
// its meaning). A config file names a preset by its "mode" and overrides any key of it:
//   {"mode": "best", "pf": {"particles": 2000}, "steps": {"kappa": 0.48},
//    "calibration": {"accel": "accel.json", "gyro": "gyro.json"}}
// `calibration` names files written by `indoorfuse calibrate accel|gyro|weinberg --json`
// (relative paths from the config file's folder); their values land in imu.* and steps.kappa.
// Unknown keys are refused (a typo would otherwise silently keep a default).
#pragma once

#include <cstdint>
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "indoorfuse/fusion/localizer.hpp"
#include "indoorfuse/host/io/json_reader.hpp"

namespace indoorfuse::host {

/// Particles a host engine may run: the replay sizes its particle storage to the config at
/// run time (20 bytes a particle: 20 MB at the limit). The MCU's capacity is its own
/// compile-time LocalizerWithStorage<N>.
constexpr std::size_t kMaxValidatedParticles = 1000000;

/// One key of the config: where it sits (section "" is the root), its type and meaning as
/// docs/config.md prints them, and how it reads and writes the LocalizerConfig. `set` throws
/// InputError naming `where` on a wrong type.
struct ConfigField {
  std::string section;
  std::string key;
  std::string type;
  std::string doc;
  std::function<nlohmann::json(const fusion::LocalizerConfig&)> get;
  std::function<void(const nlohmann::json&, const std::string& source, const std::string& where,
                     fusion::LocalizerConfig*)>
      set;
};

/// The table, in the order docs/config.md lists it.
const std::vector<ConfigField>& config_fields();

/// Applies the JSON object `j` (from `source`, for messages and relative calibration paths)
/// over `config`. Throws InputError naming the key on unknown keys, wrong types, or a value the
/// engine's validate() refuses.
void apply_config_json(const nlohmann::json& j, const std::string& source,
                       fusion::LocalizerConfig* config);

/// Loads a config file: the preset of its "mode" (or `default_mode`), then its overrides.
fusion::LocalizerConfig load_localizer_config(const std::string& path, fusion::Mode default_mode);

/// The configuration an engine runs with. Every parameter has one owner, the config; a flag
/// overrides only when given:
///   the preset of `mode_flag` if given, else of the file's "mode", else best;
///   the file's values over it (`mode_flag` still names the mode);
///   `particles` and `seed` over pf.particles and pf.seed when given.
/// Throws InputError when the engine refuses the result (validated against
/// `particle_capacity`), std::invalid_argument for an unknown mode name.
fusion::LocalizerConfig effective_config(const std::string& config_path, const std::optional<std::string>& mode_flag,
                                         std::optional<std::size_t> particles, std::optional<std::uint64_t> seed,
                                         std::size_t particle_capacity);

/// The config as JSON in the same shape (every key of the table written; reals as the shortest
/// decimal that reads back to the same value).
nlohmann::json config_to_json(const fusion::LocalizerConfig& config);

/// docs/config.md as the table gives it.
std::string config_reference_markdown();

}  // namespace indoorfuse::host
