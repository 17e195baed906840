// Importers: public dataset formats -> the event log (docs/event-log.md) and a site file.
//
// Each importer takes a file or a directory. Given a directory it finds the recordings by
// layout and format (never by a fixed file name) and returns one recording per source file.
// Malformed input: InputError with file:line.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "indoorfuse/host/io/event_log.hpp"
#include "indoorfuse/host/io/imu_logs.hpp"
#include "indoorfuse/host/io/site.hpp"

namespace indoorfuse::host {

struct ImportedRecording {
  std::string name;            ///< Source file name without extension.
  std::string source;          ///< Source path.
  std::vector<LogEvent> events;
  std::vector<std::string> comments;  ///< Extra "# key value" lines (e.g. true_steps 385).
  Site site;                   ///< Empty when the format has no beacons.
  std::vector<std::string> csv;  ///< Table formats (ng-rss-distance): CSV lines, header first.
  /// IMU-only formats (navigine-steps, oxford-steps, mpu6050-calib): the log as read, so that
  /// nothing reads the file a second time.
  std::optional<ImuLog> imu;
};

/// The formats this build imports.
std::vector<std::string> importer_formats();

/// The formats whose files `path` holds, by each format's detector (the first line of its key
/// file; formats without one are tried), in registry order. Reads nothing but first lines for
/// the formats with a detector.
std::vector<std::string> formats_found(const std::string& path);

/// Throws std::invalid_argument for an unknown format, InputError for bad input.
std::vector<ImportedRecording> import_dataset(const std::string& format, const std::string& path);

/// Writes a recording's event log (with its comment lines after the header), whole or not at all.
void write_recording_log(const std::string& path, const ImportedRecording& rec);
/// The same log as text (a CSV-table recording: its CSV lines).
std::string recording_log_text(const ImportedRecording& rec);

}  // namespace indoorfuse::host
