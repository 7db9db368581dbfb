#include "omniloc/experiments/chapter_3.hpp"

#include "omniloc/experiments/calibration_runs.hpp"

namespace omniloc {

namespace {

/// The scenarios of the odometry series (Tables 3.1 and 3.2), in the order their seeds follow.
std::vector<ScenarioSpec> odometrySeries() {
  std::vector<ScenarioSpec> series;
  for (double length : {4.0, 8.0}) {
    for (double speed : {0.2, 0.6, 1.0}) {
      ScenarioSpec spec;
      spec.kind = "straight";
      spec.length_m = length;
      spec.speed_mps = speed;
      series.push_back(spec);
    }
  }
  for (bool ccw : {true, false}) {
    ScenarioSpec spec;
    spec.kind = "circle";
    spec.radius_m = 1.0;
    spec.ccw = ccw;
    series.push_back(spec);
  }
  return series;
}

/// The circles of the gyro series (Tables 3.3 and 3.4): 0.16 and 0.30 rad/s, both directions.
std::vector<ScenarioSpec> gyroSeries() {
  std::vector<ScenarioSpec> series;
  for (double yaw_rate : {0.16, 0.30}) {
    for (bool ccw : {true, false}) {
      ScenarioSpec spec;
      spec.kind = "circle";
      spec.radius_m = 1.0;
      spec.speed_mps = yaw_rate * spec.radius_m;
      spec.ccw = ccw;
      series.push_back(spec);
    }
  }
  return series;
}

}  // namespace

Chapter3Results runChapter3(int runs, const ParallelOptions& parallel) {
  SimulatorConfig config;
  config.wheels = WheelMode::kAdmissible;
  // Random errors for the odometry series: what (3.4) models once the systematic errors are
  // calibrated out, which is where the thesis applied it. The gyro series keep the default
  // errors, whose direction-dependent scale is what Table 3.3 shows.
  config.noise = NoiseLevel::kRandom;
  // Seeds run from 1 over the odometry series' runs, then on over the gyro series'; run k of
  // the list below has seed k + 1 whatever thread simulates it.
  const std::vector<ScenarioSpec> odometry_specs = odometrySeries();
  const int odometry_count = static_cast<int>(odometry_specs.size()) * runs;
  const std::vector<ScenarioSpec> gyro_specs = gyroSeries();
  const int total = odometry_count + static_cast<int>(gyro_specs.size()) * runs;
  ParallelOptions odometry_parallel = parallel;
  ParallelOptions gyro_parallel = parallel;
  if (parallel.on_done) {
    gyro_parallel.on_done = [&parallel, odometry_count, total](int done, int) {
      parallel.on_done(odometry_count + done, total);
    };
    odometry_parallel.on_done = [&parallel, total](int done, int) {
      parallel.on_done(done, total);
    };
  }
  const std::vector<OdometryRun> odometry = parallelMap(
      odometry_count,
      [&](int k) {
        const ScenarioSpec& spec = odometry_specs[static_cast<std::size_t>(k / runs)];
        SimulatorConfig c = config;
        c.seed = static_cast<std::uint64_t>(k + 1);
        const SimulatedRunFiles f = simulateScenario(spec, c);
        return odometryRun(f.info, f.run.odometry, f.run.groundtruth.back().T_world_platform,
                           std::nullopt, "simulated " + spec.kind);
      },
      odometry_parallel);
  Chapter3Results out;
  out.odometry = calibrateOdometry(odometry, config.platform.moduleCount());

  config.simulate_gyro = true;
  config.noise = NoiseLevel::kDefault;
  const std::vector<GyroTurn> turns = parallelMap(
      total - odometry_count,
      [&](int k) {
        SimulatorConfig c = config;
        c.seed = static_cast<std::uint64_t>(odometry_count + k + 1);
        const SimulatedRunFiles f =
            simulateScenario(gyro_specs[static_cast<std::size_t>(k / runs)], c);
        return gyroTurn(f.info, f.run.odometry, f.gyro, f.run.groundtruth, "simulated circle");
      },
      gyro_parallel);
  out.gyro = calibrateGyroScale(turns, config.gyro.time_variance_rad2_per_s, 2);
  return out;
}

}  // namespace omniloc
