#include "indoorfuse/host/io/finite_output.hpp"
#include "indoorfuse/host/eval/html_report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>

#include "indoorfuse/base/status.hpp"
#include "indoorfuse/fusion/localizer.hpp"
#include "indoorfuse/host/eval/report.hpp"
#include "indoorfuse/host/io/output_file.hpp"

namespace indoorfuse::host::report {
namespace {

// Colour per track, in legend order (distinguishable in print and for common colour blindness).
const char* const kPalette[] = {"#0072b2", "#d55e00", "#009e73", "#cc79a7",
                                "#e69f00", "#56b4e9", "#7f3c8d", "#3a3a3a"};
const char* colour(std::size_t i) { return kPalette[i % (sizeof kPalette / sizeof kPalette[0])]; }

std::string esc(const std::string& s) {
  std::string out;
  out.reserve(s.size());
  for (char c : s) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&#39;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

std::string num(double v, int decimals = 2) {
  if (!std::isfinite(v)) return "0";
  char b[40];
  std::snprintf(b, sizeof b, "%.*f", decimals, v);
  return b;
}

/// Rounds v to the precision the page needs (the embedded data stays small).
double round_to(double v, int decimals) {
  const double s = std::pow(10.0, decimals);
  return std::round(v * s) / s;
}

/// A step of 1, 2 or 5 times a power of ten giving about `ticks` intervals over [0, span].
double nice_step(double span, int ticks) {
  if (!(span > 0)) return 1;
  const double raw = span / ticks;
  const double p = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 5.0, 10.0}) {
    if (raw <= m * p) return m * p;
  }
  return 10 * p;
}

std::string json_for_script(const nlohmann::json& j) {
  std::string s = json_text(j, -1);
  // Inside <script>, "</" would end the element.
  std::string out;
  out.reserve(s.size());
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s[i] == '<' && i + 1 < s.size() && s[i + 1] == '/') {
      out += "<\\/";
      ++i;
    } else {
      out += s[i];
    }
  }
  return out;
}

/// The points of a track that are drawn and scored: position estimates, inside the truth's
/// time span when there is a truth. Each with its error (NaN without truth).
struct Drawn {
  std::vector<const TrackPoint*> points;
  std::vector<double> errors;
};

Drawn drawable(const Track& track, const TruthTrack& truth) {
  Drawn d;
  for (const TrackPoint& p : track.points) {
    if (!is_position_estimate(p.status)) continue;
    double x = 0, y = 0;
    if (!truth.empty()) {
      if (!truth.at(p.t_s, &x, &y)) continue;
      d.errors.push_back(std::hypot(p.x_m - x, p.y_m - y));
    } else {
      d.errors.push_back(std::nan(""));
    }
    d.points.push_back(&p);
  }
  return d;
}

/// Indices 0..n-1 thinned to at most `cap`, evenly, first and last kept.
std::vector<std::size_t> thin(std::size_t n, std::size_t cap) {
  std::vector<std::size_t> idx;
  if (n <= cap) {
    for (std::size_t i = 0; i < n; ++i) idx.push_back(i);
    return idx;
  }
  for (std::size_t k = 0; k < cap; ++k) {
    idx.push_back(static_cast<std::size_t>(std::llround(
        static_cast<double>(k) * static_cast<double>(n - 1) / static_cast<double>(cap - 1))));
  }
  return idx;
}

struct Box {
  double x0 = 0, y0 = 0, x1 = 0, y1 = 0;
  bool empty = true;
  void add(double x, double y) {
    if (!std::isfinite(x) || !std::isfinite(y)) return;
    if (empty) {
      x0 = x1 = x;
      y0 = y1 = y;
      empty = false;
      return;
    }
    x0 = std::min(x0, x);
    x1 = std::max(x1, x);
    y0 = std::min(y0, y);
    y1 = std::max(y1, y);
  }
};

/// World metres to the plan's pixels (y up in the world, down on the page).
struct PlanScale {
  Box world;
  double scale = 1;  ///< px per metre
  double margin = 24;
  double width = 0, height = 0;
  double px(double x) const { return margin + (x - world.x0) * scale; }
  double py(double y) const { return margin + (world.y1 - y) * scale; }
};

