// The estimator with the stereo camera on the simulated stereo demo (thesis Figs. 6.3-6.5): the
// simulator's truth (IWC wheels with the thesis's systematic errors, the gyro's, a camera whose
// frames arrive late, a map surveyed with an error) is not the filter's model.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "omniloc/eval/trajectory_metrics.hpp"
#include "omniloc/experiments/chapter_5.hpp"
#include "omniloc/experiments/run_pipeline.hpp"
#include "omniloc/geometry/angle.hpp"
#include "support/statistics.hpp"

namespace omniloc {

namespace {

SimulatedRunFiles stereoDemo(std::uint64_t seed, double survey_std_m = -1.0) {
  return simulateStereoDemo(
      seed, survey_std_m >= 0.0 ? std::optional<double>(survey_std_m) : std::nullopt);
}

EstimateOptions stereoOptions(const SimulatedRunFiles& files, StereoLandmarkFilter filter) {
  EstimateOptions options;
  options.initial_pose = files.info.initial_pose;
  options.fusion = FusionSettings{};
  options.fusion.use_tracker = false;
  options.fusion.stereo.use = true;
  options.fusion.stereo.camera = *files.info.stereo_camera;
  options.fusion.stereo.map = files.stereo->surveyed_map;
  options.fusion.stereo.filter = filter;
  return options;
}

double endPositionError(const SimulatedRunFiles& files, const EstimateResult& result) {
  const Pose2& truth = files.run.groundtruth.back().T_world_platform;
  return (result.rows.back().T_world_platform.translation() - truth.translation()).norm();
}

}  // namespace

TEST(StereoSimulation, TheDemoStartsAndEndsSeeingTheMapAndLosesItWhileTurning) {
  const SimulatedRunFiles files = stereoDemo(1);
  ASSERT_TRUE(files.stereo.has_value());
  const SimulatedStereo& stereo = *files.stereo;
  EXPECT_GE(stereo.frames.size(), 150u);  // 2 Hz over ~80 s
  EXPECT_EQ(stereo.truth.size(), stereo.readings.size());
  std::vector<int> seen(stereo.frames.size(), 0);
  for (const StereoReading& r : stereo.truth) {
    ++seen[static_cast<std::size_t>(r.frame)];
  }
  // At rest before the motion and after it, every landmark is in view; during the full turns
  // on the spot, none for a while (landmarks leave the view and come back).
  EXPECT_EQ(seen.front(), 5);
  EXPECT_GE(seen.back(), 4);
  EXPECT_GT(std::count(seen.begin(), seen.end(), 0), 4);
  // Arrival = exposure + the camera's delay.
  EXPECT_NEAR(stereo.frames[3].t_arrival_s - stereo.frames[3].t_exposure_s,
              files.config.stereo.camera.delay_s, 1e-12);
}

/// End-pose errors and NEES over the first seeds of the demo, for one filter.
struct DemoScore {
  std::vector<double> ratio;  ///< end position error with stereo / with odometry alone
  std::vector<double> nees;   ///< mean NEES over time with stereo
};

DemoScore scoreDemo(StereoLandmarkFilter filter, int seeds, double survey_std_m = -1.0,
                    double map_std_m = -1.0) {
  DemoScore score;
  for (int seed = 1; seed <= seeds; ++seed) {
    const SimulatedRunFiles files = stereoDemo(static_cast<std::uint64_t>(seed), survey_std_m);
    RunSamples samples = stereoDemoSamples(files);
    EstimateOptions odometry = stereoOptions(files, filter);
    odometry.fusion.stereo.use = false;
    odometry.fusion.use_gyro = false;  // "odometry alone", as the thesis's Fig. 6.4
    const EstimateResult alone = estimateRun(files.info.platform, samples, std::nullopt, odometry);
    EstimateOptions with_stereo = stereoOptions(files, filter);
    if (map_std_m >= 0.0) {
      with_stereo.fusion.stereo.map_std_m = map_std_m;
    }
    const EstimateResult fused =
        estimateRun(files.info.platform, samples, std::nullopt, with_stereo);
    score.ratio.push_back(endPositionError(files, fused) / endPositionError(files, alone));
    score.nees.push_back(evaluateTrajectory(files.run.groundtruth, fused.rows).nees_mean);
    const MeasurementCounters& c = fused.counters.of(AbsoluteSensor::kStereo);
    EXPECT_GT(c.applied, samples.stereo.size() / 2) << "seed " << seed;
    std::printf("%s seed %d: end error %.4f m (odometry alone %.4f m), NEES %.2f\n",
                toString(filter).c_str(), seed, endPositionError(files, fused),
                endPositionError(files, alone), score.nees.back());
  }
  return score;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

constexpr int kDemoSeeds = 5;

TEST(StereoEstimator, AugmentedFilterCutsTheDemosEndErrorFivefoldAndStaysConsistent) {
  const DemoScore score = scoreDemo(StereoLandmarkFilter::kAugmented, kDemoSeeds);
  EXPECT_LE(median(score.ratio), 0.2);
  for (const double nees : score.nees) {
    EXPECT_GE(nees, 1.0);
    EXPECT_LE(nees, 6.0);  // the project's band for NEES over time (docs/fusion.md)
  }
}

TEST(StereoEstimator, MapFilterCutsTheDemosEndErrorFivefoldAndStaysConsistent) {
  const DemoScore score = scoreDemo(StereoLandmarkFilter::kMap, kDemoSeeds);
  EXPECT_LE(median(score.ratio), 0.2);
  for (const double nees : score.nees) {
    EXPECT_GE(nees, 1.0);
    EXPECT_LE(nees, 6.0);
  }
}

TEST(StereoEstimator, WithACoarseSurveyTheMapFilterBecomesOverconfident) {
  // Surveyed to 3 mm (the filter told 5 mm): the error is the same in every frame. The map
  // filter takes it as white noise each frame, the augmented filter once per landmark entered
  // (docs/stereo.md, "Which filter when").
  const DemoScore map = scoreDemo(StereoLandmarkFilter::kMap, kDemoSeeds, 0.003, 0.005);
  const DemoScore augmented = scoreDemo(StereoLandmarkFilter::kAugmented, kDemoSeeds, 0.003, 0.005);
  EXPECT_GT(testing::mean(map.nees), testing::mean(augmented.nees) + 1.0);
  EXPECT_LE(testing::mean(augmented.nees), 6.0);
}

/// The largest position error of the rows from t_s on.
double largestErrorFrom(const SimulatedRunFiles& files, const EstimateResult& result, double t_s) {
  double largest = 0.0;
  for (const EstimateRow& row : result.rows) {
    Pose2 truth;
    if (row.t_s >= t_s && interpolatePose(files.run.groundtruth, row.t_s, truth)) {
      largest =
          std::max(largest, (row.T_world_platform.translation() - truth.translation()).norm());
    }
  }
  return largest;
}

TEST(StereoEstimator, LandmarksCorrectAWrongStart) {
  const SimulatedRunFiles files = stereoDemo(2);
  const RunSamples samples = stereoDemoSamples(files);
  // The thesis's Fig. 6.2: from one second after the first frame on.
  const double after_first_frame = files.stereo->frames.front().t_arrival_s + 1.0;
  for (const StereoLandmarkFilter filter :
       {StereoLandmarkFilter::kAugmented, StereoLandmarkFilter::kMap}) {
    EstimateOptions options = stereoOptions(files, filter);
    // 0.5 m and 10 deg off, stated with the confidence of a pose one believed to the cm.
    options.initial_pose = files.info.initial_pose * Pose2(0.3, -0.4, degToRad(10.0));
    options.initial_covariance = Eigen::Vector3d(1e-4, 1e-4, 1e-4).asDiagonal();
    const EstimateResult corrected =
        estimateRun(files.info.platform, samples, std::nullopt, options);
    options.fusion.stereo.initialise_from_landmarks = false;
    const EstimateResult wrong = estimateRun(files.info.platform, samples, std::nullopt, options);
    EXPECT_LE(largestErrorFrom(files, corrected, after_first_frame), 0.03) << toString(filter);
    EXPECT_GE(largestErrorFrom(files, wrong, after_first_frame), 0.3) << toString(filter);
    EXPECT_EQ(corrected.counters.of(AbsoluteSensor::kStereo).initialisation, 5u)
        << "the first frame's five readings gave the pose";
  }
}

TEST(StereoEstimator, WithoutAnInitialPoseTheFirstFrameGivesIt) {
  const SimulatedRunFiles files = stereoDemo(3);
  EstimateOptions options = stereoOptions(files, StereoLandmarkFilter::kAugmented);
  options.initial_pose_from_landmarks = true;
  const EstimateResult result =
      estimateRun(files.info.platform, stereoDemoSamples(files), std::nullopt, options);
  ASSERT_FALSE(result.rows.empty());
  const TrajectoryEvaluation eval = evaluateTrajectory(files.run.groundtruth, result.rows);
  EXPECT_LE(std::hypot(eval.end_error.longitudinal_m, eval.end_error.lateral_m), 0.03);
  EXPECT_LE(result.rows.front().t_s, files.stereo->frames.front().t_arrival_s + 1e-9);
}

TEST(StereoEstimator, UnidentifiedReadingsAreAssociated) {
  const SimulatedRunFiles files = stereoDemo(4);
  RunSamples samples = stereoDemoSamples(files);
  for (StereoReading& r : samples.stereo) {
    r.landmark_id = -1;  // as `omniloc extract` writes them
  }
  for (const StereoLandmarkFilter filter :
       {StereoLandmarkFilter::kAugmented, StereoLandmarkFilter::kMap}) {
    const EstimateResult result =
        estimateRun(files.info.platform, samples, std::nullopt, stereoOptions(files, filter));
    const MeasurementCounters& c = result.counters.of(AbsoluteSensor::kStereo);
    EXPECT_GT(c.applied, samples.stereo.size() / 2) << toString(filter);
    EXPECT_LE(endPositionError(files, result), 0.03) << toString(filter);
  }
}

}  // namespace omniloc
