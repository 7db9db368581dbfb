#include "omniloc/odometry/dead_reckoning.hpp"

#include "omniloc/odometry/pose_propagation.hpp"

namespace omniloc {

DeadReckoning::DeadReckoning(const OdometryModel& model, const Pose2& T_world_platform_initial,
                             const Eigen::Matrix3d& initial_covariance)
    : model_(model), pose_(T_world_platform_initial), covariance_(initial_covariance) {}

std::optional<SampleOutcome> screenOdometrySample(const OdometrySample& sample, int module_count,
                                                  std::optional<double> last_t_s,
                                                  SampleCounters& counters) {
  if (sample.module_count != module_count) {
    ++counters.rejected_module_count;
    return SampleOutcome::kRejectedModuleCount;
  }
  if (!sample.allFinite()) {
    ++counters.rejected_non_finite;
    return SampleOutcome::kRejectedNonFinite;
  }
  if (last_t_s && !(sample.t_s > *last_t_s)) {
    ++counters.rejected_time;
    return SampleOutcome::kRejectedTime;
  }
  return std::nullopt;
}

SampleOutcome DeadReckoning::addOdometry(const OdometrySample& sample) {
  if (const auto rejected =
          screenOdometrySample(sample, model_.platform().moduleCount(), time(), counters_)) {
    return *rejected;
  }
  if (!last_) {
    last_ = sample;
    ++counters_.accepted;
    return SampleOutcome::kInitialised;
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
