#pragma once
// Thesis Table 2.1: odometry pose error on circles, IWC and AWC, both kinematic solutions.

#include <functional>
#include <string>
#include <vector>

#include "omniloc/experiments/parallel.hpp"
#include "omniloc/experiments/run_pipeline.hpp"

namespace omniloc {

struct Table21Case {
  std::string label;  ///< e.g. "R=1.75 m IWC"
  double radius_m;
  WheelMode wheels;
  bool ccw;
};

struct Table21Row {
  Table21Case scenario;
  KinematicsMethod method;
  int runs = 0;
  double mean_e_long_m = 0.0;
  double mean_e_lat_m = 0.0;
  double mean_e_psi_rad = 0.0;
  double mean_abs_e_long_m = 0.0;
  double mean_abs_e_psi_rad = 0.0;
  double thesis_e_long_m = 0.0;  ///< Table 2.1 of the thesis, for comparison
  double thesis_e_lat_m = 0.0;
  double thesis_e_psi_rad = 0.0;
};

struct Table21Options {
  int runs = 10;
  std::uint64_t first_seed = 1;
  double speed_mps = 0.3;
  SimulatorConfig simulator;  ///< noise level and truth; scenario fields are set per case
  /// The runs of a case on this many threads (results identical for any number), and progress.
  ParallelOptions parallel;
  /// Called with every run and its estimates, in seed order on the caller's thread, e.g. to
  /// write them out. May be empty.
  std::function<void(const Table21Case&, int run, const SimulatedRunFiles&,
                     const std::vector<std::pair<KinematicsMethod, EstimateResult>>&)>
      on_run;
};

std::vector<Table21Case> table21Cases();
std::vector<Table21Row> runTable21(const Table21Options& options);

}  // namespace omniloc
