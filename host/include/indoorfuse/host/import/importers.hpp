// Importers: public dataset formats -> the event log (docs/event-log.md) and a site file.
//
// Each importer takes a file or a directory. Given a directory it finds the recordings by
// layout and format (never by a fixed file name) and returns one recording per source file.
// Malformed input: InputError with file:line.
#pragma once

#include <optional>
#include <set>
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

/// Throws std::invalid_argument for an unknown format, InputError for bad input. A file under
/// the folder that cannot be read at all (a broken link, a device, a read error) is an
/// InputError too: a recording is never dropped because it could not be opened.
std::vector<ImportedRecording> import_dataset(const std::string& format, const std::string& path);

/// A file an import looked at and did not take as a recording, and why (its first line is not
/// the format's: a README, a side table such as a beacon list, another format).
struct SkippedFile {
  std::string path;
  std::string reason;
};

/// While one of these lives, every import on its thread lists the files it passed over in it,
/// so that a folder import (and `bench accuracy`, through its protocols' imports) can say
/// what it left out instead of dropping it silently. Scopes nest; the innermost collects.
class SkippedFiles {
 public:
  SkippedFiles();
  ~SkippedFiles();
  SkippedFiles(const SkippedFiles&) = delete;
  SkippedFiles& operator=(const SkippedFiles&) = delete;
  /// The files passed over and not used otherwise (a beacon list read beside the recordings
  /// is not skipped), in the order they were met, each once.
  std::vector<SkippedFile> files() const;
  /// Adds to the innermost live scope on this thread (none: nothing happens).
  static void note(const std::string& path, const std::string& reason);
  /// `path` was read after all (a side table, a recording found by another scan).
  static void used(const std::string& path);

 private:
  std::vector<SkippedFile> files_;
  std::set<std::string> used_;
  SkippedFiles* outer_;
};

/// Writes a recording's event log (with its comment lines after the header), whole or not at all.
void write_recording_log(const std::string& path, const ImportedRecording& rec);
/// The same log as text (a CSV-table recording: its CSV lines).
std::string recording_log_text(const ImportedRecording& rec);

}  // namespace indoorfuse::host
