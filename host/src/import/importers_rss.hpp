// Importers of the RSS-only datasets (private to the host library; reached through
// import_dataset()). Each recording's site holds the fixed radios (receivers in kolakowski and
// position-annotated, beacons in uji-ble); the events are adverts, truth positions and 1 s scan
// ends. Recording comments carry what the protocols need beyond the event log:
//   part <name>            which part of the dataset (calibration, tests, static, track, ...)
//   tag_height_m <z>       height of the mobile radio, when the dataset documents it
//   static_position_m x y z   for a static recording
#pragma once

#include <string>
#include <vector>

#include "indoorfuse/host/import/importers.hpp"

namespace indoorfuse::host::detail {

/// Kolakowski flat: anchors.csv (`id,x,y,z`) and every `*_df.csv` table (`ts` in ns, optional
/// `x`,`y`, `rssi_<anchor id>` columns) under the folder.
std::vector<ImportedRecording> import_kolakowski(const std::string& path);

/// Daniş et al.: the `*.dev` receiver list, every track (`trk`, 16 fields per line, truth in
/// each line) and every static set (`hst`, 4 fields, position in the file name
/// `<receiver>_<x>_<y>_<z>.mbd`; the receivers of one position are merged into one recording).
std::vector<ImportedRecording> import_position_annotated(const std::string& path);

/// UJI BLE database: per zone (`rss/<zone>_rss.csv` with `_crd`, `_ids` beside it and
/// `dep/<zone>.csv`), one recording per phone and campaign; fingerprint k is the burst of
/// adverts at t = k s, its truth at t = k s and a scan end at k + 0.5 s.
std::vector<ImportedRecording> import_uji_ble(const std::string& path);

/// A plain RSSI table (docs/event-log.md, "import rss-table"): every CSV whose header has `t_s`
/// or `point`, in the long form (`beacon_id`, `rssi_dbm`) or the wide form (one column per
/// beacon), optional truth `x_m`, `y_m`; a beacon list (`beacon_id,x_m,y_m[,z_m,...]`) in the
/// folder becomes the site. One recording per table.
std::vector<ImportedRecording> import_rss_table(const std::string& path);

}  // namespace indoorfuse::host::detail
