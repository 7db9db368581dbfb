#include "omniloc/filters/absolute_filter.hpp"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "omniloc/odometry/pose_propagation.hpp"
#include "omniloc/sensors/range_bearing_model.hpp"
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

/// A 3.2 s arc (0.3 m/s, 0.19 rad/s, the bench's circle) with the bias and drift states on,
/// measurements made every `every` steps and arriving `delay_steps` steps later (23: 180 ms),
/// from a start estimate that is off by `heading_error`. The same inputs go to one filter per
/// late_update, so the runs differ only by how the late measurements reach the later steps.
struct LateRun {
  bool range_bearing = false;
  int steps = 400;
  int every = 4;
  int delay_steps = 23;
  int per_step = 1;  ///< measurements made at a measuring step
  double heading_error = 0.0;
  double heading_std = 0.01;
  double tolerance_m = 1e-6;  ///< late_linearisation_tolerance_m
  std::size_t history_steps = 256;
  /// Fixes depend on the delay (Measurement::delay_dependent), whose error has this prior std
  /// [s] (0: not), and were truly measured delay_error_steps steps before their stamp.
  double delay_std_s = 0.0;
  int delay_error_steps = 0;
};

struct LateRunResult {
  AbsoluteFilter filter;
  int late = 0;              ///< measurements applied at a past step
  int cross_covariance = 0;  ///< of them, carried by the cross-covariance
  /// Sum over the late measurements of 0.5 dpsi^2 d, dpsi the heading correction at the newest
  /// step and d the distance from the measurement's step to the newest: the second-order term
  /// that replay's re-linearisation keeps and the cross-covariance drops.
  double relinearisation_m = 0.0;
  double largest_heading_correction = 0.0;  ///< [rad]
  double shortest_span_m = 1e300;           ///< of the late measurements' d
};

LateRunResult runLate(const LateRun& run, LateUpdate method) {
  AbsoluteFilterConfig config;
  config.bias_state = true;
  config.late_update = method;
  config.late_linearisation_tolerance_m = run.tolerance_m;
  config.history_steps = run.history_steps;
  const Pose2 truth0(1.0, 2.0, 0.3);
  const Eigen::Matrix3d P0 =
      Eigen::Vector3d(1e-4, 1e-4, run.heading_std * run.heading_std).asDiagonal();
  LateRunResult out{AbsoluteFilter(config, 0.0, Pose2(1.0, 2.0, 0.3 + run.heading_error), P0)};
  out.filter.setDriftErrorVariance(1e-6);
  out.filter.setDelayErrorVariance(run.delay_std_s * run.delay_std_s);
  std::vector<Pose2> path{truth0};  // the true pose at every step
  std::mt19937 rng(11);
  std::normal_distribution<double> unit;
  const std::vector<Eigen::Vector2d> landmarks = {{2.0, 3.0}, {0.0, 4.0}, {3.0, 1.0}, {1.5, 5.0}};
  const Pose2 T_platform_sensor(0.2, 0.05, 0.1);
  std::vector<std::pair<int, Measurement>> in_flight;
  Pose2 truth = truth0;
  for (int k = 1; k <= run.steps; ++k) {
    OdometryIncrement inc = turnStep(k);
    inc.drift_jacobian_s = Eigen::Vector3d(1e-4, -2e-4, 0.008);
    truth = propagatePose(truth, inc.increment);
    path.push_back(truth);
    out.filter.predict(0.008 * k, inc);
    for (int i = 0; k % run.every == 0 && i < run.per_step; ++i) {
      Measurement m;
      m.t_s = 0.008 * k;
      m.systematic_std_m = 0.0;
      if (run.range_bearing) {
        m.kind = MeasurementKind::kRangeBearing;
        m.T_platform_sensor = T_platform_sensor;
        m.p_target_world =
            landmarks[static_cast<std::size_t>(k / run.every + i) % landmarks.size()];
        m.R = Eigen::Vector2d(0.01 * 0.01, 0.005 * 0.005).asDiagonal();
        m.z = predictRangeBearing(truth, T_platform_sensor, m.p_target_world) +
              Eigen::Vector2d(0.01 * unit(rng), 0.005 * unit(rng));
      } else {
        m.kind = MeasurementKind::kPositionFix;
        m.T_platform_sensor = Pose2(Eigen::Vector2d(0.1, -0.05), Rotation2());
        m.R = Eigen::Matrix2d::Identity() * 9e-6;
        m.systematic_std_m = 0.002;
        m.delay_dependent = run.delay_std_s > 0.0;
        const Pose2& then = path[static_cast<std::size_t>(std::max(0, k - run.delay_error_steps))];
        m.z = predictFix(then, m.T_platform_sensor.translation()) +
              Eigen::Vector2d(0.003 * unit(rng), 0.003 * unit(rng));
      }
      in_flight.emplace_back(k + run.delay_steps, m);
    }
    for (const auto& [arrival, m] : in_flight) {
      if (arrival != k) {
        continue;
      }
      const Pose2 before = out.filter.pose();
      const double d = (out.filter.pose().translation() -
                        out.filter.estimateAt(m.t_s)->T_world_platform.translation())
                           .norm();
      const MeasurementResult r = out.filter.applyMeasurement(m);
      if (r.outcome != MeasurementOutcome::kApplied &&
          r.outcome != MeasurementOutcome::kDownweighted) {
        continue;
      }
      const double dpsi = out.filter.pose().heading() - before.heading();
      ++out.late;
      out.cross_covariance += r.cross_covariance ? 1 : 0;
      out.relinearisation_m += 0.5 * dpsi * dpsi * d;
      out.largest_heading_correction = std::max(out.largest_heading_correction, std::abs(dpsi));
      out.shortest_span_m = std::min(out.shortest_span_m, d);
    }
  }
  return out;
}

