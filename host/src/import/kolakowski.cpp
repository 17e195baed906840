// Kolakowski BLE RSS (flat): anchors and RSS frame tables.
#include "rss_common.hpp"

namespace indoorfuse::host::detail {

using namespace rss;  // NOLINT(google-build-using-namespace): the helpers of this file family
namespace fs = std::filesystem;

std::vector<ImportedRecording> import_kolakowski(const std::string& path) {
  const auto side = side_files(path, {is_anchor_table, is_layout_table});
  const std::vector<std::string>& anchor_files = side[0];
  const std::vector<std::string>& layout_files = side[1];
  if (anchor_files.size() != 1) {
    throw InputError(path, 0,
                     anchor_files.empty() ? "no anchor table (header 'id,x,y,z') found"
                                          : "more than one anchor table (header 'id,x,y,z') found");
  }
  Site site;
  const CsvTable at = read_csv(anchor_files[0], {"id", "x", "y", "z"});
  for (const CsvRow& row : at.rows) {
    SiteBeacon b;
    b.id = row.fields[0];
    b.x_m = parse_finite(row.fields[1], at.path, row.line, "x");
    b.y_m = parse_finite(row.fields[2], at.path, row.line, "y");
    b.z_m = parse_finite(row.fields[3], at.path, row.line, "z");
    if (b.id.empty()) throw InputError(at.path, row.line, "empty anchor id");
    if (site.find(b.id) != Site::npos)
      throw InputError(at.path, row.line, "duplicate anchor id " + b.id);
    site.beacons.push_back(b);
  }
  if (site.beacons.empty()) throw InputError(at.path, 0, "no anchors");
  if (layout_files.size() == 1) {
    const CsvTable lt = read_csv(layout_files[0], {"x", "y"});
    SiteBounds bb{1e300, 1e300, -1e300, -1e300};
    for (const CsvRow& row : lt.rows) {
      if (row.fields[0].empty() && row.fields[1].empty()) continue;  // polyline break
      const double x = parse_finite(row.fields[0], lt.path, row.line, "x");
      const double y = parse_finite(row.fields[1], lt.path, row.line, "y");
      bb = {std::min(bb.min_x_m, x), std::min(bb.min_y_m, y), std::max(bb.max_x_m, x),
            std::max(bb.max_y_m, y)};
    }
    if (bb.max_x_m > bb.min_x_m && bb.max_y_m > bb.min_y_m) site.bounds = bb;
  }

  const std::vector<std::string> tables = files_where(path, is_rss_frame_table, "RSS frame tables");
  if (tables.empty())
    throw InputError(path, 0, "no RSS frame tables (header with 'ts' and 'rssi_<id>') found");
  std::vector<ImportedRecording> out;
  std::vector<std::set<long long>> frame_times;  // ns, per table: to find tables repeated in others
  for (const std::string& file : tables) {
    const auto header = split_fields(first_line(file));
    std::vector<std::string> rssi_cols;
    for (const std::string& h : header) {
      if (h.rfind("rssi_", 0) != 0) continue;
      const std::string id = h.substr(5);
      if (site.find(id) == Site::npos)
        throw InputError(file, 1, "column " + h + ": no anchor '" + id + "' in " + at.path);
      rssi_cols.push_back(h);
    }
    const bool has_xy = std::find(header.begin(), header.end(), "x") != header.end() &&
                        std::find(header.begin(), header.end(), "y") != header.end();
    std::vector<std::string> required = {"ts"};
    required.insert(required.end(), rssi_cols.begin(), rssi_cols.end());
    if (has_xy) {
      required.push_back("x");
      required.push_back("y");
    }
    const CsvTable t = read_csv(file, required);
    ImportedRecording r;
    r.name = fs::path(file).stem().string();
    r.source = file;
    r.site = site;
    double t0 = 0, last = -1e300;
    frame_times.emplace_back();
    for (const CsvRow& row : t.rows) {
      const double ts_ns = parse_finite(row.fields[0], file, row.line, "ts");
      frame_times.back().insert(std::llround(ts_ns / 1e3));  // to the microsecond
      const double ts_s = ts_ns * 1e-9;
      if (&row == &t.rows.front()) t0 = ts_s;
      const double tr = ts_s - t0;
      if (tr < last) throw InputError(file, row.line, "ts goes backwards");
      last = tr;
      for (std::size_t k = 0; k < rssi_cols.size(); ++k) {
        const std::string& v = row.fields[1 + k];
        if (v.empty()) continue;  // not received
        r.events.push_back(
            make_advert(tr, rssi_cols[k].substr(5), parse_finite(v, file, row.line, rssi_cols[k])));
      }
      if (has_xy) {
        const std::size_t xi = 1 + rssi_cols.size();
        r.events.push_back(make_event(tr, EventType::kTruthPos,
                                      parse_finite(row.fields[xi], file, row.line, "x"),
                                      parse_finite(row.fields[xi + 1], file, row.line, "y")));
      }
    }
    if (t.rows.empty()) throw InputError(file, 0, "no data rows");
    finish(&r);
    r.comments.push_back("part " + fs::path(file).parent_path().filename().string());
    r.comments.push_back(
        "tag_height_m 1.3");  // the dataset description: tag on a 1 m pole on the robot
    r.comments.push_back("t0_unix_s " + fmt(t0));
    out.push_back(std::move(r));
  }
  // The public tree also has the calibration runs one by one beside their merge: a table whose
  // frames all appear in another table is dropped (of two equal ones, the later path).
  std::vector<bool> drop(out.size(), false);
  for (std::size_t a = 0; a < out.size(); ++a) {
    for (std::size_t b = 0; b < out.size() && !drop[a]; ++b) {
      if (a == b || drop[b] || frame_times[a].size() > frame_times[b].size()) continue;
      const bool inside = std::includes(frame_times[b].begin(), frame_times[b].end(),
                                        frame_times[a].begin(), frame_times[a].end());
      if (inside && (frame_times[a].size() < frame_times[b].size() || a > b)) drop[a] = true;
    }
  }
  std::vector<ImportedRecording> kept;
  for (std::size_t a = 0; a < out.size(); ++a) {
    if (!drop[a]) kept.push_back(std::move(out[a]));
  }
  return kept;
}

// ---------------------------------------------------------------------------------------------
// Daniş et al. position-annotated

bool looks_like_kolakowski(const std::string& first_line) { return is_rss_frame_table(first_line); }

}  // namespace indoorfuse::host::detail
