#pragma once
// Accuracy and consistency of an estimated trajectory against ground truth.

#include <Eigen/Core>
#include <limits>
#include <optional>
#include <vector>

#include "omniloc/geometry/pose2.hpp"
#include "omniloc/geometry/timed_pose.hpp"

namespace omniloc {

/// One row of an estimate: pose in the world and covariance over (x, y, psi).
struct EstimateRow {
  double t_s = 0.0;
  Pose2 T_world_platform;
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
};

/// Error of an estimated pose, true minus estimated, in the true platform frame (as the thesis
/// reports it): longitudinal (platform x), lateral (platform y) [m], heading [rad, wrapped].
struct PlatformFrameError {
  double longitudinal_m = 0.0;
  double lateral_m = 0.0;
  double heading_rad = 0.0;
};

PlatformFrameError platformFrameError(const Pose2& T_world_true, const Pose2& T_world_estimate);

/// Rotates a world-frame (x, y, psi) covariance into the platform frame of heading psi.
Eigen::Matrix3d covarianceInPlatformFrame(const Eigen::Matrix3d& P_world, double heading_rad);

/// Normalised estimation error squared e^T P^-1 e, e = true - estimate (heading wrapped).
/// Returns a negative value when P is not positive definite (e.g. the exact initial pose).
double nees(const Pose2& T_world_true, const EstimateRow& estimate);

struct TrajectoryEvaluation {
  PlatformFrameError end_error;  ///< at the last estimate row
  double rmse_position_m = 0.0;
  double rmse_heading_rad = 0.0;
  double nees_mean = 0.0;  ///< over rows with a positive definite covariance
  /// At the last scored row (the end error's), -1 when its covariance is not positive definite.
  double nees_final = -1.0;
  int rows_matched = 0;    ///< estimate rows within the ground-truth time span
  int rows_unmatched = 0;  ///< estimate rows outside it or across its gaps (not scored)
  int nees_rows = 0;
};

/// Ten times the truth's median sampling interval: a longer interval is a gap in the motion
/// capture (infinity with fewer than two samples).
double typicalTruthGap(const std::vector<TimedPose>& truth);

/// Rows outside the truth's span or across a gap in it (an interval longer than
/// max_truth_gap_s, by default typicalTruthGap) are counted (rows_unmatched), not scored.
/// Throws std::invalid_argument when no estimate row falls within the ground truth's span.
TrajectoryEvaluation evaluateTrajectory(const std::vector<TimedPose>& truth,
                                        const std::vector<EstimateRow>& estimate,
                                        std::optional<double> max_truth_gap_s = std::nullopt);

}  // namespace omniloc
