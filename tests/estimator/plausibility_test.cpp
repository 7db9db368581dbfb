// Plausibility limits, held samples and gaps, sample by sample (docs/reliability.md).

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

#include "omniloc/estimator/estimator.hpp"
#include "support/tracker_fixtures.hpp"

namespace omniloc {

namespace {

constexpr double kDt = 0.008;
constexpr double kSpeed = 0.2;  // [m/s], straight ahead
constexpr double kWheelRadius = 0.05;

/// Every wheel of the thesis platform rolled straight ahead to time t.
OdometrySample straightAt(double t_s) {
  OdometrySample s;
  s.t_s = t_s;
  s.module_count = 4;
  for (int i = 0; i < 4; ++i) {
    s.drive_rad[i] = kSpeed * t_s / kWheelRadius;
  }
  return s;
}

Estimator makeEstimator(FusionSettings settings = {}) {
  settings.use_tracker = false;
  return Estimator(OdometryModel(thesisPlatform(), KinematicsMethod::kLeastSquares, {}), settings,
                   std::nullopt, Pose2());
}

/// Samples k in [from, to) at kDt, the gyro first or the odometry first at each instant.
void feed(Estimator& e, int from, int to, bool gyro_first, double offset_s = 0.0) {
  for (int k = from; k < to; ++k) {
    const double t = offset_s + k * kDt;
    if (gyro_first) {
      e.addGyro({t, 0.0});
      e.addOdometry(straightAt(t));
    } else {
      e.addOdometry(straightAt(t));
      e.addGyro({t, 0.0});
    }
  }
}

/// The same pose to 1e-12, and the covariance to `relative` of b's (0: to 1e-15).
void expectSamePose(const Estimator& a, const Estimator& b, double relative = 0.0) {
  EXPECT_NEAR(a.pose().x(), b.pose().x(), 1e-12);
  EXPECT_NEAR(a.pose().y(), b.pose().y(), 1e-12);
  EXPECT_NEAR(a.pose().heading(), b.pose().heading(), 1e-12);
  EXPECT_NEAR((a.covariance() - b.covariance()).norm(), 0.0,
              std::max(1e-15, relative * b.covariance().norm()));
}

}  // namespace

TEST(Gaps, AfterAPauseOfEverySensorTheGyroMayComeFirst) {
  // An online caller feeding each instant's gyro reading before its odometry: the first reading
  // after a 2 s pause leads every other sensor by 2 s. It waits for the odometry, and is used.
  Estimator gyro_first = makeEstimator();
  Estimator odometry_first = makeEstimator();
  for (Estimator* e : {&gyro_first, &odometry_first}) {
    const bool first = e == &gyro_first;
    feed(*e, 0, 100, first);
    feed(*e, 350, 400, first);  // 2 s later
    e->finish();
  }
  EXPECT_EQ(gyro_first.counters().gyro.accepted, 150u);
  EXPECT_EQ(gyro_first.counters().gyro.rejected_time, 0u);
  EXPECT_EQ(gyro_first.counters().gyro.gaps, 1u);
  expectSamePose(gyro_first, odometry_first);
  EXPECT_NEAR(gyro_first.pose().x(), kSpeed * 399 * kDt, 1e-9);
}

TEST(Gaps, AGapInTheStandstillsGyroReadingsRestartsTheDriftsMeasurement) {
  // 12 s standing at a drift of 1e-3 rad/s, no readings from 4 s to 5 s, and the first after the
  // gap 0.5 rad/s off: held over the gap, it would add 0.5 rad to the standstill's angle. The
  // drift is measured over the 7 s after it.
  constexpr double kDrift = 1e-3;
  Estimator e = makeEstimator();
  for (int k = 0; k <= 1600; ++k) {
    const double t = k * kDt;
    OdometrySample s = straightAt(std::max(0.0, t - 12.0));  // the motion starts at 12 s
    s.t_s = t;
    e.addOdometry(s);
    if (t <= 4.0 || t >= 5.0) {
      e.addGyro({t, k == 625 ? kDrift + 0.5 : kDrift});
    }
  }
  const EstimatorCounters c = e.counters();
  EXPECT_EQ(c.gyro.gaps, 1u);
  ASSERT_TRUE(c.drift_measured);
  EXPECT_NEAR(c.standstill_s, 12.0 - 5.0, kDt);
  EXPECT_NEAR(c.drift_radps, kDrift, 1e-12);
}

TEST(Gaps, AGyroReadingStampedFarAheadIsAGlitchWhenTheNextGoesBack) {
  Estimator glitched = makeEstimator();
  Estimator clean = makeEstimator();
  feed(glitched, 0, 100, false);
  feed(clean, 0, 200, false);
  EXPECT_EQ(glitched.addGyro({100 * kDt + 50.0, 1.0}), SampleOutcome::kHeld);
  feed(glitched, 100, 200, false);
  EXPECT_EQ(glitched.counters().gyro.rejected_time, 1u);
  EXPECT_EQ(glitched.counters().gyro.gaps, 0u);
  expectSamePose(glitched, clean);
}

TEST(HeldSamples, AnOdometrySampleStampedFarAheadIsAGlitchWhenTheNextGoesBack) {
  // One odometry row 1000 s late, its readings ordinary. Accepted, it would make every later
  // sample go back in time; held, the next one (back on the time line) shows it a glitch, and
  // spans it: the estimate is the one without that sample, and all but that of the run whose
  // sample was stamped right.
  Estimator glitched = makeEstimator();
  Estimator without = makeEstimator();  // the sample never given
  Estimator clean = makeEstimator();    // stamped right
  for (Estimator* e : {&glitched, &without, &clean}) {
    feed(*e, 0, 100, false);
  }
  OdometrySample glitch = straightAt(100 * kDt);
  glitch.t_s += 1000.0;
  EXPECT_EQ(glitched.addOdometry(glitch), SampleOutcome::kHeld);
  EXPECT_EQ(glitched.stepCount(), 99u);  // nothing done with it yet
  clean.addOdometry(straightAt(100 * kDt));
  for (Estimator* e : {&glitched, &without, &clean}) {
    e->addGyro({100 * kDt, 0.0});  // far before the held one: no confirmation
  }
  EXPECT_EQ(glitched.addOdometry(straightAt(101 * kDt)), SampleOutcome::kPropagated);
  glitched.addGyro({101 * kDt, 0.0});
  for (Estimator* e : {&without, &clean}) {
    e->addOdometry(straightAt(101 * kDt));
    e->addGyro({101 * kDt, 0.0});
  }
  for (Estimator* e : {&glitched, &without, &clean}) {
    feed(*e, 102, 200, false);
    e->finish();
  }
  const EstimatorCounters c = glitched.counters();
  EXPECT_EQ(c.odometry.rejected_time, 1u);
  EXPECT_EQ(c.odometry.accepted, 199u);  // every other sample
  EXPECT_EQ(c.gyro.rejected_time, 0u);
  EXPECT_EQ(c.gyro.accepted, 200u);
  EXPECT_EQ(c.odometry_without_gyro, 0u);
  EXPECT_EQ(c.recovery.odometry_gaps, 0u);
  EXPECT_EQ(glitched.stepCount(), clean.stepCount() - 1);  // the glitch has no step (no row)
  EXPECT_NEAR(glitched.time(), 199 * kDt, 1e-12);
  expectSamePose(glitched, without);
  // One 16 ms interval for two of 8 ms: the same motion, and the covariance to 1e-7 of itself.
  expectSamePose(glitched, clean, 1e-7);
}

TEST(HeldSamples, AfterAPauseOfEverySensorAFarAheadOdometrySampleIsUsed) {
  // 2 s without any sensor, and the odometry first after it: held until the gyro's reading at
  // its time confirms it, then used. The same estimate as an estimator that holds nothing.
  FusionSettings holds_nothing;
  holds_nothing.max_lead_s = std::numeric_limits<double>::infinity();
  Estimator e = makeEstimator();
  Estimator reference = makeEstimator(holds_nothing);
  feed(e, 0, 100, false);
  feed(reference, 0, 100, false);
  EXPECT_EQ(e.addOdometry(straightAt(350 * kDt)), SampleOutcome::kHeld);
  EXPECT_EQ(reference.addOdometry(straightAt(350 * kDt)), SampleOutcome::kPropagated);
  e.addGyro({350 * kDt, 0.0});  // confirms it
  reference.addGyro({350 * kDt, 0.0});
  EXPECT_NEAR(e.time(), 350 * kDt, 1e-12);
  feed(e, 351, 400, false);
  feed(reference, 351, 400, false);
  e.finish();
  reference.finish();
  EXPECT_EQ(e.counters().odometry.accepted, 150u);
  EXPECT_EQ(e.counters().odometry.rejected_time, 0u);
  EXPECT_EQ(e.counters().gyro.gaps, 1u);
  expectSamePose(e, reference);
  EXPECT_NEAR(e.pose().x(), kSpeed * 399 * kDt, 1e-9);
}

TEST(HeldSamples, AnOdometryOnlyRunWithAPauseLosesNothing) {
  // The odometry is the only sensor: the first sample after a pause leads its own previous
  // sample by 2 s and is held; the next one, later still, confirms it.
  FusionSettings odometry_only;
  odometry_only.use_gyro = false;
  FusionSettings holds_nothing = odometry_only;
  holds_nothing.max_lead_s = std::numeric_limits<double>::infinity();
  Estimator e = makeEstimator(odometry_only);
  Estimator reference = makeEstimator(holds_nothing);
  for (Estimator* x : {&e, &reference}) {
    for (int k = 0; k < 100; ++k) {
      x->addOdometry(straightAt(k * kDt));
    }
  }
  EXPECT_EQ(e.addOdometry(straightAt(350 * kDt)), SampleOutcome::kHeld);
  EXPECT_EQ(e.addOdometry(straightAt(351 * kDt)), SampleOutcome::kPropagated);
  EXPECT_NEAR(e.time(), 351 * kDt, 1e-12);  // both used
  reference.addOdometry(straightAt(350 * kDt));
  for (int k = 351; k < 400; ++k) {
    reference.addOdometry(straightAt(k * kDt));
    if (k > 351) {
      e.addOdometry(straightAt(k * kDt));
    }
  }
  e.finish();
  reference.finish();
  EXPECT_EQ(e.counters().odometry.accepted, 150u);
  EXPECT_EQ(e.counters().odometry.rejected_time, 0u);
  EXPECT_EQ(e.stepCount(), reference.stepCount());
  expectSamePose(e, reference);

  // A glitch in such a run is rejected as well; the run goes on from the last good sample.
  Estimator glitched = makeEstimator(odometry_only);
  for (int k = 0; k < 200; ++k) {
    OdometrySample s = straightAt(k * kDt);
    s.t_s += k == 100 ? 1000.0 : 0.0;
    glitched.addOdometry(s);
  }
  glitched.finish();
  EXPECT_EQ(glitched.counters().odometry.rejected_time, 1u);
  EXPECT_EQ(glitched.counters().odometry.accepted, 199u);
  EXPECT_NEAR(glitched.pose().x(), kSpeed * 199 * kDt, 1e-12);
}

TEST(HeldSamples, AtTheEndAHeldOdometrySampleIsUsed) {
  // The run's last sample comes after a pause of every sensor: nothing after it says it was a
  // glitch, and every odometry sample gets its estimate.
  FusionSettings odometry_only;
  odometry_only.use_gyro = false;
  Estimator e = makeEstimator(odometry_only);
  for (int k = 0; k < 100; ++k) {
    e.addOdometry(straightAt(k * kDt));
  }
  EXPECT_EQ(e.addOdometry(straightAt(350 * kDt)), SampleOutcome::kHeld);
  EXPECT_EQ(e.stepCount(), 99u);
  e.finish();
  EXPECT_EQ(e.stepCount(), 100u);
  EXPECT_EQ(e.counters().odometry.accepted, 101u);
  EXPECT_EQ(e.counters().odometry.rejected_time, 0u);
  EXPECT_NEAR(e.time(), 350 * kDt, 1e-12);
  EXPECT_NEAR(e.pose().x(), kSpeed * 350 * kDt, 1e-9);
}

TEST(HeldSamples, ATwistStampedFarAheadIsAGlitchWhenTheNextGoesBack) {
  FusionSettings settings;
  settings.use_gyro = false;
  settings.use_tracker = false;
  const auto make = [&] {
    return Estimator(IncrementSource(TwistParameters{}), settings, std::nullopt,
                     PoseEstimate{0.0, Pose2(), Eigen::Matrix3d::Zero()});
  };
  Estimator glitched = make();
  Estimator without = make();
  Estimator clean = make();
  for (int k = 0; k < 100; ++k) {
    const TwistSample s{k * 0.02, kSpeed, 0.0, 0.1};
    clean.addTwist(s);
    if (k == 50) {
      EXPECT_EQ(glitched.addTwist({s.t_s + 1000.0, kSpeed, 0.0, 0.1}), SampleOutcome::kHeld);
    } else {
      glitched.addTwist(s);
      without.addTwist(s);
    }
  }
  for (Estimator* e : {&glitched, &without, &clean}) {
    e->finish();
  }
  EXPECT_EQ(glitched.counters().twist.rejected_time, 1u);
  EXPECT_EQ(glitched.counters().twist.accepted, 99u);
  EXPECT_NEAR(glitched.time(), 99 * 0.02, 1e-12);
  expectSamePose(glitched, without);
  expectSamePose(glitched, clean, 1e-6);
}

TEST(Gaps, AFixArrivingFirstAfterAPauseOfEverySensorIsUsed) {
  const TrackerGrid grid = testing::undistortedThesisGrid(1e-5);
  FusionSettings settings;
  settings.delay_compensation = false;  // the fix is taken at the newest state
  Estimator e(OdometryModel(thesisPlatform(), KinematicsMethod::kLeastSquares, {}), settings,
              TrackerCalibration(grid, 0.0), Pose2(1.0, 2.5, 0.0),
              Eigen::Vector3d(1e-4, 1e-4, 1e-4).asDiagonal());
  const auto at = [](double t) {
    OdometrySample s = straightAt(t);
    for (double& drive : s.drive_rad) {
      drive *= 0.0;  // standing: the position stays at (1, 2.5)
    }
    return s;
  };
  for (int k = 0; k < 100; ++k) {
    e.addOdometry(at(k * kDt));
    e.addGyro({k * kDt, 0.0});
  }
  const double back = 3.0;
  EXPECT_EQ(e.addTracker({back, Eigen::Vector2d(1.0, 2.5)}), AbsoluteOutcome::kPending);
  e.addOdometry(at(back));
  e.addGyro({back, 0.0});
  e.addOdometry(at(back + kDt));
  EXPECT_EQ(e.counters().of(AbsoluteSensor::kTracker).applied, 1u);
  EXPECT_EQ(e.counters().of(AbsoluteSensor::kTracker).future, 0u);
}

TEST(Plausibility, AWheelFasterThanTheLimitIsRejectedAndTheNextSampleSpansIt) {
  Estimator glitched = makeEstimator();
  Estimator clean = makeEstimator();
  feed(glitched, 0, 100, false);
  feed(clean, 0, 100, false);
  OdometrySample glitch = straightAt(100 * kDt);
  glitch.drive_rad[2] += 100.0 * kDt / kWheelRadius;  // 100 m/s for one interval
  EXPECT_EQ(glitched.addOdometry(glitch), SampleOutcome::kRejectedImplausible);
  glitched.addGyro({100 * kDt, 0.0});
  clean.addGyro({100 * kDt, 0.0});
  feed(glitched, 101, 200, false);
  feed(clean, 101, 200, false);
  EXPECT_EQ(glitched.counters().implausible.wheel_speed, 1u);
  EXPECT_EQ(glitched.counters().odometry.accepted, 199u);
  expectSamePose(glitched, clean);
}

TEST(Plausibility, ASteeringJointFasterThanTheLimitIsRejected) {
  FusionSettings settings;
  settings.limits.max_steering_rate_radps = 10.0;  // the platform's servo
  Estimator e = makeEstimator(settings);
  feed(e, 0, 10, false);
  OdometrySample turned = straightAt(10 * kDt);
  turned.steer_rad[0] = 1.0;  // 1 rad in 8 ms: 125 rad/s
  EXPECT_EQ(e.addOdometry(turned), SampleOutcome::kRejectedImplausible);
  EXPECT_EQ(e.counters().implausible.steering_rate, 1u);
}

TEST(Plausibility, AfterABurstOfGarbageTheNextGoodSamplesAreUsed) {
  Estimator glitched = makeEstimator();
  Estimator clean = makeEstimator();
  feed(glitched, 0, 100, false);
  feed(clean, 0, 100, false);
  for (int k = 100; k < 110; ++k) {
    OdometrySample garbage = straightAt(k * kDt);
    garbage.drive_rad[k % 4] = 1e3 * (k % 2 == 0 ? 1.0 : -1.0);
    EXPECT_EQ(glitched.addOdometry(garbage), SampleOutcome::kRejectedImplausible);
    glitched.addGyro({k * kDt, 0.0});
    clean.addOdometry(straightAt(k * kDt));
    clean.addGyro({k * kDt, 0.0});
  }
  feed(glitched, 110, 200, false);
  feed(clean, 110, 200, false);
  EXPECT_EQ(glitched.counters().implausible.wheel_speed, 10u);
  EXPECT_EQ(glitched.counters().implausible.odometry_jumps, 0u);
  EXPECT_NEAR(glitched.pose().x(), clean.pose().x(), 1e-9);
  EXPECT_NEAR(glitched.pose().heading(), clean.pose().heading(), 1e-12);
}

TEST(Plausibility, ReadingsThatJumpAndStayAreTakenFromTheJump) {
  // Every reading from sample 100 on is 0.8 m further: the first is rejected, the second agrees
  // with it, and the interval of the jump is bridged at the velocity before it.
  Estimator e = makeEstimator();
  feed(e, 0, 100, false);
  const double jump_rad = 100.0 * kDt / kWheelRadius;
  for (int k = 100; k < 200; ++k) {
    OdometrySample s = straightAt(k * kDt);
    for (int i = 0; i < 4; ++i) {
      s.drive_rad[i] += jump_rad;
    }
    const SampleOutcome outcome = e.addOdometry(s);
    EXPECT_EQ(outcome, k == 100 ? SampleOutcome::kRejectedImplausible : SampleOutcome::kPropagated);
    e.addGyro({k * kDt, 0.0});
  }
  EXPECT_EQ(e.counters().implausible.odometry_jumps, 1u);
  EXPECT_NEAR(e.pose().x(), kSpeed * 199 * kDt, 1e-9);  // constant speed: the bridge is exact
}

TEST(Plausibility, AGyroReadingBeyondItsRangeIsRejected) {
  Estimator e = makeEstimator();
  feed(e, 0, 10, false);
  EXPECT_EQ(e.addGyro({10 * kDt, 1e6}), SampleOutcome::kRejectedImplausible);
  EXPECT_EQ(e.counters().gyro.rejected_range, 1u);
  FusionSettings settings;
  EXPECT_EQ(settings.limits.gyro_range_radps, degToRad(2000.0));
}

TEST(Plausibility, AFixOutsideTheTrackersWorkingAreaIsRejected) {
  FusionSettings settings;
  settings.limits.tracker_area_min = Eigen::Vector2d(-0.5, -0.5);
  settings.limits.tracker_area_max = Eigen::Vector2d(5.5, 5.5);
  Estimator e(OdometryModel(thesisPlatform(), KinematicsMethod::kLeastSquares, {}), settings,
              std::nullopt, Pose2(1.0, 1.0, 0.0));
  feed(e, 0, 10, false);
  EXPECT_EQ(e.addTracker({10 * kDt, Eigen::Vector2d(1.0, 7.0)}), AbsoluteOutcome::kImplausible);
  EXPECT_EQ(e.counters().of(AbsoluteSensor::kTracker).implausible, 1u);
}

TEST(Plausibility, ATwistFasterThanTheWheelsIsRejected) {
  FusionSettings settings;
  settings.use_gyro = false;
  settings.use_tracker = false;
  Estimator e(IncrementSource(TwistParameters{}), settings, std::nullopt,
              PoseEstimate{0.0, Pose2(), Eigen::Matrix3d::Zero()});
  e.addTwist({0.0, 0.5, 0.0, 0.0});
  EXPECT_EQ(e.addTwist({0.1, 50.0, 0.0, 0.0}), SampleOutcome::kRejectedImplausible);
  EXPECT_EQ(e.addTwist({0.2, 0.5, 0.0, 0.0}), SampleOutcome::kPropagated);
  EXPECT_EQ(e.counters().implausible.twist_speed, 1u);
}

TEST(Plausibility, LimitsAndRecoverySettingsMustBeUsable) {
  const auto make = [](FusionSettings settings) { return makeEstimator(settings); };
  FusionSettings speed;
  speed.limits.max_wheel_speed_mps = 0.0;
  EXPECT_THROW(make(speed), std::invalid_argument);
  FusionSettings area;
  area.limits.tracker_area_min = Eigen::Vector2d(1.0, 0.0);
  area.limits.tracker_area_max = Eigen::Vector2d(0.0, 1.0);
  EXPECT_THROW(make(area), std::invalid_argument);
  FusionSettings gap;
  gap.recovery.max_gap_s = -1.0;
  EXPECT_THROW(make(gap), std::invalid_argument);
  FusionSettings gyro_gap;
  gyro_gap.gyro_max_gap_s = 0.0;
  EXPECT_THROW(make(gyro_gap), std::invalid_argument);
}

TEST(RolledDistanceSmoother, GivesALongIntervalTheDistanceItRolled) {
  // Smoothed as a speed: after 8 ms intervals at 0.3 m/s, a 2 s interval rolled 0.6 m.
  RolledDistanceSmoother smoother;
  for (int k = 0; k < 2000; ++k) {  // far beyond its 0.25 s time constant
    smoother.update(0, 0.3 * kDt, kDt);
  }
  EXPECT_NEAR(smoother.value(0, kDt), 0.3 * kDt, 1e-12);
  EXPECT_NEAR(smoother.value(0, 2.0), 0.6, 1e-9);
}

}  // namespace omniloc
