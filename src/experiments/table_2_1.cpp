#include "omniloc/experiments/table_2_1.hpp"

#include <cmath>

#include "omniloc/experiments/parallel.hpp"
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

namespace {

/// One run of a case: the simulated files and both estimates with their end errors.
struct Table21Run {
  SimulatedRunFiles files;
  std::vector<std::pair<KinematicsMethod, EstimateResult>> estimates;
  std::vector<PlatformFrameError> end_errors;  ///< per method, in kMethods order
};

constexpr KinematicsMethod kMethods[2] = {KinematicsMethod::kAveraging,
                                          KinematicsMethod::kLeastSquares};

Table21Run simulateTable21Run(const Table21Options& options, const Table21Case& c, int run) {
  ScenarioSpec spec;
  spec.kind = "circle";
  spec.radius_m = c.radius_m;
  spec.ccw = c.ccw;
  spec.speed_mps = options.speed_mps;
  SimulatorConfig config = options.simulator;
  config.wheels = c.wheels;
  config.seed = options.first_seed + static_cast<std::uint64_t>(run);
  Table21Run out{simulateScenario(spec, config), {}, {}};
  for (const KinematicsMethod method : kMethods) {
    EstimateOptions estimate;
    estimate.kinematics = method;
    estimate.initial_pose = out.files.info.initial_pose;
    EstimateResult result =
        estimateOdometry(out.files.info.platform, out.files.run.odometry, estimate);
    out.end_errors.push_back(evaluateTrajectory(out.files.run.groundtruth, result.rows).end_error);
    out.estimates.emplace_back(method, std::move(result));
  }
  return out;
}

}  // namespace

std::vector<Table21Row> runTable21(const Table21Options& options) {
  const std::vector<Table21Case> cases = table21Cases();
  std::vector<Table21Row> rows;
  for (std::size_t c = 0; c < cases.size(); ++c) {
    Table21Row sums[2];
    for (int m = 0; m < 2; ++m) {
      sums[m].scenario = cases[c];
      sums[m].method = kMethods[m];
      sums[m].thesis_e_long_m = kThesis[c][m].e_long_mm * 1e-3;
      sums[m].thesis_e_lat_m = kThesis[c][m].e_lat_mm * 1e-3;
      sums[m].thesis_e_psi_rad = degToRad(kThesis[c][m].e_psi_deg);
    }
    ParallelOptions parallel = options.parallel;
    if (options.parallel.on_done) {  // progress over the whole table, not the case
      const int before = static_cast<int>(c) * options.runs;
      const int total = static_cast<int>(cases.size()) * options.runs;
      parallel.on_done = [&options, before, total](int done, int) {
        options.parallel.on_done(before + done, total);
      };
    }
    // The runs in seed order, summed in that order: the same sums for any number of jobs.
    const std::vector<Table21Run> runs = parallelMap(
        options.runs, [&](int run) { return simulateTable21Run(options, cases[c], run); },
        parallel);
    for (int run = 0; run < options.runs; ++run) {
      const Table21Run& r = runs[static_cast<std::size_t>(run)];
      for (int m = 0; m < 2; ++m) {
        const PlatformFrameError& e = r.end_errors[static_cast<std::size_t>(m)];
        Table21Row& s = sums[m];
        ++s.runs;
        s.mean_e_long_m += e.longitudinal_m;
        s.mean_e_lat_m += e.lateral_m;
        s.mean_e_psi_rad += e.heading_rad;
        s.mean_abs_e_long_m += std::abs(e.longitudinal_m);
        s.mean_abs_e_psi_rad += std::abs(e.heading_rad);
      }
      if (options.on_run) {
        options.on_run(cases[c], run, r.files, r.estimates);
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
