#include "omniloc/experiments/run_pipeline.hpp"

#include <filesystem>

namespace omniloc {

SimulatedRunFiles simulateScenario(const ScenarioSpec& spec, const SimulatorConfig& config) {
  SimulatorConfig placed = config;
  placed.T_world_platform_start = scenarioStart(spec);
  const MotionPlan plan = scenarioPlan(spec);
  SimulatedRunFiles files;
  files.run = simulate(placed, plan);
  files.info.platform = placed.platform;
  files.info.initial_pose = placed.T_world_platform_start;
  files.info.sensors = {"odometry"};
  YAML::Node extra(YAML::NodeType::Map);
  extra["producer"] = "omniloc simulate";
  extra["scenario"] = scenarioToYaml(spec);
  extra["wheels"] = toString(placed.wheels);
  extra["noise"] = toString(placed.noise);
  extra["seed"] = placed.seed;
  extra["rates"]["odometry"] = placed.odometry_rate_hz;
  extra["truth"] = io::simulatorConfigToYaml(placed);
  files.info.extra = extra;
  return files;
}

void writeRunDirectory(const std::string& run_dir, const SimulatedRunFiles& files) {
  std::filesystem::create_directories(run_dir);
  const std::filesystem::path dir(run_dir);
  io::writeOdometry((dir / "odometry.csv").string(), files.run.odometry);
  io::writeGroundtruth((dir / "groundtruth.csv").string(), files.run.groundtruth);
  io::writeRunInfo(run_dir, files.info);
}

KinematicsMethod defaultKinematics(const Platform& platform) {
  return platform.rectangle() ? KinematicsMethod::kAveraging : KinematicsMethod::kLeastSquares;
}

EstimateResult estimateOdometry(const Platform& platform,
                                const std::vector<OdometrySample>& samples,
                                const EstimateOptions& options) {
  EstimateResult result;
  result.kinematics = options.kinematics.value_or(defaultKinematics(platform));
  const OdometryModel model(platform, result.kinematics, options.odometry);
  DeadReckoning estimator(model, options.initial_pose, options.initial_covariance);
  result.rows.reserve(samples.size());
  for (const OdometrySample& sample : samples) {
    estimator.addOdometry(sample);
    // A row at every sample whose time moves forward: a rejected reading holds the estimate.
    const bool time_ok = std::isfinite(sample.t_s) &&
                         (result.rows.empty() || sample.t_s > result.rows.back().t_s);
    if (time_ok) {
      result.rows.push_back({sample.t_s, estimator.pose(), estimator.covariance()});
    }
  }
  result.counters = estimator.counters();
  return result;
}

}  // namespace omniloc
