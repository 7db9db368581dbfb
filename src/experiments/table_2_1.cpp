#include "omniloc/experiments/table_2_1.hpp"

#include <cmath>

#include "omniloc/geometry/angle.hpp"

namespace omniloc {

namespace {

struct ThesisValue {
  double e_long_mm, e_lat_mm, e_psi_deg;
};

// Table 2.1a/b of the thesis (mean of 10 runs), indexed [case][method: 0 averaging, 1 lsq].
constexpr ThesisValue kThesis[4][2] = {
    {{622, -96, 19.8}, {350, -24, 11.2}},
    {{328, -47, -9.8}, {97, -9, -2.4}},
    {{57, -3, 3.6}, {49, -2, 3.1}},
    {{-26, 3, 1.5}, {-32, 3, 1.8}},
};

}  // namespace

std::vector<Table21Case> table21Cases() {
  return {{"R=1.75 m IWC", 1.75, WheelMode::kInadmissible, true},
          {"R=1.75 m IWC", 1.75, WheelMode::kInadmissible, false},
          {"R=1 m AWC", 1.0, WheelMode::kAdmissible, true},
          {"R=1 m AWC", 1.0, WheelMode::kAdmissible, false}};
}

std::vector<Table21Row> runTable21(const Table21Options& options) {
  const std::vector<Table21Case> cases = table21Cases();
  const KinematicsMethod methods[2] = {KinematicsMethod::kAveraging,
                                       KinematicsMethod::kLeastSquares};
  std::vector<Table21Row> rows;
  for (std::size_t c = 0; c < cases.size(); ++c) {
    Table21Row sums[2];
    for (int m = 0; m < 2; ++m) {
      sums[m].scenario = cases[c];
      sums[m].method = methods[m];
      sums[m].thesis_e_long_m = kThesis[c][m].e_long_mm * 1e-3;
      sums[m].thesis_e_lat_m = kThesis[c][m].e_lat_mm * 1e-3;
      sums[m].thesis_e_psi_rad = degToRad(kThesis[c][m].e_psi_deg);
    }
    for (int run = 0; run < options.runs; ++run) {
      ScenarioSpec spec;
      spec.kind = "circle";
      spec.radius_m = cases[c].radius_m;
      spec.ccw = cases[c].ccw;
      spec.speed_mps = options.speed_mps;
      SimulatorConfig config = options.simulator;
      config.wheels = cases[c].wheels;
      config.seed = options.first_seed + static_cast<std::uint64_t>(run);
      const SimulatedRunFiles files = simulateScenario(spec, config);
      std::vector<std::pair<KinematicsMethod, EstimateResult>> estimates;
      for (int m = 0; m < 2; ++m) {
        EstimateOptions estimate;
        estimate.kinematics = methods[m];
        estimate.initial_pose = files.info.initial_pose;
        EstimateResult result = estimateOdometry(files.info.platform, files.run.odometry, estimate);
        const TrajectoryEvaluation eval = evaluateTrajectory(files.run.groundtruth, result.rows);
        Table21Row& s = sums[m];
        ++s.runs;
        s.mean_e_long_m += eval.end_error.longitudinal_m;
        s.mean_e_lat_m += eval.end_error.lateral_m;
        s.mean_e_psi_rad += eval.end_error.heading_rad;
        s.mean_abs_e_long_m += std::abs(eval.end_error.longitudinal_m);
        s.mean_abs_e_psi_rad += std::abs(eval.end_error.heading_rad);
        estimates.emplace_back(methods[m], std::move(result));
      }
      if (options.on_run) {
        options.on_run(cases[c], run, files, estimates);
      }
    }
    for (Table21Row& s : sums) {
      const double n = std::max(1, s.runs);
      s.mean_e_long_m /= n;
      s.mean_e_lat_m /= n;
      s.mean_e_psi_rad /= n;
      s.mean_abs_e_long_m /= n;
      s.mean_abs_e_psi_rad /= n;
      rows.push_back(s);
    }
  }
  return rows;
}

}  // namespace omniloc
