#include "omniloc/filters/absolute_filter.hpp"

#include <gtest/gtest.h>

#include "support/numerical_jacobian.hpp"

namespace omniloc {

namespace {

OdometryIncrement turnStep(int k) {
  OdometryIncrement inc;
  inc.increment = {0.0024, 0.0001 * std::sin(0.1 * k), 0.0015};
  inc.covariance = Eigen::Vector3d(3e-7, 1e-7, 6e-7).asDiagonal();
  return inc;
}

AbsoluteFix fixAt(double t, const Eigen::Vector2d& z) {
  AbsoluteFix fix;
  fix.t_s = t;
  fix.z_world = z;
  fix.covariance = Eigen::Matrix2d::Identity() * 1e-3;
  fix.lever_arm = {0.1, -0.05};
  return fix;
}

}  // namespace

TEST(AbsoluteFilter, LateFixGivesExactlyTheOnTimeResult) {
  const Eigen::Matrix3d P0 = Eigen::Vector3d(1e-4, 1e-4, 1e-3).asDiagonal();
  AbsoluteFilter on_time({}, 0.0, Pose2(1.0, 2.0, 0.3), P0);
  AbsoluteFilter late({}, 0.0, Pose2(1.0, 2.0, 0.3), P0);
  const AbsoluteFix a = fixAt(0.08, {1.14, 2.03});
  const AbsoluteFix b = fixAt(0.16, {1.16, 2.04});
  for (int k = 1; k <= 40; ++k) {
    on_time.predict(0.008 * k, turnStep(k));
    late.predict(0.008 * k, turnStep(k));
    if (k == 10) {
      on_time.applyFix(a);
    }
    if (k == 20) {
      on_time.applyFix(b);
    }
  }
  // b arrives first, then a: out of order, both late.
  const MeasurementResult rb = late.applyFix(b);
  const MeasurementResult ra = late.applyFix(a);
  EXPECT_EQ(rb.outcome, MeasurementOutcome::kApplied);
  EXPECT_EQ(ra.outcome, MeasurementOutcome::kApplied);
  EXPECT_EQ(ra.steps_repropagated, 30u);
  EXPECT_NEAR((late.pose().vector() - on_time.pose().vector()).norm(), 0.0, 1e-12);
  EXPECT_TRUE(testing::matricesNear(late.covariance(), on_time.covariance(), 1e-15));
  EXPECT_NEAR((late.estimateAt(0.08)->T_world_platform.vector() -
               on_time.estimateAt(0.08)->T_world_platform.vector())
                  .norm(),
              0.0, 1e-12);
}

TEST(AbsoluteFilter, FixesOutsideTheHistoryAreRefused) {
  AbsoluteFilterConfig config;
  config.history_steps = 16;
  AbsoluteFilter filter(config, 0.0, Pose2(), Eigen::Matrix3d::Identity() * 1e-4);
  for (int k = 1; k <= 40; ++k) {
    filter.predict(0.008 * k, turnStep(k));
  }
  EXPECT_EQ(filter.applyFix(fixAt(0.1, {0.0, 0.0})).outcome, MeasurementOutcome::kTooOld);
  EXPECT_EQ(filter.applyFix(fixAt(0.5, {0.0, 0.0})).outcome, MeasurementOutcome::kFuture);
  EXPECT_FALSE(filter.estimateAt(0.05).has_value());
}

TEST(AbsoluteFilter, OutlierIsGatedAndChangesNothing) {
  AbsoluteFilter filter({}, 0.0, Pose2(), Eigen::Matrix3d::Identity() * 1e-4);
  filter.predict(0.008, turnStep(1));
  const Pose2 before = filter.pose();
  const MeasurementResult r = filter.applyFix(fixAt(0.008, {1.0, 0.0}));
  EXPECT_EQ(r.outcome, MeasurementOutcome::kGated);
  EXPECT_GT(r.nis, filter.gateNis());
  EXPECT_EQ(filter.pose().vector(), before.vector());
}

TEST(AbsoluteFilter, MeasurementJacobianMatchesCentralDifferences) {
  const Eigen::Vector2d lever(0.3, -0.2);
  const auto h = [&](const Eigen::Vector3d& x) -> Eigen::Vector2d {
    return predictFix(Pose2(x.x(), x.y(), x.z()), lever);
  };
  const Eigen::Vector3d x(1.0, 2.0, 0.7);
  Eigen::Matrix<double, 2, 3> H;
  predictFix(Pose2(x.x(), x.y(), x.z()), lever, &H);
  EXPECT_TRUE(testing::matricesNear(H, testing::numericalJacobian<2, 3>(h, x), 1e-9));
}

TEST(AbsoluteFilter, CorrelatedResidualIsNotAveragedAwayStandingStill) {
  // 660 fixes at one spot (20 s at 33 Hz): white noise averages down to sigma / sqrt(660),
  // a bias of the table does not; the filter must not claim better than the bias.
  AbsoluteFilterConfig config;
  config.bias_state = true;
  const double bias_std = 0.002;
  AbsoluteFilter filter(config, 0.0, Pose2(1.0, 1.0, 0.0), Eigen::Matrix3d::Identity() * 1e-2);
  OdometryIncrement still;  // no motion, no covariance
  for (int k = 1; k <= 660; ++k) {
    filter.predict(0.0303 * k, still);
    AbsoluteFix fix = fixAt(0.0303 * k, {1.0, 1.0});
    fix.covariance = Eigen::Matrix2d::Identity() * 9e-6;
    fix.lever_arm.setZero();
    fix.systematic_std_m = bias_std;
    filter.applyFix(fix);
  }
  EXPECT_GT(std::sqrt(filter.covariance()(0, 0)), 0.9 * bias_std);
  EXPECT_LT(std::sqrt(filter.covariance()(0, 0)), 1.1 * bias_std);
}

TEST(AbsoluteFilter, WhiteResidualIsAddedToEachFix) {
  // Without the bias state the residual's variance joins the fix's noise (the thesis): one fix
  // of noise variance r and residual std s on a prior p gives the posterior p (r + s^2) /
  // (p + r + s^2).
  AbsoluteFilterConfig config;
  const double p = 1e-4;
  const double r = 9e-6;
  const double s = 0.003;
  AbsoluteFilter filter(config, 0.0, Pose2(1.0, 1.0, 0.0), Eigen::Matrix3d::Identity() * p);
  AbsoluteFix fix = fixAt(0.0, {1.0, 1.0});
  fix.covariance = Eigen::Matrix2d::Identity() * r;
  fix.lever_arm.setZero();
  fix.systematic_std_m = s;
  ASSERT_EQ(filter.applyFix(fix).outcome, MeasurementOutcome::kApplied);
  EXPECT_NEAR(filter.covariance()(0, 0), p * (r + s * s) / (p + r + s * s), 1e-15);
  EXPECT_DOUBLE_EQ(filter.normalisedBias().norm(), 0.0);
}

TEST(AbsoluteFilter, LateFixEquivalenceHoldsWithTheBiasAndDriftStates) {
  AbsoluteFilterConfig config;
  config.bias_state = true;
  const Eigen::Matrix3d P0 = Eigen::Vector3d(1e-4, 1e-4, 1e-3).asDiagonal();
  AbsoluteFilter on_time(config, 0.0, Pose2(1.0, 2.0, 0.3), P0);
  AbsoluteFilter late(config, 0.0, Pose2(1.0, 2.0, 0.3), P0);
  on_time.setDriftErrorVariance(1e-6);
  late.setDriftErrorVariance(1e-6);
  AbsoluteFix a = fixAt(0.08, {1.14, 2.03});
  a.systematic_std_m = 0.003;
  const AbsoluteFix b = fixAt(0.24, {1.3, 2.1});  // on time for both: re-applied by the late one
  const auto step = [](int k) {
    OdometryIncrement inc = turnStep(k);
    inc.drift_jacobian_s = Eigen::Vector3d(1e-4, -2e-4, 0.008);  // EKF1's gain times dt / Kg
    return inc;
  };
  for (int k = 1; k <= 40; ++k) {
    on_time.predict(0.008 * k, step(k));
    late.predict(0.008 * k, step(k));
    if (k == 10) {
      on_time.applyFix(a);
    }
    if (k == 30) {
      on_time.applyFix(b);
      late.applyFix(b);
    }
  }
  ASSERT_EQ(late.applyFix(a).outcome, MeasurementOutcome::kApplied);
  EXPECT_NE(on_time.driftError(), 0.0);  // the fixes informed it
  EXPECT_NEAR((late.pose().vector() - on_time.pose().vector()).norm(), 0.0, 1e-12);
  EXPECT_NEAR((late.normalisedBias() - on_time.normalisedBias()).norm(), 0.0, 1e-12);
  EXPECT_NEAR(late.driftError() - on_time.driftError(), 0.0, 1e-12);
  EXPECT_TRUE(testing::matricesNear(late.covariance(), on_time.covariance(), 1e-15));
}

TEST(AbsoluteFilter, DriftErrorMakesTheHeadingVarianceGrowWithTimeSquared) {
  // Rotating in place, each increment's heading moves by dt per rad/s of drift error: after n
  // steps the heading variance is var_eps (n dt)^2, all of it correlated with epsilon.
  AbsoluteFilterConfig config;
  config.acceleration_noise = false;
  AbsoluteFilter filter(config, 0.0, Pose2(1.0, 1.0, 0.0), Eigen::Matrix3d::Zero());
  const double var_eps = 4.7e-8;
  filter.setDriftErrorVariance(var_eps);
  constexpr double kDt = 0.008;
  constexpr int kSteps = 1250;
  OdometryIncrement spin;
  spin.increment = {0.0, 0.0, 0.002};
  spin.drift_jacobian_s = Eigen::Vector3d(0.0, 0.0, kDt);
  for (int k = 1; k <= kSteps; ++k) {
    filter.predict(kDt * k, spin);
  }
  const double t = kDt * kSteps;
  EXPECT_NEAR(filter.covariance()(2, 2), var_eps * t * t, 1e-12 * var_eps * t * t);
  EXPECT_NEAR(filter.covariance()(0, 0), 0.0, 1e-20);  // in place: no position error
  EXPECT_DOUBLE_EQ(filter.driftError(), 0.0);          // nothing has informed it
}

TEST(AbsoluteFilter, FixesEstimateTheDriftErrorAndCorrectTheIncrements) {
  // Driving straight along x with a drift error: the heading turns the track, the fixes see it.
  // Fixes on the true straight line pull epsilon towards the error that was injected.
  AbsoluteFilterConfig config;
  config.acceleration_noise = false;
  const Eigen::Matrix3d P0 = Eigen::Vector3d(1e-6, 1e-6, 1e-8).asDiagonal();
  AbsoluteFilter filter(config, 0.0, Pose2(0.5, 2.5, 0.0), P0);
  filter.setDriftErrorVariance(1e-6);
  constexpr double kDt = 0.008;
  const double eps = 5e-4;  // rad/s: the increments' heading carries +eps dt each step
  OdometryIncrement step;
  step.increment = {0.008, 0.0, eps * kDt};
  step.covariance = Eigen::Vector3d(1e-10, 1e-10, 1e-12).asDiagonal();
  step.drift_jacobian_s = Eigen::Vector3d(0.0, 0.0, kDt);
  for (int k = 1; k <= 500; ++k) {
    filter.predict(kDt * k, step);
    if (k % 4 == 0) {
      AbsoluteFix fix = fixAt(kDt * k, {0.5 + 0.008 * k, 2.5});
      fix.covariance = Eigen::Matrix2d::Identity() * 1e-6;
      fix.lever_arm.setZero();
      ASSERT_EQ(filter.applyFix(fix).outcome, MeasurementOutcome::kApplied);
    }
  }
  EXPECT_NEAR(filter.driftError(), eps, 0.1 * eps);
  EXPECT_NEAR(filter.pose().heading(), 0.0, 0.1 * eps * kDt * 500);
}

}  // namespace omniloc
