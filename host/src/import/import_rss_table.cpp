// `indoorfuse import rss-table`: a user's own RSSI recordings as a plain CSV table.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <set>

#include "formats.hpp"
#include "indoorfuse/host/io/csv.hpp"
#include "indoorfuse/host/io/input_error.hpp"

namespace indoorfuse::host::detail {
namespace {

namespace fs = std::filesystem;

const std::set<std::string> kKeyColumns = {"t_s", "point", "x_m", "y_m", "floor"};

std::string first_line(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) {
    const auto f = line.find_first_not_of(" \t\r");
    if (f != std::string::npos && line[f] != '#') return line;
  }
  return {};
}

std::vector<std::string> header_of(const std::string& path) { return split_fields(first_line(path)); }

bool has(const std::vector<std::string>& h, const std::string& c) { return std::find(h.begin(), h.end(), c) != h.end(); }

bool is_beacon_list(const std::vector<std::string>& h) {
  return has(h, "beacon_id") && has(h, "x_m") && has(h, "y_m") && !has(h, "rssi_dbm") && !has(h, "t_s") &&
         !has(h, "point");
}

bool is_table(const std::vector<std::string>& h) { return has(h, "t_s") || has(h, "point"); }

/// `# not_heard V` in the file's comment lines, if any.
std::optional<double> declared_not_heard(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  std::size_t n = 0;
  while (std::getline(in, line)) {
    ++n;
    const auto f = line.find_first_not_of(" \t\r");
    if (f == std::string::npos) continue;
    if (line[f] != '#') break;
    const std::string body = line.substr(f + 1);
    const auto key = body.find("not_heard");
    if (key == std::string::npos) continue;
    std::string value = body.substr(key + 9);
    value.erase(0, value.find_first_not_of(" \t:="));
    return parse_finite(value.substr(0, value.find_first_of(" \t\r")), path, n, "not_heard");
  }
  return std::nullopt;
}

Site read_beacon_list(const std::string& path) {
  const CsvTable t = read_csv(path, {"beacon_id", "x_m", "y_m"},
                              {"z_m", "rssi_at_1m_dbm", "path_loss_exponent", "shadowing_sigma_db"});
  Site site;
  site.path = path;
  for (const CsvRow& row : t.rows) {
    SiteBeacon b;
    b.id = row.fields[0];
    if (b.id.empty()) throw InputError(path, row.line, "empty beacon_id");
    if (site.find(b.id) != Site::npos) throw InputError(path, row.line, "duplicate beacon id '" + b.id + "'");
    b.x_m = parse_finite(row.fields[1], path, row.line, "x_m");
    b.y_m = parse_finite(row.fields[2], path, row.line, "y_m");
    auto opt = [&](std::size_t i, const char* name) -> std::optional<double> {
      if (!t.present[i] || row.fields[i].empty()) return std::nullopt;
      return parse_finite(row.fields[i], path, row.line, name);
    };
    b.z_m = opt(3, "z_m");
    b.rssi_at_1m_dbm = opt(4, "rssi_at_1m_dbm");
    b.path_loss_exponent = opt(5, "path_loss_exponent");
    b.shadowing_sigma_db = opt(6, "shadowing_sigma_db");
    if (b.path_loss_exponent && !(*b.path_loss_exponent > 0)) {
      throw InputError(path, row.line, "path_loss_exponent must be > 0");
    }
    site.beacons.push_back(b);
  }
  if (site.beacons.empty()) throw InputError(path, 0, "no beacons in the beacon list");
  return site;
}

/// One window of the table: its time, optional truth, and the readings heard.
struct Window {
  double t_s = 0;
  std::optional<std::pair<double, double>> truth;
  std::vector<std::pair<std::string, double>> readings;
  std::size_t line = 0;
};

ImportedRecording import_table(const std::string& path, const Site& beacons) {
  const std::vector<std::string> h = header_of(path);
  const bool timed = has(h, "t_s");
  const bool long_form = has(h, "beacon_id") && has(h, "rssi_dbm");
  const std::optional<double> not_heard = declared_not_heard(path);
  // Not heard: an empty field, the declared value, or a value no receiver reports (>= 0 dBm,
  // as UJI's +100, or <= -200 dBm).
  auto heard = [&](const std::string& text, std::size_t line, const std::string& column, double* rssi) {
    if (text.empty() || text == "nan" || text == "NaN" || text == "NA") return false;
    const double v = parse_finite(text, path, line, column);
    if (not_heard && v == *not_heard) return false;
    if (v >= 0 || v <= -200) return false;
    *rssi = v;
    return true;
  };
  std::vector<std::string> required = {timed ? "t_s" : "point"};
  std::vector<std::string> beacon_columns;
  if (long_form) {
    required.push_back("beacon_id");
    required.push_back("rssi_dbm");
  } else {
    for (const std::string& c : h) {
      if (!kKeyColumns.count(c)) beacon_columns.push_back(c);
    }
    if (beacon_columns.empty()) throw InputError(path, 1, "no beacon columns (and no beacon_id,rssi_dbm pair)");
    required.insert(required.end(), beacon_columns.begin(), beacon_columns.end());
  }
  const CsvTable t = read_csv(path, required, {"x_m", "y_m"});
  const std::size_t ix = required.size(), iy = required.size() + 1;
  const bool with_truth = t.present[ix] && t.present[iy];

  std::vector<Window> windows;
  std::map<std::string, std::size_t> by_key;  // long form: rows of one time or point go together
  for (const CsvRow& row : t.rows) {
    const std::string& key = row.fields[0];
    if (key.empty()) throw InputError(path, row.line, std::string("empty ") + required[0]);
    Window* w = nullptr;
    const auto found = long_form ? by_key.find(key) : by_key.end();
    if (found != by_key.end()) {
      w = &windows[found->second];
    } else {
      Window nw;
      nw.line = row.line;
      // Points without times are one second apart, in file order.
      nw.t_s = timed ? parse_finite(key, path, row.line, "t_s") : static_cast<double>(windows.size());
      if (!windows.empty() && nw.t_s < windows.back().t_s) {
        throw InputError(path, row.line, "t_s goes backwards (rows must be in time order)");
      }
      if (long_form) by_key[key] = windows.size();
      windows.push_back(nw);
      w = &windows.back();
    }
    if (with_truth && !row.fields[ix].empty()) {
      w->truth = std::make_pair(parse_finite(row.fields[ix], path, row.line, "x_m"),
                                parse_finite(row.fields[iy], path, row.line, "y_m"));
    }
    double rssi = 0;
    if (long_form) {
      if (row.fields[1].empty()) throw InputError(path, row.line, "empty beacon_id");
      if (heard(row.fields[2], row.line, "rssi_dbm", &rssi)) w->readings.emplace_back(row.fields[1], rssi);
    } else {
      for (std::size_t b = 0; b < beacon_columns.size(); ++b) {
        if (heard(row.fields[1 + b], row.line, beacon_columns[b], &rssi)) w->readings.emplace_back(beacon_columns[b], rssi);
      }
    }
  }
  if (windows.empty()) throw InputError(path, 0, "no data rows after the header");

  ImportedRecording r;
  r.name = fs::path(path).stem().string();
  r.source = path;
  r.site = beacons;
  std::set<std::string> unknown;
  for (const Window& w : windows) {
    if (w.truth) r.events.push_back(make_event(w.t_s, EventType::kTruthPos, w.truth->first, w.truth->second));
    for (const auto& [id, rssi] : w.readings) {
      if (!beacons.beacons.empty() && beacons.find(id) == Site::npos) {
        unknown.insert(id);
        continue;
      }
      r.events.push_back(make_advert(w.t_s, id, rssi));
    }
    r.events.push_back(make_event(w.t_s, EventType::kScanEnd));
  }
  r.comments.push_back(std::string("rss-table ") + (long_form ? "long" : "wide") + ", " +
                       (timed ? "timed" : "points 1 s apart") + ", " + std::to_string(windows.size()) + " windows");
  if (!unknown.empty()) {
    std::string list;
    for (const std::string& id : unknown) list += (list.empty() ? "" : " ") + id;
    r.comments.push_back("readings of beacons not in the beacon list, left out: " + list);
  }
  if (beacons.beacons.empty()) r.comments.push_back("no beacon list: give run a site with these ids");
  return r;
}

}  // namespace

