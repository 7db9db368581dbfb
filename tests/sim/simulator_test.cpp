#include "omniloc/sim/simulator.hpp"

#include <gtest/gtest.h>

#include "omniloc/experiments/run_pipeline.hpp"
#include "omniloc/experiments/table_2_1.hpp"

namespace omniloc {

namespace {

TrajectoryEvaluation runAndEvaluate(const ScenarioSpec& spec, const SimulatorConfig& config,
                                    KinematicsMethod method) {
  const SimulatedRunFiles files = simulateScenario(spec, config);
  EstimateOptions options;
  options.kinematics = method;
  options.initial_pose = files.info.initial_pose;
  const EstimateResult result = estimateOdometry(files.info.platform, files.run.odometry, options);
  return evaluateTrajectory(files.run.groundtruth, result.rows);
}

ScenarioSpec circle(double radius, bool ccw) {
  ScenarioSpec spec;
  spec.kind = "circle";
  spec.radius_m = radius;
  spec.ccw = ccw;
  return spec;
}

}  // namespace

TEST(Simulator, NoiseFreeAdmissibleCircleIsRecoveredByBothSolutions) {
  SimulatorConfig config;
  config.noise = NoiseLevel::kNone;
  config.wheels = WheelMode::kAdmissible;
  for (bool ccw : {true, false}) {
    for (KinematicsMethod m : {KinematicsMethod::kLeastSquares, KinematicsMethod::kAveraging}) {
      const TrajectoryEvaluation e = runAndEvaluate(circle(1.0, ccw), config, m);
      EXPECT_LT(std::hypot(e.end_error.longitudinal_m, e.end_error.lateral_m), 1e-3);
      EXPECT_LT(std::abs(e.end_error.heading_rad), degToRad(0.01));
    }
  }
}

TEST(Simulator, EndsWhereTheCommandedCircleEnds) {
  SimulatorConfig config;
  config.noise = NoiseLevel::kNone;
  config.wheels = WheelMode::kAdmissible;
  const ScenarioSpec spec = circle(1.0, true);
  const SimulatedRunFiles files = simulateScenario(spec, config);
  const Pose2& start = files.run.groundtruth.front().T_world_platform;
  const Pose2& end = files.run.groundtruth.back().T_world_platform;
  EXPECT_NEAR((end.translation() - start.translation()).norm(), 0.0, 1e-9);
  // Half a turn in, the platform is at the far side of the circle, facing back.
  const TimedPose& half = files.run.groundtruth[files.run.groundtruth.size() / 2];
  EXPECT_GT(half.T_world_platform.y() - start.y(), 1.5);
}

TEST(Simulator, IsDeterministicPerSeedAndSeedsDiffer) {
  SimulatorConfig config;
  const ScenarioSpec spec = circle(1.75, true);
  const SimulatedRun a = simulateScenario(spec, config).run;
  const SimulatedRun b = simulateScenario(spec, config).run;
  config.seed = 2;
  const SimulatedRun c = simulateScenario(spec, config).run;
  ASSERT_EQ(a.odometry.size(), b.odometry.size());
  EXPECT_EQ(a.odometry.back().drive_rad, b.odometry.back().drive_rad);
  EXPECT_NE(a.odometry.back().drive_rad, c.odometry.back().drive_rad);
}

TEST(Simulator, InadmissibleWheelsFavourLeastSquaresAsInTable21) {
  // The thesis's Table 2.1 finding, on seeds the report does not use.
  Table21Options options;
  options.runs = 10;
  options.first_seed = 1001;
  const std::vector<Table21Row> rows = runTable21(options);
  ASSERT_EQ(rows.size(), 8u);
  for (std::size_t k = 0; k < rows.size(); k += 2) {
    const Table21Row& avg = rows[k];
    const Table21Row& lsq = rows[k + 1];
    ASSERT_EQ(avg.method, KinematicsMethod::kAveraging);
    if (avg.scenario.wheels == WheelMode::kInadmissible) {
      EXPECT_LT(lsq.mean_abs_e_long_m, avg.mean_abs_e_long_m) << avg.scenario.label;
      EXPECT_LT(lsq.mean_abs_e_psi_rad, avg.mean_abs_e_psi_rad) << avg.scenario.label;
    } else {
      // AWC: the two solutions are equivalent (within 30 %).
      EXPECT_NEAR(lsq.mean_abs_e_long_m / avg.mean_abs_e_long_m, 1.0, 0.3);
      EXPECT_NEAR(lsq.mean_abs_e_psi_rad / avg.mean_abs_e_psi_rad, 1.0, 0.3);
    }
  }
}

TEST(Simulator, DifferentialDriveRunIsRecoveredExactlyWithoutNoise) {
  SimulatorConfig config;
  config.platform = differentialDrivePlatform(0.2, 0.05);
  config.noise = NoiseLevel::kNone;
  config.odometry.radius_error.clear();
  config.odometry.steering_offset_error_rad.clear();
  const TrajectoryEvaluation e =
      runAndEvaluate(circle(1.0, false), config, KinematicsMethod::kLeastSquares);
  EXPECT_LT(std::hypot(e.end_error.longitudinal_m, e.end_error.lateral_m), 1e-9);
}

TEST(Simulator, FigureEightAndWaypointsAreDrivenAndTracked) {
  SimulatorConfig config;
  config.noise = NoiseLevel::kNone;
  config.wheels = WheelMode::kAdmissible;
  ScenarioSpec eight;
  eight.kind = "figure8";
  const TrajectoryEvaluation e8 = runAndEvaluate(eight, config, KinematicsMethod::kLeastSquares);
  EXPECT_LT(e8.rmse_position_m, 2e-3);
  ScenarioSpec square;
  square.kind = "waypoints";
  square.waypoints = {{3.5, 2.5}, {3.5, 3.5}, {2.5, 3.5}, {2.5, 2.5}};
  const SimulatedRunFiles files = simulateScenario(square, config);
  const Pose2& end = files.run.groundtruth.back().T_world_platform;
  EXPECT_NEAR(end.x(), 2.5, 1e-6);
  EXPECT_NEAR(end.y(), 2.5, 1e-6);
}

TEST(Simulator, RejectsUnusableConfiguration) {
  SimulatorConfig config;
  config.odometry.radius_error = {0.1, 0.2};  // 2 entries for 4 modules
  EXPECT_THROW(simulateScenario(circle(1.0, true), config), std::invalid_argument);
  ScenarioSpec unknown;
  unknown.kind = "spiral";
  EXPECT_THROW(simulateScenario(unknown, SimulatorConfig{}), std::invalid_argument);
}

}  // namespace omniloc
