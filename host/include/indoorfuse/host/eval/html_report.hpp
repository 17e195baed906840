// The HTML report: one self-contained page (inline SVG, one small inline script, no network)
// with the site to scale, the ground truth and each track on it, the error CDF per method,
// the error against time, the statistics table and, for `bench accuracy`, each figure beside
// the peer's. Specified in docs/report.md.
#pragma once

#include <cstddef>
#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "indoorfuse/host/eval/truth.hpp"
#include "indoorfuse/host/io/event_log.hpp"
#include "indoorfuse/host/io/site.hpp"
#include "indoorfuse/host/io/track.hpp"

namespace indoorfuse::fusion {
class Localizer;
}

namespace indoorfuse::host::report {

/// A track drawn on the plan; its errors against the section's truth are computed here.
struct Track {
  std::string label;
  std::vector<TrackPoint> points;
};

/// A method's errors for the CDF when they are pooled over more than the drawn track (the
/// demo's seeded runs). Sorted ascending.
struct ErrorSeries {
  std::string label;
  std::vector<double> sorted_m;
};

/// Where the particles were after one update (at most kMaxParticlesPerSnapshot of them).
struct ParticleSnapshot {
  double t_s = 0;
  std::vector<std::pair<float, float>> xy_m;
};
constexpr std::size_t kMaxParticlesPerSnapshot = 400;

/// One figure beside the peer's (a row of `bench accuracy`).
struct Bar {
  std::string metric;
  std::string unit;
  double value = 0;
  std::optional<double> peer;
  bool higher_is_better = false;
  std::string protocol;
};

struct BarGroup {
  std::string title;
  std::vector<Bar> bars;
};

/// A plain table: the header and the cells, already formatted.
struct Table {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
};

struct Section {
  std::string title;
  std::vector<std::string> paragraphs;
  std::optional<Site> site;
  TruthTrack truth;  ///< Empty: nothing is scored, every position estimate is drawn.
  std::vector<Track> tracks;
  /// The CDF's series; when empty, each track's own errors against the truth.
  std::vector<ErrorSeries> cdf;
  /// Extra table (the demo's seed ranges); the statistics table is built from the CDF's series.
  std::optional<Table> extra_table;
  std::vector<ParticleSnapshot> particles;
  std::vector<BarGroup> bars;
};

struct Report {
  std::string title;
  std::vector<std::string> paragraphs;
  std::vector<Section> sections;
};

/// Tracks longer than this are decimated for drawing (evenly, first and last points kept) and
/// the page says so; statistics and CDFs always use every point.
constexpr std::size_t kMaxDrawnPointsPerTrack = 3000;

/// A section for one replayed log: the site, the log's truth (if any) and the tracks.
Section log_section(std::string title, const Site& site, const EventLog& log,
                    std::vector<Track> tracks);

/// For ReplayOptions::on_update: every `every`-th update of a particle-filter back end, up to
/// kMaxParticlesPerSnapshot particles (evenly over the cloud) into `out`. Other back ends add
/// nothing. `every` >= 1.
std::function<void(const fusion::Localizer&)> particle_recorder(std::size_t every,
                                                                std::vector<ParticleSnapshot>* out);

/// The page.
std::string render_html(const Report& report);

/// Writes the page whole or not at all (PATH.part, then renamed).
void write_html(const std::string& path, const Report& report);

}  // namespace indoorfuse::host::report