std::vector<ImportedRecording> import_rss_table(const std::string& path) {
  std::error_code ec;
  std::vector<std::string> tables, lists;
  auto classify = [&](const std::string& file) {
    const std::vector<std::string> h = header_of(file);
    if (is_beacon_list(h)) lists.push_back(file);
    else if (is_table(h)) tables.push_back(file);
    else SkippedFiles::note(file, "neither an RSS table (t_s or point column) nor a beacon list");
  };
  if (fs::is_regular_file(path, ec)) {
    classify(path);
    // A beacon list beside a single table is found too.
    const fs::path dir = fs::path(path).parent_path().empty() ? fs::path(".") : fs::path(path).parent_path();
    for (const auto& e : fs::directory_iterator(dir, ec)) {
      if (e.is_regular_file(ec) && e.path().string() != path && e.path().extension() == ".csv" &&
          is_beacon_list(header_of(e.path().string()))) {
        lists.push_back(e.path().string());
      }
    }
  } else if (fs::is_directory(path, ec)) {
    for (const auto& e : fs::recursive_directory_iterator(path, fs::directory_options::skip_permission_denied, ec)) {
      if (e.is_directory(ec)) continue;
      (void)readable_first_line(e);  // an unreadable file is an error, not a file left out
      if (e.path().extension() == ".csv") {
        classify(e.path().string());
      } else {
        SkippedFiles::note(e.path().string(), "not a .csv file");
      }
    }
  } else {
    throw InputError(path, 0, "no such file or directory");
  }
  std::sort(tables.begin(), tables.end());
  if (tables.empty()) {
    throw InputError(path, 0, "no RSS table (a CSV whose header has t_s or point) found here");
  }
  if (lists.size() > 1) {
    throw InputError(lists[1], 0, "a second beacon list (beacon_id,x_m,y_m) beside " + lists[0] + ": keep one");
  }
  const Site beacons = lists.empty() ? Site{} : read_beacon_list(lists[0]);
  if (!lists.empty()) SkippedFiles::used(lists[0]);
  std::vector<ImportedRecording> out;
  for (const std::string& table : tables) out.push_back(import_table(table, beacons));
  return out;
}

}  // namespace indoorfuse::host::detail
