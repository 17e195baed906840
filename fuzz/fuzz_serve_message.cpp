// libFuzzer: the live service's message handling (topic, newline, payload), with the clock
// advanced by the input, against a fixed config.yaml: every message is accepted or rejected
// with a reason, and the counts add up.
#include <cstdint>
#include <fstream>
#include <string>
#include <vector>

#include "fuzz_support.hpp"
#include "indoorfuse/host/serve/tracker.hpp"

namespace {

indoorfuse::host::serve::Tracker& tracker() {
  static indoorfuse::host::serve::Tracker* t = [] {
    const char yaml[] =
        "mqtt: {host: 127.0.0.1}\ntimeout: 5\naway_timeout: 20\n"
        "floors:\n  - id: g\n    bounds: [[0, 0, 0], [10, 10, 3]]\n    rooms:\n"
        "      - {name: A, points: [[0, 0], [5, 0], [5, 10], [0, 10]]}\n"
        "nodes:\n  - {name: a, point: [0, 0, 1]}\n  - {name: b, point: [10, 0, 1]}\n  - {name: c, point: [5, 10, 1]}\n"
        "indoorfuse: {max_devices: 16, node_calibration: true}\n";
    const std::string path = indoorfuse::fuzz::as_file(reinterpret_cast<const std::uint8_t*>(yaml), sizeof yaml - 1, ".yaml");
    return new indoorfuse::host::serve::Tracker(indoorfuse::host::serve::load_serve_config(path));
  }();
  return *t;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static double now = 0;
  const std::string in(reinterpret_cast<const char*>(data), size);
  const std::size_t nl = in.find('\n');
  std::vector<indoorfuse::host::serve::OutMessage> out;
  auto& t = tracker();
  now += size > 0 ? data[0] / 64.0 : 0.1;
  t.on_message(in.substr(0, nl), nl == std::string::npos ? "" : in.substr(nl + 1), now, &out);
  t.tick(now, &out);
  const auto& m = t.metrics();
  std::uint64_t rejected = 0;
  for (const auto& [reason, n] : m.rejected) rejected += n;
  if (m.messages_in != m.accepted + rejected) __builtin_trap();
  return 0;
}
