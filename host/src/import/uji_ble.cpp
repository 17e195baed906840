// UJI BLE RSS database: one recording per phone and campaign of a zone.
#include "rss_common.hpp"

namespace indoorfuse::host::detail {

using namespace rss;  // NOLINT(google-build-using-namespace): the helpers of this file family
namespace fs = std::filesystem;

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
  for (const std::string& f : files_where(path, is_uji_rss, "UJI RSS tables")) {
    const std::string s = fs::path(f).stem().string();
    if (s.size() > 4 && s.compare(s.size() - 4, 4, "_rss") == 0) {
      rss_files.push_back(f);
    } else {
      SkippedFiles::note(f, "not read: a zone is its '<zone>_rss.csv' with the _crd and _ids tables beside it and ../dep/<zone>.csv");
    }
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
      SkippedFiles::used(f);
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

bool looks_like_uji_ble(const std::string& first_line) { return is_uji_rss(first_line); }

}  // namespace indoorfuse::host::detail
