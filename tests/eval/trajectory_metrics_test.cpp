#include "omniloc/eval/trajectory_metrics.hpp"

#include <gtest/gtest.h>

namespace omniloc {

TEST(PlatformFrameError, IsTrueMinusEstimateInTheTruePlatformFrame) {
  const Pose2 truth(1.0, 1.0, kPi / 2);  // facing +y: longitudinal is world +y
  const PlatformFrameError e = platformFrameError(truth, Pose2(1.1, 0.8, kPi / 2 - 0.1));
  EXPECT_NEAR(e.longitudinal_m, 0.2, 1e-12);
  EXPECT_NEAR(e.lateral_m, 0.1, 1e-12);
  EXPECT_NEAR(e.heading_rad, 0.1, 1e-12);
}

TEST(Nees, IsTheMahalanobisDistanceAndSkipsSingularCovariance) {
  EstimateRow row;
  row.T_world_platform = Pose2(0.1, 0.0, 0.0);
  row.covariance = Eigen::Vector3d(0.01, 0.04, 0.0025).asDiagonal();
  EXPECT_NEAR(nees(Pose2(0.0, 0.2, 0.05), row), 1.0 + 1.0 + 1.0, 1e-12);
  row.covariance.setZero();
  EXPECT_LT(nees(Pose2(), row), 0.0);
  // Rank two up to rounding (a first step with no side slip): skipped, not scored as 1e15.
  const Eigen::Vector3d u(0.6, 0.0, 0.8);
  const Eigen::Vector3d v(0.0, 1.0, 0.0);
  row.covariance =
      1e-9 * (u * u.transpose() + v * v.transpose()) + 1e-24 * Eigen::Matrix3d::Identity();
  EXPECT_LT(nees(Pose2(0.1, 0.0, 1e-10), row), 0.0);
  // A small but real variance in one direction is scored.
  row.covariance = Eigen::Vector3d(1e-9, 1e-9, 1e-18).asDiagonal();
  EXPECT_NEAR(nees(Pose2(0.1, 0.0, 1e-9), row), 1.0, 1e-9);
}

TEST(EvaluateTrajectory, InterpolatesTruthAndScoresRows) {
  std::vector<TimedPose> truth{{0.0, Pose2(0, 0, 0)}, {1.0, Pose2(1, 0, 0)}};
  std::vector<EstimateRow> est(2);
  est[0].t_s = 0.5;
  est[0].T_world_platform = Pose2(0.5, 0.0, 0.0);
  est[1].t_s = 1.0;
  est[1].T_world_platform = Pose2(0.9, 0.0, 0.0);
  const TrajectoryEvaluation e = evaluateTrajectory(truth, est);
  EXPECT_EQ(e.rows_matched, 2);
  EXPECT_NEAR(e.end_error.longitudinal_m, 0.1, 1e-12);
  EXPECT_NEAR(e.rmse_position_m, std::sqrt(0.01 / 2), 1e-12);
  est[0].t_s = 5.0;
  est[1].t_s = 6.0;
  EXPECT_THROW(evaluateTrajectory(truth, est), std::invalid_argument);
}

TEST(InterpolatePose, TakesHeadingTheShortWayThroughPi) {
  std::vector<TimedPose> truth{{0.0, Pose2(0, 0, kPi - 0.1)}, {1.0, Pose2(0, 0, -kPi + 0.1)}};
  Pose2 mid;
  ASSERT_TRUE(interpolatePose(truth, 0.5, mid));
  EXPECT_NEAR(std::abs(mid.heading()), kPi, 1e-12);
}

TEST(EvaluateTrajectory, RowsAcrossAGapInTheTruthAreCountedNotScored) {
  // Truth at 10 Hz with a 2 s hole: a row inside the hole is not compared with a straight line
  // drawn across it.
  std::vector<TimedPose> truth;
  for (int k = 0; k <= 10; ++k) {
    truth.push_back({0.1 * k, Pose2(0.1 * k, 0, 0)});
  }
  for (int k = 30; k <= 40; ++k) {
    truth.push_back({0.1 * k, Pose2(0.1 * k, 0, 0)});
  }
  std::vector<EstimateRow> est(3);
  est[0].t_s = 0.5;
  est[0].T_world_platform = Pose2(0.5, 0, 0);
  est[1].t_s = 2.0;  // in the hole
  est[1].T_world_platform = Pose2(9.0, 0, 0);
  est[2].t_s = 3.5;
  est[2].T_world_platform = Pose2(3.5, 0, 0);
  EXPECT_NEAR(typicalTruthGap(truth), 1.0, 1e-9);
  const TrajectoryEvaluation e = evaluateTrajectory(truth, est);
  EXPECT_EQ(e.rows_matched, 2);
  EXPECT_EQ(e.rows_unmatched, 1);
  EXPECT_NEAR(e.rmse_position_m, 0.0, 1e-12);
  // Told that any interval is fine, it scores the row against the straight line.
  EXPECT_EQ(evaluateTrajectory(truth, est, 10.0).rows_matched, 3);
}

}  // namespace omniloc
