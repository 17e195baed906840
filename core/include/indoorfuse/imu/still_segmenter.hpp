// Still-period detection on a 3-axis stream (accelerometer or gyroscope).
//
// A sample is "still" when the last `window_samples` samples (this one included) have a
// standard deviation below `std_threshold` on every axis. Consecutive still samples form a
// segment, which starts at the first sample of the first still window; the segment closes at
// the first sample that is not still (or at flush()) and is reported if it holds at least
// `min_segment_samples` samples. Segment means feed the static calibrations of seed
// section 4.1 (accelerometer poses, eq. 19-20; gyroscope bias, eq. 22).
#pragma once

#include <cstddef>
#include <cstdint>

#include "indoorfuse/base/compensated_sum.hpp"
#include "indoorfuse/base/real.hpp"
#include "indoorfuse/base/status.hpp"
#include "indoorfuse/base/time.hpp"
#include "indoorfuse/base/vec3.hpp"

namespace indoorfuse::imu {

constexpr std::size_t kMaxStillWindow = 256;

struct StillSegmenterConfig {
  std::size_t window_samples = 50;      ///< 0.5 s at 100 Hz.
  Real std_threshold = Real(0.1);       ///< Per-axis standard deviation bound, signal units.
  std::size_t min_segment_samples = 100;

  [[nodiscard]] Status validate() const;
};

struct StillSegment {
  std::uint64_t first_index = 0;  ///< Index of the first sample in the segment.
  std::uint64_t last_index = 0;   ///< Index of the last sample (inclusive).
  Timestamp t_start;
  Timestamp t_end;
  std::size_t count = 0;
  Vec3 mean;
};

class StillSegmenter {
 public:
  explicit StillSegmenter(const StillSegmenterConfig& config = {});

  /// Feeds the next sample. kNonFiniteInput / kTimeNotMonotonic refuse it (state unchanged).
  /// On kOk, segment_ready() tells whether a segment closed with this sample.
  [[nodiscard]] Status update(const Vec3& sample, Timestamp t);
  /// Closes an open segment at the end of the stream.
  void flush();

  bool segment_ready() const { return ready_; }
  /// The segment that closed last; consumes the ready flag.
  StillSegment take_segment();
  /// Whether the latest sample was still.
  bool still() const { return in_segment_; }

 private:
  bool window_is_still() const;
  void close_segment();

  StillSegmenterConfig config_;
  bool config_ok_;
  Vec3 window_[kMaxStillWindow];
  Timestamp window_t_[kMaxStillWindow];
  std::size_t head_ = 0;  // next write position
  std::size_t filled_ = 0;
  std::uint64_t index_ = 0;  // index of the next sample
  Timestamp last_t_;
  bool in_segment_ = false;
  bool ready_ = false;
  StillSegment open_;
  CompensatedSum sum_[3];
  StillSegment done_;
};

}  // namespace indoorfuse::imu