PlanScale plan_scale(const Section& s, const std::vector<Drawn>& drawn) {
  Box core;  // what the plan is about: the site and the truth
  if (s.site) {
    for (const SiteBeacon& b : s.site->beacons) core.add(b.x_m, b.y_m);
    if (s.site->bounds) {
      core.add(s.site->bounds->min_x_m, s.site->bounds->min_y_m);
      core.add(s.site->bounds->max_x_m, s.site->bounds->max_y_m);
    }
    for (const SiteWall& w : s.site->walls) {
      core.add(w.x1_m, w.y1_m);
      core.add(w.x2_m, w.y2_m);
    }
  }
  for (std::size_t i = 0; i < s.truth.size(); ++i) core.add(s.truth.x(i), s.truth.y(i));
  Box all = core;
  for (const Drawn& d : drawn) {
    for (const TrackPoint* p : d.points) all.add(p->x_m, p->y_m);
  }
  PlanScale ps;
  if (all.empty) all.add(0, 0);
  if (core.empty) {
    ps.world = all;
  } else {
    // Tracks may wander far off (a poor radio model): the plan shows the site with a margin of
    // a quarter of its size (at least 2 m) and clips what lies beyond; the page counts it.
    const double pad = std::max(2.0, 0.25 * std::max(core.x1 - core.x0, core.y1 - core.y0));
    ps.world.x0 = std::max(all.x0, core.x0 - pad);
    ps.world.x1 = std::min(all.x1, core.x1 + pad);
    ps.world.y0 = std::max(all.y0, core.y0 - pad);
    ps.world.y1 = std::min(all.y1, core.y1 + pad);
    ps.world.empty = false;
  }
  const double w = std::max(1.0, ps.world.x1 - ps.world.x0),
               h = std::max(1.0, ps.world.y1 - ps.world.y0);
  ps.world.x1 = ps.world.x0 + w;
  ps.world.y1 = ps.world.y0 + h;
  const double max_w = 760, max_h = 620;
  ps.scale = std::min(max_w / w, max_h / h);
  ps.width = w * ps.scale + 2 * ps.margin;
  ps.height = h * ps.scale + 2 * ps.margin;
  return ps;
}

std::string path_d(const std::vector<std::pair<double, double>>& xy) {
  std::string d;
  d.reserve(xy.size() * 16);
  for (std::size_t i = 0; i < xy.size(); ++i) {
    d += i == 0 ? "M" : " L";
    d += num(xy[i].first, 1);
    d += ' ';
    d += num(xy[i].second, 1);
  }
  return d;
}

/// Chart geometry shared by the CDF and error-time charts.
struct Chart {
  double width = 640, height = 300;
  double left = 56, right = 16, top = 14, bottom = 40;
  double xmin = 0, xmax = 1, ymin = 0, ymax = 1;
  double px(double x) const { return left + (x - xmin) / (xmax - xmin) * (width - left - right); }
  double py(double y) const {
    return height - bottom - (y - ymin) / (ymax - ymin) * (height - top - bottom);
  }
};

void chart_axes(std::ostringstream& o, const Chart& c, const std::string& xlabel,
                const std::string& ylabel, double ystep, int ydecimals,
                const std::string& clip_id) {
  o << "<defs><clipPath id=\"" << clip_id << "\"><rect x=\"" << num(c.left) << "\" y=\""
    << num(c.top) << "\" width=\"" << num(c.width - c.left - c.right) << "\" height=\""
    << num(c.height - c.top - c.bottom) << "\"/></clipPath></defs>";
  const double xstep = nice_step(c.xmax - c.xmin, 8);
  for (double x = std::ceil(c.xmin / xstep) * xstep; x <= c.xmax + 1e-9; x += xstep) {
    o << "<line class=\"grid\" x1=\"" << num(c.px(x)) << "\" x2=\"" << num(c.px(x)) << "\" y1=\""
      << num(c.top) << "\" y2=\"" << num(c.height - c.bottom) << "\"/><text class=\"tick\" x=\""
      << num(c.px(x)) << "\" y=\"" << num(c.height - c.bottom + 14) << "\" text-anchor=\"middle\">"
      << num(x, xstep < 1 ? 1 : 0) << "</text>";
  }
  for (double y = c.ymin; y <= c.ymax + 1e-9; y += ystep) {
    o << "<line class=\"grid\" x1=\"" << num(c.left) << "\" x2=\"" << num(c.width - c.right)
      << "\" y1=\"" << num(c.py(y)) << "\" y2=\"" << num(c.py(y)) << "\"/><text class=\"tick\" x=\""
      << num(c.left - 6) << "\" y=\"" << num(c.py(y) + 4) << "\" text-anchor=\"end\">"
      << num(y, ydecimals) << "</text>";
  }
  o << "<text class=\"axis-label\" x=\"" << num((c.left + c.width - c.right) / 2) << "\" y=\""
    << num(c.height - 6) << "\" text-anchor=\"middle\">" << esc(xlabel)
    << "</text><text class=\"axis-label\" transform=\"translate(14 "
    << num((c.top + c.height - c.bottom) / 2) << ") rotate(-90)\" text-anchor=\"middle\">"
    << esc(ylabel) << "</text>";
}

double quantile(const std::vector<double>& sorted, double f) {
  if (sorted.empty()) return 0;
  const double rank = f * static_cast<double>(sorted.size() - 1);
  const auto lo = static_cast<std::size_t>(rank);
  const double frac = rank - static_cast<double>(lo);
  return lo + 1 < sorted.size() ? sorted[lo] + frac * (sorted[lo + 1] - sorted[lo]) : sorted.back();
}

/// Where the error axes end: past every method's p98 (and 1.2 x its p90); 0 without errors.
double error_axis_top(const std::vector<ErrorSeries>& series) {
  double top = 0;
  for (const ErrorSeries& s : series) {
    if (!s.sorted_m.empty()) {
      top = std::max(top, std::max(quantile(s.sorted_m, 0.98), 1.2 * quantile(s.sorted_m, 0.9)));
    }
  }
  return top;
}

