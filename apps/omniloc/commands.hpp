#pragma once
// The omniloc subcommands. Each takes parsed options and returns the process exit status.

#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "omniloc/experiments/run_options.hpp"
#include "omniloc/experiments/run_pipeline.hpp"
#include "omniloc/io/yaml_config.hpp"

namespace omniloc::cli {

/// Exit status of a command that failed on its input: a file missing or malformed, a run that
/// cannot support the command, an output that cannot be written.
inline constexpr int kInputErrorStatus = 1;
/// Exit status of a command line that is wrong: CLI11's parse errors, and UsageError.
inline constexpr int kUsageErrorStatus = 2;

/// A command line that parses but is wrong: an option value the command refuses (an unknown
/// wheel mode), or options that do not go together. Exits with kUsageErrorStatus.
class UsageError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

struct SimulateOptions {
  std::string scenario = "circle";
  std::optional<double> length, radius, turns, speed, duration, standstill;
  std::optional<std::string> waypoints;  ///< "X,Y;X,Y;..." for --scenario waypoints
  std::string direction = "ccw";
  std::string wheels = "iwc";
  std::string sensors = "odometry";
  std::string noise = "default";
  unsigned long long seed = 1;
  std::vector<std::string> sets;
  std::string config;
  std::string out;
  /// Write into `out` even when it holds an earlier run, whose run files are removed first.
  bool force = false;
};

struct EstimateCliOptions {
  std::string run_dir;
  std::string sensors;
  std::string kinematics;
  std::vector<std::string> config;
  std::string initial_pose;
  std::optional<double> tracker_rate;
  bool no_delay_compensation = false;
  /// map (the known-map update) | augmented (the augmented EKF); empty: the config's, else map
  std::string landmarks;
  bool strict = false;
  std::string format = "csv";
  std::string out;
};

struct EvaluateOptions {
  std::string run_dir;
  std::string estimate;
  std::string format = "auto";  ///< auto | omniloc | tum | csv (io::parseTrajectoryFormat)
  bool json = false;
};

struct ReportOptions {
  std::string out = "omniloc-report";
  bool quick = false;
  int runs = 10;
  /// Which simulated runs of Table 2.1 to write under OUT/runs: "first" of each case (the one
  /// plotted, about 9 MB), "all" (about 90 MB) or "none". Each holds its run.yaml, so any run
  /// can be simulated again.
  std::string keep_runs = "first";
  /// Threads for the Monte Carlo runs (the results are the same for any number).
  int jobs = 2;
  /// Tables only: no figures drawn (the page says so), for tests that need no plot.
  bool no_figures = false;
  // Provenance for results.json, filled by main().
  std::string command_line;
  std::string version = "unknown";
  std::string commit = "unknown";
};

struct ExportOptions {
  std::string input;
  std::string out;
};

int runSimulate(const SimulateOptions& options);
int runEstimate(const EstimateCliOptions& options);

/// What `estimate` sets up before its replay: the run.yaml, config and options read, the
/// low-rate landmark readings and the tracker table loaded; the high-rate files are only named
/// (the replay streams them). Throws what runEstimate reports.
struct EstimateSetup {
  Platform platform;
  EstimateOptions options;
  io::EstimateFormat format = io::EstimateFormat::kCsv;
  RunFiles files;
  std::vector<LandmarkObservation> landmarks;
  std::vector<StereoReading> stereo;
  std::optional<TrackerCalibration> calibration;
  std::string no_rows_reason;  ///< the error when the replay produces no row
};
EstimateSetup prepareEstimate(const EstimateCliOptions& options);
int runEvaluate(const EvaluateOptions& options);
int runReport(const ReportOptions& options);
int runExportTum(const ExportOptions& options);

}  // namespace omniloc::cli

namespace omniloc::cli {

struct CalibrateOptions {
  std::string what;
  std::vector<std::string> inputs;
  std::string out;
  std::string report;
  std::string config;
  std::string kinematics;
  std::string model = "independent";
  double segment_s = 3600.0;
  double warmup_s = 3600.0;
  double delay_min_s = 0.0;
  double delay_max_s = 0.5;
  /// tracker: the survey's reading rate [Hz], which turns the noise's correlation from one
  /// reading to the next into a time (0: not given, none measured).
  double survey_rate_hz = 0.0;
  double latency_min_s = -0.5;  ///< twist: latency search range [s]
  double latency_max_s = 0.5;
  double window_s = 1.0;     ///< twist: window the increments are compared over [s]
  bool from_images = false;  ///< camera: the pattern's images even where camera_pattern.csv is
  std::string pattern;       ///< camera: the pattern's markers (YAML), for images
  bool json = false;
};

int runCalibrate(const CalibrateOptions& options);

/// `omniloc import DATASET INPUT --out RUN_DIR` (apps/omniloc/import.cpp).
struct ImportOptions {
  std::string dataset;       ///< mrclam | litw
  std::string input;         ///< the data set's directory
  std::optional<int> robot;  ///< mrclam: 1..5
  std::string out;           ///< run directory to write
};

int runImport(const ImportOptions& options);

/// The tracker table an estimate of `run_dir` uses (omniloc::loadTrackerCalibration, shared
/// with the Python bindings), under the name the CLI's callers know.
using omniloc::loadTrackerCalibration;

}  // namespace omniloc::cli