::testing::AssertionResult symmetricPositiveSemiDefinite(const Eigen::Matrix3d& P) {
  if (!(P == P.transpose())) {
    return ::testing::AssertionFailure() << "not symmetric:\n" << P;
  }
  const double smallest = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(P).eigenvalues()(0);
  if (smallest < -1e-15 * P.trace()) {
    return ::testing::AssertionFailure() << "smallest eigenvalue " << smallest << ":\n" << P;
  }
  return ::testing::AssertionSuccess();
}

/// Largest difference between two runs over every stored step: position [m], heading [rad] and
/// covariance (relative to the replayed covariance's largest entry).
struct RunDifference {
  double position_m = 0.0;
  double heading_rad = 0.0;
  double covariance_relative = 0.0;
};

RunDifference difference(const AbsoluteFilter& a, const AbsoluteFilter& replay) {
  RunDifference d;
  for (std::size_t age = 0; age < replay.storedSteps(); ++age) {
    const PoseEstimate x = a.recent(age);
    const PoseEstimate y = replay.recent(age);
    d.position_m = std::max(
        d.position_m, (x.T_world_platform.translation() - y.T_world_platform.translation()).norm());
    d.heading_rad = std::max(d.heading_rad,
                             std::abs(x.T_world_platform.heading() - y.T_world_platform.heading()));
    d.covariance_relative =
        std::max(d.covariance_relative, (x.covariance - y.covariance).cwiseAbs().maxCoeff() /
                                            y.covariance.cwiseAbs().maxCoeff());
  }
  return d;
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
  // b goes through the cross-covariance (nothing later is stored), a through replay (b is).
  const MeasurementResult rb = late.applyFix(b);
  const MeasurementResult ra = late.applyFix(a);
  EXPECT_EQ(rb.outcome, MeasurementOutcome::kApplied);
  EXPECT_EQ(ra.outcome, MeasurementOutcome::kApplied);
  EXPECT_TRUE(rb.cross_covariance);
  EXPECT_FALSE(ra.cross_covariance);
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
  // On time for both, re-applied by the late one: a measurement at a later step makes the
  // cross-covariance path fall back to replay, so the equivalence is exact by default too.
  const AbsoluteFix b = fixAt(0.24, {1.19, 2.03});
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
      ASSERT_EQ(on_time.applyFix(b).outcome, MeasurementOutcome::kApplied);
      ASSERT_EQ(late.applyFix(b).outcome, MeasurementOutcome::kApplied);
    }
  }
  const MeasurementResult ra = late.applyFix(a);
  ASSERT_EQ(ra.outcome, MeasurementOutcome::kApplied);
  EXPECT_FALSE(ra.cross_covariance);
  EXPECT_EQ(ra.steps_repropagated, 30u);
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