void render_legend(std::ostringstream& o, const std::vector<std::string>& labels) {
  o << "<div class=\"legend\">";
  for (std::size_t i = 0; i < labels.size(); ++i) {
    o << "<span class=\"legend-item\" data-index=\"" << i << "\" data-label=\"" << esc(labels[i])
      << "\"><i style=\"background:" << colour(i) << "\"></i>" << esc(labels[i]) << "</span>";
  }
  o << "</div>";
}

void render_plan(std::ostringstream& o, const Section& s, const std::vector<Drawn>& drawn,
                 nlohmann::json& data) {
  const PlanScale ps = plan_scale(s, drawn);
  o << "<figure class=\"plan-figure\"><svg class=\"plan\" xmlns=\"http://www.w3.org/2000/svg\" "
       "viewBox=\"0 0 "
    << num(ps.width, 0) << " " << num(ps.height, 0) << "\" width=\"" << num(ps.width, 0)
    << "\" height=\"" << num(ps.height, 0) << "\" data-px-per-m=\"" << num(ps.scale, 4) << "\">";
  o << "<rect class=\"paper\" x=\"0\" y=\"0\" width=\"" << num(ps.width, 0) << "\" height=\""
    << num(ps.height, 0) << "\"/>";
  // A 1-2-5 metre grid with its scale bar.
  const double step = nice_step(std::max(ps.world.x1 - ps.world.x0, ps.world.y1 - ps.world.y0), 10);
  for (double x = std::ceil(ps.world.x0 / step) * step; x <= ps.world.x1 + 1e-9; x += step) {
    o << "<line class=\"grid\" x1=\"" << num(ps.px(x)) << "\" x2=\"" << num(ps.px(x)) << "\" y1=\""
      << num(ps.py(ps.world.y1)) << "\" y2=\"" << num(ps.py(ps.world.y0)) << "\"/>";
  }
  for (double y = std::ceil(ps.world.y0 / step) * step; y <= ps.world.y1 + 1e-9; y += step) {
    o << "<line class=\"grid\" x1=\"" << num(ps.px(ps.world.x0)) << "\" x2=\""
      << num(ps.px(ps.world.x1)) << "\" y1=\"" << num(ps.py(y)) << "\" y2=\"" << num(ps.py(y))
      << "\"/>";
  }
  o << "<g class=\"scale-bar\"><line x1=\"" << num(ps.margin) << "\" x2=\""
    << num(ps.margin + step * ps.scale) << "\" y1=\"" << num(ps.height - 8) << "\" y2=\""
    << num(ps.height - 8) << "\"/><text x=\"" << num(ps.margin + step * ps.scale + 6) << "\" y=\""
    << num(ps.height - 4) << "\">" << num(step, step < 1 ? 1 : 0) << " m</text></g>";
  if (s.site && s.site->bounds) {
    const SiteBounds& b = *s.site->bounds;
    o << "<rect class=\"bounds\" x=\"" << num(ps.px(b.min_x_m)) << "\" y=\""
      << num(ps.py(b.max_y_m)) << "\" width=\"" << num((b.max_x_m - b.min_x_m) * ps.scale)
      << "\" height=\"" << num((b.max_y_m - b.min_y_m) * ps.scale)
      << "\"><title>site bounds</title></rect>";
  }
  if (s.site) {
    for (const SiteWall& w : s.site->walls) {
      o << "<line class=\"wall\" x1=\"" << num(ps.px(w.x1_m)) << "\" y1=\"" << num(ps.py(w.y1_m))
        << "\" x2=\"" << num(ps.px(w.x2_m)) << "\" y2=\"" << num(ps.py(w.y2_m))
        << "\"><title>wall, " << num(w.attenuation_db, 1) << " dB</title></line>";
    }
  }
  std::size_t clipped = 0;
  const auto inside = [&ps](double x, double y) {
    return x >= ps.world.x0 && x <= ps.world.x1 && y >= ps.world.y0 && y <= ps.world.y1;
  };
  if (!s.truth.empty()) {
    const std::vector<std::size_t> idx = thin(s.truth.size(), kMaxDrawnPointsPerTrack);
    std::vector<std::pair<double, double>> xy;
    nlohmann::json t = nlohmann::json::array(), x = nlohmann::json::array(),
                   y = nlohmann::json::array();
    for (std::size_t i : idx) {
      xy.emplace_back(ps.px(s.truth.x(i)), ps.py(s.truth.y(i)));
      t.push_back(round_to(s.truth.t(i), 3));
      x.push_back(round_to(xy.back().first, 1));
      y.push_back(round_to(xy.back().second, 1));
    }
    o << "<path class=\"truth\" data-vertices=\"" << xy.size() << "\" d=\"" << path_d(xy)
      << "\"><title>ground truth</title></path>";
    data["truth"] = {{"t", t}, {"x", x}, {"y", y}};
  }
  // Particle clouds, hidden until the slider reaches them.
  nlohmann::json snaps = nlohmann::json::array();
  for (std::size_t k = 0; k < s.particles.size(); ++k) {
    const ParticleSnapshot& p = s.particles[k];
    o << "<g class=\"particles\" data-index=\"" << k << "\" data-t=\"" << num(p.t_s, 3)
      << "\" style=\"display:none\">";
    for (const auto& [x, y] : p.xy_m) {
      o << "<circle cx=\"" << num(ps.px(static_cast<double>(x)), 1) << "\" cy=\"" << num(ps.py(static_cast<double>(y)), 1)
        << "\" r=\"1.3\"/>";
    }
    o << "</g>";
    snaps.push_back(round_to(p.t_s, 3));
  }
  data["particles_t"] = snaps;
  bool decimated = false;
  nlohmann::json tracks = nlohmann::json::array();
  for (std::size_t k = 0; k < s.tracks.size(); ++k) {
    const Drawn& d = drawn[k];
    const std::vector<std::size_t> idx = thin(d.points.size(), kMaxDrawnPointsPerTrack);
    decimated = decimated || idx.size() < d.points.size();
    std::vector<std::pair<double, double>> xy;
    nlohmann::json t = nlohmann::json::array(), x = nlohmann::json::array(),
                   y = nlohmann::json::array(), e = nlohmann::json::array(),
                   st = nlohmann::json::array();
    for (std::size_t i : idx) {
      const TrackPoint& p = *d.points[i];
      xy.emplace_back(ps.px(p.x_m), ps.py(p.y_m));
      t.push_back(round_to(p.t_s, 3));
      x.push_back(round_to(xy.back().first, 1));
      y.push_back(round_to(xy.back().second, 1));
      if (std::isfinite(d.errors[i])) {
        e.push_back(round_to(d.errors[i], 3));
      } else {
        e.push_back(nullptr);
      }
      st.push_back(to_string(p.status));
    }
    for (const TrackPoint* p : d.points) clipped += !inside(p->x_m, p->y_m);
    o << "<path class=\"track\" data-index=\"" << k << "\" data-label=\"" << esc(s.tracks[k].label)
      << "\" data-vertices=\"" << xy.size() << "\" data-points=\"" << d.points.size()
      << "\" stroke=\"" << colour(k) << "\" d=\"" << path_d(xy) << "\"/>";
    tracks.push_back(
        {{"label", s.tracks[k].label}, {"t", t}, {"x", x}, {"y", y}, {"e", e}, {"s", st}});
  }
  data["tracks"] = tracks;
  if (s.site) {
    for (const SiteBeacon& b : s.site->beacons) {
      if (!inside(b.x_m, b.y_m)) continue;
      o << "<g class=\"beacon\" data-id=\"" << esc(b.id) << "\"><rect x=\"" << num(ps.px(b.x_m) - 4)
        << "\" y=\"" << num(ps.py(b.y_m) - 4) << "\" width=\"8\" height=\"8\"/><text x=\""
        << num(ps.px(b.x_m) + 6) << "\" y=\"" << num(ps.py(b.y_m) - 6) << "\">" << esc(b.id)
        << "</text><title>beacon " << esc(b.id) << " (" << num(b.x_m) << ", " << num(b.y_m)
        << ") m</title></g>";
    }
  }
  // Slider markers: the truth and each track at the slider's time.
  if (!s.truth.empty())
    o << "<circle class=\"marker truth-marker\" r=\"5\" cx=\"-20\" cy=\"-20\"/>";
  for (std::size_t k = 0; k < s.tracks.size(); ++k) {
    o << "<circle class=\"marker track-marker\" data-index=\"" << k
      << "\" r=\"5\" cx=\"-20\" cy=\"-20\" fill=\"" << colour(k) << "\"/>";
  }
  o << "<circle class=\"hover-ring\" r=\"7\" cx=\"-20\" cy=\"-20\"/></svg>";
  std::vector<std::string> labels;
  for (const Track& t : s.tracks) labels.push_back(t.label);
  o << "<figcaption>";
  render_legend(o, labels);
  o << "<div class=\"controls\"><label>time <input type=\"range\" class=\"slider\" min=\"0\" "
       "max=\"1000\" value=\"1000\"></label> <span class=\"slider-time\"></span>";
  if (!s.particles.empty()) {
    o << " <label><input type=\"checkbox\" class=\"show-particles\" checked> particles ("
      << s.particles.size() << " snapshots, at most " << kMaxParticlesPerSnapshot
      << " particles each)</label>";
  }
  o << "</div><div class=\"tooltip\" hidden></div>";
  o << "<p class=\"note\">Grid " << num(step, step < 1 ? 1 : 0) << " m. ";
  if (!s.truth.empty()) {
    o << "Black: the ground truth. Each track is drawn over the truth's time span (its position "
         "estimates only). ";
  }
  o << "Hover a track for its time, error and status; the slider moves the markers in time.";
  if (decimated) {
    o << " <strong class=\"decimated\">Tracks longer than " << kMaxDrawnPointsPerTrack
      << " points are drawn decimated (evenly, first and last kept); the statistics and CDFs use "
         "every point.</strong>";
  }
  if (clipped)
    o << " <span class=\"clipped\">" << clipped << " estimates lie outside the drawn area.</span>";
  o << "</p></figcaption></figure>";
}

