#include "omniloc/odometry/dead_reckoning.hpp"

#include <gtest/gtest.h>

#include <limits>

#include "support/odometry_fixtures.hpp"

namespace omniloc {

namespace {

OdometryModel model() { return {thesisPlatform(), KinematicsMethod::kLeastSquares, {}}; }

OdometrySample at(double t, double drive) {
  OdometrySample s;
  s.t_s = t;
  s.module_count = 4;
  s.drive_rad.fill(drive);
  return s;
}

}  // namespace

TEST(DeadReckoning, FirstSampleInitialisesThenStraightMotionIntegrates) {
  DeadReckoning dr(model(), Pose2(1.0, 2.0, kPi / 2));
  EXPECT_EQ(dr.addOdometry(at(0.0, 0.0)), SampleOutcome::kInitialised);
  EXPECT_EQ(dr.addOdometry(at(0.008, 20.0)), SampleOutcome::kPropagated);  // 1 m
  EXPECT_NEAR(dr.pose().x(), 1.0, 1e-12);
  EXPECT_NEAR(dr.pose().y(), 3.0, 1e-12);
  EXPECT_GT(dr.covariance()(1, 1), 0.0);
  EXPECT_EQ(dr.counters().accepted, 2u);
}

TEST(DeadReckoning, NonFiniteSampleIsRejectedCountedAndLosesNothing) {
  DeadReckoning dr(model(), Pose2());
  dr.addOdometry(at(0.0, 0.0));
  OdometrySample bad = at(0.008, 10.0);
  bad.steer_rad[2] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(dr.addOdometry(bad), SampleOutcome::kRejectedNonFinite);
  EXPECT_EQ(dr.pose().x(), 0.0);
  dr.addOdometry(at(0.016, 20.0));  // cumulative readings: the gap is spanned
  EXPECT_NEAR(dr.pose().x(), 1.0, 1e-12);
  EXPECT_TRUE(dr.covariance().allFinite());
  EXPECT_EQ(dr.counters().rejected_non_finite, 1u);
}

TEST(DeadReckoning, TimeNotIncreasingIsRejectedAndCounted) {
  DeadReckoning dr(model(), Pose2());
  dr.addOdometry(at(1.0, 0.0));
  EXPECT_EQ(dr.addOdometry(at(1.0, 1.0)), SampleOutcome::kRejectedTime);
  EXPECT_EQ(dr.addOdometry(at(0.5, 1.0)), SampleOutcome::kRejectedTime);
  EXPECT_EQ(dr.counters().rejected_time, 2u);
  EXPECT_EQ(dr.pose().x(), 0.0);
  EXPECT_EQ(dr.time(), 1.0);
}

TEST(DeadReckoning, WrongModuleCountIsRejected) {
  DeadReckoning dr(model(), Pose2());
  OdometrySample two = at(0.0, 0.0);
  two.module_count = 2;
  EXPECT_EQ(dr.addOdometry(two), SampleOutcome::kRejectedModuleCount);
  EXPECT_FALSE(dr.time().has_value());
}

}  // namespace omniloc
