#pragma once
// `omniloc report`, step 1: run the experiments and keep what the page, results.json and the
// figures need. The figures' data goes to OUT/data (and OUT/stereo) as CSV for
// scripts/report_figures.py; the numbers stay here for results.json (report_json.hpp).

#include <filesystem>
#include <string>
#include <vector>

#include "omniloc/commands.hpp"
#include "omniloc/experiments/chapter_3.hpp"
#include "omniloc/experiments/chapter_5.hpp"
#include "omniloc/experiments/chapter_6.hpp"
#include "omniloc/experiments/table_2_1.hpp"
#include "omniloc/report_recorded.hpp"

namespace omniloc::cli {

struct Chapter5Results {
  Figure510 fig510;
  Figure62 fig62;
  StereoDemoFigures demo;
  StereoDemoTable table;
  Table63 cpu;
};

/// End error of the first (plotted) run of a Table 2.1 case, world frame as Fig. 2.3 writes it.
struct FirstRunError {
  std::string slug;  ///< "iwc-r1.75-ccw"
  std::string method;
  double ex_m = 0.0, ey_m = 0.0, epsi_rad = 0.0;
};

/// Fig. 2.4: heading of odometry against the gyro on the IWC circle (its own run, with a gyro).
struct HeadingFigure {
  std::uint64_t seed = 1;
  double end_error_averaging_rad = 0.0;  ///< true - estimate at the end
  double end_error_lsq_rad = 0.0;
  double end_error_gyro_rad = 0.0;  ///< the gyro integrated, drift from the standstill, 1/Kg
};

/// Fig. 3.1: drift-compensated gyro readings at rest, and the Gaussian fitted to them.
struct GyroRestFigure {
  std::uint64_t seed = 1;
  double duration_s = 0.0;
  int samples = 0;
  double drift_radps = 0.0;      ///< alpha of (3.17)
  double residual_mean = 0.0;    ///< of the compensated readings [rad/s]
  double sigma2_radps2 = 0.0;    ///< their variance [(rad/s)^2]
  double excess_kurtosis = 0.0;  ///< 0 for a Gaussian
};

/// Figs. 3.2 and 3.3: the tracker's distortion over the survey grid, and a circle's fixes
/// before and after the table.
struct TrackerFigures {
  std::uint64_t seed = 1;
  int grid_points = 0;
  double max_distortion_m = 0.0;  ///< largest |mean reading - true point| on the grid
  double survey_rms_raw_m = 0.0;  ///< the table's own check (calibrateTrackerSurvey)
  double survey_rms_corrected_m = 0.0;
  int fixes = 0;
  double circle_rms_raw_m = 0.0;        ///< fixes against the truth when they were measured
  double circle_rms_corrected_m = 0.0;  ///< the same after the table
};

/// Beyond the thesis: one run of Table 6.2a with each sensor set, over time.
struct FusionTrackScore {
  std::string sensors;
  double rmse_position_m = 0.0;
  double end_position_m = 0.0;
  double nees_mean = 0.0;
  /// Share of the sampled times whose NEES (3 dof) is inside the 95 % chi-square band.
  double nees_share_in_band = 0.0;
  int nees_samples = 0;
};
struct FusionOverTime {
  std::string table = "6.2a";
  int seed = 1;
  double sample_interval_s = 0.1;
  double nees_low = 0.0;  ///< the 95 % band of one NEES value, 3 dof
  double nees_high = 0.0;
  std::vector<FusionTrackScore> tracks;  ///< in runFusionCase's order (the last: no delay)
};

struct ReportData {
  int runs = 0;  ///< per case and series (3 with --quick)
  std::vector<Table21Row> table21;
  std::vector<FirstRunError> first_runs;
  HeadingFigure fig24;
  Chapter3Results chapter3;
  GyroRestFigure fig31;
  TrackerFigures tracker;
  std::vector<FusionRow> fusion;
  std::vector<TrackerRatePoint> fig61;
  Chapter5Results chapter5;
  FusionOverTime over_time;
  RecordedAccuracy recorded;   ///< beyond the thesis: the real-data accuracy (not with --quick)
  double experiments_s = 0.0;  ///< wall time of collectReportData
};

/// Runs every experiment (on options.jobs threads, progress on stderr), writes the runs asked
/// for under OUT/runs, the figures' CSV under OUT/data and OUT/stereo.
ReportData collectReportData(const ReportOptions& options, const std::filesystem::path& out);

/// The files and folders a report writes into OUT; removed before a new report is written so
/// that nothing of an earlier one survives that the new page does not describe.
std::vector<std::string> reportOutputs();

}  // namespace omniloc::cli