void render_cdf(std::ostringstream& o, const std::vector<ErrorSeries>& series,
                std::size_t section) {
  Chart c;
  const double top = error_axis_top(series);
  c.xmax = top > 0 ? std::ceil(top / nice_step(top, 8)) * nice_step(top, 8) : 1;
  const std::string clip = "cdf-clip-" + std::to_string(section);
  o << "<figure><svg class=\"cdf\" xmlns=\"http://www.w3.org/2000/svg\" viewBox=\"0 0 "
    << num(c.width, 0) << " " << num(c.height, 0) << "\" width=\"" << num(c.width, 0)
    << "\" height=\"" << num(c.height, 0) << "\" data-y0=\"" << num(c.py(0), 1) << "\" data-y1=\""
    << num(c.py(1), 1) << "\">";
  chart_axes(o, c, "position error [m]", "fraction of estimates", 0.25, 2, clip);
  std::vector<std::string> labels;
  for (std::size_t k = 0; k < series.size(); ++k) {
    const std::vector<double>& v = series[k].sorted_m;
    labels.push_back(series[k].label);
    if (v.empty()) continue;
    const std::size_t n = v.size();
    std::vector<std::pair<double, double>> xy{{c.px(v.front()), c.py(0)}};
    // The empirical CDF's steps, thinned to at most 600 vertices; the last one at F = 1.
    const std::vector<std::size_t> idx = thin(n, 600);
    for (std::size_t i : idx) {
      xy.emplace_back(c.px(v[i]), c.py(static_cast<double>(i + 1) / static_cast<double>(n)));
    }
    o << "<path class=\"cdf-line\" clip-path=\"url(#" << clip << ")\" data-index=\"" << k
      << "\" data-label=\"" << esc(series[k].label) << "\" data-n=\"" << n << "\" stroke=\""
      << colour(k) << "\" d=\"" << path_d(xy) << "\"/>";
    for (double f : {0.5, 0.75, 0.9}) {
      const double q = quantile(v, f);
      if (q > c.xmax) continue;
      o << "<circle class=\"quantile\" data-index=\"" << k << "\" data-fraction=\"" << f
        << "\" cx=\"" << num(c.px(q), 1) << "\" cy=\"" << num(c.py(f), 1) << "\" r=\"3.5\" fill=\""
        << colour(k) << "\"><title>" << esc(series[k].label) << ": p" << static_cast<int>(f * 100)
        << " = " << num(q, 3) << " m</title></circle>";
    }
  }
  for (double f : {0.5, 0.75, 0.9}) {
    o << "<text class=\"tick\" x=\"" << num(c.width - c.right - 2) << "\" y=\"" << num(c.py(f) - 3)
      << "\" text-anchor=\"end\">p" << static_cast<int>(f * 100) << "</text>";
  }
  o << "</svg><figcaption>";
  render_legend(o, labels);
  o << "<p class=\"note\">Error CDF per method; dots mark p50, p75 and p90. The axis ends at "
    << num(c.xmax, 1)
    << " m; longer tails run off it (the table has the maximum).</p></figcaption></figure>";
}

