// libFuzzer: the event-log reader, and replaying what it accepts through the engine (best).
#include <cstdint>
#include <stdexcept>

#include "fuzz_support.hpp"
#include "indoorfuse/host/io/event_log.hpp"
#include "indoorfuse/host/io/input_error.hpp"
#include "indoorfuse/host/runtime/replay.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace indoorfuse;
  const std::string path = fuzz::as_file(data, size, ".log");
  host::EventLog log;
  try {
    log = host::read_event_log(path);
  } catch (const host::InputError&) {
    return 0;
  }
  host::Site site;
  for (const char* id : {"b1", "b2", "b3"}) site.beacons.push_back({id, 0, 0, std::nullopt, -59.0, 2.0, 4.0});
  site.beacons[1].x_m = 4;
  site.beacons[2].y_m = 4;
  fusion::LocalizerConfig cfg = fusion::LocalizerConfig::preset(fusion::Mode::kBest);
  cfg.pf.filter.particles = 200;  // the engine's paths, not its cost
  try {
    (void)host::replay(log, site, cfg, host::ReplayOptions{});
  } catch (const host::InputError&) {  // an advert of a beacon the site lacks, a refused config
  }
  return 0;
}