TEST(AbsoluteFilter, TheDriftsRandomWalkMakesTheHeadingVarianceGrowWithTimeCubed) {
  // A drift known exactly at t = 0 that wanders as a random walk of strength q: the heading's
  // error is its integral, of variance q^2 t^3 / 3 (the discrete sum, with epsilon's noise added
  // after each step's use, is q^2 dt^3 sum_{k < n} k^2 = q^2 dt^3 (n - 1) n (2n - 1) / 6).
  AbsoluteFilterConfig config;
  config.acceleration_noise = false;
  config.drift_random_walk = 1.14e-5;
  AbsoluteFilter filter(config, 0.0, Pose2(1.0, 1.0, 0.0), Eigen::Matrix3d::Zero());
  constexpr double kDt = 0.008;
  constexpr int kSteps = 7500;  // 60 s
  OdometryIncrement spin;
  spin.increment = {0.0, 0.0, 0.002};
  spin.drift_jacobian_s = Eigen::Vector3d(0.0, 0.0, kDt);
  for (int k = 1; k <= kSteps; ++k) {
    filter.predict(kDt * k, spin);
  }
  const double n = kSteps;
  const double q2 = config.drift_random_walk * config.drift_random_walk;
  const double expected = q2 * kDt * kDt * kDt * (n - 1.0) * n * (2.0 * n - 1.0) / 6.0;
  EXPECT_NEAR(filter.covariance()(2, 2), expected, 1e-9 * expected);
  EXPECT_NEAR(expected, q2 * std::pow(60.0, 3) / 3.0, 1e-3 * expected);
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

// The cross-covariance update is the Kalman update of the system linearised about the trajectory
// as it was propagated; replay re-linearises about the corrected one. For the mean the first
// difference is second order: a heading correction dpsi at the measurement's step turns the
// track from there to the newest step (length d) by dpsi, which replay does exactly and the
// linear transition to first order, leaving 0.5 dpsi^2 d. Later updates are computed at states
// that differ by the earlier terms, and the filter forgets a difference only as fast as the
// measurements pull both runs together, so the bound for a run is the sum of the terms over its
// late measurements, with a factor 3 for the gains computed at the differing states (observed:
// 0.2 to 1.2 times the sum). The heading differs only through those gains: by at most the sum
// over the shortest span d. The covariance differs at first order: replay turns each step's
// u = (-dy, dx) and increment covariance by the heading correction, so relatively by at most
// the largest heading correction; so do the other states, in units of their std.
namespace {

void expectAgreement(const LateRunResult& x, const LateRunResult& replay) {
  ASSERT_GT(x.late, 0);
  const RunDifference d = difference(x.filter, replay.filter);
  EXPECT_LE(d.position_m, 3.0 * x.relinearisation_m);
  EXPECT_LE(d.heading_rad, x.relinearisation_m / x.shortest_span_m);
  EXPECT_LE(d.covariance_relative, x.largest_heading_correction);
  // The bias and the drift error are reached only through the gains: in units of their prior
  // std (1, and 1e-3 rad/s from setDriftErrorVariance(1e-6)), like the covariance.
  EXPECT_LE(std::abs(x.filter.driftError() - replay.filter.driftError()),
            1e-3 * x.largest_heading_correction);
  EXPECT_LE((x.filter.normalisedBias() - replay.filter.normalisedBias()).norm(),
            x.largest_heading_correction);
  for (std::size_t age = 0; age < x.filter.storedSteps(); ++age) {
    ASSERT_TRUE(symmetricPositiveSemiDefinite(x.filter.recent(age).covariance)) << "age " << age;
  }
}

}  // namespace

TEST(AbsoluteFilter, CrossCovarianceAgreesWithReplayForLateFixes) {
  const LateRun run;  // fixes 180 ms late every 4 steps, as the thesis's tracker
  const LateRunResult x = runLate(run, LateUpdate::kCrossCovariance);
  const LateRunResult replay = runLate(run, LateUpdate::kReplay);
  EXPECT_EQ(x.cross_covariance, x.late);
  EXPECT_EQ(replay.cross_covariance, 0);
  expectAgreement(x, replay);
  // What it amounts to here (0.003 m fixes): microns, against a position std of millimetres.
  EXPECT_LT(difference(x.filter, replay.filter).position_m, 2e-5);
}

TEST(AbsoluteFilter, CrossCovarianceAgreesWithReplayWithTheDelayState) {
  LateRun run;
  run.steps = 800;
  run.delay_std_s = 0.05;
  run.delay_error_steps = 5;  // 40 ms: the tracker's delay 40 ms longer than configured
  const LateRunResult x = runLate(run, LateUpdate::kCrossCovariance);
  const LateRunResult replay = runLate(run, LateUpdate::kReplay);
  EXPECT_EQ(x.cross_covariance, x.late);
  expectAgreement(x, replay);
  EXPECT_LE(std::abs(x.filter.delayError() - replay.filter.delayError()),
            0.05 * x.largest_heading_correction);
  // The fixes on the arc inform the delay, though at a constant speed on an arc it trades with
  // the heading (a path turned about the arc's centre by omega delta): 40 ms within three of
  // its claimed stds, which are below half the prior's.
  const double std_s = std::sqrt(x.filter.delayErrorVariance());
  EXPECT_LT(std_s, 0.5 * run.delay_std_s);
  EXPECT_NEAR(x.filter.delayError(), 0.04, 3.0 * std_s);
}

TEST(AbsoluteFilter, DelayJacobianIsMinusTheSensorsVelocity) {
  // On the arc of turnStep, h(t - delta) of a fix at the lever arm, by central differences of
  // the exactly propagated path, against the filter's velocity over its 0.4 s window (a chord
  // of an arc of radius 1.6 m: short of the tangent by 1 - sinc(0.075 rad), 1e-3 relative).
  AbsoluteFilterConfig config;
  AbsoluteFilter filter(config, 0.0, Pose2(1.0, 2.0, 0.3), Eigen::Matrix3d::Identity() * 1e-4);
  filter.setDelayErrorVariance(0.05 * 0.05);
  OdometryIncrement arc;
  arc.increment = {0.0024, 0.0, 0.0015};
  arc.covariance = Eigen::Matrix3d::Identity() * 1e-12;
  constexpr int kSteps = 100;
  for (int k = 1; k <= kSteps; ++k) {
    filter.predict(0.008 * k, arc);
  }
  const Eigen::Vector2d lever(0.1, -0.05);
  const double t = 0.008 * 60;  // 40 steps (320 ms) late: the window fits on both sides
  const Pose2 at_t = filter.estimateAt(t)->T_world_platform;
  const auto h_of_delay = [&](const Eigen::Matrix<double, 1, 1>& delta) {
    const double steps_back = delta(0) / 0.008;
    const Pose2 then =
        propagatePose(at_t, Increment2::fromVector(-steps_back * arc.increment.vector()));
    return Eigen::Vector2d(predictFix(then, lever));
  };
  const Eigen::Matrix<double, 2, 1> numeric =
      testing::numericalJacobian<2, 1>(h_of_delay, Eigen::Matrix<double, 1, 1>(0.0));
  Measurement m = positionFixMeasurement(fixAt(t, predictFix(at_t, lever)), 1e9);
  m.T_platform_sensor = Pose2(lever, Rotation2());
  m.R = Eigen::Matrix2d::Identity();  // barely moves the state
  m.delay_dependent = true;
  const MeasurementResult r = filter.applyMeasurement(m);
  ASSERT_EQ(r.outcome, MeasurementOutcome::kApplied);
  EXPECT_LT((r.delay_jacobian - numeric.col(0)).norm(), 1e-3 * numeric.norm());
  // The sensor's speed: the platform's 0.3 m/s plus the lever arm turning at 0.1875 rad/s.
  const Eigen::Vector2d v_platform(0.3 - 0.1875 * lever.y(), 0.1875 * lever.x());
  EXPECT_NEAR(numeric.norm(), v_platform.norm(), 1e-6);
}

TEST(AbsoluteFilter, CrossCovarianceAgreesWithReplayForLateRangeBearing) {
  LateRun run;
  run.range_bearing = true;  // non-linear: h and H at the measurement's step, as replay has them
  const LateRunResult x = runLate(run, LateUpdate::kCrossCovariance);
  const LateRunResult replay = runLate(run, LateUpdate::kReplay);
  EXPECT_EQ(x.cross_covariance, x.late);
  expectAgreement(x, replay);
}

TEST(AbsoluteFilter, CrossCovarianceStaysConsistentWhenItsRecordOverflows) {
  // Three landmarks every step, 8 steps late, 32 steps kept: about 100 corrections outlive the
  // 32 the record holds, so the oldest are applied to their steps and dropped.
  LateRun run;
  run.range_bearing = true;
  run.every = 1;
  run.per_step = 3;
  run.delay_steps = 8;
  run.history_steps = 32;
  const LateRunResult x = runLate(run, LateUpdate::kCrossCovariance);
  const LateRunResult replay = runLate(run, LateUpdate::kReplay);
  EXPECT_EQ(x.cross_covariance, x.late);
  expectAgreement(x, replay);
}

TEST(AbsoluteFilter, LargeHeadingCorrectionsAreReplayed) {
  // Worst case: the start heading off by 0.05 rad with a std to match, so the first fixes
  // correct the heading by centimetres' worth over the 0.055 m of a 180 ms span.
  LateRun run;
  run.heading_error = 0.05;
  run.heading_std = 0.05;
  const LateRunResult replay = runLate(run, LateUpdate::kReplay);
  const LateRunResult guarded = runLate(run, LateUpdate::kCrossCovariance);
  EXPECT_LT(guarded.cross_covariance, guarded.late);  // the first ones were replayed
  expectAgreement(guarded, replay);
  run.tolerance_m = std::numeric_limits<double>::infinity();
  const LateRunResult unguarded = runLate(run, LateUpdate::kCrossCovariance);
  EXPECT_EQ(unguarded.cross_covariance, unguarded.late);
  expectAgreement(unguarded, replay);
  EXPECT_LT(difference(guarded.filter, replay.filter).position_m,
            difference(unguarded.filter, replay.filter).position_m);
}

TEST(AbsoluteFilter, OneLateFixDiffersFromReplayByItsSecondOrderTerm) {
  // One fix, 30 steps late, correcting the heading by about 0.02 rad: the predicted term
  // 0.5 dpsi^2 d is the difference (to the first omitted order), and above the tolerance the
  // filter replays it exactly.
  const auto run = [](double tolerance_m, double& dpsi, double& d) {
    AbsoluteFilterConfig config;
    config.late_linearisation_tolerance_m = tolerance_m;
    AbsoluteFilter filter(config, 0.0, Pose2(1.0, 2.0, 0.3),
                          Eigen::Vector3d(1e-6, 1e-6, 1e-3).asDiagonal());
    for (int k = 1; k <= 40; ++k) {
      filter.predict(0.008 * k, turnStep(k));
    }
    const Pose2 at = filter.estimateAt(0.08)->T_world_platform;
    const Pose2 before = filter.pose();
    AbsoluteFix fix = fixAt(0.08, predictFix(Pose2(at.translation(), at.rotation().turnedBy(0.03)),
                                             Eigen::Vector2d(0.1, -0.05)));
    fix.lever_arm = Eigen::Vector2d(0.1, -0.05);
    fix.covariance = Eigen::Matrix2d::Identity() * 1e-8;
    const MeasurementResult r = filter.applyFix(fix);
    EXPECT_EQ(r.outcome, MeasurementOutcome::kApplied);
    dpsi = filter.pose().heading() - before.heading();
    d = (before.translation() - at.translation()).norm();
    return std::make_pair(filter, r);
  };
  double dpsi = 0.0;
  double d = 0.0;
  const auto [replayed, r_replayed] = run(0.0, dpsi, d);
  const auto [linear, r_linear] = run(std::numeric_limits<double>::infinity(), dpsi, d);
  EXPECT_FALSE(r_replayed.cross_covariance);
  EXPECT_TRUE(r_linear.cross_covariance);
  const double term = 0.5 * dpsi * dpsi * d;
  EXPECT_GT(std::abs(dpsi), 0.01);
  const double difference_m = (linear.pose().translation() - replayed.pose().translation()).norm();
  EXPECT_GT(difference_m, 0.5 * term);
  EXPECT_LT(difference_m, 2.0 * term);
  EXPECT_TRUE(symmetricPositiveSemiDefinite(linear.covariance()));
}

}  // namespace omniloc
