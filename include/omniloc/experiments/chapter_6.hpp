#pragma once
// The thesis's Chapter 6 experiments in simulation: Tables 6.1, 6.2a/b and Fig. 6.1.

#include <string>
#include <vector>

#include "omniloc/experiments/parallel.hpp"
#include "omniloc/experiments/run_pipeline.hpp"

namespace omniloc {

/// Mean absolute end-pose error (platform frame), position RMSE and consistency (NEES, 3 dof)
/// over the runs of one case with one sensor set.
struct FusionRow {
  std::string table;    ///< "6.1", "6.2a", "6.2b"
  std::string label;    ///< the case
  std::string sensors;  ///< "odometry", "odometry+gyro", "odometry+gyro+tracker"
  int runs = 0;
  double mean_abs_e_long_m = 0.0;
  double mean_abs_e_lat_m = 0.0;
  double mean_abs_e_psi_rad = 0.0;
  double mean_rmse_position_m = 0.0;
  double mean_nees_final = 0.0;  ///< of the last estimate
  double mean_nees = 0.0;        ///< of each run's mean over time (evaluate's nees_mean)
};

/// Table 6.1 (4000 mm straight at 1 m/s, IWC), 6.2a (circle R = 1.75 m IWC, 0.3 m/s) and 6.2b
/// (R = 1 m AWC): each with odometry alone, + gyro, + tracker; default noise, seeds 1..runs.
/// The runs on parallel.jobs threads: the results are the same for any number.
std::vector<FusionRow> runChapter6Tables(int runs, const ParallelOptions& parallel = {});

struct TrackerRatePoint {
  double rate_hz = 0.0;
  double mean_rmse_position_m = 0.0;
  double mean_end_position_m = 0.0;
};

/// Fig. 6.1: pose error against the tracker update rate (0.5 to 30 Hz), circle R = 1.75 m IWC.
std::vector<TrackerRatePoint> runFigure61(int runs, const ParallelOptions& parallel = {});

/// One run of a case of Tables 6.1-6.2b (`table`: "6.1", "6.2a", "6.2b"), seed `seed`, with
/// its estimates for the report's figures: odometry, odometry+gyro, odometry+gyro+tracker
/// (the tables' three sensor sets, the same estimates) and, fourth, odometry+gyro+tracker with
/// the tracker's delay not compensated. Throws std::invalid_argument for another table.
struct FusionCaseRun {
  SimulatedRunFiles files;
  std::vector<std::pair<std::string, EstimateResult>> estimates;
};
FusionCaseRun runFusionCase(const std::string& table, int seed);

}  // namespace omniloc
