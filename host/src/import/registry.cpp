// The registry of importers: one row per format, its name (the `indoorfuse import` argument),
// what it reads, and its reader.
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "formats.hpp"
#include "indoorfuse/host/io/input_error.hpp"

namespace indoorfuse::host {
namespace {

struct Importer {
  const char* name;
  const char* reads;
  std::vector<ImportedRecording> (*read)(const std::string& path);
};

const Importer kImporters[] = {
    {"navigine-steps", "Navigine pedometer logs", detail::import_navigine_steps},
    {"oxford-steps", "Oxford Step Counter files", detail::import_oxford_steps},
    {"mpu6050-calib", "MPU-6050 calibration logs", detail::import_mpu6050},
    {"xio-fusion", "x-io Fusion sensor logs", detail::import_xio},
    {"ng-rss-distance", "Ng et al. RSS-distance tables", detail::import_ng},
    {"navigine-ble", "Navigine position_estimation logs", detail::import_navigine_ble},
    {"ilc2020", "ILC 2.0 path files", detail::import_ilc},
    {"ipin2023", "IPIN 2023 Track 3 logfiles", detail::import_ipin},
    {"kolakowski", "Kolakowski BLE RSS (flat)", detail::import_kolakowski},
    {"position-annotated", "Danis et al. position-annotated BLE RSSI", detail::import_position_annotated},
    {"uji-ble", "UJI BLE RSS database", detail::import_uji_ble},
    {"rss-table", "plain RSSI tables with a beacon list", detail::import_rss_table},
};

}  // namespace

std::vector<std::string> importer_formats() {
  std::vector<std::string> out;
  for (const Importer& i : kImporters) out.emplace_back(i.name);
  return out;
}

std::vector<ImportedRecording> import_dataset(const std::string& format, const std::string& path) {
  for (const Importer& i : kImporters) {
    if (format == i.name) return i.read(path);
  }
  throw std::invalid_argument("unknown import format '" + format + "'");
}

void write_recording_log(const std::string& path, const ImportedRecording& rec) {
  std::ostringstream body;
  write_event_log(body, rec.events);
  std::string text = body.str();
  // Comments go right after the two header lines.
  std::string comments;
  comments += "# source " + rec.source + "\n";
  for (const std::string& c : rec.comments) comments += "# " + c + "\n";
  const auto second = text.find('\n', text.find('\n') + 1);
  text.insert(second + 1, comments);
  std::ofstream out(path);
  if (!out) throw InputError(path, 0, "cannot write file");
  out << text;
}

}  // namespace indoorfuse::host
