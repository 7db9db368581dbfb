#pragma once
// `omniloc report`, beyond the thesis: the real-data accuracy table (docs/accuracy.md), made in
// process exactly as scripts/accuracy.sh makes it: each recorded data set imported (`omniloc
// import`), estimated with no config and no initial pose (`omniloc estimate RUN_DIR`) and scored
// against its motion capture (`omniloc evaluate RUN_DIR estimate.csv`), through the same
// functions and the same files, so that every number is the one `omniloc evaluate --json` gives.

#include <filesystem>
#include <string>
#include <vector>

#include "omniloc/commands.hpp"
#include "omniloc/eval/trajectory_metrics.hpp"

namespace omniloc::cli {

/// One recorded run, scored.
struct RecordedRunScore {
  std::string name;            ///< "mrclam6_robot1", as scripts/accuracy.sh names its run folders
  std::string label;           ///< "MRCLAM 6, robot 1"
  std::string dataset;         ///< "MRCLAM dataset 6" or "UTIAS Lost in the Woods"
  std::string source;          ///< the data set's folder read
  std::string import_command;  ///< the `omniloc import` arguments that make the run
  std::vector<std::string> sensors;  ///< those the estimate used (every sensor of the run)
  int rows = 0;                      ///< rows of the estimate
  TrajectoryEvaluation evaluation;
};

struct RecordedAccuracy {
  bool built = false;
  std::string notice;                ///< why it is not built (built = false)
  std::string data_dir;              ///< the folder of the data sets looked in (empty: none known)
  std::string data_dir_from;         ///< "$OMNILOC_DATA_DIR" or "the source tree's ../shared/data"
  std::vector<std::string> missing;  ///< data sets not found there (each scored when present)
  std::vector<RecordedRunScore> runs;  ///< MRCLAM 6 robots 1-5, then Lost in the Woods
  double seconds = 0.0;                ///< wall time of the imports, estimates and scores
};

/// The data sets' folder: $OMNILOC_DATA_DIR when set, else `<source dir>/../shared/data`.
struct RecordedDataDir {
  std::filesystem::path dir;  ///< empty: neither is known
  std::string from;
};

/// Imports, estimates and scores every run of the data sets found in the data sets' folder
/// (RecordedDataDir; on options.jobs threads), with their run folders under OUT/recorded
/// (removed once scored). With --quick, where no data set is found, or where one fails: not
/// built, with a notice saying why.
RecordedAccuracy scoreRecordedData(const ReportOptions& options, const std::filesystem::path& out);

}  // namespace omniloc::cli
