#include "importers_rss.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "indoorfuse/host/io/csv.hpp"
#include "indoorfuse/host/io/input_error.hpp"

namespace indoorfuse::host::detail {
namespace {

namespace fs = std::filesystem;


bool blank(const std::string& l) { return l.find_first_not_of(" \t\r") == std::string::npos; }

std::string first_line(const fs::path& p) {
  std::ifstream in(p);
  std::string l;
  std::getline(in, l);
  if (!l.empty() && l.back() == '\r') l.pop_back();
  return l;
}

/// Regular files under `dir` (recursively) whose first line passes `test`, sorted.
std::vector<std::string> files_where(const std::string& dir, bool (*test)(const std::string&)) {
  std::vector<std::string> out;
  std::error_code ec;
  if (fs::is_regular_file(dir, ec))
    return test(first_line(dir)) ? std::vector<std::string>{dir} : out;
  for (const auto& e : fs::recursive_directory_iterator(dir, ec)) {
    if (e.is_regular_file() && test(first_line(e.path()))) out.push_back(e.path().string());
  }
  std::sort(out.begin(), out.end());
  return out;
}

/// The dataset root to search for side files: the folder itself, or up to two levels above a
/// file (tables sit one folder below the root in the public layouts).
std::vector<std::string> roots_of(const std::string& path) {
  std::error_code ec;
  if (fs::is_directory(path, ec)) return {path};
  if (!fs::is_regular_file(path, ec)) throw InputError(path, 0, "no such file or directory");
  const fs::path parent = fs::path(path).parent_path();
  return {parent.empty() ? std::string(".") : parent.string(),
          parent.has_parent_path() ? parent.parent_path().string() : std::string()};
}

/// The side files of a dataset (anchor lists, map parameters) by content: for each test, the
/// files passing it under the first root (roots_of) where the first test finds any.
std::vector<std::vector<std::string>> side_files(
    const std::string& path, std::initializer_list<bool (*)(const std::string&)> tests) {
  std::vector<std::vector<std::string>> out(tests.size());
  for (const std::string& root : roots_of(path)) {
    if (root.empty()) continue;
    std::size_t k = 0;
    for (auto test : tests) out[k++] = files_where(root, test);
    if (!out[0].empty()) break;
  }
  return out;
}

/// Closes every 1 s window that holds an advert with a scan end at its end (gaps without
/// adverts get none), then sorts by time (stable, so same-time events keep their order).
void finish(ImportedRecording* r) {
  std::vector<double> ends;
  for (const LogEvent& e : r->events) {
    if (e.type == EventType::kAdvert) ends.push_back(std::floor(e.t_s) + 1.0);
  }
  std::sort(ends.begin(), ends.end());
  ends.erase(std::unique(ends.begin(), ends.end()), ends.end());
  for (double t : ends) r->events.push_back(make_event(t, EventType::kScanEnd));
  std::stable_sort(r->events.begin(), r->events.end(),
                   [](const LogEvent& a, const LogEvent& b) { return a.t_s < b.t_s; });
}

std::string fmt(double v) {
  std::ostringstream o;
  o.precision(15);
  o << v;
  return o.str();
}

// ---------------------------------------------------------------------------------------------
// Kolakowski flat

bool is_anchor_table(const std::string& l) { return l == "id,x,y,z"; }

bool is_rss_frame_table(const std::string& l) {
  const auto f = split_fields(l);
  const bool ts = std::find(f.begin(), f.end(), "ts") != f.end();
  const bool rssi = std::any_of(f.begin(), f.end(),
                                [](const std::string& s) { return s.rfind("rssi_", 0) == 0; });
  return ts && rssi;
}

bool is_layout_table(const std::string& l) { return l == "x,y"; }

}  // namespace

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

