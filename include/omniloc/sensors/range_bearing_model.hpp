#pragma once
// A range-bearing sensor (laser, camera with range) seeing mapped landmarks.

#include <Eigen/Core>

#include "omniloc/geometry/pose2.hpp"

namespace omniloc {

/// The sensor and its noise. Frames: the sensor's x axis is its boresight; bearing is CCW from
/// it. T_platform_sensor is its mount pose on the platform [m, m, rad].
struct RangeBearingSensor {
  Pose2 T_platform_sensor;
  /// Range noise std sqrt(range_std_m^2 + (range_std_per_m r)^2) at range r: a fixed part,
  /// and one that grows with the range (a camera judging range from the landmark's apparent
  /// size; MRCLAM's grow from 0.05 m at 1 m to 0.2 m at 4-6 m).
  double range_std_m = 0.1;
  double range_std_per_m = 0.0;  ///< [m/m]
  double bearing_std_rad = 0.02;
  /// A sighting stamped t was taken at t - delay_s [s] (its late arrival is replayed).
  double delay_s = 0.0;
  /// Robust weighting (Huber on the Mahalanobis distance d = sqrt(NIS)): beyond
  /// NIS = 2 huber_k^2 (2 dof) a sighting's weight is sqrt(2 huber_k^2 / NIS), its innovation
  /// covariance S / weight (docs/fusion.md), so that its pull on the state stays bounded;
  /// infinity turns it off. Heavy-tailed ranges and wrong associations
  /// then cost little, while the chi-square gate still rejects the grossest ones.
  double huber_k = 2.0;
  /// Sightings whose NIS exceeds the chi-square quantile (2 dof) at this probability are gated.
  double gate_probability = 0.9999;
};

/// Throws std::invalid_argument naming the field when a parameter is out of range.
void validate(const RangeBearingSensor& sensor);

/// The (range [m], bearing [rad, wrapped]) of landmark p_landmark_world seen by a sensor mounted
/// at T_platform_sensor on a platform at T_world_platform, and optionally its Jacobian with
/// respect to the platform pose (x, y, psi). The range must be > 0 for the Jacobian to exist
/// (the caller rejects a landmark at the sensor's origin).
Eigen::Vector2d predictRangeBearing(const Pose2& T_world_platform, const Pose2& T_platform_sensor,
                                    const Eigen::Vector2d& p_landmark_world,
                                    Eigen::Matrix<double, 2, 3>* J_z_pose = nullptr);

}  // namespace omniloc
