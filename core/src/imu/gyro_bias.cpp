#include "indoorfuse/imu/gyro_bias.hpp"

namespace indoorfuse::imu {

Status GyroBiasEstimator::add_segment(const StillSegment& segment) {
  if (!segment.mean.finite()) return Status::kNonFiniteInput;
  if (segment.count == 0) return Status::kInvalidArgument;
  const auto n = static_cast<Real>(segment.count);
  sum_[0].add(segment.mean.x * n);
  sum_[1].add(segment.mean.y * n);
  sum_[2].add(segment.mean.z * n);
  samples_ += segment.count;
  return Status::kOk;
}

Status GyroBiasEstimator::bias(Vec3* bias_rps) const {
  if (samples_ == 0) return Status::kNoData;
  const Real inv = Real(1) / static_cast<Real>(samples_);
  *bias_rps = {sum_[0].value() * inv, sum_[1].value() * inv, sum_[2].value() * inv};
  return Status::kOk;
}

}  // namespace indoorfuse::imu