void render_error_time(std::ostringstream& o, const Section& s, const std::vector<Drawn>& drawn,
                       double ymax, std::size_t section) {
  Chart c;
  c.xmin = s.truth.start_s();
  c.xmax = std::max(s.truth.end_s(), c.xmin + 1);
  c.ymax = ymax > 0 ? ymax : 1;
  const std::string clip = "et-clip-" + std::to_string(section);
  o << "<figure><svg class=\"error-time\" xmlns=\"http://www.w3.org/2000/svg\" viewBox=\"0 0 "
    << num(c.width, 0) << " " << num(c.height, 0) << "\" width=\"" << num(c.width, 0)
    << "\" height=\"" << num(c.height, 0) << "\">";
  chart_axes(o, c, "time [s]", "error [m]", nice_step(c.ymax, 5), 1, clip);
  for (std::size_t k = 0; k < drawn.size(); ++k) {
    const std::vector<std::size_t> idx = thin(drawn[k].points.size(), kMaxDrawnPointsPerTrack);
    std::vector<std::pair<double, double>> xy;
    for (std::size_t i : idx)
      xy.emplace_back(c.px(drawn[k].points[i]->t_s), c.py(drawn[k].errors[i]));
    if (xy.empty()) continue;
    o << "<path class=\"error-line\" clip-path=\"url(#" << clip << ")\" data-index=\"" << k
      << "\" data-label=\"" << esc(s.tracks[k].label) << "\" stroke=\"" << colour(k) << "\" d=\""
      << path_d(xy) << "\"/>";
  }
  o << "</svg><figcaption><p class=\"note\">Error against time (the y axis is the "
       "CDF's).</p></figcaption></figure>";
}

void render_table(std::ostringstream& o, const Table& t, const char* cls) {
  o << "<table class=\"" << cls << "\"><thead><tr>";
  for (const std::string& h : t.header) o << "<th>" << esc(h) << "</th>";
  o << "</tr></thead><tbody>";
  for (const auto& row : t.rows) {
    o << "<tr>";
    for (const std::string& cell : row) o << "<td>" << esc(cell) << "</td>";
    o << "</tr>";
  }
  o << "</tbody></table>";
}

