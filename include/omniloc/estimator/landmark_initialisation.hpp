#pragma once
// The initial pose from the first landmark sightings, when no one says where the robot starts.

#include <Eigen/Core>
#include <cstddef>
#include <optional>

#include "omniloc/filters/measurement_model.hpp"
#include "omniloc/geometry/pose2.hpp"

namespace omniloc {

/// A sighting taken while the pose was still unknown, with where the platform was at the
/// sighting relative to where it is now (dead reckoned over the short window):
/// T_now_then = T_world_now^-1 T_world_then.
struct InitialSighting {
  Measurement measurement;  ///< kRangeBearing or kPositionFix
  Pose2 T_now_then;
  /// Covariance of T_now_then's error (the dead reckoning between the two times) over
  /// (x, y, psi), in the frame of the platform now: it adds to the sighting's noise.
  Eigen::Matrix3d relative_covariance = Eigen::Matrix3d::Zero();
};

struct InitialPose {
  Pose2 T_world_platform;  ///< now
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
  double chi_square = 0.0;  ///< sum of the sightings' normalised squared residuals
  int dof = 0;              ///< 2 n - 3
};

/// The least-squares pose X = T_world_now that explains every sighting (range and bearing of
/// its landmark from X T_now_then, or a position fix of the sensor there), by Gauss-Newton from
/// a closed-form start (the heading from the pair of landmarks, or fixes, farthest apart, the
/// position from their mean). Each sighting's noise
/// is its R plus its relative_covariance seen through the measurement's Jacobian. The
/// covariance is (J^T W J)^-1 at the solution; nullopt also when Gauss-Newton does not
/// converge. nullopt when fewer than two distinct landmarks are seen,
/// when the geometry leaves the pose unobservable, or when the residuals fail the chi-square
/// test at `probability` (a wrong association or an outlier among the sightings).
std::optional<InitialPose> poseFromSightings(const InitialSighting* sightings, std::size_t count,
                                             double probability = 0.999);

}  // namespace omniloc
