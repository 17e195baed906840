// Pedestrian dead reckoning (seed report section 4.5, the seed's MobileUser): from a start
// position, each step moves the walker by its length along the heading,
//   x += L cos(psi),  y += L sin(psi)    (ENU, psi anticlockwise from east).
// The history of steps goes to an optional caller-provided buffer (oldest overwritten).
#pragma once

#include <cstddef>
#include <cstdint>

#include "indoorfuse/base/matrix.hpp"
#include "indoorfuse/base/real.hpp"
#include "indoorfuse/base/span.hpp"
#include "indoorfuse/base/status.hpp"
#include "indoorfuse/base/time.hpp"

namespace indoorfuse::pdr {

struct StepRecord {
  Timestamp t;
  Real length_m = 0;
  Real heading_rad = 0;
  Vec2 position_m;  ///< Position after the step.
};

class DeadReckoner {
 public:
  /// history may be empty (no history kept); it is used as a ring buffer.
  explicit DeadReckoner(Vec2 start_m = {}, Span<StepRecord> history = {});

  /// Applies one step. Refuses non-finite or negative length, non-finite heading and time
  /// going backwards, leaving the position unchanged.
  [[nodiscard]] Status add_step(Timestamp t, Real length_m, Real heading_rad);

  Vec2 position_m() const { return position_m_; }
  std::uint32_t steps() const { return steps_; }
  Real distance_m() const { return distance_m_; }
  /// The latest step; kNoData before the first.
  [[nodiscard]] Status last_step(StepRecord* record) const;
  /// Records kept in the history buffer, oldest first: record(i) for i < history_size().
  std::size_t history_size() const;
  const StepRecord& history(std::size_t i) const;
  void reset(Vec2 start_m);

 private:
  Vec2 position_m_;
  Span<StepRecord> history_;
  StepRecord last_;
  std::uint32_t steps_ = 0;
  Real distance_m_ = 0;
};

}  // namespace indoorfuse::pdr
