// Danis et al. position-annotated BLE RSSI: receivers, tracks and static sets.
#include "rss_common.hpp"

namespace indoorfuse::host::detail {

using namespace rss;  // NOLINT(google-build-using-namespace): the helpers of this file family
namespace fs = std::filesystem;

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
  for (const std::string& file : files_where(path, is_mbd_line, "measurement tables")) {
    SkippedFiles::used(file);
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

bool looks_like_position_annotated(const std::string& first_line) { return is_dev_file(first_line); }

}  // namespace indoorfuse::host::detail
