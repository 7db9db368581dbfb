// `omniloc report`, beyond the thesis: the real-data accuracy table (report_recorded.hpp).

#include "omniloc/report_recorded.hpp"

#include <chrono>
#include <cstdlib>
#include <iostream>
#include <stdexcept>

#include "omniloc/experiments/parallel.hpp"
#include "omniloc/experiments/run_options.hpp"
#include "omniloc/io/dataset_import.hpp"
#include "omniloc/io/estimate_writer.hpp"
#include "omniloc/io/run_directory.hpp"
#include "omniloc/io/trajectory_files.hpp"

#ifndef OMNILOC_SOURCE_DIR
#define OMNILOC_SOURCE_DIR ""
#endif

namespace omniloc::cli {

namespace fs = std::filesystem;

namespace {

/// A run of scripts/accuracy.sh: robot 1..5 of MRCLAM dataset 6, or (robot 0) Lost in the Woods.
struct RecordedRunSpec {
  std::string name;
  std::string label;
  std::string dataset;
  fs::path folder;  ///< under the data sets' folder
  int robot = 0;
};

std::vector<RecordedRunSpec> recordedRuns() {
  std::vector<RecordedRunSpec> runs;
  for (int robot = 1; robot <= 5; ++robot) {
    runs.push_back({"mrclam6_robot" + std::to_string(robot),
                    "MRCLAM 6, robot " + std::to_string(robot), "MRCLAM dataset 6",
                    fs::path("mrclam") / "MRCLAM_Dataset6", robot});
  }
  runs.push_back({"litw", "Lost in the Woods", "UTIAS Lost in the Woods",
                  fs::path("utias-lost-in-the-woods"), 0});
  return runs;
}

/// import, estimate with no config, evaluate: what scripts/accuracy.sh runs, through the same
/// calls and files as runImport, runEstimate and runEvaluate.
RecordedRunScore scoreRun(const RecordedRunSpec& spec, const fs::path& data, const fs::path& work) {
  RecordedRunScore s;
  s.name = spec.name;
  s.label = spec.label;
  s.dataset = spec.dataset;
  s.source = (data / spec.folder).string();
  s.import_command = spec.robot > 0
                         ? "import mrclam " + s.source + " --robot " + std::to_string(spec.robot)
                         : "import litw " + s.source;
  const fs::path run_dir = work / spec.name;
  const io::ImportedRun imported =
      spec.robot > 0 ? io::importMrclam(s.source, spec.robot) : io::importLostInTheWoods(s.source);
  io::writeImportedRun(run_dir.string(), imported);

  EstimateCliOptions e;
  e.run_dir = run_dir.string();
  e.out = (run_dir / "estimate.csv").string();
  EstimateSetup setup = prepareEstimate(e);
  s.sensors = estimateSensors(io::readRunInfo(e.run_dir), EstimateChoices{});
  io::EstimateWriter writer(e.out, setup.format);
  const StreamedEstimate estimated =
      estimateRunFiles(setup.platform, setup.files, setup.landmarks, setup.stereo,
                       std::move(setup.calibration), setup.options, writer);
  if (estimated.rows == 0) {
    throw std::runtime_error(setup.no_rows_reason);
  }
  writer.commit();

  const std::vector<TimedPose> truth = io::readGroundtruth((run_dir / "groundtruth.csv").string());
  if (truth.empty()) {
    throw std::runtime_error(spec.name + ": the import wrote no ground truth");
  }
  const io::Trajectory trajectory = io::readTrajectory(e.out, io::TrajectoryFormat::kAuto);
  s.rows = static_cast<int>(trajectory.rows.size());
  s.evaluation = evaluateTrajectory(truth, trajectory.rows);
  return s;
}

RecordedDataDir findRecordedData() {
  if (const char* given = std::getenv("OMNILOC_DATA_DIR"); given != nullptr && *given != '\0') {
    return {fs::path(given), "$OMNILOC_DATA_DIR"};
  }
  const std::string source(OMNILOC_SOURCE_DIR);
  if (source.empty()) {
    return {};
  }
  return {(fs::path(source) / ".." / "shared" / "data").lexically_normal(),
          "the source tree's ../shared/data"};
}

}  // namespace

RecordedAccuracy scoreRecordedData(const ReportOptions& o, const fs::path& out) {
  RecordedAccuracy r;
  const RecordedDataDir data = findRecordedData();
  r.data_dir = data.dir.string();
  r.data_dir_from = data.from;
  if (o.quick) {
    r.notice =
        "skipped with --quick: the full report (without --quick) imports, estimates and scores "
        "the recorded data sets";
    return r;
  }
  if (data.dir.empty()) {
    r.notice =
        "the recorded data sets are not on this machine ($OMNILOC_DATA_DIR is not set and the "
        "source tree is not known)";
    return r;
  }
  std::vector<RecordedRunSpec> present;
  for (const RecordedRunSpec& spec : recordedRuns()) {
    if (fs::is_directory(data.dir / spec.folder)) {
      present.push_back(spec);
    } else if (r.missing.empty() || r.missing.back() != spec.folder.string()) {
      r.missing.push_back(spec.folder.string());
    }
  }
  if (present.empty()) {
    r.notice = "the recorded data sets are not on this machine (no " +
               (data.dir / "mrclam" / "MRCLAM_Dataset6").string() + ", no " +
               (data.dir / "utias-lost-in-the-woods").string() +
               "; set $OMNILOC_DATA_DIR to the folder that holds them)";
    return r;
  }
  std::cerr << "  real-data accuracy: " << present.size() << " recorded runs from "
            << data.dir.string() << "\n";
  const auto start = std::chrono::steady_clock::now();
  const fs::path work = out / "recorded";
  fs::remove_all(work);
  try {
    ParallelOptions parallel;
    parallel.jobs = o.jobs;
    r.runs = parallelMap(
        static_cast<int>(present.size()),
        [&](int k) { return scoreRun(present[static_cast<std::size_t>(k)], data.dir, work); },
        parallel);
    r.built = true;
  } catch (const std::exception& e) {
    r.runs.clear();
    r.notice =
        "the recorded data in " + data.dir.string() + " could not be scored (" + e.what() + ")";
    std::cerr << "omniloc report: real-data accuracy not built: " << r.notice << "\n";
  }
  fs::remove_all(work);
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return r;
}

}  // namespace omniloc::cli
