// indoorfuse serve / publish: the live multi-tag service over MQTT, and a replayer that turns an
// event log into ESPresense messages.
#include <atomic>
#include <csignal>
#include <cstdio>
#include <string>

#include "commands.hpp"
#include "indoorfuse/host/serve/service.hpp"

namespace indoorfuse::apps {
namespace {

std::atomic<bool> g_stop{false};

void on_signal(int) { g_stop.store(true); }

void install_signal_handlers() {
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGTERM, &sa, nullptr);
  sigaction(SIGINT, &sa, nullptr);
  std::signal(SIGPIPE, SIG_IGN);
}

}  // namespace

void add_serve_commands(CLI::App& app, int& exit_code) {
  auto opt = std::make_shared<host::serve::ServeOptions>();
  CLI::App* s = app.add_subcommand(
      "serve", "Track BLE devices live from ESPresense MQTT messages (an ESPresense-companion config.yaml)");
  s->add_option("--config", opt->config, "ESPresense-companion config.yaml (optional indoorfuse: section)")->required();
  s->add_option("--engine-config", opt->engine_config, "Engine config JSON, over the indoorfuse.engine settings");
  s->add_option("--state", opt->state_file, "SQLite file of the device states (over indoorfuse.state_file)");
  s->add_option("--duration", opt->duration_s, "Stop cleanly after this many seconds (default: run until SIGTERM)");
  s->add_flag("--print-positions", opt->print_positions, "Print each position as it is published");
  s->callback([opt, &exit_code] {
    install_signal_handlers();
    try {
      exit_code = host::serve::run_service(*opt, g_stop);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "indoorfuse serve: %s\n", e.what());
      exit_code = kExitBadInput;
    }
  });

  auto pub = std::make_shared<host::serve::PublishOptions>();
  CLI::App* p = app.add_subcommand("publish", "Publish an event log's adverts as ESPresense device messages");
  p->add_option("--log", pub->log, "Event log (each advert's beacon id is the node that heard it)")->required();
  p->add_option("--config", pub->config, "config.yaml: the broker, the input prefix and the nodes")->required();
  p->add_option("--device", pub->device, "Device id of the messages")->capture_default_str();
  p->add_option("--speed", pub->speed, "1: real time, 10: ten times faster, 0: as fast as possible")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1e6));
  p->add_option("--qos", pub->qos, "MQTT QoS of the messages")->capture_default_str()->check(CLI::Range(0, 2));
  p->callback([pub, &exit_code] {
    install_signal_handlers();
    try {
      const std::size_t n = host::serve::run_publish(*pub, g_stop);
      std::printf("published %zu messages from %s\n", n, pub->log.c_str());
      exit_code = 0;
    } catch (const std::exception& e) {
      std::fprintf(stderr, "indoorfuse publish: %s\n", e.what());
      exit_code = kExitBadInput;
    }
  });
}

}  // namespace indoorfuse::apps
