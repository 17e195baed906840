#include "indoorfuse/imu/still_segmenter.hpp"

#include <cmath>

namespace indoorfuse::imu {

Status StillSegmenterConfig::validate() const {
  if (window_samples < 2 || window_samples > kMaxStillWindow) return Status::kInvalidConfig;
  if (!is_finite(std_threshold) || !(std_threshold > Real(0))) return Status::kInvalidConfig;
  if (min_segment_samples < window_samples) return Status::kInvalidConfig;
  return Status::kOk;
}

StillSegmenter::StillSegmenter(const StillSegmenterConfig& config)
    : config_(config), config_ok_(config.validate() == Status::kOk) {}

bool StillSegmenter::window_is_still() const {
  if (filled_ < config_.window_samples) return false;
  const std::size_t n = config_.window_samples;
  // Two passes over the window: exact enough in float for a 9.8 m/s^2 mean and mg noise.
  Vec3 mean{};
  for (std::size_t i = 0; i < n; ++i) mean += window_[i];
  mean = mean * (Real(1) / static_cast<Real>(n));
  Real var[3] = {0, 0, 0};
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3 d = window_[i] - mean;
    var[0] += d.x * d.x;
    var[1] += d.y * d.y;
    var[2] += d.z * d.z;
  }
  const Real limit = config_.std_threshold * config_.std_threshold * static_cast<Real>(n - 1);
  return var[0] < limit && var[1] < limit && var[2] < limit;
}

Status StillSegmenter::update(const Vec3& sample, Timestamp t) {
  if (!config_ok_) return Status::kInvalidConfig;
  if (!sample.finite()) return Status::kNonFiniteInput;
  if (index_ > 0 && t < last_t_) return Status::kTimeNotMonotonic;
  ready_ = false;
  const std::size_t n = config_.window_samples;
  window_[head_] = sample;
  window_t_[head_] = t;
  head_ = (head_ + 1) % n;
  if (filled_ < n) ++filled_;
  last_t_ = t;
  const std::uint64_t index = index_++;

  const bool still = window_is_still();
  if (still && !in_segment_) {
    // The segment starts with the oldest sample of this first still window (at head_).
    in_segment_ = true;
    open_ = StillSegment{};
    open_.first_index = index + 1 - n;
    open_.t_start = window_t_[head_];
    for (CompensatedSum& s : sum_) s = CompensatedSum{};
    for (std::size_t i = 0; i < n; ++i) {
      sum_[0].add(window_[i].x);
      sum_[1].add(window_[i].y);
      sum_[2].add(window_[i].z);
    }
    open_.count = n;
  } else if (still) {
    sum_[0].add(sample.x);
    sum_[1].add(sample.y);
    sum_[2].add(sample.z);
    ++open_.count;
  } else if (in_segment_) {
    close_segment();
    return Status::kOk;
  }
  if (in_segment_) {
    open_.last_index = index;
    open_.t_end = t;
  }
  return Status::kOk;
}

void StillSegmenter::close_segment() {
  in_segment_ = false;
  if (open_.count < config_.min_segment_samples) return;
  const Real inv = Real(1) / static_cast<Real>(open_.count);
  open_.mean = Vec3{sum_[0].value() * inv, sum_[1].value() * inv, sum_[2].value() * inv};
  done_ = open_;
  ready_ = true;
}

void StillSegmenter::flush() {
  ready_ = false;
  if (in_segment_) close_segment();
}

StillSegment StillSegmenter::take_segment() {
  ready_ = false;
  return done_;
}

}  // namespace indoorfuse::imu
