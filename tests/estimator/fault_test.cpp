// Faults a robot's sensors have, injected into simulated runs (docs/reliability.md, "Faults and
// recovery"): each test checks that the estimate recovers once good data is back and that its
// covariance is honest while the fault lasts.
//
// The run: the thesis's Table 6.2a circle (R = 1.75 m, 0.3 m/s, inadmissible wheels, the
// reference platform's errors), three turns after the 20 s standstill that measures the drift,
// with odometry, gyro and tracker. Each fault starts 40 s in (20 s into the motion) and is
// replayed in arrival order by estimateRun, against the same run without it.
//
// Recovery: within 5 s of good data's return, a second's position RMSE is back within 3 times
// the clean run's over the same second; and the position and heading RMSE over the 10 s from 5 s
// after the return are within 3 times the clean run's over the same span.
//
// Honesty: a run's NEES averaged over the fault window (its start to 5 s after good data) has
// mean 3 and a variance no larger than one sample's, 6 (averaging correlated chi-square values
// cannot add spread), so the mean over n seeds lies within 3 +- 3.29 sqrt(6 / n) (99.9 %). The
// NEES at one instant of the fault, summed over the seeds, is chi-square with 3 n dof where the
// model holds exactly; where the filter is conservative by construction (after a gap it cannot
// bridge: the a_max term, a heading re-initialised as uniform) only the upper bound applies.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <iostream>
#include <map>
#include <string>
#include <vector>

#include "omniloc/calibration/tracker_survey_calibration.hpp"
#include "omniloc/estimator/estimator.hpp"
#include "omniloc/experiments/run_pipeline.hpp"
#include "omniloc/geometry/angle.hpp"
#include "support/statistics.hpp"

