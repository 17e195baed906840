// The registry of importers: one row per format, its name (the `indoorfuse import` argument),
// what it reads, and its reader.
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "formats.hpp"
#include "indoorfuse/host/io/finite_output.hpp"
#include "indoorfuse/host/io/input_error.hpp"
#include "indoorfuse/host/io/output_file.hpp"

namespace indoorfuse::host {
namespace {

struct Importer {
  const char* name;
  const char* reads;
  /// The first line of the format's key file; nullptr: only reading the folder tells.
  bool (*detect)(const std::string& first_line);
  std::vector<ImportedRecording> (*read)(const std::string& path);
};

const Importer kImporters[] = {
    {"navigine-steps", "Navigine pedometer logs", detail::looks_like_navigine_steps, detail::import_navigine_steps},
    {"oxford-steps", "Oxford Step Counter files", detail::looks_like_oxford_steps, detail::import_oxford_steps},
    {"mpu6050-calib", "MPU-6050 calibration logs", detail::looks_like_mpu6050, detail::import_mpu6050},
    {"xio-fusion", "x-io Fusion sensor logs", detail::looks_like_xio, detail::import_xio},
    {"ng-rss-distance", "Ng et al. RSS-distance tables", detail::looks_like_ng, detail::import_ng},
    {"navigine-ble", "Navigine position_estimation logs", nullptr, detail::import_navigine_ble},
    {"ilc2020", "ILC 2.0 path files", detail::looks_like_ilc, detail::import_ilc},
    {"ipin2023", "IPIN 2023 Track 3 logfiles", detail::looks_like_ipin, detail::import_ipin},
    {"kolakowski", "Kolakowski BLE RSS (flat)", detail::looks_like_kolakowski, detail::import_kolakowski},
    {"position-annotated", "Danis et al. position-annotated BLE RSSI", detail::looks_like_position_annotated,
     detail::import_position_annotated},
    {"uji-ble", "UJI BLE RSS database", detail::looks_like_uji_ble, detail::import_uji_ble},
    {"rss-table", "plain RSSI tables with a beacon list", nullptr, detail::import_rss_table},
};

/// The first line of every regular file under `path` (or of `path` itself).
std::vector<std::string> first_lines(const std::string& path) {
  std::vector<std::string> out;
  std::error_code ec;
  auto add = [&](const std::filesystem::path& p) {
    std::ifstream in(p);
    std::string line;
    if (std::getline(in, line)) out.push_back(line);
  };
  if (std::filesystem::is_regular_file(path, ec)) {
    add(path);
    return out;
  }
  for (const auto& e : std::filesystem::recursive_directory_iterator(path, ec)) {
    if (e.is_regular_file(ec)) add(e.path());
  }
  return out;
}

}  // namespace

std::vector<std::string> importer_formats() {
  std::vector<std::string> out;
  for (const Importer& i : kImporters) out.emplace_back(i.name);
  return out;
}

std::vector<std::string> formats_found(const std::string& path) {
  const std::vector<std::string> lines = first_lines(path);
  std::vector<std::string> out;
  for (const Importer& i : kImporters) {
    bool found = false;
    if (i.detect) {
      for (const std::string& l : lines) found = found || i.detect(l);
    } else {
      try {
        found = !i.read(path).empty();
      } catch (const std::exception&) {
        found = false;  // not this format
      }
    }
    if (found) out.emplace_back(i.name);
  }
  return out;
}

std::vector<ImportedRecording> import_dataset(const std::string& format, const std::string& path) {
  for (const Importer& i : kImporters) {
    if (format != i.name) continue;
    std::vector<ImportedRecording> recs = i.read(path);
    for (const ImportedRecording& r : recs) SkippedFiles::used(r.source);
    return recs;
  }
  throw std::invalid_argument("unknown import format '" + format + "'");
}

void write_recording_log(const std::string& path, const ImportedRecording& rec) {
  OutputFile file(path);
  file.stream() << recording_log_text(rec);
  file.commit();
}

std::string recording_log_text(const ImportedRecording& rec) {
  if (!rec.csv.empty()) {
    std::string text;
    for (const std::string& line : rec.csv) text += line + "\n";
    return text;
  }
  std::ostringstream body;
  try {
    write_event_log(body, rec.events);
  } catch (const NonFiniteOutput& e) {
    throw InputError(rec.source, e.line(), e.what());
  }
  std::string text = body.str();
  // Comments go right after the two header lines.
  std::string comments;
  comments += "# source " + rec.source + "\n";
  for (const std::string& c : rec.comments) comments += "# " + c + "\n";
  const auto second = text.find('\n', text.find('\n') + 1);
  text.insert(second + 1, comments);
  return text;
}

}  // namespace indoorfuse::host
