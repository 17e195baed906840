// The engine's configuration as JSON, driven by one field table (config_fields.cpp): each row
// names a key, its type, its meaning and how it reads and writes the LocalizerConfig. Parsing,
// writing, the per-key validation message and docs/config.md all come from that table.
#include "indoorfuse/host/io/localizer_config.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "config_json.hpp"
#include "indoorfuse/host/io/input_error.hpp"

namespace indoorfuse::host {
namespace {

using namespace config_json;  // NOLINT(google-build-using-namespace): this file's vocabulary
using fusion::LocalizerConfig;

std::string where_of(const ConfigField& f) {
  return f.section.empty() ? f.key : f.section + "." + f.key;
}

/// The `calibration` section: files written by `indoorfuse calibrate ... --json`, by path
/// (relative to the config file), whose values land in imu.*, steps.kappa and (from two
/// calibration walks or more) pf.step_scale_init_sigma.
void apply_calibration_files(const json& cal, const std::string& source, LocalizerConfig* c) {
  if (!cal.is_object()) fail(source, "calibration", "must be a JSON object");
  for (auto it = cal.begin(); it != cal.end(); ++it) {
    const std::string where = "calibration." + it.key();
    if (it.key() != "accel" && it.key() != "gyro" && it.key() != "weinberg") {
      fail(source, where, "unknown key (accel, gyro or weinberg)");
    }
    if (!it.value().is_string()) fail(source, where, "must be a file path");
    std::filesystem::path p = it.value().get<std::string>();
    if (p.is_relative()) p = std::filesystem::path(source).parent_path() / p;
    const std::string path = p.string();
    const json j = read_json_file(path);
    const auto need = [&](const char* key, const char* command) -> const json& {
      if (!j.is_object() || !j.contains(key)) {
        throw InputError(path, 0, std::string("not the output of `indoorfuse calibrate ") + command +
                                      " --json` (it has no " + key + "), named by config " + where);
      }
      return j[key];
    };
    if (it.key() == "accel") {
      c->inertial.accel_calibration.bias_mps2 = vec3_of(need("bias_mps2", "accel"), path, "bias_mps2");
      matrix3_of(need("matrix", "accel"), path, "matrix", c->inertial.accel_calibration.matrix);
    } else if (it.key() == "gyro") {
      c->inertial.gyro_bias_rps = vec3_of(need("bias_rps", "gyro"), path, "bias_rps");
    } else {
      c->inertial.steps.detector.weinberg_kappa = static_cast<Real>(number(need("kappa", "weinberg"), path, "kappa"));
      // From two walks or more: how uncertain a new walk's scale is (decision 0018).
      if (j.contains("step_scale_init_sigma")) {
        c->pf.filter.step_scale_init_sigma =
            static_cast<Real>(number(j["step_scale_init_sigma"], path, "step_scale_init_sigma"));
      }
    }
  }
}

}  // namespace


void apply_config_json(const json& j, const std::string& source, LocalizerConfig* c) {
  if (!j.is_object()) fail(source, "", "must be a JSON object");
  std::map<std::string, std::map<std::string, const ConfigField*>> by_section;
  for (const ConfigField& f : config_fields()) by_section[f.section][f.key] = &f;
  // Every key of the file, in the order the JSON object holds them (sorted by name), through its row; unknown keys are refused (a
  // typo would otherwise keep a default without a word).
  std::vector<std::pair<const ConfigField*, const json*>> given;
  for (auto it = j.begin(); it != j.end(); ++it) {
    if (it.key() == "calibration") continue;
    const auto root = by_section[""].find(it.key());
    if (root != by_section[""].end()) {
      given.emplace_back(root->second, &it.value());
      continue;
    }
    const auto section = by_section.find(it.key());
    if (section == by_section.end() || it.key().empty()) fail(source, it.key(), "unknown key");
    if (!it.value().is_object()) fail(source, it.key(), "must be a JSON object");
    for (auto k = it.value().begin(); k != it.value().end(); ++k) {
      const auto row = section->second.find(k.key());
      if (row == section->second.end()) fail(source, it.key() + "." + k.key(), "unknown key");
      given.emplace_back(row->second, &k.value());
    }
  }
  // The engine's own validation names the key: apply one at a time and report the first key
  // after which a valid configuration no longer is.
  bool valid = c->validate(kMaxValidatedParticles) == Status::kOk;
  for (const auto& [row, value] : given) {
    row->set(*value, source, where_of(*row), c);
    const bool now_valid = c->validate(kMaxValidatedParticles) == Status::kOk;
    if (valid && !now_valid) {
      fail(source, where_of(*row), value->dump() + " is out of the engine's range, with the keys before it (docs/config.md)");
    }
    valid = now_valid;
  }
  if (j.contains("calibration")) apply_calibration_files(j["calibration"], source, c);
  if (valid && c->validate(kMaxValidatedParticles) != Status::kOk) {
    fail(source, "calibration", "the calibration files give values the engine refuses");
  }
}

namespace {

/// The preset a config file starts from: the one its "mode" names, else `fallback`.
LocalizerConfig preset_of(const json& j, const std::string& path, fusion::Mode fallback) {
  fusion::Mode mode = fallback;
  if (j.is_object() && j.contains("mode") && j["mode"].is_string()) {
    if (fusion::parse_mode(j["mode"].get<std::string>().c_str(), &mode) != Status::kOk) {
      throw InputError(path, 0, "config mode: unknown mode '" + j["mode"].get<std::string>() + "'");
    }
  }
  return LocalizerConfig::preset(mode);
}

}  // namespace

LocalizerConfig load_localizer_config(const std::string& path, fusion::Mode default_mode) {
  const json j = read_json_file(path);
  LocalizerConfig c = preset_of(j, path, default_mode);
  apply_config_json(j, path, &c);
  return c;
}

LocalizerConfig effective_config(const std::string& config_path, const std::optional<std::string>& mode_flag,
                                 std::optional<std::size_t> particles, std::optional<std::uint64_t> seed,
                                 std::size_t particle_capacity) {
  fusion::Mode mode = fusion::Mode::kBest;
  if (mode_flag && fusion::parse_mode(mode_flag->c_str(), &mode) != Status::kOk) {
    throw std::invalid_argument("unknown --mode '" + *mode_flag + "'");
  }
  LocalizerConfig c = LocalizerConfig::preset(mode);
  if (!config_path.empty()) {
    const json j = read_json_file(config_path);
    // The flag names the preset when given (the file's values still apply over it), else the
    // file's mode does.
    if (!mode_flag) c = preset_of(j, config_path, mode);
    apply_config_json(j, config_path, &c);
    if (mode_flag) c.mode = mode;
  }
  if (particles) c.pf.filter.particles = *particles;
  if (seed) c.pf.filter.seed = *seed;
  if (c.validate(particle_capacity) != Status::kOk) {
    throw InputError(config_path.empty() ? std::string("--particles") : config_path, 0,
                     "the engine refuses this configuration: pf.particles must be 1.." +
                         std::to_string(particle_capacity));
  }
  return c;
}

json config_to_json(const LocalizerConfig& c) {
  json j = json::object();
  for (const ConfigField& f : config_fields()) {
    if (f.section.empty()) {
      j[f.key] = f.get(c);
    } else {
      j[f.section][f.key] = f.get(c);
    }
  }
  return j;
}

std::string config_reference_markdown() {
  const LocalizerConfig best = LocalizerConfig::preset(fusion::Mode::kBest);
  const LocalizerConfig seed = LocalizerConfig::preset(fusion::Mode::kSeedKf);
  std::ostringstream out;
  out << "# Engine configuration reference\n\n"
      << "Generated by `indoorfuse config --reference` from the field table in\n"
      << "`host/src/io/config_fields.cpp`; `ctest -R ConfigReference` fails when this file is not what\n"
      << "the table gives. A config file is a JSON object: the root keys, and one object per section\n"
      << "(`{\"mode\": \"best\", \"pf\": {\"particles\": 2000}}`). It starts from the preset its `mode`\n"
      << "names (or `run --mode`), and only the keys it gives change; unknown keys are refused.\n"
      << "`indoorfuse config --print [--mode NAME] [--config FILE]` prints every key as the engine would\n"
      << "get it, and `run --json` prints the configuration as run under `config`. The presets are in\n"
      << "the repository as files too (`presets/NAME.json`, every key written): copy one to start a\n"
      << "configuration of your own.\n\n"
      << "Flags override a file only when given: `run --mode` (the preset), `--particles`\n"
      << "(pf.particles), `--seed` (pf.seed). Replay sets `start_m`, `initial_heading_rad` and\n"
      << "`steps.rate_hz` from the log (truth start, measured accelerometer rate).\n\n"
      << "A value the engine refuses (its ranges are in `core/include/indoorfuse/*/`) is reported with\n"
      << "its key: keys apply in the file's order (sections and keys sorted by name), and the first\n"
      << "key after which the configuration no longer validates is named.\n\n"
      << "Where each section lives in `fusion::LocalizerConfig` (core/include/indoorfuse/fusion/):\n\n"
      << "| JSON section | member | owner |\n|---|---|---|\n"
      << "| root | `mode`, `start_m`, `start_var_m2`; `inertial.frame` (heading, gravity) | the engine |\n"
      << "| `imu`, `orientation`, `steps` | `inertial` | inertial front end (inertial_front_end.hpp) |\n"
      << "| `rssi`, `heights` | `radio` | radio front end (radio_front_end.hpp) |\n"
      << "| `trilateration` | `trilateration` | the fixes of lsq, kf and loose pf |\n"
      << "| `pdr` | `pdr` | pdr back end (back_ends.hpp) |\n"
      << "| `kf` | `kf` (`q_m2`, `r_m2`, `p0_m2`, `gate`: `kf.filter`) | kf back end |\n"
      << "| `pf` | `pf` (the particle filter's own keys: `pf.filter`) | pf back end |\n"
      << "| `radio` | `pf.monitor` | the pf back end's radio monitor (radio_monitor.hpp) |\n\n"
      << "## calibration\n\n"
      << "Files written by `indoorfuse calibrate ... --json > FILE`, by path (relative to the config\n"
      << "file's folder); they are read after the other keys and set them:\n\n"
      << "| key | file from | sets |\n|---|---|---|\n"
      << "| `accel` | `calibrate accel --json` | `imu.accel_bias_mps2`, `imu.accel_matrix` |\n"
      << "| `gyro` | `calibrate gyro --json` | `imu.gyro_bias_rps` |\n"
      << "| `weinberg` | `calibrate weinberg --json` | `steps.kappa`; with two walks or more also "
         "`pf.step_scale_init_sigma` (decision 0018) |\n\n"
      << "Path-loss fits (`calibrate pathloss --json`) belong to each beacon: the site file takes them "
         "by path (`\"calibration\": \"b1.json\"`, docs/site-format.md).\n";
  std::string section = "\x01";
  for (const ConfigField& f : config_fields()) {
    if (f.section != section) {
      section = f.section;
      out << "\n## " << (section.empty() ? "root" : section) << "\n\n"
          << "| key | type | best | seed-kf | meaning |\n|---|---|---|---|---|\n";
    }
    out << "| `" << f.key << "` | " << f.type << " | `" << f.get(best).dump() << "` | `" << f.get(seed).dump()
        << "` | " << f.doc << " |\n";
  }
  return out.str();
}

}  // namespace indoorfuse::host