Table stats_table(const std::vector<ErrorSeries>& series) {
  Table t;
  t.header = {"method", "n", "mean [m]", "std [m]", "p50 [m]", "p75 [m]", "p90 [m]", "max [m]"};
  for (const ErrorSeries& s : series) {
    if (s.sorted_m.empty()) {
      t.rows.push_back({s.label, "0", "-", "-", "-", "-", "-", "-"});
      continue;
    }
    std::vector<Real> v(s.sorted_m.begin(), s.sorted_m.end());
    const nlohmann::json j = stats_to_json(summarize(v), "m");
    t.rows.push_back({s.label, std::to_string(j["n"].get<long long>()),
                      num(j["mean_m"].get<double>(), 3), num(j["std_m"].get<double>(), 3),
                      num(j["p50_m"].get<double>(), 3), num(j["p75_m"].get<double>(), 3),
                      num(j["p90_m"].get<double>(), 3), num(j["max_m"].get<double>(), 3)});
  }
  return t;
}

void render_bars(std::ostringstream& o, const BarGroup& g) {
  const double row_h = 40, label_w = 330, bar_w = 300, width = label_w + bar_w + 170;
  o << "<h3>" << esc(g.title)
    << "</h3><svg class=\"bars\" xmlns=\"http://www.w3.org/2000/svg\" viewBox=\"0 0 "
    << num(width, 0) << " " << num(row_h * static_cast<double>(g.bars.size()) + 8, 0)
    << "\" width=\"" << num(width, 0) << "\" height=\""
    << num(row_h * static_cast<double>(g.bars.size()) + 8, 0) << "\">";
  for (std::size_t i = 0; i < g.bars.size(); ++i) {
    const Bar& b = g.bars[i];
    const double y = 4 + row_h * static_cast<double>(i);
    const double top = std::max(std::fabs(b.value), b.peer ? std::fabs(*b.peer) : 0.0);
    const double len = top > 0 ? bar_w * std::fabs(b.value) / top : 0;
    const char* standing = !b.peer ? "no-peer"
                           : (b.higher_is_better ? b.value >= *b.peer : b.value <= *b.peer)
                               ? "ahead"
                               : "behind";
    std::string metric = b.metric;
    if (metric.size() > 52) metric = metric.substr(0, 50) + "…";
    o << "<g class=\"bar-row\" data-metric=\"" << esc(b.metric) << "\"><title>" << esc(b.metric)
      << " — " << esc(b.protocol) << "</title><text class=\"bar-label\" x=\"0\" y=\"" << num(y + 15)
      << "\">" << esc(metric) << "</text><rect class=\"bar ours " << standing
      << "\" x=\"" << num(label_w) << "\" y=\"" << num(y + 3) << "\" width=\"" << num(len)
      << "\" height=\"14\"/>";
    o << "<text class=\"bar-value\" x=\"" << num(label_w + bar_w + 8) << "\" y=\"" << num(y + 15)
      << "\">ours " << num(b.value, 3) << " " << esc(b.unit) << "</text>";
    if (b.peer) {
      const double plen = top > 0 ? bar_w * std::fabs(*b.peer) / top : 0;
      o << "<rect class=\"bar peer\" x=\"" << num(label_w) << "\" y=\"" << num(y + 20)
        << "\" width=\"" << num(plen) << "\" height=\"14\"/><text class=\"bar-value\" x=\""
        << num(label_w + bar_w + 8) << "\" y=\"" << num(y + 32) << "\">peer " << num(*b.peer, 3)
        << " " << esc(b.unit) << "</text>";
    }
    o << "<text class=\"bar-note\" x=\"0\" y=\"" << num(y + 31) << "\">"
      << (b.higher_is_better ? "higher" : "lower") << " is better"
      << (b.peer ? "" : "; no peer figure") << "</text></g>";
  }
  o << "</svg>";
}

