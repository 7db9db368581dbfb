// Monte Carlo consistency of the odometry error model against the simulator.

#include <gtest/gtest.h>

#include "omniloc/experiments/run_pipeline.hpp"
#include "support/statistics.hpp"

namespace omniloc {

TEST(OdometryStatistics, StraightLineErrorsMatchTheFilterCovarianceAndEquation312) {
  // 200 runs of 4 m at 0.2 m/s with random slip only (Vo = 1.4e-4). The end-pose errors in the
  // platform frame are zero-mean Gaussian with the filter's final covariance if the model is
  // right, so n * m2 / sigma^2 ~ chi-square(n) per axis.
  const int runs = 200;
  const double Vo = 1.4e-4;
  const double s = 4.0;
  const double w = 0.20;
  ScenarioSpec spec;
  spec.kind = "straight";
  spec.length_m = s;
  spec.speed_mps = 0.2;
  SimulatorConfig config;
  config.noise = NoiseLevel::kRandom;
  Eigen::Vector3d sum_sq = Eigen::Vector3d::Zero();
  Eigen::Matrix3d predicted = Eigen::Matrix3d::Zero();
  for (int run = 0; run < runs; ++run) {
    config.seed = 5000 + static_cast<std::uint64_t>(run);
    const SimulatedRunFiles files = simulateScenario(spec, config);
    EstimateOptions options;
    options.initial_pose = files.info.initial_pose;
    const EstimateResult result = estimateOdometry(files.info.platform, files.run.odometry, options);
    ASSERT_EQ(result.kinematics, KinematicsMethod::kAveraging);
    const EstimateRow& end = result.rows.back();
    const PlatformFrameError e =
        platformFrameError(files.run.groundtruth.back().T_world_platform, end.T_world_platform);
    sum_sq += Eigen::Vector3d(e.longitudinal_m * e.longitudinal_m, e.lateral_m * e.lateral_m,
                              e.heading_rad * e.heading_rad);
    predicted = covarianceInPlatformFrame(end.covariance, end.T_world_platform.heading());
  }
  const double lo = testing::chiSquareQuantile(runs, -testing::kZ999) / runs;
  const double hi = testing::chiSquareQuantile(runs, testing::kZ999) / runs;
  const Eigen::Vector3d m2 = sum_sq / runs;
  for (int axis = 0; axis < 3; ++axis) {
    const double ratio = m2(axis) / predicted(axis, axis);
    EXPECT_GT(ratio, lo) << "axis " << axis << " m2 " << m2(axis);
    EXPECT_LT(ratio, hi) << "axis " << axis << " m2 " << m2(axis);
  }
  // The filter's own lateral variance is the closed form of (3.12), to the ramp's discretisation.
  EXPECT_NEAR(predicted(1, 1) / (Vo * s * s * s / (48.0 * w * w)), 1.0, 0.01);
  const double lateral_ratio = m2(1) / (Vo * s * s * s / (48.0 * w * w));
  EXPECT_GT(lateral_ratio, lo);
  EXPECT_LT(lateral_ratio, hi);
}

}  // namespace omniloc
