// libFuzzer: engine configs (the JSON schema of docs/config.md) over a preset, then the engine's
// own validation.
#include <cstdint>
#include <string>

#include "indoorfuse/host/io/input_error.hpp"
#include "indoorfuse/host/io/json_reader.hpp"
#include "indoorfuse/host/io/localizer_config.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace indoorfuse;
  try {
    const nlohmann::json j = host::parse_json_text(std::string(reinterpret_cast<const char*>(data), size), "fuzz.json");
    fusion::LocalizerConfig cfg = fusion::LocalizerConfig::preset(fusion::Mode::kBest);
    host::apply_config_json(j, "fuzz.json", &cfg);
    (void)host::config_to_json(cfg);
  } catch (const host::InputError&) {
  }
  return 0;
}