// The page's behaviour: the slider, hover read-outs, legend toggles. No network, no globals
// beyond this function's.
const char* const kScript = R"JS(
(function () {
  function lastAtOrBefore(ts, t) {
    var lo = 0, hi = ts.length - 1, k = -1;
    while (lo <= hi) { var m = (lo + hi) >> 1; if (ts[m] <= t) { k = m; lo = m + 1; } else { hi = m - 1; } }
    return k;
  }
  document.querySelectorAll('section.report-section').forEach(function (sec) {
    var holder = sec.querySelector('script.section-data');
    if (!holder) return;
    var data = JSON.parse(holder.textContent);
    var plan = sec.querySelector('svg.plan');
    if (!plan) return;
    var tracks = data.tracks || [];
    var t0 = Infinity, t1 = -Infinity;
    var spans = tracks.map(function (tr) { return tr.t; });
    if (data.truth) spans.push(data.truth.t);
    spans.forEach(function (ts) { if (ts.length) { t0 = Math.min(t0, ts[0]); t1 = Math.max(t1, ts[ts.length - 1]); } });
    if (!isFinite(t0)) { t0 = 0; t1 = 1; }
    var slider = sec.querySelector('input.slider');
    var label = sec.querySelector('.slider-time');
    var showParticles = sec.querySelector('input.show-particles');
    var clouds = plan.querySelectorAll('g.particles');
    var hidden = {};
    function place(t) {
      label.textContent = 't = ' + t.toFixed(1) + ' s';
      tracks.forEach(function (tr, k) {
        var m = plan.querySelector('circle.track-marker[data-index="' + k + '"]');
        var i = lastAtOrBefore(tr.t, t);
        if (i < 0 || hidden[k]) { m.setAttribute('cx', -20); m.setAttribute('cy', -20); return; }
        m.setAttribute('cx', tr.x[i]); m.setAttribute('cy', tr.y[i]);
      });
      if (data.truth) {
        var tm = plan.querySelector('circle.truth-marker');
        var j = lastAtOrBefore(data.truth.t, t);
        if (j >= 0) { tm.setAttribute('cx', data.truth.x[j]); tm.setAttribute('cy', data.truth.y[j]); }
      }
      var c = lastAtOrBefore(data.particles_t || [], t);
      clouds.forEach(function (g, k) {
        g.style.display = (k === c && (!showParticles || showParticles.checked)) ? '' : 'none';
      });
    }
    function sliderTime() { return t0 + (t1 - t0) * slider.value / 1000; }
    slider.addEventListener('input', function () { place(sliderTime()); });
    if (showParticles) showParticles.addEventListener('change', function () { place(sliderTime()); });
    place(sliderTime());
    sec.querySelectorAll('.legend-item').forEach(function (item) {
      item.addEventListener('click', function () {
        var k = +item.dataset.index;
        hidden[k] = !hidden[k];
        item.classList.toggle('off', !!hidden[k]);
        sec.querySelectorAll('[data-index="' + k + '"]').forEach(function (el) {
          if (el.classList.contains('legend-item') || el.tagName === 'g') return;
          el.style.visibility = hidden[k] ? 'hidden' : '';
        });
        place(sliderTime());
      });
    });
    var tip = sec.querySelector('.tooltip');
    var ring = plan.querySelector('circle.hover-ring');
    plan.addEventListener('mousemove', function (ev) {
      var ctm = plan.getScreenCTM();
      if (!ctm) return;
      var pt = plan.createSVGPoint(); pt.x = ev.clientX; pt.y = ev.clientY;
      var p = pt.matrixTransform(ctm.inverse());
      var best = null, bestD = 100;
      tracks.forEach(function (tr, k) {
        if (hidden[k]) return;
        for (var i = 0; i < tr.x.length; i++) {
          var dx = tr.x[i] - p.x, dy = tr.y[i] - p.y, d = dx * dx + dy * dy;
          if (d < bestD) { bestD = d; best = [k, i]; }
        }
      });
      if (!best) { tip.hidden = true; ring.setAttribute('cx', -20); return; }
      var tr = tracks[best[0]], i = best[1];
      ring.setAttribute('cx', tr.x[i]); ring.setAttribute('cy', tr.y[i]);
      tip.textContent = tr.label + ' · t = ' + tr.t[i].toFixed(2) + ' s' +
          (tr.e[i] === null ? '' : ' · error ' + tr.e[i].toFixed(2) + ' m') + ' · ' + tr.s[i];
      tip.hidden = false;
    });
    plan.addEventListener('mouseleave', function () { tip.hidden = true; ring.setAttribute('cx', -20); });
  });
})();
)JS";

