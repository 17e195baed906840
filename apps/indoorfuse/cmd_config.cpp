// indoorfuse config: the effective engine configuration, as the engine would get it.
#include <cstdio>
#include <iostream>
#include <optional>
#include <string>

#include "commands.hpp"
#include "indoorfuse/host/io/finite_output.hpp"
#include "indoorfuse/host/io/localizer_config.hpp"
#include "indoorfuse/host/runtime/replay.hpp"

namespace indoorfuse::apps {
namespace {

struct ConfigOptions {
  bool print = false;
  bool reference = false;
  std::optional<std::string> mode;
  std::string config;
};

int run_config(const ConfigOptions& opt) {
  try {
    if (opt.reference) {
      std::cout << host::config_reference_markdown();
      return 0;
    }
    if (!opt.print) throw std::invalid_argument("say what to do: --print or --reference");
    const fusion::LocalizerConfig c =
        host::effective_config(opt.config, opt.mode, std::nullopt, std::nullopt, host::kMaxReplayParticles);
    std::cout << host::json_text(host::config_to_json(c)) << "\n";
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "indoorfuse config: %s\n", e.what());
    return kExitBadInput;
  }
}

}  // namespace

void add_config_command(CLI::App& app, int& exit_code) {
  auto opt = std::make_shared<ConfigOptions>();
  CLI::App* c = app.add_subcommand(
      "config", "Print the effective engine configuration as JSON (the preset, a config file over it)");
  c->add_flag("--print", opt->print, "Print the configuration as JSON (every key; `run --config` reads it back)");
  c->add_flag("--reference", opt->reference, "Print the reference of every key as Markdown (docs/config.md)");
  c->add_option("--mode", opt->mode, "Preset: lsq, pdr, kf, pf, seed-kf, seed-pf or best (default: the file's mode, else best)")
      ->check(CLI::IsMember({"lsq", "pdr", "kf", "pf", "seed-kf", "seed-pf", "best"}));
  c->add_option("--config", opt->config, "Engine config JSON applied over the preset");
  c->callback([opt, &exit_code] { exit_code = run_config(*opt); });
}

}  // namespace indoorfuse::apps
