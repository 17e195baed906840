#include "indoorfuse/host/eval/truth.hpp"

#include <algorithm>

namespace indoorfuse::host {

TruthTrack TruthTrack::of(const std::vector<LogEvent>& events) {
  TruthTrack tt;
  for (const LogEvent& e : events) {
    if (e.type != EventType::kTruthPos) continue;
    tt.t_.push_back(e.t_s);
    tt.x_.push_back(e.v[0]);
    tt.y_.push_back(e.v[1]);
  }
  return tt;
}

bool TruthTrack::at(double ts, double* px, double* py) const {
  if (t_.empty() || ts < t_.front() || ts > t_.back()) return false;
  const std::size_t i = static_cast<std::size_t>(std::lower_bound(t_.begin(), t_.end(), ts) - t_.begin());
  if (i == 0) {
    *px = x_[0];
    *py = y_[0];
    return true;
  }
  const double f = (ts - t_[i - 1]) / std::max(1e-12, t_[i] - t_[i - 1]);
  *px = x_[i - 1] + f * (x_[i] - x_[i - 1]);
  *py = y_[i - 1] + f * (y_[i] - y_[i - 1]);
  return true;
}

}  // namespace indoorfuse::host
