#include "omniloc/experiments/chapter_6.hpp"

#include <cmath>
#include <stdexcept>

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
                            double tracker_rate_hz = 0.0, bool delay_compensation = true) {
  EstimateOptions options;
  options.initial_pose = files.info.initial_pose;
  options.fusion = FusionSettings{};
  options.fusion.use_gyro = gyro;
  options.fusion.use_tracker = tracker;
  options.fusion.delay_compensation = delay_compensation;
  if (tracker_rate_hz > 0.0) {
    options.fusion.tracker_min_interval_s = 1.0 / tracker_rate_hz;
  }
  const TrackerSurveyCalibration& cal = *files.tracker_calibration;
  const RunSamples samples{files.run.odometry, files.gyro, files.tracker, {}, {}, {}};
  return estimateRun(files.info.platform, samples, tableFromSurvey(cal), options);
}

}  // namespace

namespace {

struct SensorSet {
  const char* name;
  bool gyro;
  bool tracker;
};

constexpr SensorSet kSensorSets[] = {{"odometry", false, false},
                                     {"odometry+gyro", true, false},
                                     {"odometry+gyro+tracker", true, true}};

/// What one run adds to each row of its case: the terms of the means, before the sum.
struct FusionRunTerms {
  double nees_final, nees_mean, abs_e_long, abs_e_lat, abs_e_psi, rmse_position;
};

std::vector<FusionRunTerms> fusionRunTerms(const Case& c, int seed) {
  const SimulatedRunFiles files = simulateFused(c.spec, c.wheels, seed);
  std::vector<FusionRunTerms> terms;
  for (const SensorSet& s : kSensorSets) {
    const EstimateResult estimate = estimateWith(files, s.gyro, s.tracker);
    const TrajectoryEvaluation e = evaluateTrajectory(files.run.groundtruth, estimate.rows);
    terms.push_back({nees(files.run.groundtruth.back().T_world_platform, estimate.rows.back()),
                     e.nees_mean, std::abs(e.end_error.longitudinal_m),
                     std::abs(e.end_error.lateral_m), std::abs(e.end_error.heading_rad),
                     e.rmse_position_m});
  }
  return terms;
}

/// `parallel` with its progress counted from `before` of `total`.
ParallelOptions offsetProgress(const ParallelOptions& parallel, int before, int total) {
  ParallelOptions shifted = parallel;
  if (parallel.on_done) {
    shifted.on_done = [&parallel, before, total](int done, int) {
      parallel.on_done(before + done, total);
    };
  }
  return shifted;
}

}  // namespace

std::vector<FusionRow> runChapter6Tables(int runs, const ParallelOptions& parallel) {
  std::vector<FusionRow> rows;
  const std::vector<Case> all = cases();
  for (std::size_t index = 0; index < all.size(); ++index) {
    const Case& c = all[index];
    std::vector<FusionRow> case_rows;
    for (const SensorSet& s : kSensorSets) {
      case_rows.push_back({c.table, c.label, s.name, runs});
    }
    // Every run's terms, then summed in seed order: the same means for any number of jobs.
    const std::vector<std::vector<FusionRunTerms>> terms = parallelMap(
        runs, [&](int run) { return fusionRunTerms(c, run + 1); },
        offsetProgress(parallel, static_cast<int>(index) * runs,
                       static_cast<int>(all.size()) * runs));
    for (const std::vector<FusionRunTerms>& run_terms : terms) {
      for (std::size_t k = 0; k < case_rows.size(); ++k) {
        const FusionRunTerms& t = run_terms[k];
        FusionRow& r = case_rows[k];
        r.mean_nees_final += t.nees_final / runs;
        r.mean_nees += t.nees_mean / runs;
        r.mean_abs_e_long_m += t.abs_e_long / runs;
        r.mean_abs_e_lat_m += t.abs_e_lat / runs;
        r.mean_abs_e_psi_rad += t.abs_e_psi / runs;
        r.mean_rmse_position_m += t.rmse_position / runs;
      }
    }
    rows.insert(rows.end(), case_rows.begin(), case_rows.end());
  }
  return rows;
}

std::vector<TrackerRatePoint> runFigure61(int runs, const ParallelOptions& parallel) {
  const Case c = cases()[1];
  std::vector<TrackerRatePoint> points;
  for (double rate : {0.5, 1.0, 2.0, 5.0, 10.0, 20.0, 30.0}) {
    points.push_back({rate, 0.0, 0.0});
  }
  // Per run and rate: the RMSE and the end position error.
  const std::vector<std::vector<std::pair<double, double>>> terms = parallelMap(
      runs,
      [&](int run) {
        const SimulatedRunFiles files = simulateFused(c.spec, c.wheels, run + 1);
        std::vector<std::pair<double, double>> per_rate;
        for (const TrackerRatePoint& p : points) {
          const TrajectoryEvaluation e = evaluateTrajectory(
              files.run.groundtruth, estimateWith(files, true, true, p.rate_hz).rows);
          per_rate.emplace_back(e.rmse_position_m,
                                std::hypot(e.end_error.longitudinal_m, e.end_error.lateral_m));
        }
        return per_rate;
      },
      parallel);
  for (const auto& per_rate : terms) {
    for (std::size_t k = 0; k < points.size(); ++k) {
      points[k].mean_rmse_position_m += per_rate[k].first / runs;
      points[k].mean_end_position_m += per_rate[k].second / runs;
    }
  }
  return points;
}

FusionCaseRun runFusionCase(const std::string& table, int seed) {
  for (const Case& c : cases()) {
    if (c.table != table) {
      continue;
    }
    FusionCaseRun out{simulateFused(c.spec, c.wheels, seed), {}};
    for (const SensorSet& s : kSensorSets) {
      out.estimates.emplace_back(s.name, estimateWith(out.files, s.gyro, s.tracker));
    }
    out.estimates.emplace_back("odometry+gyro+tracker, no delay compensation",
                               estimateWith(out.files, true, true, 0.0, false));
    return out;
  }
  throw std::invalid_argument("no Chapter 6 case '" + table + "' (6.1, 6.2a, 6.2b)");
}

}  // namespace omniloc
