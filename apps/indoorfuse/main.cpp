// indoorfuse: command-line front end over the host library and the portable core.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>

#include "commands.hpp"

int main(int argc, char** argv) {
  CLI::App app{
      "indoorfuse: BLE + inertial indoor positioning engine.\n"
      "Run 'indoorfuse <command> --help' for the options of each command."};
  app.require_subcommand(1);
  int exit_code = 0;
  indoorfuse::apps::add_calibrate_command(app, exit_code);
  indoorfuse::apps::add_trilaterate_command(app, exit_code);
  indoorfuse::apps::add_demo_command(app, exit_code);
  indoorfuse::apps::add_steps_command(app, exit_code);
  indoorfuse::apps::add_design_command(app, exit_code);
  indoorfuse::apps::add_bench_command(app, exit_code);
  indoorfuse::apps::add_replay_commands(app, exit_code);
  indoorfuse::apps::add_import_command(app, exit_code);
  indoorfuse::apps::add_config_command(app, exit_code);
  indoorfuse::apps::add_report_command(app, exit_code);
  indoorfuse::apps::add_serve_commands(app, exit_code);
  indoorfuse::apps::add_site_command(app, exit_code);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return indoorfuse::apps::kExitBadInput;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "indoorfuse: %s\n", e.what());
    return indoorfuse::apps::kExitBadInput;
  }
  return exit_code;
}
