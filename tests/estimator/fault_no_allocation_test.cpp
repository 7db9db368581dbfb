// The fault paths allocate nothing either: gaps, held samples (odometry, gyro, used or rejected as
// time glitches), rejected samples, a jump in the readings and the re-initialisations
// (docs/reliability.md). Global operator new is counted, so this is a binary of its own.

#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include "omniloc/estimator/estimator.hpp"
#include "support/counted_allocations.hpp"
#include "support/tracker_fixtures.hpp"

using omniloc::testing::g_allocations;

namespace omniloc {

namespace {

constexpr double kDt = 0.008;
constexpr double kSpeed = 0.1;  // [m/s] along x from (1, 2.5), inside the 5 m grid
constexpr double kWheelRadius = 0.05;
constexpr double kTrackerDelay = 0.18;

OdometrySample straightAt(double t_s, double extra_drive_rad) {
  OdometrySample s;
  s.t_s = t_s;
  s.module_count = 4;
  for (int i = 0; i < 4; ++i) {
    s.drive_rad[i] = kSpeed * t_s / kWheelRadius + extra_drive_rad;
  }
  return s;
}

Eigen::Vector2d positionAt(double t_s) {
  return {1.0 + kSpeed * t_s, 2.5};
}

}  // namespace

TEST(NoAllocation, FaultsGapsAndReinitialisations) {
  const TrackerGrid grid = testing::undistortedThesisGrid(1e-5);
  Estimator estimator(OdometryModel(thesisPlatform(), KinematicsMethod::kLeastSquares, {}),
                      FusionSettings{}, TrackerCalibration(grid, 0.0), Pose2(1.0, 2.5, 0.0));
  estimator.addOdometry(straightAt(0.0, 0.0));
  estimator.addGyro({0.0, 0.0});
  const long before = g_allocations.load();
  double jump_rad = 0.0;
  for (int k = 1; k <= 4000; ++k) {
    const double t = k * kDt;
    if (k >= 1000 && k < 1250) {
      continue;  // every sensor paused for 2 s: a gap past max_gap
    }
    if (k == 1250) {
      // The first sample after the pause is the odometry's: held, and confirmed by the gyro.
      EXPECT_EQ(estimator.addOdometry(straightAt(t, jump_rad)), SampleOutcome::kHeld);
    }
    if (k < 2000 || k >= 2100) {                     // 0.8 s without the gyro
      estimator.addGyro({t, k == 500 ? 1e6 : 0.0});  // a spike beyond the gyro's range
    }
    if (k == 800) {
      estimator.addGyro({t + 1000.0, 0.0});  // a time glitch: held, then rejected
    }
    if (k == 3000) {
      jump_rad = 16.0;  // the readings jump by 0.8 m and stay
    }
    if (k == 600) {
      estimator.addOdometry(straightAt(t, 16.0));  // a one-sample glitch
    } else if (k == 700) {
      OdometrySample glitch = straightAt(t, jump_rad);
      glitch.t_s += 1000.0;  // a time glitch: held, then rejected
      EXPECT_EQ(estimator.addOdometry(glitch), SampleOutcome::kHeld);
    } else if (k != 1250) {
      estimator.addOdometry(straightAt(t, jump_rad));
    }
    if (k % 4 == 0 && t > kTrackerDelay) {
      // Fixes 180 ms late; from 28 s to 29.6 s one metre off, which the filter first gates and
      // then, gating them for a second, takes for its own divergence.
      const bool off = t >= 28.0 && t < 29.6;
      const TrackerSample fix{t, positionAt(t - kTrackerDelay) + Eigen::Vector2d(0.0, off ? 1 : 0)};
      estimator.addTracker(fix);
      if (k == 1600) {
        estimator.addTracker(fix);  // a row written twice
      }
    }
  }
  // The last sample 1 s after the one before (within max_gap): held, and used at the end.
  EXPECT_EQ(estimator.addOdometry(straightAt(4000 * kDt + 1.0, jump_rad)), SampleOutcome::kHeld);
  estimator.finish();
  const EstimatorCounters c = estimator.counters();
  EXPECT_EQ(c.odometry.rejected_time, 1u);
  EXPECT_EQ(c.gyro.rejected_time, 1u);
  // All but the paused ones, the glitches at 600 and 700 and the jump at 3000, with the first
  // and the last.
  EXPECT_EQ(c.odometry.accepted, 4000u - 250u - 3u + 2u);
  EXPECT_EQ(c.gyro.rejected_range, 1u);
  EXPECT_EQ(c.implausible.wheel_speed, 2u);
  EXPECT_EQ(c.implausible.odometry_jumps, 1u);
  EXPECT_GE(c.gyro.gaps, 2u);
  EXPECT_EQ(c.recovery.reinitialised_after_gap, 1u);
  EXPECT_GE(c.recovery.reinitialised_after_divergence, 1u);
  EXPECT_GE(c.recovery.reinitialisations_completed, 2u);
  EXPECT_EQ(c.of(AbsoluteSensor::kTracker).duplicate, 1u);
  EXPECT_EQ(g_allocations.load() - before, 0);
}

}  // namespace omniloc
