#include "omniloc/kinematics/steering_direction_cache.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "omniloc/odometry/odometry_model.hpp"

namespace omniloc {

namespace {

/// Steering that moves every sample (slowly, then by a large jump every 97th sample), with
/// the drive rolling: exercises the rotated, the series-free and the recomputed paths.
OdometrySample movingSample(int k) {
  OdometrySample s;
  s.t_s = 0.008 * k;
  s.module_count = 4;
  for (int i = 0; i < 4; ++i) {
    s.drive_rad[i] = 0.05 * k + 0.01 * i;
    s.steer_rad[i] = 1.3 * std::sin(0.004 * k + i) + (k % 97 == 0 ? 0.8 : 0.0);
  }
  return s;
}

}  // namespace

TEST(SteeringDirectionCache, LongRunMatchesFreshComputationEverySample) {
  Platform platform = thesisPlatform();
  platform.modules[1].steering_offset_rad = 0.01;  // the offset must cancel in dphi
  const OdometryModel model(platform, KinematicsMethod::kLeastSquares, {});
  SteeringDirectionCache cache;
  OdometrySample previous = movingSample(0);
  double worst = 0.0;
  for (int k = 1; k < 20000; ++k) {
    const OdometrySample current = movingSample(k);
    const OdometryIncrement cached = model.increment(previous, current, cache);
    const OdometryIncrement fresh = model.increment(previous, current);  // its own new cache
    worst = std::max(worst, (cached.increment.vector() - fresh.increment.vector()).norm());
    EXPECT_NEAR((cached.covariance - fresh.covariance).norm(), 0.0,
                1e-12 * fresh.covariance.norm());
    previous = current;
  }
  // Rounding of the chained rotations stays near 1e-16 per step and is reset every
  // kMaxChainedRotations samples: far below the 2.5 mm increments here.
  EXPECT_LT(worst, 1e-15);
}

TEST(SteeringDirectionCache, SkippedReadingIsNeverServedStale) {
  const Platform platform = thesisPlatform();
  const OdometryModel model(platform, KinematicsMethod::kAveraging, {});
  SteeringDirectionCache cache;
  // The cache saw sample 1; the next pair starts from sample 5 (samples 2-4 rejected upstream).
  model.increment(movingSample(0), movingSample(1), cache);
  const OdometryIncrement cached = model.increment(movingSample(5), movingSample(6), cache);
  const OdometryIncrement fresh = model.increment(movingSample(5), movingSample(6));
  EXPECT_NEAR((cached.increment.vector() - fresh.increment.vector()).norm(), 0.0, 1e-16);
}

TEST(SteeringDirectionCache, DirectionIsTheModuleAngleIncludingOffset) {
  WheelModule module;
  module.steering_offset_rad = 0.2;
  SteeringDirectionCache cache;
  const UnitDirection d = cache.direction(module, 3, 0.5);
  EXPECT_DOUBLE_EQ(d.cos, std::cos(0.7));
  EXPECT_DOUBLE_EQ(d.sin, std::sin(0.7));
}

}  // namespace omniloc
