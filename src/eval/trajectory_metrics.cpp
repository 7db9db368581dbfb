#include "omniloc/eval/trajectory_metrics.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace omniloc {

PlatformFrameError platformFrameError(const Pose2& T_world_true, const Pose2& T_world_estimate) {
  const Eigen::Vector2d e_world = T_world_true.translation() - T_world_estimate.translation();
  const Eigen::Vector2d e_platform = T_world_true.rotation().inverse() * e_world;
  return {e_platform.x(), e_platform.y(),
          angleDifference(T_world_true.heading(), T_world_estimate.heading())};
}

Eigen::Matrix3d covarianceInPlatformFrame(const Eigen::Matrix3d& P_world, double heading_rad) {
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  R.topLeftCorner<2, 2>() = Rotation2(heading_rad).inverse().matrix();
  return R * P_world * R.transpose();
}

double nees(const Pose2& T_world_true, const EstimateRow& estimate) {
  const Eigen::Vector3d e(
      T_world_true.x() - estimate.T_world_platform.x(),
      T_world_true.y() - estimate.T_world_platform.y(),
      angleDifference(T_world_true.heading(), estimate.T_world_platform.heading()));
  const Eigen::LLT<Eigen::Matrix3d> llt(estimate.covariance);
  if (llt.info() != Eigen::Success) {
    return -1.0;
  }
  // An eigenvalue below 1e-12 of the trace is rounding, not information: P is summed from
  // terms of its own size, with relative error about 1e-16 each (the first step of a straight
  // line, for one, is exactly singular in the model, with no side slip). The smallest Cholesky
  // pivot can stay above that bound while the smallest eigenvalue does not (two nearly equal
  // rows): the first step off a standstill once gave NEES means of 7e4.
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eigen(estimate.covariance,
                                                             Eigen::EigenvaluesOnly);
  if (eigen.eigenvalues().minCoeff() <= 1e-12 * estimate.covariance.trace()) {
    return -1.0;  // numerically singular: no meaningful normalisation
  }
  return e.dot(llt.solve(e));
}

double typicalTruthGap(const std::vector<TimedPose>& truth) {
  if (truth.size() < 2) {
    return std::numeric_limits<double>::infinity();
  }
  std::vector<double> intervals;
  intervals.reserve(truth.size() - 1);
  for (std::size_t k = 1; k < truth.size(); ++k) {
    intervals.push_back(truth[k].t_s - truth[k - 1].t_s);
  }
  const auto middle = intervals.begin() + static_cast<std::ptrdiff_t>(intervals.size() / 2);
  std::nth_element(intervals.begin(), middle, intervals.end());
  return 10.0 * *middle;
}

TrajectoryEvaluation evaluateTrajectory(const std::vector<TimedPose>& truth,
                                        const std::vector<EstimateRow>& estimate,
                                        std::optional<double> max_truth_gap_s_option) {
  const double max_truth_gap_s = max_truth_gap_s_option.value_or(typicalTruthGap(truth));
  TrajectoryEvaluation result;
  double sum_position = 0.0;
  double sum_heading = 0.0;
  double sum_nees = 0.0;
  const EstimateRow* last = nullptr;
  Pose2 last_truth;
  for (const EstimateRow& row : estimate) {
    Pose2 true_pose;
    if (!interpolatePose(truth, row.t_s, true_pose, max_truth_gap_s)) {
      ++result.rows_unmatched;
      continue;
    }
    ++result.rows_matched;
    const PlatformFrameError e = platformFrameError(true_pose, row.T_world_platform);
    sum_position += e.longitudinal_m * e.longitudinal_m + e.lateral_m * e.lateral_m;
    sum_heading += e.heading_rad * e.heading_rad;
    const double n = nees(true_pose, row);
    if (n >= 0.0) {
      sum_nees += n;
      ++result.nees_rows;
    }
    last = &row;
    last_truth = true_pose;
  }
  if (last == nullptr) {
    throw std::invalid_argument("no estimate row lies within the ground truth's time span");
  }
  result.end_error = platformFrameError(last_truth, last->T_world_platform);
  result.nees_final = nees(last_truth, *last);
  result.rmse_position_m = std::sqrt(sum_position / result.rows_matched);
  result.rmse_heading_rad = std::sqrt(sum_heading / result.rows_matched);
  result.nees_mean = result.nees_rows > 0 ? sum_nees / result.nees_rows : 0.0;
  return result;
}

}  // namespace omniloc
