#pragma once
// Absolute measurements of the pose: every sensor that sees the world is one small model here,
// and every model goes through the one update path of AbsoluteFilter (history, late-arrival
// replay, gate, robust weighting).

#include <Eigen/Core>
#include <cstdint>
#include <limits>

#include "omniloc/geometry/pose2.hpp"

namespace omniloc {

/// The measurement models. A new sensor is a new kind here, its case in predictMeasurement and
/// measurementResidual, and its config section: the filter, its history and its counters take
/// it as they are.
enum class MeasurementKind : std::uint8_t {
  /// A world-frame position fix of a sensor at T_platform_sensor's translation (the lever arm):
  /// h = p + R(psi) l [m] (the tracker).
  kPositionFix,
  /// Range [m] and bearing [rad, CCW from the sensor's x axis] of a mapped landmark at
  /// p_target_world, seen by a sensor at T_platform_sensor.
  kRangeBearing,
  /// The position [m] of a mapped landmark at p_target_world in the frame of a sensor at
  /// T_platform_sensor, h = (T_world_platform T_platform_sensor)^-1 p_target_world: a
  /// triangulated stereo point (thesis 5.3) in the camera frame.
  kPointInSensor,
};

/// One measurement, held by value (fixed size, no heap) in the filter's history so that a late
/// one can be re-applied when the steps after it are re-propagated.
struct Measurement {
  double t_s = 0.0;  ///< when it was measured (arrival minus the sensor's delay)
  MeasurementKind kind = MeasurementKind::kPositionFix;
  std::uint8_t sensor = 0;  ///< the caller's sensor index (for its counters)
  Eigen::Vector2d z = Eigen::Vector2d::Zero();
  Eigen::Matrix2d R = Eigen::Matrix2d::Identity();
  Pose2 T_platform_sensor;
  Eigen::Vector2d p_target_world = Eigen::Vector2d::Zero();  ///< kRangeBearing: the landmark
  /// kPositionFix: the residual systematic error at the fix, per axis [m] (the tracker table's);
  /// the filter's bias state beta enters as h += systematic_std_m beta.
  double systematic_std_m = 0.0;
  /// kPositionFix: t_s is the stamp less a configured delay that may be short by the filter's
  /// delay error delta (AbsoluteFilter::setDelayErrorVariance), so that it was measured at
  /// t_s - delta; the filter then adds delay_jacobian delta to h, delay_jacobian = -(the
  /// sensor's velocity) [m/s], which it sets.
  bool delay_dependent = false;
  Eigen::Vector2d delay_jacobian = Eigen::Vector2d::Zero();
  /// A delay-dependent measurement's own timing noise [s^2] (jitter): R grows by
  /// delay_jacobian delay_jacobian^T times it.
  double delay_jitter_variance = 0.0;
  /// Chi-square gate on the NIS (2 dof); infinity: no gate.
  double gate_nis = std::numeric_limits<double>::infinity();
  /// Huber weighting: above this NIS, R is inflated by NIS / huber_nis (see RangeBearingSensor).
  double huber_nis = std::numeric_limits<double>::infinity();
  /// Motion of the platform from the step the measurement is applied at to t_s, in the world
  /// frame (dx, dy, dpsi): h is evaluated at the step's pose moved by it. Set by the filter.
  Eigen::Vector3d step_offset = Eigen::Vector3d::Zero();
};

/// h(x) of the measurement at the platform pose T_world_platform, and optionally its Jacobian
/// J_h_pose with respect to (x, y, psi).
Eigen::Vector2d predictMeasurement(const Measurement& m, const Pose2& T_world_platform,
                                   Eigen::Matrix<double, 2, 3>* J_h_pose = nullptr);

/// h of kPointInSensor, and optionally its Jacobian with respect to (x, y, psi).
Eigen::Vector2d predictPointInSensor(const Pose2& T_world_platform, const Pose2& T_platform_sensor,
                                     const Eigen::Vector2d& p_target_world,
                                     Eigen::Matrix<double, 2, 3>* J_h_pose = nullptr);

/// z - h, with angular components wrapped.
Eigen::Vector2d measurementResidual(const Measurement& m, const Eigen::Vector2d& h);

/// The fix a sensor at `lever_arm` (platform frame) should read at pose T_world_platform,
/// h(x) = p + R(psi) l, and optionally its Jacobian with respect to (x, y, psi).
Eigen::Vector2d predictFix(const Pose2& T_world_platform, const Eigen::Vector2d& lever_arm,
                           Eigen::Matrix<double, 2, 3>* H = nullptr);

}  // namespace omniloc
