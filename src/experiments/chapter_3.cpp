#include "omniloc/experiments/chapter_3.hpp"

#include "omniloc/experiments/calibration_runs.hpp"

namespace omniloc {

Chapter3Results runChapter3(int runs) {
  SimulatorConfig config;
  config.wheels = WheelMode::kAdmissible;
  // Random errors for the odometry series: what (3.4) models once the systematic errors are
  // calibrated out, which is where the thesis applied it. The gyro series keep the default
  // errors, whose direction-dependent scale is what Table 3.3 shows.
  config.noise = NoiseLevel::kRandom;
  std::vector<OdometryRun> odometry;
  std::uint64_t seed = 1;
  const auto series = [&](const ScenarioSpec& spec) {
    for (int r = 0; r < runs; ++r) {
      config.seed = seed++;
      const SimulatedRunFiles f = simulateScenario(spec, config);
      odometry.push_back(odometryRun(f.info, f.run.odometry,
                                     f.run.groundtruth.back().T_world_platform, std::nullopt,
                                     "simulated " + spec.kind));
    }
  };
  for (double length : {4.0, 8.0}) {
    for (double speed : {0.2, 0.6, 1.0}) {
      ScenarioSpec spec;
      spec.kind = "straight";
      spec.length_m = length;
      spec.speed_mps = speed;
      series(spec);
    }
  }
  for (bool ccw : {true, false}) {
    ScenarioSpec spec;
    spec.kind = "circle";
    spec.radius_m = 1.0;
    spec.ccw = ccw;
    series(spec);
  }
  Chapter3Results out;
  out.odometry = calibrateOdometry(odometry, config.platform.moduleCount());

  config.simulate_gyro = true;
  config.noise = NoiseLevel::kDefault;
  std::vector<GyroTurn> turns;
  for (double yaw_rate : {0.16, 0.30}) {
    for (bool ccw : {true, false}) {
      ScenarioSpec spec;
      spec.kind = "circle";
      spec.radius_m = 1.0;
      spec.speed_mps = yaw_rate * spec.radius_m;
      spec.ccw = ccw;
      for (int r = 0; r < runs; ++r) {
        config.seed = seed++;
        const SimulatedRunFiles f = simulateScenario(spec, config);
        turns.push_back(gyroTurn(f.info, f.run.odometry, f.gyro, f.run.groundtruth,
                                 "simulated circle"));
      }
    }
  }
  out.gyro = calibrateGyroScale(turns, config.gyro.time_variance_rad2_per_s, 2);
  return out;
}

}  // namespace omniloc
