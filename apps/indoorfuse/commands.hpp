// Subcommands of the indoorfuse CLI. Each registers its options on the parent app and returns
// the exit code through the callback it installs: 0 success, 2 bad input or usage.
#pragma once

#include <CLI/CLI.hpp>
#include <string>

namespace indoorfuse::apps {

/// Exit code for malformed input files and bad option values.
constexpr int kExitBadInput = 2;

void add_calibrate_command(CLI::App& app, int& exit_code);
void add_trilaterate_command(CLI::App& app, int& exit_code);
void add_demo_command(CLI::App& app, int& exit_code);
void add_steps_command(CLI::App& app, int& exit_code);
void add_design_command(CLI::App& app, int& exit_code);
void add_bench_command(CLI::App& app, int& exit_code);
void add_replay_commands(CLI::App& app, int& exit_code);
void add_import_command(CLI::App& app, int& exit_code);
void add_config_command(CLI::App& app, int& exit_code);
void add_report_command(CLI::App& app, int& exit_code);
void add_serve_commands(CLI::App& app, int& exit_code);
void add_site_command(CLI::App& app, int& exit_code);
/// Scenario folder: the flag, else $INDOORFUSE_SCENARIOS, else the source tree's scenarios/.
std::string scenario_dir(const std::string& flag);

}  // namespace indoorfuse::apps
