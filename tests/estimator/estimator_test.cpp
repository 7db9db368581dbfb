#include "omniloc/estimator/estimator.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <stdexcept>

#include "omniloc/experiments/run_pipeline.hpp"
#include "omniloc/geometry/angle.hpp"
#include "support/statistics.hpp"
#include "support/tracker_fixtures.hpp"

namespace omniloc {

namespace {

struct FusedRun {
  SimulatedRunFiles files;
  RunSamples samples;
};

FusedRun simulateCircle(std::uint64_t seed, NoiseLevel noise,
                        WheelMode wheels = WheelMode::kInadmissible, double radius = 1.75) {
  ScenarioSpec spec;
  spec.kind = "circle";
  spec.radius_m = radius;
  SimulatorConfig config;
  config.seed = seed;
  config.noise = noise;
  config.wheels = wheels;
  config.simulate_gyro = true;
  config.simulate_tracker = true;
  FusedRun run{simulateScenario(spec, config), {}};
  run.samples = {run.files.run.odometry, run.files.gyro, run.files.tracker, {}, {}, {}};
  return run;
}

TrackerCalibration table(const FusedRun& run) {
  return tableFromSurvey(*run.files.tracker_calibration);
}

EstimateResult estimate(const FusedRun& run, bool gyro, bool tracker, bool compensate = true) {
  EstimateOptions options;
  options.initial_pose = run.files.info.initial_pose;
  options.fusion = FusionSettings{};
  options.fusion.use_gyro = gyro;
  options.fusion.use_tracker = tracker;
  options.fusion.delay_compensation = compensate;
  return estimateRun(run.files.info.platform, run.samples, table(run), options);
}

TrajectoryEvaluation evaluate(const FusedRun& run, const EstimateResult& result) {
  return evaluateTrajectory(run.files.run.groundtruth, result.rows);
}

double endPositionError(const TrajectoryEvaluation& e) {
  return std::hypot(e.end_error.longitudinal_m, e.end_error.lateral_m);
}

/// A 4 m straight at 0.2 m/s (20 s) with odometry and a gyro, random errors, after a standstill
/// of standstill_s (0: the simulator's default with a gyro, 20 s).
FusedRun simulateGyroStraight(std::uint64_t seed, double standstill_s) {
  ScenarioSpec spec;
  spec.kind = "straight";
  spec.length_m = 4.0;
  spec.speed_mps = 0.2;
  spec.standstill_s = standstill_s;
  SimulatorConfig config;
  config.seed = seed;
  config.noise = NoiseLevel::kRandom;
  config.simulate_gyro = true;
  FusedRun run{simulateScenario(spec, config), {}};
  run.samples = {run.files.run.odometry, run.files.gyro, {}, {}, {}, {}};
  return run;
}

/// Odometry + gyro, from the run's initial pose.
EstimateOptions odometryAndGyro(const FusedRun& run) {
  EstimateOptions options;
  options.initial_pose = run.files.info.initial_pose;
  options.fusion.use_gyro = true;
  options.fusion.use_tracker = false;
  return options;
}

/// e_psi^2 / P_psi of the last estimate.
double finalHeadingNees(const FusedRun& run, const EstimateResult& result) {
  const EstimateRow& last = result.rows.back();
  const double e = angleDifference(run.files.run.groundtruth.back().T_world_platform.heading(),
                                   last.T_world_platform.heading());
  return e * e / last.covariance(2, 2);
}

}  // namespace

TEST(Estimator, FusionPaysOnTheIwcCircle) {
  const FusedRun run = simulateCircle(11, NoiseLevel::kDefault);
  const TrajectoryEvaluation odometry = evaluate(run, estimate(run, false, false));
  const TrajectoryEvaluation gyro = evaluate(run, estimate(run, true, false));
  const TrajectoryEvaluation all = evaluate(run, estimate(run, true, true));
  EXPECT_LT(std::abs(gyro.end_error.heading_rad), std::abs(odometry.end_error.heading_rad));
  EXPECT_LT(10.0 * endPositionError(all), endPositionError(odometry))
      << endPositionError(all) << " vs " << endPositionError(odometry);
}

TEST(Estimator, DelayCompensationAtLeastHalvesThePositionRmse) {
  const FusedRun run = simulateCircle(12, NoiseLevel::kDefault);
  const double compensated = evaluate(run, estimate(run, true, true, true)).rmse_position_m;
  const double naive = evaluate(run, estimate(run, true, true, false)).rmse_position_m;
  EXPECT_LT(2.0 * compensated, naive) << compensated << " vs " << naive;
}

TEST(Estimator, OutlierFixesAreGatedAndMoveNothing) {
  FusedRun clean = simulateCircle(13, NoiseLevel::kDefault);
  FusedRun dirty = clean;
  const TrackerCalibration lab = table(clean);
  std::vector<TrackerSample> kept;
  int outliers = 0;
  int off_mesh = 0;
  for (std::size_t k = 0; k < clean.samples.tracker.size(); ++k) {
    if (k % 50 == 25) {
      const double direction = 0.7 * static_cast<double>(k);
      dirty.samples.tracker[k].p_raw += Eigen::Vector2d(std::cos(direction), std::sin(direction));
      ++outliers;
      off_mesh += lab.correct(dirty.samples.tracker[k].p_raw) ? 0 : 1;
    } else {
      kept.push_back(clean.samples.tracker[k]);
    }
  }
  // Some land beyond the surveyed area, where the table cannot correct them.
  ASSERT_GT(off_mesh, 0);
  clean.samples.tracker = kept;  // the same run with the outliers never received
  const EstimateResult with = estimate(dirty, true, true);
  const EstimateResult without = estimate(clean, true, true);
  // All are gated, those off the mesh too: a metre is more than any distortion explains.
  EXPECT_EQ(with.counters.of(AbsoluteSensor::kTracker).gated -
                without.counters.of(AbsoluteSensor::kTracker).gated,
            static_cast<std::uint64_t>(outliers));
  EXPECT_EQ(with.counters.of(AbsoluteSensor::kTracker).outside_calibration,
            without.counters.of(AbsoluteSensor::kTracker).outside_calibration);
  ASSERT_EQ(with.rows.size(), without.rows.size());
  double worst = 0.0;
  for (std::size_t k = 0; k < with.rows.size(); ++k) {
    worst = std::max(worst, (with.rows[k].T_world_platform.translation() -
                             without.rows[k].T_world_platform.translation())
                                .norm());
  }
  EXPECT_LT(worst, 0.01);
}

TEST(Estimator, AGenuineFixJustOffTheMeshIsOutsideCalibrationNotGated) {
  // An undistorted 7 x 7 grid; the platform stands 1 cm inside its x = 0 edge.
  const TrackerGrid grid = testing::undistortedThesisGrid(1e-5);
  const FusionSettings settings;
  Estimator estimator(OdometryModel(thesisPlatform(), KinematicsMethod::kLeastSquares, {}),
                      settings, TrackerCalibration(grid, 0.0), Pose2(0.01, 2.5, 0.0),
                      Eigen::Vector3d(1e-4, 1e-4, 1e-4).asDiagonal());
  OdometrySample s;
  s.module_count = 4;
  for (int k = 0; k <= 10; ++k) {
    s.t_s = k * 0.008;
    estimator.addGyro({s.t_s, 0.0});
    estimator.addOdometry(s);
  }
  // Fixes measured at the newest step, arriving the tracker's delay later.
  const double arrival = s.t_s + settings.tracker_delay_s;
  // 5 mm off the mesh and 1.5 cm from the estimate (std 1 cm, NIS about 2): may well be real.
  EXPECT_EQ(estimator.addTracker({arrival, Eigen::Vector2d(-0.005, 2.5)}),
            TrackerOutcome::kOutsideCalibration);
  // A metre off: an outlier.
  EXPECT_EQ(estimator.addTracker({arrival, Eigen::Vector2d(-0.98, 2.5)}), TrackerOutcome::kGated);
  // Measured before the history, off the mesh or on it: too old.
  EXPECT_EQ(estimator.addTracker({arrival - 100.0, Eigen::Vector2d(-0.98, 2.5)}),
            TrackerOutcome::kTooOld);
  // Measured after the newest state: nothing to test it against yet.
  EXPECT_EQ(estimator.addTracker({arrival + 0.1, Eigen::Vector2d(-0.98, 2.5)}),
            TrackerOutcome::kOutsideCalibration);
  const TrackerCounters c = estimator.counters().of(AbsoluteSensor::kTracker);
  EXPECT_EQ(c.outside_calibration, 2u);
  EXPECT_EQ(c.gated, 1u);
  EXPECT_EQ(c.too_old, 1u);
}

TEST(Estimator, BadSamplesAreRejectedCountedAndNeverPropagated) {
  FusedRun run = simulateCircle(14, NoiseLevel::kRandom);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  run.samples.gyro[3000].rate_radps = nan;
  run.samples.gyro[3001].t_s = run.samples.gyro[2990].t_s;  // back in time
  run.samples.tracker[700].t_s += 50.0;                     // far in the future
  run.samples.tracker[701].t_s -= 30.0;                     // far in the past
  run.samples.tracker[702].p_raw.x() = std::numeric_limits<double>::infinity();
  const EstimateResult result = estimate(run, true, true);
  EXPECT_EQ(result.counters.gyro.rejected_non_finite, 1u);
  EXPECT_EQ(result.counters.gyro.rejected_time, 1u);
  EXPECT_EQ(result.counters.of(AbsoluteSensor::kTracker).future, 1u);
  EXPECT_EQ(result.counters.of(AbsoluteSensor::kTracker).too_old, 1u);
  EXPECT_EQ(result.counters.of(AbsoluteSensor::kTracker).rejected_non_finite, 1u);
  for (const EstimateRow& row : result.rows) {
    ASSERT_TRUE(row.T_world_platform.vector().allFinite() && row.covariance.allFinite());
  }
  EXPECT_LT(endPositionError(evaluate(run, result)), 0.01);
}

TEST(Estimator, DriftIsMeasuredFromTheStandstill) {
  const FusedRun run = simulateCircle(15, NoiseLevel::kRandom);
  const EstimateResult result = estimate(run, true, false);
  ASSERT_TRUE(result.counters.drift_measured);
  // The mean of 20 s of rate noise of variance Vdot_g / dt: std sqrt(Vdot_g / 20 s).
  const double sigma = std::sqrt(GyroTruth{}.time_variance_rad2_per_s / 20.0);
  EXPECT_NEAR(result.counters.drift_radps, GyroTruth{}.drift_radps, testing::kZ999 * sigma);
}

/// Mean NEES of the final estimate over seeds, all three sensors, random errors: within the
/// two-sided 99.9 % chi-square band of 3 * seeds degrees of freedom.
TEST(Estimator, FinalEstimateIsConsistentWithAllThreeSensors) {
  constexpr int kSeeds = 30;
  double sum = 0.0;
  for (int s = 0; s < kSeeds; ++s) {
    const FusedRun run = simulateCircle(1000 + s, NoiseLevel::kRandom, WheelMode::kAdmissible, 1.0);
    const EstimateResult result = estimate(run, true, true);
    const EstimateRow& last = result.rows.back();
    const TimedPose& truth = run.files.run.groundtruth.back();
    sum += nees(truth.T_world_platform, last);
  }
  const double dof = 3.0 * kSeeds;
  EXPECT_GT(sum, testing::chiSquareQuantile(dof, -testing::kZ999));
  EXPECT_LT(sum, testing::chiSquareQuantile(dof, testing::kZ999));
}

/// Odometry + gyro on the IWC circle with the reference platform's errors (systematic ones
/// included): the wheels fight, their heading is biased by about 0.2 rad a turn, and EKF1 takes
/// the heading from the gyro while they do. The final NEES must lie in the two-sided 99.9 %
/// chi-square band of 3 * seeds dof. The time-averaged NEES of a run has mean 3 and a variance
/// no larger than one sample's (6: averaging correlated chi-square values cannot add spread),
/// so the mean over seeds lies within 3 +- 3.29 sqrt(6 / seeds).
TEST(Estimator, OdometryPlusGyroIsConsistentOnTheIwcCircle) {
  constexpr int kSeeds = 30;
  double final_sum = 0.0;
  double over_time_sum = 0.0;
  for (int s = 0; s < kSeeds; ++s) {
    const FusedRun run = simulateCircle(2000 + s, NoiseLevel::kDefault);
    const EstimateResult result = estimate(run, true, false);
    EXPECT_GT(result.counters.odometry_heading_from_gyro, result.counters.odometry_with_gyro / 2);
    final_sum += nees(run.files.run.groundtruth.back().T_world_platform, result.rows.back());
    over_time_sum += evaluate(run, result).nees_mean;
  }
  const double dof = 3.0 * kSeeds;
  EXPECT_GT(final_sum, testing::chiSquareQuantile(dof, -testing::kZ999));
  EXPECT_LT(final_sum, testing::chiSquareQuantile(dof, testing::kZ999));
  EXPECT_NEAR(over_time_sum / kSeeds, 3.0, testing::kZ999 * std::sqrt(6.0 / kSeeds));
}

/// On admissible wheels nothing fights: the odometry's heading is fused with the gyro's.
TEST(Estimator, AdmissibleWheelsKeepTheOdometryHeading) {
  const FusedRun run = simulateCircle(16, NoiseLevel::kDefault, WheelMode::kAdmissible, 1.0);
  const EstimateResult result = estimate(run, true, false);
  EXPECT_GT(result.counters.odometry_with_gyro, 0u);
  EXPECT_EQ(result.counters.odometry_heading_from_gyro, 0u);
}

/// A drift measured from T seconds of standstill is off by a random epsilon of variance
/// Vdot_g / T, and the heading error it makes grows with the time since: on a 20 s straight
/// after a 6 s standstill (the estimator needs 5 s), that is several times the gyro's
/// own noise. The final heading NEES over the seeds must lie in the two-sided 99.9 %
/// chi-square band of `seeds` dof. Measured: 0.89 per seed; without the drift-error state
/// (the heading variance growing only linearly) about 3.3.
TEST(Estimator, HeadingStaysConsistentWithTheDriftsOwnError) {
  constexpr int kSeeds = 100;
  double sum = 0.0;
  for (int s = 0; s < kSeeds; ++s) {
    const FusedRun run = simulateGyroStraight(3000 + s, 6.0);
    const EstimateResult result =
        estimateRun(run.files.info.platform, run.samples, std::nullopt, odometryAndGyro(run));
    ASSERT_TRUE(result.counters.drift_measured);
    sum += finalHeadingNees(run, result);
  }
  EXPECT_GT(sum, testing::chiSquareQuantile(kSeeds, -testing::kZ999));
  EXPECT_LT(sum, testing::chiSquareQuantile(kSeeds, testing::kZ999));
}

/// Without a standstill measurement the configured drift is used, and it is off by some error. Here
/// the error is drawn per seed from N(0, sigma^2) and gyro.drift_std says sigma: on a 20 s straight
/// it makes a heading error of about sigma * 20 s = 0.01 rad, twice the gyro noise's own 0.0044,
/// so the final heading NEES over the seeds must lie in the two-sided 99.9 % chi-square band of
/// `seeds` dof only when the filter carries it. Measured: 0.91 per seed; taken as exact, 4.3.
TEST(Estimator, ConfiguredDriftStdKeepsTheHeadingConsistent) {
  constexpr int kSeeds = 100;
  constexpr double kSigma = 5e-4;  // [rad/s]
  std::mt19937_64 draw(99);
  std::normal_distribution<double> error(0.0, kSigma);
  double with_std = 0.0;
  double exact = 0.0;
  for (int s = 0; s < kSeeds; ++s) {
    const FusedRun run = simulateGyroStraight(4000 + s, 0.0);
    EstimateOptions options = odometryAndGyro(run);
    options.fusion.drift_from_standstill = false;
    options.fusion.gyro.drift_radps = GyroTruth{}.drift_radps + error(draw);
    const auto headingNees = [&](double drift_std) {
      options.fusion.gyro.drift_std_radps = drift_std;
      const EstimateResult result =
          estimateRun(run.files.info.platform, run.samples, std::nullopt, options);
      EXPECT_FALSE(result.counters.drift_measured);
      EXPECT_EQ(result.counters.drift_std_radps, drift_std);
      return finalHeadingNees(run, result);
    };
    with_std += headingNees(kSigma);
    exact += headingNees(0.0);
  }
  EXPECT_GT(with_std, testing::chiSquareQuantile(kSeeds, -testing::kZ999));
  EXPECT_LT(with_std, testing::chiSquareQuantile(kSeeds, testing::kZ999));
  EXPECT_GT(exact, testing::chiSquareQuantile(kSeeds, testing::kZ999));  // the test can fail
}

TEST(Estimator, RejectsANegativeDriftStd) {
  FusionSettings settings;
  settings.gyro.drift_std_radps = -1e-4;
  EXPECT_THROW(Estimator(OdometryModel(thesisPlatform(), KinematicsMethod::kLeastSquares, {}),
                         settings, std::nullopt, Pose2()),
               std::invalid_argument);
}

TEST(EstimatorReplay, OdometryWaitingForAGyroThatNeverCameGetsItsRows) {
  // The gyro is on but gyro.csv is empty: the last intervals wait for it, and the end of the
  // replay releases them (every odometry sample has its row: the first's is the start).
  FusedRun run = simulateCircle(1, NoiseLevel::kRandom);
  run.samples.gyro.clear();
  const EstimateResult result = estimate(run, true, false);
  EXPECT_EQ(result.rows.size(), run.samples.odometry.size());
  EXPECT_EQ(result.counters.odometry_without_gyro + 1, run.samples.odometry.size());
}

TEST(EstimatorReplay, ADuplicatedTrackerRowIsUsedOnce) {
  FusedRun run = simulateCircle(2, NoiseLevel::kRandom);
  const std::size_t k = run.samples.tracker.size() / 2;
  run.samples.tracker.insert(run.samples.tracker.begin() + static_cast<std::ptrdiff_t>(k),
                             run.samples.tracker[k]);
  const EstimateResult result = estimate(run, true, true);
  EXPECT_EQ(result.counters.of(AbsoluteSensor::kTracker).duplicate, 1u);
}

}  // namespace omniloc
