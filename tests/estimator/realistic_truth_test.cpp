// Consistency against a truth the filter does not share (issue 14, docs/fusion.md "A truth the
// filter does not share"): the realistic simulator's errors are not the filter's model, so a
// NEES in band here says the model covers them, not that the code agrees with itself.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <iostream>
#include <vector>

#include "omniloc/estimator/estimator.hpp"
#include "omniloc/eval/trajectory_metrics.hpp"
#include "omniloc/experiments/parallel.hpp"
#include "omniloc/experiments/run_pipeline.hpp"
#include "support/statistics.hpp"

namespace omniloc {

namespace {

/// Seeds per check: a mean over 20 runs of a 3-dof NEES has a 99.9 % band of [1.6, 5.0] for
/// the final value; the mean over time is correlated within a run, so the issue's [1, 6].
constexpr int kSeeds = 20;

struct RunScore {
  double nees_final = 0.0;
  double nees_over_time = 0.0;
  double rmse_position_m = 0.0;
  double delay_s = 0.0;      ///< the delay the filter ended with
  double delay_std_s = 0.0;  ///< and its claimed std
};

/// The thesis's IWC circle (R = 1.75 m) with odometry, gyro and tracker, simulated from
/// `truth` with `seed` and estimated with the estimator's defaults (the run's own table, the
/// configured 0.18 s delay), as `omniloc simulate` then `omniloc estimate` do.
RunScore scoreCircle(SimulatorConfig truth, std::uint64_t seed) {
  ScenarioSpec spec;
  spec.kind = "circle";
  spec.radius_m = 1.75;
  truth.seed = seed;
  truth.wheels = WheelMode::kInadmissible;
  truth.simulate_gyro = true;
  truth.simulate_tracker = true;
  const SimulatedRunFiles files = simulateScenario(spec, truth);
  const RunSamples samples{files.run.odometry, files.gyro, files.tracker, {}, {}, {}};
  EstimateOptions options;
  options.initial_pose = files.info.initial_pose;
  options.fusion = FusionSettings{};  // every sensor, the estimator's defaults
  const EstimateResult result = estimateRun(files.info.platform, samples,
                                            tableFromSurvey(*files.tracker_calibration), options);
  const TrajectoryEvaluation e = evaluateTrajectory(files.run.groundtruth, result.rows);
  return {e.nees_final, e.nees_mean, e.rmse_position_m, result.counters.tracker_delay_s,
          result.counters.tracker_delay_std_s};
}

std::vector<RunScore> scoreSeeds(const SimulatorConfig& truth, std::uint64_t first_seed) {
  ParallelOptions two_cores;
  two_cores.jobs = 2;
  return parallelMap(
      kSeeds, [&](int k) { return scoreCircle(truth, first_seed + k); }, two_cores);
}

struct Means {
  double nees_final = 0.0;
  double nees_over_time = 0.0;
  double rmse_position_m = 0.0;
};

Means means(const std::vector<RunScore>& runs) {
  Means m;
  const auto n = static_cast<double>(runs.size());
  for (const RunScore& r : runs) {
    m.nees_final += r.nees_final / n;
    m.nees_over_time += r.nees_over_time / n;
    m.rmse_position_m += r.rmse_position_m / n;
  }
  return m;
}

/// The 99.9 % band of the mean of n chi-square(3) values.
void expectFinalInBand(double mean_final, int n) {
  const double dof = 3.0 * n;
  EXPECT_GE(mean_final, testing::chiSquareQuantile(dof, -testing::kZ999) / n);
  EXPECT_LE(mean_final, testing::chiSquareQuantile(dof, testing::kZ999) / n);
}

}  // namespace

TEST(RealisticTruth, AllThreeSensorsStayConsistent) {
  // Every term of --noise realistic at once: the drift wanders, slips partly cancel and come in
  // bursts, the platform's offsets are its own, the delay is 5 ms off and jitters, the tracker's
  // noise is coloured and the survey's probe was misplaced by 3 cm.
  const Means m = means(scoreSeeds(realisticTruth({}), 3001));
  EXPECT_GE(m.nees_over_time, 1.0);
  EXPECT_LE(m.nees_over_time, 6.0);
  expectFinalInBand(m.nees_final, kSeeds);
  std::cout << "[ realistic ] mean NEES over time " << m.nees_over_time << ", final "
            << m.nees_final << ", position RMSE " << m.rmse_position_m << " m\n";
}

TEST(RealisticTruth, ATrackerDelayFortyMillisecondsOffIsEstimated) {
  // The true delay 0.22 s, the configured one 0.18 s (the thesis's): without the delay state
  // the mean NEES over time was 44.9. The same seeds with the true delay are the yardstick.
  SimulatorConfig matched;
  SimulatorConfig late = matched;
  late.tracker.delay_s = 0.22;
  const std::vector<RunScore> late_runs = scoreSeeds(late, 4001);
  const Means off = means(late_runs);
  const Means on = means(scoreSeeds(matched, 4001));
  EXPECT_LE(off.nees_over_time, 6.0);
  expectFinalInBand(off.nees_final, kSeeds);
  EXPECT_LE(off.rmse_position_m, 1.5 * on.rmse_position_m);
  // Each run's delay estimate is off by no more than its claimed std allows (99.9 %).
  for (const RunScore& r : late_runs) {
    EXPECT_NEAR(r.delay_s, 0.22, testing::kZ999 * r.delay_std_s);
    EXPECT_LT(r.delay_std_s, 0.02);  // the fixes taught it something beyond the prior
  }
  std::cout << "[ delay +40 ms ] mean NEES over time " << off.nees_over_time << ", final "
            << off.nees_final << ", position RMSE " << off.rmse_position_m << " m (matched "
            << on.rmse_position_m << " m)\n";
}

}  // namespace omniloc
