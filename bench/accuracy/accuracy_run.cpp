#include "accuracy/accuracy.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "indoorfuse/fusion/localizer.hpp"
#include "indoorfuse/host/io/csv.hpp"
#include "indoorfuse/host/import/importers.hpp"
#include "indoorfuse/host/eval/imu_calibration.hpp"
#include "indoorfuse/host/io/imu_logs.hpp"
#include "indoorfuse/host/io/input_error.hpp"
#include "indoorfuse/host/eval/scoring.hpp"
#include "indoorfuse/host/runtime/replay.hpp"
#include "indoorfuse/host/eval/report.hpp"
#include "indoorfuse/host/eval/step_counting.hpp"
#include "indoorfuse/orientation/mahony_ahrs.hpp"
#include "indoorfuse/ranging/path_loss_fit.hpp"
#include "indoorfuse/steps/step_detector.hpp"
#include "indoorfuse/steps/weinberg_calibration.hpp"
#include "indoorfuse/trilateration/trilaterator.hpp"

#include "accuracy_protocols.hpp"
#include "rss_protocols.hpp"

namespace indoorfuse::host {

namespace fs = std::filesystem;

namespace {

/// run_accuracy's `best` while it runs (bench accuracy is one thread).
const fusion::LocalizerConfig* g_best = nullptr;

std::vector<AccuracyRow> run_protocols(const std::string& data_dir, std::vector<std::string>* missing,
                                       std::vector<std::string>* failures, std::vector<std::string>* skipped);

bool exists(const std::string& p) {
  std::error_code ec;
  return fs::exists(p, ec);
}

struct Protocol {
  const char* folder;
  void (*run)(const std::string&, std::vector<AccuracyRow>*);
};

const Protocol kProtocols[] = {{"navigine-pedometer-logs", detail::navigine_protocol},
                               {"oxford-step-counter", detail::oxford_protocol},
                               {"ng-ble-rss-distance", detail::ng_protocol},
                               {"mpu6050-imu-calibration", detail::mpu_protocol},
                               {"xio-fusion-sample", detail::xio_protocol},
                               {"ilc2020-sample", detail::ilc_protocol},
                               {"ipin2023-track3", detail::ipin_protocol},
                               {"uji-ble-rss", detail::uji_protocol},
                               {"kolakowski-ble-rss-flat", detail::kolakowski_protocol},
                               {"position-annotated-ble-rssi", detail::position_annotated_protocol}};

/// The folder's RSS tables when it is a folder of the user's own (`import rss-table`) with truth
/// and a calibrated beacon list; empty otherwise.
std::vector<ImportedRecording> scorable_rss_tables(const std::string& dir) {
  std::vector<ImportedRecording> recs;
  try {
    recs = import_dataset("rss-table", dir);
  } catch (const InputError&) {
    return {};
  }
  bool truth = false, calibrated = !recs.empty() && !recs.front().site.beacons.empty();
  for (const ImportedRecording& r : recs) {
    for (const LogEvent& e : r.events) truth = truth || e.type == EventType::kTruthPos;
  }
  for (const SiteBeacon& b : recs.empty() ? std::vector<SiteBeacon>{} : recs.front().site.beacons) {
    calibrated = calibrated && b.rssi_at_1m_dbm && b.path_loss_exponent;
  }
  if (!truth || !calibrated) return {};
  return recs;
}

/// Such a folder scored: the engine (`best`, no IMU) and the trilaterator (`lsq`) replay each
/// table as `indoorfuse run` does (started at its first accepted fix), every estimate scored.
/// False when the folder is not such a folder.
bool rss_table_protocol(const std::string& dir, const std::string& name, std::vector<AccuracyRow>* rows) {
  const std::vector<ImportedRecording> recs = scorable_rss_tables(dir);
  if (recs.empty()) return false;
  const std::string proto = "rss-table: each table replayed from its first accepted fix, every estimate scored";
  for (fusion::Mode mode : {fusion::Mode::kBest, fusion::Mode::kLsq}) {
    std::vector<Real> errors;
    std::vector<double> m2;
    for (const ImportedRecording& r : recs) {
      EventLog log;
      log.path = r.source;
      log.events = r.events;
      ReplayOptions ro;
      ro.seed = 1;
      ro.start_from_truth = false;
      fusion::LocalizerConfig cfg = mode == fusion::Mode::kBest ? detail::best_preset() : fusion::LocalizerConfig::preset(mode);
      cfg.start = fusion::StartPolicy::kFirstFix;
      const TrackErrors e = score_track(replay(log, r.site, cfg, ro).track, log);
      for (double v : e.sorted) errors.push_back(static_cast<Real>(v));
      m2.insert(m2.end(), e.mahalanobis2.begin(), e.mahalanobis2.end());
    }
    if (errors.empty()) continue;
    const ErrorStats st = summarize(errors);
    const int n = static_cast<int>(st.n);
    const std::string what = mode == fusion::Mode::kBest ? "engine (best, no IMU)" : "LSQ";
    rows->push_back({name, proto, what + " mean error", "m", static_cast<double>(st.mean), std::nullopt, "lower", n});
    rows->push_back({name, proto, what + " p75 error", "m", static_cast<double>(st.p75), std::nullopt, "lower", n});
    if (mode == fusion::Mode::kBest) {
      const Coverage cv = coverage(m2);
      rows->push_back({name, proto, what + " errors inside its 1-sigma ellipse", "%", cv.one_sigma_pct, 39.35, "higher", n});
      rows->push_back({name, proto, what + " errors inside its 2-sigma ellipse", "%", cv.two_sigma_pct, 86.47, "higher", n});
    }
  }
  return true;
}

}  // namespace

namespace detail {
fusion::LocalizerConfig best_preset() { return g_best ? *g_best : fusion::LocalizerConfig::preset(fusion::Mode::kBest); }
}  // namespace detail

std::vector<std::string> unscored_folders(const std::string& data_dir) {
  std::vector<std::string> out;
  std::error_code ec;
  std::vector<std::string> folders;
  for (const auto& e : std::filesystem::directory_iterator(data_dir, ec)) {
    if (e.is_directory(ec)) folders.push_back(e.path().filename().string());
  }
  std::sort(folders.begin(), folders.end());
  for (const std::string& f : folders) {
    bool scored = false;
    for (const Protocol& p : kProtocols) scored = scored || f == p.folder;
    if (scored || !scorable_rss_tables(data_dir + "/" + f).empty()) continue;
    const std::vector<std::string> found = formats_found(data_dir + "/" + f);
    const std::string by = found.empty() ? "" : found.front();
    out.push_back(f + ": " + (by.empty() ? "no importer recognises it" : "importer '" + by + "' reads it") +
                  ", no accuracy protocol: not scored");
  }
  return out;
}

std::vector<AccuracyRow> run_accuracy(const std::string& data_dir,
                                      std::vector<std::string>* missing,
                                      std::vector<std::string>* failures,
                                      std::vector<std::string>* skipped,
                                      const fusion::LocalizerConfig* best, const std::string& best_label) {
  struct BestFor {  // the overlay for this run only, on every way out
    explicit BestFor(const fusion::LocalizerConfig* c) { g_best = c; }
    ~BestFor() { g_best = nullptr; }
  } best_for{best};
  std::vector<AccuracyRow> rows = run_protocols(data_dir, missing, failures, skipped);
  if (best) {
    for (AccuracyRow& r : rows) r.protocol += " [best: " + best_label + "]";
  }
  return rows;
}

namespace {

std::vector<AccuracyRow> run_protocols(const std::string& data_dir, std::vector<std::string>* missing,
                                       std::vector<std::string>* failures, std::vector<std::string>* skipped) {
  std::vector<AccuracyRow> rows;
  for (const Protocol& p : kProtocols) {
    const std::string dir = data_dir + "/" + p.folder;
    if (!exists(dir)) {
      if (missing) missing->push_back(p.folder);
      continue;
    }
    SkippedFiles passed_over;
    struct Report {  // on every way out of this dataset, failed or not
      const SkippedFiles& files;
      std::vector<std::string>* out;
      const char* folder;
      ~Report() {
        if (!out) return;
        for (const SkippedFile& f : files.files()) out->push_back(std::string(folder) + ": " + f.path + ": " + f.reason);
      }
    } report{passed_over, skipped, p.folder};
    if (!failures) {
      p.run(dir, &rows);
      continue;
    }
    std::vector<AccuracyRow> these;
    try {
      p.run(dir, &these);
    } catch (const InputError& e) {
      failures->push_back(std::string(p.folder) + ": " + e.what());
      continue;  // none of a failed dataset's rows: a partial protocol would mislead
    }
    rows.insert(rows.end(), these.begin(), these.end());
  }
  // Every other folder that holds the user's own RSS tables with truth.
  std::error_code ec;
  std::vector<std::string> others;
  for (const auto& e : std::filesystem::directory_iterator(data_dir, ec)) {
    if (!e.is_directory(ec)) continue;
    const std::string f = e.path().filename().string();
    bool known = false;
    for (const Protocol& p : kProtocols) known = known || f == p.folder;
    if (!known) others.push_back(f);
  }
  std::sort(others.begin(), others.end());
  for (const std::string& f : others) {
    try {
      (void)rss_table_protocol(data_dir + "/" + f, f, &rows);
    } catch (const InputError& e) {
      if (!failures) throw;
      failures->push_back(f + ": " + e.what());
    }
  }
  return rows;
}

}  // namespace

nlohmann::json rows_to_json(const std::vector<AccuracyRow>& rows) {
  nlohmann::json out = nlohmann::json::array();
  for (const AccuracyRow& r : rows) {
    out.push_back({{"dataset", r.dataset},
                   {"protocol", r.protocol},
                   {"metric", r.metric},
                   {"unit", r.unit},
                   {"value", r.value},
                   {"peer", r.peer ? nlohmann::json(*r.peer) : nlohmann::json(nullptr)},
                   {"better", r.better},
                   {"n", r.n}});
  }
  return out;
}

std::string rows_to_markdown(const std::vector<AccuracyRow>& rows) {
  std::string md =
      "| dataset | protocol | metric | indoorfuse | peer | ratio | n |\n| --- | --- | --- | --- | "
      "--- | --- | --- |\n";
  char buf[512];
  for (const AccuracyRow& r : rows) {
    char peer[32] = "-", ratio[32] = "-";
    if (r.peer) {
      std::snprintf(peer, sizeof peer, "%.4g", *r.peer);
      if (*r.peer != 0) std::snprintf(ratio, sizeof ratio, "%.2f", r.value / *r.peer);
    }
    std::snprintf(buf, sizeof buf, "| %s | %s | %s | %.4g %s | %s | %s | %d |\n", r.dataset.c_str(),
                  r.protocol.c_str(), r.metric.c_str(), r.value, r.unit.c_str(), peer, ratio, r.n);
    md += buf;
  }
  return md;
}

}  // namespace indoorfuse::host

