// Subcommands of the indoorfuse CLI. Each registers its options on the parent app and returns
// the exit code through the callback it installs: 0 success, 2 bad input or usage.
#pragma once

#include <CLI/CLI.hpp>
#include <charconv>
#include <cstdint>
#include <string>
#include <system_error>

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

/// For unsigned options (seeds): the text must be a whole number in [0, 2^64 - 1] with no sign.
/// CLI11 would take "-1" as 2^64 - 1 and 2^64 as something else: a seed that silently wraps.
inline const CLI::Validator& unsigned_64() {
  static const CLI::Validator v(
      [](std::string& text) -> std::string {
        std::uint64_t value = 0;
        const char* end = text.data() + text.size();
        const auto [ptr, ec] = std::from_chars(text.data(), end, value);
        if (text.empty() || ec != std::errc() || ptr != end) {
          return "expected a whole number from 0 to 18446744073709551615, found '" + text + "'";
        }
        return std::string();
      },
      "UINT64");
  return v;
}

}  // namespace indoorfuse::apps