  const std::vector<std::string> tables = files_where(path, is_rss_frame_table);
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

namespace {

bool is_dev_file(const std::string& l) { return l.rfind("Dongles:", 0) == 0; }
bool is_mbd_line(const std::string& l) {
  const auto f = split_fields(l);
  return (f.size() == 4 || f.size() == 16) && !f[0].empty() &&
         std::isdigit(static_cast<unsigned char>(f[0][0]));
}
bool is_par_file(const std::string& l) { return l.find("\"limits\"") != std::string::npos; }

struct Receiver {
  std::string alias;
  double x, y, z;
};

std::map<std::string, Receiver> read_dev(const std::string& file) {
  std::ifstream in(file);
  std::string l;
  std::size_t n = 0;
  std::map<std::string, Receiver> out;
  while (std::getline(in, l)) {
    ++n;
    if (l.rfind("Dongles:", 0) != 0) continue;
    nlohmann::json j;
    try {
      j = nlohmann::json::parse(l.substr(8));
    } catch (const nlohmann::json::exception& e) {
      throw InputError(file, n, std::string("Dongles: malformed JSON: ") + e.what());
    }
    if (!j.is_object()) throw InputError(file, n, "Dongles: expected an object of receivers");
    for (const auto& [mac, v] : j.items()) {
      if (!v.is_array() || v.size() < 3 || !v[0].is_array() || v[0].size() != 3 ||
          !v[2].is_string()) {
        throw InputError(file, n, "receiver " + mac + ": expected [[x, y, z], colour, \"alias\"]");
      }
      Receiver r{v[2].get<std::string>(), 0, 0, 0};
      double* xyz[] = {&r.x, &r.y, &r.z};
      for (std::size_t k = 0; k < 3; ++k) {
        if (!v[0][k].is_number())
          throw InputError(file, n, "receiver " + mac + ": coordinates must be numbers");
        *xyz[k] = v[0][k].get<double>();
      }
      out[mac] = r;
    }
  }
  if (out.empty()) throw InputError(file, 0, "no 'Dongles:' receivers");
  return out;
}

/// `<receiver>_<x>_<y>_<z>` -> x, y, z.
bool static_position(const std::string& stem, double xyz[3]) {
  const auto f = split_fields(stem, '_');
  if (f.size() < 4) return false;
  for (int k = 0; k < 3; ++k) {
    const std::string& s = f[f.size() - 3 + static_cast<std::size_t>(k)];
    char* end = nullptr;
    xyz[k] = std::strtod(s.c_str(), &end);
    if (s.empty() || *end != '\0' || !std::isfinite(xyz[k])) return false;
  }
  return true;
}

}  // namespace

std::vector<ImportedRecording> import_position_annotated(const std::string& path) {
  const auto side = side_files(path, {is_dev_file, is_par_file});
  const std::vector<std::string>& devs = side[0];
  const std::vector<std::string>& pars = side[1];
  if (devs.size() != 1)
    throw InputError(path, 0,
                     devs.empty() ? "no receiver list ('Dongles:' file) found"
                                  : "more than one receiver list found");
  const std::map<std::string, Receiver> receivers = read_dev(devs[0]);
  Site site;
  for (const auto& [mac, r] : receivers) {
    SiteBeacon b;
    b.id = r.alias;
    b.x_m = r.x;
    b.y_m = r.y;
    b.z_m = r.z;
    if (site.find(b.id) != Site::npos)
      throw InputError(devs[0], 0, "duplicate receiver alias " + b.id);
    site.beacons.push_back(b);
  }
  if (pars.size() == 1) {
    std::ifstream in(pars[0]);
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    try {
      const auto j = nlohmann::json::parse(text);
      const auto& lim = j.at("limits");
      if (lim.size() == 4)
        site.bounds = SiteBounds{lim[0].get<double>(), lim[1].get<double>(), lim[2].get<double>(),
                                 lim[3].get<double>()};
    } catch (const nlohmann::json::exception& e) {
      throw InputError(pars[0], 0, std::string("map parameters: ") + e.what());
    }
  }

  struct Line {
    double t;
    std::string receiver;
    double rssi;
    bool has_truth;
    double x, y, z;
  };
  // One recording per track file, per (folder, static position), per beacon.
  std::map<std::string, std::vector<Line>> groups;
  std::map<std::string, std::array<double, 3>> static_at;
  std::map<std::string, std::string> source_of, part_of;
  std::map<std::string, bool> from_parts;
  for (const std::string& file : files_where(path, is_mbd_line)) {
    const fs::path fp(file);
    // Static sets are named by their two folders (hst/set_1 and fpt/set_1 are different sets).
    const std::string folder = fp.parent_path().parent_path().filename().string() + "_" +
                               fp.parent_path().filename().string();
    std::ifstream in(file);
    std::string l;
    std::size_t n = 0;
    double xyz[3] = {0, 0, 0};
    bool is_static = false;
    while (std::getline(in, l)) {
      ++n;
      if (blank(l)) continue;
      const auto f = split_fields(l);
      if (n == 1) {
        is_static = f.size() == 4;
        if (is_static && !static_position(fp.stem().string(), xyz)) {
          throw InputError(file, 0, "static file name must end in _<x>_<y>_<z> (metres)");
        }
      }
      if (f.size() != (is_static ? 4u : 16u)) {
        throw InputError(
            file, n,
            is_static ? "expected 'timestamp,receiver_mac,beacon_mac,rssi'"
                      : "expected 16 fields 'timestamp,receiver,beacon,rssi,x,y,z,r11..r33'");
      }
      const auto rec = receivers.find(f[1]);
      if (rec == receivers.end())
        throw InputError(file, n, "receiver " + f[1] + " is not in " + devs[0]);
      Line line{parse_finite(f[0], file, n, "timestamp"),
                rec->second.alias,
                parse_finite(f[3], file, n, "rssi"),
                !is_static,
                0,
                0,
                0};
      if (!is_static) {
        line.x = parse_finite(f[4], file, n, "x");
        line.y = parse_finite(f[5], file, n, "y");
        line.z = parse_finite(f[6], file, n, "z");
      }
      // A track file named like a receiver's part (`<receiver>_<x>_<y>_<z>`) is one receiver's
      // share of the track its folder names; the parts of one folder make one recording.
      double unused[3];
      const bool part = !is_static && static_position(fp.stem().string(), unused);
      std::string key = is_static
                            ? folder + "_" + fmt(xyz[0]) + "_" + fmt(xyz[1]) + "_" + fmt(xyz[2])
                            : (part ? fp.parent_path().filename().string() : fp.stem().string());
      key += "@" + f[2];
      if (!source_of.count(key)) {
        source_of[key] = is_static || part ? fp.parent_path().string() : file;
        from_parts[key] = part;
        part_of[key] = is_static ? "static" : "track";
        if (is_static) static_at[key] = {xyz[0], xyz[1], xyz[2]};
      }
      groups[key].push_back(line);
    }
  }
  if (groups.empty()) throw InputError(path, 0, "no .mbd track or static files found");
  // The public layout has each track twice: receiver-wise parts in a folder and their merge
  // beside it. A track whose readings all appear in another is dropped (the parts, when equal).
  std::map<std::string, std::set<std::pair<double, std::string>>> readings_of;
  for (const auto& [key, lines] : groups) {
    if (part_of[key] != "track") continue;
    for (const Line& l : lines) readings_of[key].insert({l.t, l.receiver});
  }
  for (const auto& [a, ra] : readings_of) {
    for (const auto& [b, rb] : readings_of) {
      if (a == b || !groups.count(b) || ra.size() > rb.size() ||
          !std::includes(rb.begin(), rb.end(), ra.begin(), ra.end())) {
        continue;
      }
      const bool equal = ra.size() == rb.size();
      if (!equal || from_parts[a] > from_parts[b] || (from_parts[a] == from_parts[b] && a > b)) {
        groups.erase(a);
        break;
      }
    }
  }
  std::map<std::string, int> beacons_per_name;
  for (const auto& [key, lines] : groups) ++beacons_per_name[key.substr(0, key.find('@'))];
  std::vector<ImportedRecording> out;
  for (auto& [key, lines] : groups) {
    std::stable_sort(lines.begin(), lines.end(),
                     [](const Line& a, const Line& b) { return a.t < b.t; });
    const std::string name = key.substr(0, key.find('@'));
    ImportedRecording r;
    r.name = beacons_per_name[name] > 1 ? name + "_" + key.substr(key.find('@') + 1) : name;
    r.source = source_of[key];
    r.site = site;
    const double t0 = lines.front().t;
    double last_x = 1e300, last_y = 1e300;
    std::vector<double> zs;
    for (const Line& l : lines) {
      r.events.push_back(make_advert(l.t - t0, l.receiver, l.rssi));
      if (l.has_truth && (l.x != last_x || l.y != last_y)) {
        r.events.push_back(make_event(l.t - t0, EventType::kTruthPos, l.x, l.y));
        last_x = l.x;
        last_y = l.y;
        zs.push_back(l.z);
      }
    }
    r.comments.push_back("part " + part_of[key]);
    if (part_of[key] == "static") {
      const auto& p = static_at[key];
      r.events.push_back(make_event(0, EventType::kTruthPos, p[0], p[1]));
      r.events.push_back(make_event(lines.back().t - t0, EventType::kTruthPos, p[0], p[1]));
      r.comments.push_back("static_position_m " + fmt(p[0]) + " " + fmt(p[1]) + " " + fmt(p[2]));
    } else if (!zs.empty()) {
      std::nth_element(zs.begin(), zs.begin() + static_cast<long>(zs.size() / 2), zs.end());
      r.comments.push_back("truth_median_z_m " + fmt(zs[zs.size() / 2]));
    }
    r.comments.push_back("beacon " + key.substr(key.find('@') + 1));
    r.comments.push_back("t0_unix_s " + fmt(t0));
    finish(&r);
    out.push_back(std::move(r));
  }
  return out;
}

// ---------------------------------------------------------------------------------------------
// UJI BLE database

namespace {

bool is_uji_rss(const std::string& l) {
  const auto f = split_fields(l);
  return f.size() >= 3 && std::all_of(f.begin(), f.end(), [](const std::string& s) {
           char* end = nullptr;
           std::strtod(s.c_str(), &end);
           return !s.empty() && *end == '\0';
         });
}

}  // namespace

std::vector<ImportedRecording> import_uji_ble(const std::string& path) {
  std::vector<std::string> rss_files;
  std::error_code ec;
  (void)roots_of(path);  // a clear error for a missing path
  for (const std::string& f : files_where(path, is_uji_rss)) {
    const std::string s = fs::path(f).stem().string();
    if (s.size() > 4 && s.compare(s.size() - 4, 4, "_rss") == 0) rss_files.push_back(f);
  }
  if (rss_files.empty()) throw InputError(path, 0, "no '<zone>_rss.csv' tables found");
  const char* phones[] = {"", "samsung-a5", "bq", "samsung-s6"};
  std::vector<ImportedRecording> out;
  for (const std::string& rss_file : rss_files) {
    const fs::path rp(rss_file);
    const std::string stem = rp.stem().string();
    const std::string zone = stem.substr(0, stem.size() - 4);
    const fs::path dir = rp.parent_path();
    const std::string crd_file = (dir / (zone + "_crd.csv")).string();
    const std::string ids_file = (dir / (zone + "_ids.csv")).string();
    const std::string dep_file = (dir.parent_path() / "dep" / (zone + ".csv")).string();
    for (const std::string& f : {crd_file, ids_file, dep_file}) {
      if (!fs::is_regular_file(f, ec))
        throw InputError(rss_file, 0, "expected " + f + " beside it (UJI layout)");
    }
    const CsvTable dep = read_csv(dep_file, {"id", "x", "y"});
    Site site;
    for (const CsvRow& row : dep.rows) {
      SiteBeacon b;
      b.id = row.fields[0];
      b.x_m = parse_finite(row.fields[1], dep.path, row.line, "x");
      b.y_m = parse_finite(row.fields[2], dep.path, row.line, "y");
      if (site.find(b.id) != Site::npos)
        throw InputError(dep.path, row.line, "duplicate beacon id " + b.id);
      site.beacons.push_back(b);
    }
    const auto rss = read_number_table(rss_file), crd = read_number_table(crd_file),
               ids = read_number_table(ids_file);
    if (rss.size() != crd.size() || rss.size() != ids.size()) {
      throw InputError(rss_file, 0,
                       "the _rss, _crd and _ids tables must have the same number of rows");
    }
    if (!rss.empty() && rss.front().size() != site.beacons.size()) {
      throw InputError(rss_file, 1,
                       "expected one column per beacon of " + dep_file + " (" +
                           std::to_string(site.beacons.size()) + ")");
    }
    if (!crd.empty() && crd.front().size() < 2) throw InputError(crd_file, 1, "expected 'x,y'");
    std::map<std::pair<int, int>, ImportedRecording> recs;  // (phone, campaign)
    std::map<std::pair<int, int>, int> fingerprints;
    for (std::size_t i = 0; i < rss.size(); ++i) {
      const long id = static_cast<long>(ids[i][0]);
      if (id < 10000000 || id > 99999999)
        throw InputError(ids_file, i + 1, "expected an 8-digit fingerprint id PWCNNNSS");
      const int phone = static_cast<int>(id / 10000000),
                campaign = static_cast<int>(id / 100000 % 10);
      ImportedRecording& r = recs[{phone, campaign}];
      if (r.source.empty()) {
        r.name = zone + "_" +
                 (phone >= 1 && phone <= 3 ? phones[phone] : "phone" + std::to_string(phone)) +
                 "_campaign" + std::to_string(campaign);
        r.source = rss_file;
        r.site = site;
        r.comments.push_back("part campaign" + std::to_string(campaign));
        r.comments.push_back("phone " + std::to_string(phone));
        r.comments.push_back("fingerprint_spacing_s 1 (synthetic: one fingerprint per second)");
      }
      const double t = fingerprints[{phone, campaign}]++;
      r.events.push_back(make_event(t, EventType::kTruthPos, crd[i][0], crd[i][1]));
      for (std::size_t b = 0; b < rss[i].size(); ++b) {
        if (rss[i][b] >= 100) continue;  // 100: not detected
        r.events.push_back(make_advert(t, site.beacons[b].id, rss[i][b]));
      }
      r.events.push_back(make_event(t + 0.5, EventType::kScanEnd));
    }
    for (auto& [key, r] : recs) out.push_back(std::move(r));
  }
  return out;
}

}  // namespace indoorfuse::host::detail
