#include "omniloc/experiments/chapter_6.hpp"

#include <cmath>

namespace omniloc {

namespace {

struct Case {
  const char* table;
  const char* label;
  ScenarioSpec spec;
  WheelMode wheels;
};

std::vector<Case> cases() {
  ScenarioSpec straight;
  straight.kind = "straight";
  straight.length_m = 4.0;
  straight.speed_mps = 1.0;
  ScenarioSpec iwc;
  iwc.kind = "circle";
  iwc.radius_m = 1.75;
  ScenarioSpec awc = iwc;
  awc.radius_m = 1.0;
  return {{"6.1", "straight 4000 mm, 1 m/s", straight, WheelMode::kInadmissible},
          {"6.2a", "circle R = 1.75 m, IWC, 0.3 m/s", iwc, WheelMode::kInadmissible},
          {"6.2b", "circle R = 1 m, AWC, 0.3 m/s", awc, WheelMode::kAdmissible}};
}

SimulatedRunFiles simulateFused(const ScenarioSpec& spec, WheelMode wheels, int seed) {
  SimulatorConfig config;
  config.wheels = wheels;
  config.seed = static_cast<std::uint64_t>(seed);
  config.simulate_gyro = true;
  config.simulate_tracker = true;
  return simulateScenario(spec, config);
}

EstimateResult estimateWith(const SimulatedRunFiles& files, bool gyro, bool tracker,
                            double tracker_rate_hz = 0.0) {
  EstimateOptions options;
  options.initial_pose = files.info.initial_pose;
  options.fusion = FusionSettings{};
  options.fusion.use_gyro = gyro;
  options.fusion.use_tracker = tracker;
  if (tracker_rate_hz > 0.0) {
    options.fusion.tracker_min_interval_s = 1.0 / tracker_rate_hz;
  }
  const TrackerSurveyCalibration& cal = *files.tracker_calibration;
  const RunSamples samples{files.run.odometry, files.gyro, files.tracker, {}, {}, {}};
  return estimateRun(files.info.platform, samples, tableFromSurvey(cal), options);
}

}  // namespace

std::vector<FusionRow> runChapter6Tables(int runs) {
  struct SensorSet {
    const char* name;
    bool gyro;
    bool tracker;
  };
  const SensorSet sets[] = {{"odometry", false, false},
                            {"odometry+gyro", true, false},
                            {"odometry+gyro+tracker", true, true}};
  std::vector<FusionRow> rows;
  for (const Case& c : cases()) {
    std::vector<FusionRow> case_rows;
    for (const SensorSet& s : sets) {
      case_rows.push_back({c.table, c.label, s.name, runs});
    }
    for (int run = 0; run < runs; ++run) {
      const SimulatedRunFiles files = simulateFused(c.spec, c.wheels, run + 1);
      for (std::size_t k = 0; k < case_rows.size(); ++k) {
        const EstimateResult estimate = estimateWith(files, sets[k].gyro, sets[k].tracker);
        const TrajectoryEvaluation e = evaluateTrajectory(files.run.groundtruth, estimate.rows);
        FusionRow& r = case_rows[k];
        r.mean_nees_final +=
            nees(files.run.groundtruth.back().T_world_platform, estimate.rows.back()) / runs;
        r.mean_nees += e.nees_mean / runs;
        r.mean_abs_e_long_m += std::abs(e.end_error.longitudinal_m) / runs;
        r.mean_abs_e_lat_m += std::abs(e.end_error.lateral_m) / runs;
        r.mean_abs_e_psi_rad += std::abs(e.end_error.heading_rad) / runs;
        r.mean_rmse_position_m += e.rmse_position_m / runs;
      }
    }
    rows.insert(rows.end(), case_rows.begin(), case_rows.end());
  }
  return rows;
}

std::vector<TrackerRatePoint> runFigure61(int runs) {
  const Case c = cases()[1];
  std::vector<TrackerRatePoint> points;
  for (double rate : {0.5, 1.0, 2.0, 5.0, 10.0, 20.0, 30.0}) {
    points.push_back({rate, 0.0, 0.0});
  }
  for (int run = 0; run < runs; ++run) {
    const SimulatedRunFiles files = simulateFused(c.spec, c.wheels, run + 1);
    for (TrackerRatePoint& p : points) {
      const TrajectoryEvaluation e = evaluateTrajectory(
          files.run.groundtruth, estimateWith(files, true, true, p.rate_hz).rows);
      p.mean_rmse_position_m += e.rmse_position_m / runs;
      p.mean_end_position_m += std::hypot(e.end_error.longitudinal_m, e.end_error.lateral_m) / runs;
    }
  }
  return points;
}

}  // namespace omniloc
