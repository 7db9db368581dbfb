#pragma once
// Importers of public data sets of robots that log v and omega into run directories
// (docs/run-format.md, "omniloc import"): UTIAS MRCLAM and UTIAS "Lost in the Woods".

#include <cstddef>
#include <string>
#include <vector>

#include "omniloc/io/run_directory.hpp"
#include "omniloc/sensors/landmark_observation.hpp"
#include "omniloc/sensors/twist_sample.hpp"

namespace omniloc::io {

/// What an import read, kept and dropped. It is written under run.yaml's `import:` and printed.
struct ImportReport {
  std::string dataset;  ///< "mrclam" or "litw"
  std::string source;   ///< the data set's directory, absolute
  int robot = 0;        ///< MRCLAM's robot (1..5); 0 for LITW
  /// Subtracted from every time of the data set [s]: its own time = t + time_origin_s (MRCLAM:
  /// Unix epoch seconds; LITW's clock already starts at 0).
  double time_origin_s = 0.0;
  std::size_t twist_rows = 0;
  /// Rows with the same time as the next one: held for no time, so the later row replaces them.
  std::size_t twist_same_time_dropped = 0;
  std::size_t landmarks = 0;
  std::size_t observations = 0;
  std::size_t dropped_robot_sightings = 0;     ///< MRCLAM: sightings of the other robots (1-5)
  std::size_t dropped_unknown_barcodes = 0;    ///< MRCLAM: barcodes not in Barcodes.dat
  std::size_t dropped_unmapped_landmarks = 0;  ///< ids not in the landmark file
  std::size_t groundtruth_rows = 0;
  std::size_t dropped_invalid_truth = 0;    ///< LITW: rows whose valid flag is 0
  std::size_t dropped_same_time_truth = 0;  ///< a pose with the same time as the next one
};

/// An imported run, read and checked whole before anything is written.
struct ImportedRun {
  RunInfo info;  ///< odometry twist, sensors [twist, landmarks], twist: and landmark_sensor:
  std::vector<TwistSample> twist;
  LandmarkMap landmarks;
  std::vector<LandmarkObservation> observations;
  std::vector<TimedPose> groundtruth;
  ImportReport report;
};

/// MRCLAM (`dataset_dir` such as MRCLAM_Dataset6): Barcodes.dat, Landmark_Groundtruth.dat and
/// RobotN_{Odometry,Measurement,Groundtruth}.dat of robot N in 1..5 (std::invalid_argument
/// otherwise). The time origin is the earliest first time of any RobotK_*.dat file of the data set
/// (the same for each of its robots). Malformed or non-finite text, and times that go backwards,
/// are an InputError naming the file and line; sightings of robots, unknown barcodes and
/// landmarks not in the map are dropped and counted.
ImportedRun importMrclam(const std::string& dataset_dir, int robot);

/// UTIAS "Lost in the Woods" (`dir` holding litw_odometry.csv, litw_measurements.csv,
/// litw_landmarks.csv, litw_groundtruth.csv and litw_params.csv): the same rules; ground-truth
/// rows whose valid flag is 0 are dropped and counted.
ImportedRun importLostInTheWoods(const std::string& dir);

/// Writes twist.csv, landmarks.csv, landmark_obs.csv, groundtruth.csv and last run.yaml into
/// run_dir (created as needed), each file atomically.
void writeImportedRun(const std::string& run_dir, const ImportedRun& run);

/// The report for people, a line per file.
std::string importSummary(const ImportReport& report);

}  // namespace omniloc::io
