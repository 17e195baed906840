#include "indoorfuse/pdr/dead_reckoner.hpp"

#include <cmath>

namespace indoorfuse::pdr {

DeadReckoner::DeadReckoner(Vec2 start_m, Span<StepRecord> history)
    : position_m_(start_m), history_(history) {}

Status DeadReckoner::add_step(Timestamp t, Real length_m, Real heading_rad) {
  if (!is_finite(length_m) || !is_finite(heading_rad)) return Status::kNonFiniteInput;
  if (length_m < 0) return Status::kInvalidArgument;
  if (steps_ > 0 && t < last_.t) return Status::kTimeNotMonotonic;
  position_m_ += Vec2{length_m * std::cos(heading_rad), length_m * std::sin(heading_rad)};
  distance_m_ += length_m;
  last_ = StepRecord{t, length_m, heading_rad, position_m_};
  if (!history_.empty()) history_[steps_ % history_.size()] = last_;
  ++steps_;
  return Status::kOk;
}

Status DeadReckoner::last_step(StepRecord* record) const {
  if (steps_ == 0) return Status::kNoData;
  *record = last_;
  return Status::kOk;
}

std::size_t DeadReckoner::history_size() const {
  return steps_ < history_.size() ? steps_ : history_.size();
}

const StepRecord& DeadReckoner::history(std::size_t i) const {
  const std::size_t size = history_size();
  const std::size_t oldest = steps_ < history_.size() ? 0 : steps_ % history_.size();
  return history_[(oldest + i) % (size == 0 ? 1 : history_.size())];
}

void DeadReckoner::reset(Vec2 start_m) {
  position_m_ = start_m;
  steps_ = 0;
  distance_m_ = 0;
  last_ = StepRecord{};
}

}  // namespace indoorfuse::pdr
