// The calibration procedures recover what the simulator was given.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "omniloc/calibration/gyro_calibration.hpp"
#include "omniloc/calibration/odometry_calibration.hpp"
#include "omniloc/calibration/tracker_delay.hpp"
#include "omniloc/experiments/calibration_runs.hpp"
#include "omniloc/geometry/angle.hpp"
#include "support/statistics.hpp"

namespace omniloc {

namespace {

SimulatedRunFiles simulateRun(const ScenarioSpec& spec, SimulatorConfig config,
                              std::uint64_t seed) {
  config.seed = seed;
  return simulateScenario(spec, config);
}

/// The calibration input of one simulated run, through the same code as run directories.
OdometryRun odometryRun(const SimulatedRunFiles& files) {
  return omniloc::odometryRun(files.info, files.run.odometry,
                              files.run.groundtruth.back().T_world_platform, std::nullopt, "sim");
}

}  // namespace

TEST(OdometryCalibration, RecoversVoFromTheLateralMomentsOfStraightRuns) {
  ScenarioSpec spec;
  spec.kind = "straight";
  spec.length_m = 4.0;
  spec.speed_mps = 0.2;
  SimulatorConfig config;
  config.noise = NoiseLevel::kRandom;
  config.wheels = WheelMode::kAdmissible;
  constexpr int kRuns = 200;
  std::vector<OdometryRun> runs;
  for (int s = 0; s < kRuns; ++s) {
    runs.push_back(odometryRun(simulateRun(spec, config, 5000 + s)));
  }
  const OdometryCalibration c = calibrateOdometry(runs, 4);
  // m2 of n normal errors: relative std sqrt(2 / n).
  const double bound = testing::kZ999 * std::sqrt(2.0 / kRuns);
  EXPECT_NEAR(c.Vo_lat / 1.4e-4, 1.0, bound) << c.Vo_lat;
  EXPECT_NEAR(c.Vo_psi / 1.4e-4, 1.0, bound) << c.Vo_psi;
  EXPECT_NEAR(c.Vo_long / 1.4e-4, 1.0, bound) << c.Vo_long;
  EXPECT_DOUBLE_EQ(c.Vo, c.Vo_lat);
}

namespace {

/// The correlated fit over `runs` AWC straights (4 m) and as many circles (R = 1 m) with random
/// errors whose slips correlate by rho; seeds from first_seed (straights) and first_seed + 1000.
OdometryCalibration calibrateStraightsAndCircles(double rho, int runs, int first_seed) {
  SimulatorConfig config;
  config.noise = NoiseLevel::kRandom;
  config.wheels = WheelMode::kAdmissible;
  config.odometry.slip_correlation = rho;
  ScenarioSpec straight;
  straight.kind = "straight";
  straight.length_m = 4.0;
  ScenarioSpec circle;
  circle.kind = "circle";
  circle.radius_m = 1.0;
  std::vector<OdometryRun> all;
  for (int s = 0; s < runs; ++s) {
    const auto seed = static_cast<std::uint64_t>(first_seed + s);
    all.push_back(odometryRun(simulateRun(straight, config, seed)));
    all.push_back(odometryRun(simulateRun(circle, config, seed + 1000)));
  }
  return calibrateOdometry(all, 4);
}

}  // namespace

TEST(OdometryCalibration, FindsCorrelatedWheelErrorsAndTheirModelFitsTheCircle) {
  // The slip shares a common-mode part: the diagonal model mispredicts the axes, the
  // correlated fit recovers rho and predicts them.
  constexpr int kRuns = 120;
  const OdometryCalibration c = calibrateStraightsAndCircles(0.6, kRuns, 7000);
  EXPECT_NEAR(c.wheel_correlation, 0.6, 0.15);
  EXPECT_NEAR(c.Vo_correlated / 1.4e-4, 1.0, 0.25);
  const double bound = testing::kZ999 * std::sqrt(2.0 / kRuns);
  for (const OdometrySeriesResult& s : c.series) {
    for (int a = 0; a < 3; ++a) {
      EXPECT_NEAR(s.model_correlated(a) / s.measured_m2(a), 1.0, 1.5 * bound)
          << s.series << " " << a;
    }
  }
  // On the straight, the diagonal model (Vo from the lateral moment) under-predicts the
  // longitudinal errors by (1 + 3 rho): the thesis's Table 3.1 finding, the other way round.
  const auto straight_series = std::find_if(c.series.begin(), c.series.end(), [](const auto& s) {
    return s.series.rfind("straight", 0) == 0;
  });
  ASSERT_NE(straight_series, c.series.end());
  EXPECT_LT(straight_series->model_independent(0), 0.6 * straight_series->measured_m2(0));
}

TEST(OdometryCalibration, FindsWheelErrorsThatCancelAsTheThesissStraightsShow) {
  // The realistic truth's slips partly cancel between the wheels (rho = -0.25, from the thesis's
  // Table 3.1): the fit recovers rho, and the diagonal model over-predicts the straight's
  // longitudinal errors, as the thesis found (its Vo from them 4 to 15 times below the lateral).
  const OdometryCalibration c = calibrateStraightsAndCircles(-0.25, 120, 17000);
  EXPECT_NEAR(c.wheel_correlation, -0.25, 0.1);
  const auto straight_series = std::find_if(c.series.begin(), c.series.end(), [](const auto& s) {
    return s.series.rfind("straight", 0) == 0;
  });
  ASSERT_NE(straight_series, c.series.end());
  // (1 + 3 rho) / (1 - rho) = 0.2: the longitudinal m2 is a fifth of the diagonal model's.
  EXPECT_GT(straight_series->model_independent(0), 2.0 * straight_series->measured_m2(0));
}

TEST(OdometryCalibration, OneRunIsAnErrorNotANumber) {
  OdometryRun run;
  run.series = "one";
  run.P_independent = Eigen::Matrix3d::Identity();
  EXPECT_THROW(calibrateOdometry({run}, 4), std::invalid_argument);
}

TEST(GyroCalibration, StandstillRecoversDriftAndTimeVariance) {
  SimulatorConfig config;
  config.noise = NoiseLevel::kRandom;
  config.seed = 21;
  const std::vector<GyroSample> log = simulateStandstillGyro(config, 3.0 * 3600.0);
  const GyroStaticCalibration c = calibrateGyroStatic(log, 1800.0, 1800.0);
  ASSERT_EQ(c.segments.size(), 5u);
  // Mean of n readings of variance Vdot/dt: std sqrt(Vdot / T).
  const double T = 2.5 * 3600.0;
  EXPECT_NEAR(c.drift_radps, config.gyro.drift_radps,
              testing::kZ999 * std::sqrt(config.gyro.time_variance_rad2_per_s / T));
  EXPECT_NEAR(c.time_variance_rad2_per_s / config.gyro.time_variance_rad2_per_s, 1.0, 0.01);
  EXPECT_THROW(calibrateGyroStatic(log, 4.0 * 3600.0, 0.0), std::invalid_argument);
}

namespace {

GyroTurn turnOf(const SimulatedRunFiles& f) {
  return gyroTurn(f.info, f.run.odometry, f.gyro, f.run.groundtruth, "sim");
}

std::vector<GyroTurn> circles(int count, double scale, std::uint64_t first_seed) {
  SimulatorConfig config;
  config.noise = NoiseLevel::kRandom;
  config.wheels = WheelMode::kAdmissible;
  config.simulate_gyro = true;
  config.gyro.scale = scale;
  ScenarioSpec circle;
  circle.kind = "circle";
  circle.radius_m = 1.0;
  std::vector<GyroTurn> turns;
  for (int s = 0; s < count; ++s) {
    circle.ccw = s % 2 == 0;
    turns.push_back(turnOf(simulateRun(circle, config, first_seed + s)));
  }
  return turns;
}

}  // namespace

TEST(GyroCalibration, CirclesRecoverTheScale) {
  const GyroScaleCalibration c = calibrateGyroScale(circles(10, 0.97, 300), 9.475e-7);
  // Per run Kg error: sqrt(Vbar 2 pi) / (2 pi) ~ 0.009; the mean of 10 ~ 0.003.
  EXPECT_NEAR(c.scale, 0.97, 0.01);
  EXPECT_NEAR(c.correction_factor, 1.0 / c.scale, 1e-12);
}

TEST(GyroCalibration, EndHeadingErrorsRecoverTheRateVariance) {
  constexpr int kRuns = 60;
  const GyroScaleCalibration c = calibrateGyroScale(circles(kRuns, 0.9835, 400), 9.475e-7);
  ASSERT_EQ(c.series.size(), 2u);
  // Two variances of 30 runs each, pooled: relative std sqrt(2 / (kRuns - 2)).
  EXPECT_NEAR(c.rate_variance_rad2_per_rad / 5e-4, 1.0,
              testing::kZ999 * std::sqrt(2.0 / (kRuns - 2)));
}

TEST(TrackerDelay, RecoveredFromOneCircleWithinTenMilliseconds) {
  SimulatorConfig config;
  config.simulate_gyro = true;
  config.simulate_tracker = true;
  config.tracker.delay_s = 0.18;
  ScenarioSpec circle;
  circle.kind = "circle";
  circle.radius_m = 1.75;
  const SimulatedRunFiles f = simulateRun(circle, config, 31);
  const RunSamples samples{f.run.odometry, f.gyro, f.tracker, {}, {}, {}};
  const TrackerCalibration table(f.tracker_calibration->grid,
                                 f.tracker_calibration->residual_std_m);
  const TrackerDelayEstimate d = trackerDelayFromRun(f.info, samples, table, 0.0, 0.5);
  EXPECT_NEAR(d.delay_s, 0.18, 0.01);
  EXPECT_EQ(d.windows_used, 2);
}

TEST(TrackerDelay, RunWithoutStartOrStopCannotTell) {
  std::vector<TimedPoint> track{{0.0, {0, 0}}, {10.0, {1, 0}}};
  std::vector<TimedPoint> fixes{{5.0, {0.5, 0}}};
  EXPECT_THROW(estimateTrackerDelay(track, fixes, {{4.0, 6.0}}, 0.0, 0.5), std::invalid_argument);
}

}  // namespace omniloc
