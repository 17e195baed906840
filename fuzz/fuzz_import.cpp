// libFuzzer: every importer that reads a single file (the first byte picks the format), the
// input as that file.
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "fuzz_support.hpp"
#include "indoorfuse/host/import/importers.hpp"
#include "indoorfuse/host/io/input_error.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace indoorfuse;
  if (size < 1) return 0;
  static const std::vector<std::string> formats = host::importer_formats();
  const std::string& format = formats[data[0] % formats.size()];
  const std::string path = fuzz::as_file(data + 1, size - 1, ".txt");
  try {
    for (const host::ImportedRecording& r : host::import_dataset(format, path)) (void)host::recording_log_text(r);
  } catch (const host::InputError&) {
  } catch (const std::invalid_argument&) {  // a format that needs a folder, named as such
  }
  return 0;
}