const char* const kStyle = R"CSS(
body { font: 14px/1.45 system-ui, sans-serif; color: #1d1d1d; margin: 24px auto; max-width: 1100px; padding: 0 16px; }
h1 { font-size: 24px; } h2 { font-size: 19px; border-top: 1px solid #ccc; padding-top: 14px; margin-top: 28px; }
h3 { font-size: 15px; margin: 18px 0 4px; }
figure { margin: 12px 0; } svg { max-width: 100%; height: auto; display: block; }
.paper { fill: #fff; stroke: #bbb; } .grid { stroke: #eee; stroke-width: 1; }
.bounds { fill: #f4f8fb; stroke: #8aa; stroke-dasharray: 5 3; } .wall { stroke: #333; stroke-width: 3; }
.beacon rect { fill: #ffcc33; stroke: #7a5a00; } .beacon text { font-size: 10px; fill: #5a4200; }
.truth { fill: none; stroke: #000; stroke-width: 2; stroke-dasharray: 6 3; }
.track, .cdf-line, .error-line { fill: none; stroke-width: 1.6; stroke-linejoin: round; }
.particles circle { fill: #7f3c8d; opacity: 0.35; }
.marker { stroke: #fff; stroke-width: 1.5; } .truth-marker { fill: #000; }
.hover-ring { fill: none; stroke: #000; stroke-width: 1.5; }
.scale-bar line { stroke: #333; stroke-width: 2; } .scale-bar text, .tick { font-size: 11px; fill: #555; }
.axis-label { font-size: 12px; fill: #333; }
.legend { display: flex; flex-wrap: wrap; gap: 4px 14px; margin: 6px 0; }
.legend-item { cursor: pointer; user-select: none; } .legend-item.off { opacity: 0.35; }
.legend-item i { display: inline-block; width: 18px; height: 4px; margin: 0 6px 3px 0; vertical-align: middle; }
.controls { margin: 4px 0; } .slider { width: 360px; vertical-align: middle; }
.tooltip { font: 12px monospace; background: #222; color: #fff; padding: 3px 7px; display: inline-block; border-radius: 3px; }
.tooltip[hidden] { display: none; }
.note { color: #555; font-size: 12.5px; } .decimated { color: #8a4b00; }
table { border-collapse: collapse; margin: 10px 0; font-size: 13px; }
th, td { border-bottom: 1px solid #ddd; padding: 3px 10px; text-align: right; }
th:first-child, td:first-child { text-align: left; }
.bar.ours.ahead { fill: #009e73; } .bar.ours.behind { fill: #d55e00; } .bar.ours.no-peer { fill: #56b4e9; } .bar.peer { fill: #aaa; }
.bar-label { font-size: 12px; } .bar-value, .bar-note { font-size: 11px; fill: #555; }
)CSS";

void render_section(std::ostringstream& o, const Section& s, std::size_t index) {
  o << "<section class=\"report-section\" id=\"section-" << index << "\"><h2>" << esc(s.title)
    << "</h2>";
  for (const std::string& p : s.paragraphs) o << "<p>" << esc(p) << "</p>";
  std::vector<Drawn> drawn;
  for (const Track& t : s.tracks) drawn.push_back(drawable(t, s.truth));
  nlohmann::json data = nlohmann::json::object();
  if (s.site || !s.tracks.empty()) render_plan(o, s, drawn, data);
  std::vector<ErrorSeries> series = s.cdf;
  if (series.empty() && !s.truth.empty()) {
    for (std::size_t k = 0; k < s.tracks.size(); ++k) {
      ErrorSeries e{s.tracks[k].label, drawn[k].errors};
      std::sort(e.sorted_m.begin(), e.sorted_m.end());
      series.push_back(std::move(e));
    }
  }
  if (!series.empty()) {
    render_cdf(o, series, index);
    const double top = error_axis_top(series);
    if (!s.truth.empty() && !s.tracks.empty()) render_error_time(o, s, drawn, top, index);
    render_table(o, stats_table(series), "stats");
  }
  if (s.extra_table) render_table(o, *s.extra_table, "extra");
  for (const BarGroup& g : s.bars) render_bars(o, g);
  if (!data.empty())
    o << "<script type=\"application/json\" class=\"section-data\">" << json_for_script(data)
      << "</script>";
  o << "</section>\n";
}

}  // namespace

Section log_section(std::string title, const Site& site, const EventLog& log,
                    std::vector<Track> tracks) {
  Section s;
  s.title = std::move(title);
  s.site = site;
  s.truth = TruthTrack::of(log);
  s.tracks = std::move(tracks);
  return s;
}

std::function<void(const fusion::Localizer&)> particle_recorder(
    std::size_t every, std::vector<ParticleSnapshot>* out) {
  auto count = std::make_shared<std::size_t>(0);
  return [every = std::max<std::size_t>(1, every), out, count](const fusion::Localizer& engine) {
    if (engine.back_end() != fusion::BackEnd::kPf) return;
    if ((*count)++ % every != 0) return;
    const fusion::ParticleFilter& pf = engine.particle_filter();
    const std::size_t n = pf.size();
    if (n == 0) return;
    ParticleSnapshot snap;
    snap.t_s = engine.estimate().t.seconds();
    const std::size_t m = std::min(n, kMaxParticlesPerSnapshot);
    for (std::size_t k = 0; k < m; ++k) {
      const std::size_t i = k * n / m;
      snap.xy_m.emplace_back(static_cast<float>(pf.buffers().x_m[i]),
                             static_cast<float>(pf.buffers().y_m[i]));
    }
    out->push_back(std::move(snap));
  };
}

std::string render_html(const Report& r) {
  std::ostringstream o;
  o << "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><meta name=\"viewport\" "
       "content=\"width=device-width, initial-scale=1\"><title>"
    << esc(r.title) << "</title><style>" << kStyle << "</style></head><body><h1>" << esc(r.title)
    << "</h1>";
  for (const std::string& p : r.paragraphs) o << "<p>" << esc(p) << "</p>";
  if (r.sections.size() > 1) {
    o << "<nav><ul>";
    for (std::size_t i = 0; i < r.sections.size(); ++i) {
      o << "<li><a href=\"#section-" << i << "\">" << esc(r.sections[i].title) << "</a></li>";
    }
    o << "</ul></nav>";
  }
  for (std::size_t i = 0; i < r.sections.size(); ++i) render_section(o, r.sections[i], i);
  o << "<footer class=\"note\">Generated by indoorfuse; self-contained (no network "
       "access).</footer><script>"
    << kScript << "</script></body></html>\n";
  return o.str();
}

void write_html(const std::string& path, const Report& report) {
  OutputFile out(path);
  out.stream() << render_html(report);
  out.commit();
}

}  // namespace indoorfuse::host::report
