// libFuzzer: the site reader, and the engine's view of what it accepts.
#include <cstdint>
#include <string>

#include "indoorfuse/host/io/input_error.hpp"
#include "indoorfuse/host/io/site.hpp"
#include "indoorfuse/host/runtime/replay.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace indoorfuse;
  try {
    const host::Site site = host::parse_site_text(std::string(reinterpret_cast<const char*>(data), size), "fuzz.site.json");
    const host::EngineSite engine(site);
    (void)host::site_to_json(site);
  } catch (const host::InputError&) {
  }
  return 0;
}
