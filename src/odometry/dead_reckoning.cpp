#include "omniloc/odometry/dead_reckoning.hpp"

#include "omniloc/odometry/pose_propagation.hpp"

namespace omniloc {

DeadReckoning::DeadReckoning(const OdometryModel& model, const Pose2& T_world_platform_initial,
                             const Eigen::Matrix3d& initial_covariance)
    : model_(model), pose_(T_world_platform_initial), covariance_(initial_covariance) {}

SampleOutcome DeadReckoning::addOdometry(const OdometrySample& sample) {
  if (sample.module_count != model_.platform().moduleCount()) {
    ++counters_.rejected_module_count;
    return SampleOutcome::kRejectedModuleCount;
  }
  if (!sample.allFinite()) {
    ++counters_.rejected_non_finite;
    return SampleOutcome::kRejectedNonFinite;
  }
  if (!last_) {
    last_ = sample;
    ++counters_.accepted;
    return SampleOutcome::kInitialised;
  }
  if (!(sample.t_s > last_->t_s)) {
    ++counters_.rejected_time;
    return SampleOutcome::kRejectedTime;
  }
  const OdometryIncrement step = model_.increment(*last_, sample, directions_);
  Eigen::Matrix3d J_pose;
  Eigen::Matrix3d J_increment;
  pose_ = propagatePose(pose_, step.increment, &J_pose, &J_increment);
  covariance_ = propagateCovariance(covariance_, J_pose, J_increment, step.covariance);
  last_ = sample;
  ++counters_.accepted;
  return SampleOutcome::kPropagated;
}

}  // namespace omniloc
