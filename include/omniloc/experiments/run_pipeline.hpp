#pragma once
// Simulate -> run directory -> estimate: the steps the CLI and the experiments share.

#include <optional>
#include <string>
#include <vector>

#include "omniloc/experiments/scenario.hpp"
#include "omniloc/io/run_directory.hpp"
#include "omniloc/io/yaml_config.hpp"
#include "omniloc/odometry/dead_reckoning.hpp"
#include "omniloc/sim/simulator.hpp"

namespace omniloc {

/// A simulated run with the run.yaml that describes it.
struct SimulatedRunFiles {
  SimulatedRun run;
  io::RunInfo info;
};

SimulatedRunFiles simulateScenario(const ScenarioSpec& spec, const SimulatorConfig& config);

/// Writes run.yaml, odometry.csv and groundtruth.csv into `run_dir` (created if needed).
void writeRunDirectory(const std::string& run_dir, const SimulatedRunFiles& files);

/// The kinematics used when none is asked for: averaging (the thesis's filter, whose
/// covariance is eq. 3.12) on the four-module rectangle, least squares on any other platform.
KinematicsMethod defaultKinematics(const Platform& platform);

struct EstimateOptions {
  std::optional<KinematicsMethod> kinematics;
  OdometryNoise odometry;
  Pose2 initial_pose;
  Eigen::Matrix3d initial_covariance = Eigen::Matrix3d::Zero();
};

struct EstimateResult {
  std::vector<EstimateRow> rows;  ///< one per sample with a finite, increasing time
  SampleCounters counters;
  KinematicsMethod kinematics = KinematicsMethod::kLeastSquares;
};

EstimateResult estimateOdometry(const Platform& platform,
                                const std::vector<OdometrySample>& samples,
                                const EstimateOptions& options);

}  // namespace omniloc
