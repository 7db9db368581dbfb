#pragma once
// The embeddable odometry-only estimator: feed encoder samples, read pose and covariance.

#include <Eigen/Core>
#include <cstdint>
#include <optional>

#include "omniloc/odometry/odometry_model.hpp"

namespace omniloc {

/// What happened to one sample given to DeadReckoning::addOdometry.
enum class SampleOutcome {
  kInitialised,          ///< first valid sample: sets the reference reading, pose unchanged
  kPropagated,           ///< pose and covariance moved forward
  kRejectedNonFinite,    ///< a NaN or infinite time or reading; state unchanged
  kRejectedTime,         ///< time not after the last accepted sample; state unchanged
  kRejectedModuleCount,  ///< sample has a different module count than the platform
  /// beyond a plausibility limit (Estimator: wheel speed, steering rate, gyro range); state
  /// unchanged
  kRejectedImplausible,
  /// stamped far ahead of every sensor (Estimator: the odometry's own previous sample included):
  /// held until a later sample tells a pause (then it is used) from a time glitch (then it is
  /// rejected as time); see Estimator
  kHeld,
};

struct SampleCounters {
  std::uint64_t accepted = 0;
  std::uint64_t rejected_non_finite = 0;
  std::uint64_t rejected_time = 0;
  std::uint64_t rejected_module_count = 0;
};

/// Checks a sample before use: module count, finite values, time after `last_t_s` (the last
/// accepted sample, if any). Returns the rejection, counted in `counters`, or nullopt when the
/// sample is usable (the caller counts it accepted). Shared by every odometry consumer, so they
/// all reject the same samples the same way.
std::optional<SampleOutcome> screenOdometrySample(const OdometrySample& sample, int module_count,
                                                  std::optional<double> last_t_s,
                                                  SampleCounters& counters);

/// Pose of the platform in the world, T_world_platform, with its 3x3 covariance over
/// (x [m], y [m], psi [rad]). Readings are cumulative, so a rejected sample loses nothing: the
/// next accepted one spans the gap.
class DeadReckoning {
 public:
  DeadReckoning(const OdometryModel& model, const Pose2& T_world_platform_initial,
                const Eigen::Matrix3d& initial_covariance = Eigen::Matrix3d::Zero());

  SampleOutcome addOdometry(const OdometrySample& sample);

  const Pose2& pose() const { return pose_; }
  const Eigen::Matrix3d& covariance() const { return covariance_; }
  /// Time of the last accepted sample, if any [s].
  std::optional<double> time() const { return last_ ? std::optional(last_->t_s) : std::nullopt; }
  const SampleCounters& counters() const { return counters_; }
  const OdometryModel& model() const { return model_; }

 private:
  OdometryModel model_;
  Pose2 pose_;
  Eigen::Matrix3d covariance_;
  std::optional<OdometrySample> last_;
  SteeringDirectionCache directions_;
  SampleCounters counters_;
};

}  // namespace omniloc