namespace omniloc {

namespace {

constexpr int kSeeds = 20;
constexpr double kFaultStart_s = 40.0;
/// Recovery and honesty are judged from good data's return to this much after it.
constexpr double kRecoveryTime_s = 5.0;
constexpr double kRecoveryWindow_s = 10.0;
constexpr double kRmseFactor = 3.0;

struct CircleRun {
  SimulatedRunFiles files;
  RunSamples samples;
  std::vector<TimedPose> truth;
  EstimateOptions options;
};

CircleRun simulateCircle(std::uint64_t seed) {
  ScenarioSpec spec;
  spec.kind = "circle";
  spec.radius_m = 1.75;
  spec.turns = 3.0;
  SimulatorConfig config;
  config.seed = seed;
  config.noise = NoiseLevel::kDefault;
  config.wheels = WheelMode::kInadmissible;
  config.simulate_gyro = true;
  config.simulate_tracker = true;
  CircleRun run{simulateScenario(spec, config), {}, {}, {}};
  run.samples = {run.files.run.odometry, run.files.gyro, run.files.tracker, {}, {}, {}};
  run.truth = run.files.run.groundtruth;
  run.options.initial_pose = run.files.info.initial_pose;
  run.options.fusion = FusionSettings{};
  return run;
}

EstimateResult estimate(const CircleRun& run) {
  return estimateRun(run.files.info.platform, run.samples,
                     tableFromSurvey(*run.files.tracker_calibration), run.options);
}

/// One estimate row against the truth at its time.
struct RowError {
  double t_s;
  double position_m;
  double heading_rad;
  double nees;  ///< negative: the covariance is not positive definite (not scored)
};

std::vector<RowError> rowErrors(const std::vector<TimedPose>& truth,
                                const std::vector<EstimateRow>& rows) {
  std::vector<RowError> out;
  std::size_t j = 0;
  for (const EstimateRow& row : rows) {
    while (j + 1 < truth.size() && truth[j].t_s < row.t_s - 1e-9) {
      ++j;
    }
    if (std::abs(truth[j].t_s - row.t_s) > 1e-6) {
      continue;  // the truth is sampled at the odometry's times
    }
    const Pose2& T = truth[j].T_world_platform;
    out.push_back({row.t_s, (row.T_world_platform.translation() - T.translation()).norm(),
                   angleDifference(row.T_world_platform.heading(), T.heading()), nees(T, row)});
  }
  return out;
}

double rmse(const std::vector<RowError>& errors, double from_s, double to_s, bool heading) {
  double sum = 0.0;
  int n = 0;
  for (const RowError& e : errors) {
    if (e.t_s >= from_s && e.t_s < to_s) {
      sum += heading ? e.heading_rad * e.heading_rad : e.position_m * e.position_m;
      ++n;
    }
  }
  return n > 0 ? std::sqrt(sum / n) : std::numeric_limits<double>::quiet_NaN();
}

double meanNees(const std::vector<RowError>& errors, double from_s, double to_s) {
  double sum = 0.0;
  int n = 0;
  for (const RowError& e : errors) {
    if (e.t_s >= from_s && e.t_s < to_s && e.nees >= 0.0) {
      sum += e.nees;
      ++n;
    }
  }
  return n > 0 ? sum / n : std::numeric_limits<double>::quiet_NaN();
}

double neesAt(const std::vector<RowError>& errors, double t_s) {
  for (const RowError& e : errors) {
    if (e.t_s >= t_s) {
      return e.nees;
    }
  }
  return std::numeric_limits<double>::quiet_NaN();
}

/// The clean run of a seed and its errors, simulated once for every test that needs it.
struct Clean {
  CircleRun run;
  std::vector<RowError> errors;
  double position_rmse_m;  ///< over the motion
};

const Clean& clean(std::uint64_t seed) {
  static std::map<std::uint64_t, Clean> cache;
  auto found = cache.find(seed);
  if (found == cache.end()) {
    CircleRun run = simulateCircle(seed);
    std::vector<RowError> errors = rowErrors(run.truth, estimate(run).rows);
    const double rmse_m = rmse(errors, 20.0, 1e9, false);
    found = cache.emplace(seed, Clean{std::move(run), std::move(errors), rmse_m}).first;
  }
  return found->second;
}

/// When a fault's data is good again, and the instant its NEES is taken at.
struct FaultTimes {
  double start_s = kFaultStart_s;
  double good_s = kFaultStart_s;  ///< good data is back
  double probe_s = kFaultStart_s;
  /// The faulted run's clock runs this much ahead of the clean run's after the fault.
  double shift_s = 0.0;
};

enum class Covariance : std::uint8_t {
  kExact,         ///< the model holds through the fault: both chi-square bounds
  kConservative,  ///< an upper bound by construction: the upper bounds only
};

struct FaultSummary {
  double window_nees = 0.0;  ///< mean over seeds of each run's mean NEES over the fault window
  double probe_nees = 0.0;   ///< sum over seeds of the NEES at probe_s
  double worst_position_ratio = 0.0;
  double worst_heading_ratio = 0.0;
  double worst_recovery_s = 0.0;  ///< see recoveryTime
  EstimatorCounters counters;     ///< of the last seed
};

/// From good data's return to the first second whose position RMSE is within kRmseFactor of
/// the clean run's over the same second (infinity if none within the recovery window).
double recoveryTime(const std::vector<RowError>& errors, const Clean& c, const FaultTimes& times) {
  constexpr double kSpan_s = 1.0;
  constexpr double kStep_s = 0.1;
  for (double t = times.good_s; t < times.good_s + kRecoveryTime_s + kRecoveryWindow_s;
       t += kStep_s) {
    const double clean_t = t - times.shift_s;
    if (rmse(errors, t, t + kSpan_s, false) <=
        kRmseFactor * rmse(c.errors, clean_t, clean_t + kSpan_s, false)) {
      return t - times.good_s;
    }
  }
  return std::numeric_limits<double>::infinity();
}

using Injector = std::function<void(CircleRun&)>;

FaultSummary runFault(const Injector& inject, const FaultTimes& times) {
  FaultSummary s;
  for (int seed = 1; seed <= kSeeds; ++seed) {
    const Clean& c = clean(static_cast<std::uint64_t>(seed));
    CircleRun faulted = c.run;
    inject(faulted);
    const EstimateResult result = estimate(faulted);
    const std::vector<RowError> errors = rowErrors(faulted.truth, result.rows);
    const double from = times.good_s + kRecoveryTime_s;
    const double to = from + kRecoveryWindow_s;
    const double clean_from = from - times.shift_s;
    s.worst_position_ratio =
        std::max(s.worst_position_ratio,
                 rmse(errors, from, to, false) /
                     rmse(c.errors, clean_from, clean_from + kRecoveryWindow_s, false));
    s.worst_heading_ratio =
        std::max(s.worst_heading_ratio,
                 rmse(errors, from, to, true) /
                     rmse(c.errors, clean_from, clean_from + kRecoveryWindow_s, true));
    s.worst_recovery_s = std::max(s.worst_recovery_s, recoveryTime(errors, c, times));
    s.window_nees += meanNees(errors, times.start_s, from) / kSeeds;
    s.probe_nees += neesAt(errors, times.probe_s);
    s.counters = result.counters;
  }
  return s;
}

void expectRecovered(const FaultSummary& s, const std::string& name) {
  std::cout << "[fault] " << name << ": RMSE after / clean: position " << s.worst_position_ratio
            << ", heading " << s.worst_heading_ratio << " (worst seed); back within 3x in "
            << s.worst_recovery_s << " s; NEES over the fault " << s.window_nees
            << ", at its probe " << s.probe_nees / kSeeds << " per seed\n";
  EXPECT_LE(s.worst_position_ratio, kRmseFactor) << name;
  EXPECT_LE(s.worst_heading_ratio, kRmseFactor) << name;
  EXPECT_LE(s.worst_recovery_s, kRecoveryTime_s) << name;
}

void expectHonest(const FaultSummary& s, Covariance covariance, const std::string& name) {
  const double spread = testing::kZ999 * std::sqrt(6.0 / kSeeds);
  EXPECT_LT(s.window_nees, 3.0 + spread) << name;
  EXPECT_LT(s.probe_nees, testing::chiSquareQuantile(3.0 * kSeeds, testing::kZ999)) << name;
  if (covariance == Covariance::kExact) {
    EXPECT_GT(s.window_nees, 3.0 - spread) << name;
    EXPECT_GT(s.probe_nees, testing::chiSquareQuantile(3.0 * kSeeds, -testing::kZ999)) << name;
  }
}

template <typename Sample>
void removeBetween(std::vector<Sample>& samples, double from_s, double to_s) {
  std::erase_if(samples, [&](const Sample& s) { return s.t_s > from_s && s.t_s < to_s; });
}

/// Index of the sample stamped t_s (the simulator stamps on a fixed clock).
template <typename Sample>
std::size_t sampleAt(const std::vector<Sample>& samples, double t_s) {
  const auto it = std::find_if(samples.begin(), samples.end(),
                               [&](const Sample& s) { return std::abs(s.t_s - t_s) < 1e-6; });
  return static_cast<std::size_t>(it - samples.begin());
}

/// The ten-minute pause, and how far round its circle the platform is carried meanwhile.
constexpr double kPause_s = 600.0;
constexpr double kCarried_rad = 2.0;

/// 100 m/s over one 8 ms interval on every wheel (radius 0.05 m): 16 rad of drive angle.
constexpr double kGlitchDriveRad = 100.0 * 0.008 / 0.05;

}  // namespace

TEST(Faults, TrackerBlackoutOf60s) {
  // Fixes arriving within the minute are lost; the first after it arrives at 100 s.
  FaultTimes times;
  times.good_s = kFaultStart_s + 60.0;
  times.probe_s = times.good_s - 0.01;  // the dead reckoning's longest stretch
  const FaultSummary s = runFault(
      [&](CircleRun& run) { removeBetween(run.samples.tracker, kFaultStart_s, times.good_s); },
      times);
  expectRecovered(s, "tracker blackout 60 s");
  expectHonest(s, Covariance::kExact, "tracker blackout 60 s");
  EXPECT_EQ(s.counters.of(AbsoluteSensor::kTracker).future, 0u);
  EXPECT_EQ(s.counters.recovery.reinitialised_after_gap +
                s.counters.recovery.reinitialised_after_divergence,
            0u);
}

TEST(Faults, GyroMissingFor10s) {
  FaultTimes times;
  times.good_s = kFaultStart_s + 10.0;
  times.probe_s = times.good_s - 0.01;
  const FaultSummary s = runFault(
      [&](CircleRun& run) { removeBetween(run.samples.gyro, kFaultStart_s, times.good_s); }, times);
  expectRecovered(s, "gyro missing 10 s");
  expectHonest(s, Covariance::kExact, "gyro missing 10 s");
  EXPECT_EQ(s.counters.gyro.gaps, 1u);
  EXPECT_EQ(s.counters.gyro.rejected_time, 0u);
  // The odometry went alone for the 10 s (1250 intervals), and then took the gyro again.
  EXPECT_GE(s.counters.odometry_without_gyro, 1250u);
  EXPECT_GT(s.counters.odometry_with_gyro, 10000u);
}

TEST(Faults, OdometryGapOf1s) {
  // Shorter than max_gap (1.41 s): dead-reckoned across, the gyro measuring its heading, the
  // a_max term its unmodelled motion; the fixes measured within it wait for the odometry.
  FaultTimes times;
  times.good_s = kFaultStart_s + 1.0;
  times.probe_s = times.good_s;
  const FaultSummary s = runFault(
      [&](CircleRun& run) { removeBetween(run.samples.odometry, kFaultStart_s, times.good_s); },
      times);
  expectRecovered(s, "odometry gap 1 s");
  expectHonest(s, Covariance::kConservative, "odometry gap 1 s");
  EXPECT_EQ(s.counters.recovery.odometry_gaps, 0u);
  EXPECT_EQ(s.counters.of(AbsoluteSensor::kTracker).queue_full, 0u);
}

TEST(Faults, AllSensorsPausedFor2s) {
  // Longer than max_gap: the filter re-initialises from the tracker. Before, the gyro's first
  // reading after the pause was held over the 2 s, and its noise turned the heading by 0.17 rad.
  FaultTimes times;
  times.good_s = kFaultStart_s + 2.0;
  times.probe_s = times.good_s;
  const FaultSummary s = runFault(
      [&](CircleRun& run) {
        removeBetween(run.samples.odometry, kFaultStart_s, times.good_s);
        removeBetween(run.samples.gyro, kFaultStart_s, times.good_s);
        removeBetween(run.samples.tracker, kFaultStart_s, times.good_s);
      },
      times);
  expectRecovered(s, "all sensors paused 2 s");
  expectHonest(s, Covariance::kConservative, "all sensors paused 2 s");
  EXPECT_EQ(s.counters.recovery.reinitialised_after_gap, 1u);
  EXPECT_EQ(s.counters.recovery.reinitialisations_completed, 1u);
  EXPECT_EQ(s.counters.gyro.rejected_time, 0u);
}

TEST(Faults, AllSensorsPausedFor10MinutesWhileThePlatformWasMoved) {
  // Every sensor stops for ten minutes, and meanwhile the platform is carried 2 rad further
  // round its circle: the encoders do not see it, and the dead reckoning across the gap is
  // wrong by 3.7 m and 2 rad. The tracker then reads the moved platform.
  FaultTimes times;
  times.good_s = kFaultStart_s + kPause_s;
  times.probe_s = times.good_s;
  times.shift_s = kPause_s;
  const FaultSummary s = runFault(
      [&](CircleRun& run) {
        const Eigen::Vector2d centre(2.5, 2.5);
        const Pose2 carried = Pose2(centre, Rotation2()) * Pose2(0.0, 0.0, kCarried_rad) *
                              Pose2(-centre, Rotation2());
        std::vector<TimedPose> moved = run.truth;
        for (TimedPose& p : moved) {
          p.T_world_platform = carried * p.T_world_platform;
        }
        const std::vector<TrackerSample> moved_fixes = simulateTracker(run.files.config, moved);
        std::erase_if(run.samples.tracker,
                      [](const TrackerSample& f) { return f.t_s >= kFaultStart_s; });
        for (TrackerSample f : moved_fixes) {
          if (f.t_s >= kFaultStart_s) {
            f.t_s += kPause_s;
            run.samples.tracker.push_back(f);
          }
        }
        const auto later = [](auto& samples) {
          for (auto& sample : samples) {
            sample.t_s += sample.t_s >= kFaultStart_s ? kPause_s : 0.0;
          }
        };
        later(run.samples.odometry);
        later(run.samples.gyro);
        for (std::size_t k = 0; k < run.truth.size(); ++k) {
          if (run.truth[k].t_s >= kFaultStart_s) {
            run.truth[k] = {run.truth[k].t_s + kPause_s, moved[k].T_world_platform};
          }
        }
      },
      times);
  expectRecovered(s, "all sensors paused 10 min, platform moved");
  expectHonest(s, Covariance::kConservative, "all sensors paused 10 min, platform moved");
  EXPECT_EQ(s.counters.recovery.reinitialised_after_gap, 1u);
  EXPECT_EQ(s.counters.recovery.reinitialisations_completed, 1u);
}

TEST(Faults, WrongInitialPoseWithTheTrackerOn) {
  // Told it starts 0.5 m and 10 deg off, and that this is exact (no initial covariance): every
  // fix is gated, and after max_gated (1 s) the filter re-initialises from the tracker: the
  // position at once, the heading once the platform moves (the motion starts at 20 s).
  FaultTimes times;
  times.start_s = 2.0;  // once the divergence is found: before it, the claimed P0 = 0 is a lie
  times.good_s = 20.0;
  times.probe_s = 10.0;  // standing, the heading unknown
  const FaultSummary s = runFault(
      [](CircleRun& run) {
        const double d = 0.5 / std::sqrt(2.0);
        run.options.initial_pose = run.options.initial_pose * Pose2(d, d, degToRad(10.0));
      },
      times);
  expectRecovered(s, "wrong initial pose 0.5 m, 10 deg");
  expectHonest(s, Covariance::kConservative, "wrong initial pose 0.5 m, 10 deg");
  EXPECT_EQ(s.counters.recovery.reinitialised_after_divergence, 1u);
  EXPECT_EQ(s.counters.recovery.reinitialisations_completed, 1u);
}

TEST(Faults, GyroSpikeOf1e6RadPerSecond) {
  FaultTimes times;
  times.probe_s = kFaultStart_s + 0.01;
  const FaultSummary s = runFault(
      [](CircleRun& run) {
        run.samples.gyro[sampleAt(run.samples.gyro, kFaultStart_s)].rate_radps = 1e6;
      },
      times);
  expectRecovered(s, "gyro spike 1e6 rad/s");
  expectHonest(s, Covariance::kExact, "gyro spike 1e6 rad/s");
  EXPECT_EQ(s.counters.gyro.rejected_range, 1u);
}

TEST(Faults, OdometryGlitchOf100MetresPerSecond) {
  // One sample's wheels 0.8 m ahead (100 m/s over its 8 ms), the next ones where they were.
  FaultTimes times;
  times.probe_s = kFaultStart_s + 0.01;
  const FaultSummary s = runFault(
      [](CircleRun& run) {
        OdometrySample& glitch =
            run.samples.odometry[sampleAt(run.samples.odometry, kFaultStart_s)];
        for (int i = 0; i < glitch.module_count; ++i) {
          glitch.drive_rad[i] += kGlitchDriveRad;
        }
      },
      times);
  expectRecovered(s, "odometry glitch 100 m/s");
  expectHonest(s, Covariance::kExact, "odometry glitch 100 m/s");
  EXPECT_EQ(s.counters.implausible.wheel_speed, 1u);
  EXPECT_EQ(s.counters.implausible.odometry_jumps, 0u);
}

TEST(Faults, OdometryTimeGlitchOf1000s) {
  // One odometry row stamped 1000 s late, its readings ordinary (a logger's clock glitch).
  // Accepted, it made every later sample go back in time, and the run lost its odometry; held
  // until the next sample, which goes back to the time line, it is rejected, and that sample
  // spans it.
  FaultTimes times;
  times.probe_s = kFaultStart_s + 0.01;
  const Injector inject = [](CircleRun& run) {
    run.samples.odometry[sampleAt(run.samples.odometry, kFaultStart_s)].t_s += 1000.0;
  };
  const FaultSummary s = runFault(inject, times);
  expectRecovered(s, "odometry time glitch 1000 s");
  expectHonest(s, Covariance::kExact, "odometry time glitch 1000 s");
  EXPECT_EQ(s.counters.odometry.rejected_time, 1u);
  EXPECT_EQ(s.counters.gyro.rejected_time, 0u);
  EXPECT_EQ(s.counters.recovery.odometry_gaps, 0u);
  EXPECT_EQ(s.counters.recovery.reinitialised_after_gap +
                s.counters.recovery.reinitialised_after_divergence,
            0u);
  // A row for every other odometry sample, in time order; none at the glitch's time.
  CircleRun faulted = clean(1).run;
  inject(faulted);
  const std::vector<EstimateRow> rows = estimate(faulted).rows;
  EXPECT_EQ(rows.size() + 1, estimate(clean(1).run).rows.size());
  EXPECT_TRUE(std::is_sorted(rows.begin(), rows.end(),
                             [](const auto& a, const auto& b) { return a.t_s <= b.t_s; }));
  EXPECT_LT(rows.back().t_s, kFaultStart_s + 1000.0);
}

TEST(Faults, OdometryReadingsJumpingAt100MetresPerSecondAndStaying) {
  // The same jump, kept by every later reading (a counter re-zeroed, say): the next sample is
  // plausible only against the jumped one, which becomes the reference.
  FaultTimes times;
  times.probe_s = kFaultStart_s + 0.01;
  const FaultSummary s = runFault(
      [](CircleRun& run) {
        for (std::size_t k = sampleAt(run.samples.odometry, kFaultStart_s);
             k < run.samples.odometry.size(); ++k) {
          for (int i = 0; i < run.samples.odometry[k].module_count; ++i) {
            run.samples.odometry[k].drive_rad[i] += kGlitchDriveRad;
          }
        }
      },
      times);
  expectRecovered(s, "odometry jump 100 m/s, kept");
  expectHonest(s, Covariance::kExact, "odometry jump 100 m/s, kept");
  EXPECT_EQ(s.counters.implausible.wheel_speed, 1u);
  EXPECT_EQ(s.counters.implausible.odometry_jumps, 1u);
}

TEST(Faults, DuplicatedFix) {
  FaultTimes times;
  times.probe_s = kFaultStart_s + 0.01;
  const FaultSummary s = runFault(
      [](CircleRun& run) {
        std::vector<TrackerSample>& fixes = run.samples.tracker;
        const auto k = std::find_if(fixes.begin(), fixes.end(),
                                    [](const TrackerSample& f) { return f.t_s >= kFaultStart_s; });
        fixes.insert(k, *k);
      },
      times);
  expectRecovered(s, "duplicated fix");
  expectHonest(s, Covariance::kExact, "duplicated fix");
  EXPECT_EQ(s.counters.of(AbsoluteSensor::kTracker).duplicate, 1u);
}

}  // namespace omniloc
