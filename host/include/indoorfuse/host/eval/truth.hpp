// Ground truth as a track: the truth_pos events of a log (or of an imported recording), in time
// order, interpolated linearly between them. The one place where the truth at a time is
// computed: replay's start, scoring and the accuracy protocols use it.
#pragma once

#include <vector>

#include "indoorfuse/host/io/event_log.hpp"

namespace indoorfuse::host {

class TruthTrack {
 public:
  /// The truth_pos events of `events` (already in time order, as logs are).
  static TruthTrack of(const std::vector<LogEvent>& events);
  static TruthTrack of(const EventLog& log) { return of(log.events); }

  bool empty() const { return t_.empty(); }
  std::size_t size() const { return t_.size(); }
  double t(std::size_t i) const { return t_[i]; }
  double x(std::size_t i) const { return x_[i]; }
  double y(std::size_t i) const { return y_[i]; }
  double start_s() const { return t_.front(); }
  double end_s() const { return t_.back(); }

  /// The position at `t_s` (linear between the truth points around it); false outside the
  /// truth's time span. Two points at the same time: the earlier one's position up to it.
  bool at(double t_s, double* x_m, double* y_m) const;

 private:
  std::vector<double> t_, x_, y_;
};

}  // namespace indoorfuse::host
