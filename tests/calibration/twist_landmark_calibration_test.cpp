// calibrateTwist and calibrateLandmarkSensor recover what a simulated robot was given.

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "omniloc/calibration/landmark_sensor_calibration.hpp"
#include "omniloc/calibration/twist_calibration.hpp"
#include "omniloc/geometry/increment2.hpp"

namespace omniloc {

namespace {

/// A robot driving a wandering path for `duration_s` at 50 Hz: its truth, and a twist log that
/// is `1 / scale` too large, `latency_s` ahead of the motion, with white noise on each sample.
TwistRun wanderingRobot(unsigned seed, double scale_linear, double scale_angular, double latency_s,
                        double duration_s = 600.0) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> n(0.0, 1.0);
  TwistRun run;
  Pose2 pose;
  const double dt = 0.02;
  for (int k = 0; k * dt <= duration_s; ++k) {
    const double t = k * dt;
    const double v = 0.3 + 0.2 * std::sin(0.13 * t + seed);
    const double omega = 0.6 * std::sin(0.21 * t) * std::cos(0.05 * t + seed);
    run.truth.push_back({t, pose});
    run.twist.push_back({t - latency_s, v / scale_linear + 0.01 * n(rng), 0.0,
                         omega / scale_angular + 0.01 * n(rng)});
    pose = pose * exp(Increment2{v * dt, 0.0, omega * dt});
  }
  return run;
}

}  // namespace

TEST(TwistCalibration, RecoversLatencyAndScales) {
  const TwistCalibration c =
      calibrateTwist({wanderingRobot(1, 0.93, 0.95, 0.2), wanderingRobot(2, 0.93, 0.95, 0.2)});
  EXPECT_NEAR(c.parameters.latency_s, 0.2, 0.01);
  EXPECT_NEAR(c.parameters.scale_linear, 0.93, 0.005);
  EXPECT_NEAR(c.parameters.scale_angular, 0.95, 0.005);
  // The two robots have the same scale and latency: the spreads between runs are small.
  EXPECT_LT(c.parameters.scale_angular_std, 0.005);
  EXPECT_LT(c.parameters.latency_std_s, 0.015);
  EXPECT_GT(c.windows, 1000);
  // White noise of 0.01 per 50 Hz sample: over a window of 1 s the heading's error variance is
  // 0.01^2 * 0.02 = 2e-6 rad^2 per second, which the model states per radian and metre: small
  // and non-negative.
  EXPECT_GE(c.parameters.noise.variance_heading_per_rad, 0.0);
  EXPECT_LT(c.parameters.noise.variance_heading_per_rad + c.parameters.noise.variance_heading_per_m,
            1e-4);
}

TEST(TwistCalibration, ALaggingLogHasANegativeLatency) {
  const TwistCalibration c = calibrateTwist({wanderingRobot(3, 1.0, 1.0, -0.15)});
  EXPECT_NEAR(c.parameters.latency_s, -0.15, 0.01);
  EXPECT_EQ(c.parameters.scale_angular_std, 0.0);  // one run: no spread to measure
}

TEST(TwistCalibration, RobotsOfOneKindWithDifferentScalesGiveTheSpread) {
  const TwistCalibration c =
      calibrateTwist({wanderingRobot(4, 1.0, 0.92, 0.0), wanderingRobot(5, 1.0, 0.96, 0.0)});
  EXPECT_NEAR(c.parameters.scale_angular, 0.94, 0.01);
  // Two runs at 0.92 and 0.96 about 0.94: relative std sqrt(2) * 0.02 / 0.94 = 0.030.
  EXPECT_NEAR(c.parameters.scale_angular_std, 0.030, 0.005);
}

TEST(TwistCalibration, RobotsWithDifferentLatenciesGiveTheirSpread) {
  const TwistCalibration c =
      calibrateTwist({wanderingRobot(8, 1.0, 1.0, 0.1), wanderingRobot(9, 1.0, 1.0, 0.3)});
  EXPECT_NEAR(c.parameters.latency_s, 0.2, 0.05);  // pooled: between the two
  // Two runs at 0.1 and 0.3 s: std sqrt(2) * 0.1 = 0.141 s.
  EXPECT_NEAR(c.parameters.latency_std_s, 0.141, 0.015);
}

TEST(TwistCalibration, NoTruthIsAnError) {
  TwistRun run = wanderingRobot(6, 1.0, 1.0, 0.0, 10.0);
  run.truth.clear();
  EXPECT_THROW(calibrateTwist({run}), std::invalid_argument);
}

TEST(LandmarkSensorCalibration, RecoversDelayAndNoise) {
  // Sightings of 4 landmarks from the wandering robot, taken 50 ms before their stamp, with
  // range noise growing with range (0.02 + 0.03 r) and bearing noise 0.01 rad.
  const TwistRun robot = wanderingRobot(7, 1.0, 1.0, 0.0);
  const LandmarkMap map({{1, {5, 0}}, {2, {0, 5}}, {3, {-5, 0}}, {4, {0, -5}}});
  std::mt19937 rng(8);
  std::normal_distribution<double> n(0.0, 1.0);
  LandmarkRun run;
  run.truth = robot.truth;
  const Pose2 mount(0.1, 0.0, 0.0);
  for (std::size_t k = 0; k < robot.truth.size(); k += 5) {
    const auto& [t, pose] = robot.truth[k];
    for (const Landmark& l : map.landmarks()) {
      const Eigen::Vector2d z = predictRangeBearing(pose, mount, l.p_world);
      const double range_std = std::hypot(0.02, 0.03 * z.x());
      run.sightings.push_back({t + 0.05, l.id, z.x() + range_std * n(rng), z.y() + 0.01 * n(rng)});
    }
  }
  const LandmarkSensorCalibration c = calibrateLandmarkSensor({run}, map, mount);
  EXPECT_NEAR(c.sensor.delay_s, 0.05, 0.01);
  EXPECT_NEAR(c.sensor.bearing_std_rad, 0.01, 0.001);
  EXPECT_NEAR(c.sensor.range_std_per_m, 0.03, 0.005);
  // The fixed part is a small share of the variance at 5 m (2 %): weakly determined.
  EXPECT_LT(c.sensor.range_std_m, 0.04);
  EXPECT_NEAR(c.bearing_bias_rad, 0.0, 0.001);
}

}  // namespace omniloc
