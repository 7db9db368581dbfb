#pragma once
// The platform's pose in the world from one stereo frame of mapped landmarks (thesis 5.7): the
// initial (and final) pose and the P0 that initialises the filter.

#include <Eigen/Core>
#include <cstddef>

#include "omniloc/camera/stereo_camera.hpp"
#include "omniloc/camera/stereo_reading.hpp"
#include "omniloc/geometry/point_registration.hpp"
#include "omniloc/sensors/landmark_observation.hpp"

namespace omniloc {

struct StereoPoseOptions {
  /// Std of each mapped landmark's surveyed position, per axis [m]. The thesis takes it as
  /// negligible (W_i = C'_i^-1); 0 is replaced by min_map_std_m so that W_i always exists.
  double map_std_m = 0.0;
  double min_map_std_m = 1e-6;
  /// The solution's cost is tested against the chi-square quantile of 2 n - 3 dof at this
  /// probability (n >= 2 landmarks; with exactly 2 the test has 1 dof).
  double chi_square_probability = 0.999;
  /// After the first solution, each landmark's covariance (5.4) is evaluated again where the
  /// solved pose puts it (not at its noisy reading) and the pose solved again, this many times.
  /// 0: the thesis's form, (5.4) at the readings.
  int covariance_passes = 1;
  RegistrationOptions registration;
};

enum class StereoPoseStatus {
  kOk,
  kTooFewLandmarks,  ///< fewer than 2 readings of mapped landmarks triangulate
  kDegenerate,       ///< the landmarks seen do not fix a pose (coincident points)
  kNotConverged,     ///< Gauss-Newton did not converge within its iterations
  kFailedChiSquare,  ///< solved, but the cost fails the chi-square test (pose filled in)
};

/// A word for people: what went wrong.
const char* describe(StereoPoseStatus status);

struct StereoPose {
  StereoPoseStatus status = StereoPoseStatus::kTooFewLandmarks;
  Pose2 T_world_platform;
  /// Over (x, y, psi) of T_world_platform [m^2, m rad, rad^2]: the filter's P0.
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
  double chi_square = 0.0;  ///< the cost (5.8) at the solution
  int dof = 0;              ///< 2 n - 3
  double chi_square_bound = 0.0;
  int landmarks_used = 0;
  int readings_skipped = 0;  ///< unknown id, not in the map, or not triangulated
  int iterations = 0;
  bool ok() const { return status == StereoPoseStatus::kOk; }
};

/// T_world_platform from `count` readings of one frame: each reading of a mapped landmark is
/// triangulated (triangulate(), its covariance (5.4)), moved into the platform frame
/// (toPlatform()) and paired with the map's position (C = map_std^2 I); registerPoints() solves
/// p_world = R p_platform + t. Readings whose id is -1 or not in the map, or that do not
/// triangulate, are skipped and counted; a landmark read twice is used twice.
StereoPose poseFromStereoFrame(const StereoCamera& camera, const LandmarkMap& map,
                               const StereoReading* readings, std::size_t count,
                               const StereoPoseOptions& options = {});

}  // namespace omniloc
