// Load generator for `indoorfuse serve` (scripts/serve-load.sh drives it): N devices heard by M
// nodes, one message per node and device every 1 / rate seconds, for a bounded time, over a real
// broker. Measures the latency from a device's burst to the position it triggers, as received
// back from the broker. Prints one JSON object.
//
//   indoorfuse_serve_load --port P [--devices 1000] [--nodes 8] [--rate 1] [--duration 60]
#include <mosquitto.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <mutex>
#include <random>
#include <string>
#include <thread>
#include <vector>

namespace {

using Clock = std::chrono::steady_clock;

struct Options {
  std::string host = "127.0.0.1";
  int port = 1883;
  int devices = 1000;
  int nodes = 8;
  double rate_hz = 1;
  double duration_s = 60;
};

struct Shared {
  std::mutex mu;
  std::vector<Clock::time_point> last_burst;  ///< Per device: when its latest burst was sent.
  std::vector<long> burst_index;              ///< Per device: which burst that was.
  long final_burst = -1;
  double period_ms = 1000;
  long quiet_closes = 0;  ///< Positions of the windows fused when the load stopped (not latency).
  std::vector<double> latency_ms;
  std::atomic<long> positions{0};
};

int device_of(const char* topic) {
  // espresense/companion/load-<k>/attributes
  const char* p = std::strstr(topic, "/load-");
  return p ? std::atoi(p + 6) : -1;
}

double percentile(std::vector<double> v, double f) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(f * static_cast<double>(v.size() - 1))];
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string a = argv[i];
    const char* v = argv[i + 1];
    if (a == "--host") o.host = v;
    else if (a == "--port") o.port = std::atoi(v);
    else if (a == "--devices") o.devices = std::atoi(v);
    else if (a == "--nodes") o.nodes = std::atoi(v);
    else if (a == "--rate") o.rate_hz = std::atof(v);
    else if (a == "--duration") o.duration_s = std::atof(v);
    else {
      std::fprintf(stderr, "serve_load: unknown option %s\n", a.c_str());
      return 2;
    }
  }
  if (o.devices < 1 || o.nodes < 3 || !(o.rate_hz > 0) || !(o.duration_s > 0) || o.duration_s > 600) {
    std::fprintf(stderr, "serve_load: need --devices >= 1, --nodes >= 3, --rate > 0, 0 < --duration <= 600\n");
    return 2;
  }
  mosquitto_lib_init();
  Shared sh;
  sh.last_burst.assign(static_cast<std::size_t>(o.devices), Clock::time_point{});
  sh.burst_index.assign(static_cast<std::size_t>(o.devices), -1);
  sh.period_ms = 1000 / o.rate_hz;
  sh.final_burst = static_cast<long>(std::floor(o.duration_s * o.rate_hz)) - 1;
  // The subscriber: positions coming back.
  mosquitto* sub = mosquitto_new("serve-load-sub", true, &sh);
  mosquitto_int_option(sub, MOSQ_OPT_TCP_NODELAY, 1);
  mosquitto_message_callback_set(sub, [](mosquitto*, void* u, const mosquitto_message* m) {
    auto* s = static_cast<Shared*>(u);
    const int k = device_of(m->topic);
    if (k < 0 || static_cast<std::size_t>(k) >= s->last_burst.size()) return;
    const auto now = Clock::now();
    std::lock_guard<std::mutex> lock(s->mu);
    const auto i = static_cast<std::size_t>(k);
    if (s->last_burst[i] == Clock::time_point{}) return;
    const double ms = std::chrono::duration<double, std::milli>(now - s->last_burst[i]).count();
    ++s->positions;
    // After a device's final burst, its last window is fused when it has been quiet for two
    // windows: that position is not a latency.
    if (s->burst_index[i] == s->final_burst && ms > 1.5 * s->period_ms) {
      ++s->quiet_closes;
      return;
    }
    s->latency_ms.push_back(ms);
  });
  if (mosquitto_connect(sub, o.host.c_str(), o.port, 30) != MOSQ_ERR_SUCCESS) {
    std::fprintf(stderr, "serve_load: cannot reach the broker\n");
    return 1;
  }
  mosquitto_subscribe(sub, nullptr, "espresense/companion/+/attributes", 0);
  mosquitto_loop_start(sub);
  mosquitto* pub = mosquitto_new("serve-load-pub", true, nullptr);
  mosquitto_max_inflight_messages_set(pub, 0);
  mosquitto_int_option(pub, MOSQ_OPT_TCP_NODELAY, 1);
  if (mosquitto_connect(pub, o.host.c_str(), o.port, 30) != MOSQ_ERR_SUCCESS) return 1;
  mosquitto_loop_start(pub);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));

  // Nodes on a circle of 10 m; devices at fixed random points inside; log-distance RSSI with
  // 4 dB noise (-59 dBm at 1 m, exponent 2).
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-7, 7);
  std::normal_distribution<double> noise(0, 4);
  std::vector<std::pair<double, double>> node_xy, dev_xy;
  for (int n = 0; n < o.nodes; ++n) {
    const double a = 2 * M_PI * n / o.nodes;
    node_xy.emplace_back(10 * std::cos(a), 10 * std::sin(a));
  }
  for (int d = 0; d < o.devices; ++d) dev_xy.emplace_back(u(rng), u(rng));
  const double period_s = 1 / o.rate_hz;
  const auto t0 = Clock::now();
  long sent = 0, failed = 0;
  const long bursts = static_cast<long>(std::floor(o.duration_s / period_s));
  for (long b = 0; b < bursts; ++b) {
    for (int d = 0; d < o.devices; ++d) {
      // Device d's burst at its phase within the period.
      const auto due = t0 + std::chrono::duration_cast<Clock::duration>(
                                std::chrono::duration<double>((static_cast<double>(b) + static_cast<double>(d) / o.devices) * period_s));
      std::this_thread::sleep_until(due);
      {
        std::lock_guard<std::mutex> lock(sh.mu);
        sh.last_burst[static_cast<std::size_t>(d)] = Clock::now();
        sh.burst_index[static_cast<std::size_t>(d)] = b;
      }
      for (int n = 0; n < o.nodes; ++n) {
        const double dist = std::max(0.3, std::hypot(dev_xy[d].first - node_xy[n].first, dev_xy[d].second - node_xy[n].second));
        const double rssi = -59 - 20 * std::log10(dist) + noise(rng);
        char topic[96], payload[96];
        std::snprintf(topic, sizeof topic, "espresense/devices/load-%d/n%d", d, n);
        std::snprintf(payload, sizeof payload, "{\"id\":\"load-%d\",\"rssi\":%.1f}", d, rssi);
        if (mosquitto_publish(pub, nullptr, topic, static_cast<int>(std::strlen(payload)), payload, 0, false) == MOSQ_ERR_SUCCESS) {
          ++sent;
        } else {
          ++failed;
        }
      }
    }
  }
  std::this_thread::sleep_for(std::chrono::seconds(3));  // the last windows close when quiet
  const double wall_s = std::chrono::duration<double>(Clock::now() - t0).count();
  mosquitto_disconnect(pub);
  mosquitto_loop_stop(pub, false);
  mosquitto_disconnect(sub);
  mosquitto_loop_stop(sub, false);
  std::vector<double> lat;
  {
    std::lock_guard<std::mutex> lock(sh.mu);
    lat = sh.latency_ms;
  }
  std::printf("{\"devices\": %d, \"nodes\": %d, \"rate_hz\": %g, \"duration_s\": %g, \"messages_sent\": %ld, "
              "\"publish_failures\": %ld, \"positions_received\": %ld, \"positions_after_the_load\": %ld, \"latency_ms\": {\"p50\": %.2f, \"p99\": %.2f, "
              "\"max\": %.2f}, \"wall_s\": %.1f}\n",
              o.devices, o.nodes, o.rate_hz, o.duration_s, sent, failed, static_cast<long>(sh.positions.load()), sh.quiet_closes,
              percentile(lat, 0.5), percentile(lat, 0.99), lat.empty() ? 0 : *std::max_element(lat.begin(), lat.end()), wall_s);
  mosquitto_destroy(pub);
  mosquitto_destroy(sub);
  mosquitto_lib_cleanup();
  return 0;
}
