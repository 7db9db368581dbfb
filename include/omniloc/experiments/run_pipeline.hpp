#pragma once
// Simulate -> run directory -> estimate: the steps the CLI and the experiments share.

#include <optional>
#include <string>
#include <vector>

#include "omniloc/calibration/camera_calibration.hpp"
#include "omniloc/estimator/estimator.hpp"
#include "omniloc/experiments/scenario.hpp"
#include "omniloc/io/estimate_writer.hpp"
#include "omniloc/io/run_directory.hpp"
#include "omniloc/io/sample_reader.hpp"
#include "omniloc/io/sensor_files.hpp"
#include "omniloc/io/tracker_calibration_file.hpp"
#include "omniloc/io/yaml_config.hpp"
#include "omniloc/odometry/dead_reckoning.hpp"
#include "omniloc/sim/sensor_simulation.hpp"
#include "omniloc/sim/simulator.hpp"
#include "omniloc/sim/stereo_simulation.hpp"

namespace omniloc {

/// A simulated run with the run.yaml that describes it.
struct SimulatedRunFiles {
  SimulatedRun run;
  io::RunInfo info;
  std::vector<GyroSample> gyro;
  std::vector<TrackerSample> tracker;
  /// The lab's calibration table (from a simulated survey of the same field), with a tracker.
  std::optional<TrackerSurveyCalibration> tracker_calibration;
  std::optional<io::SurveyFile> survey;  ///< the grid-survey scenario's readings
  /// The stereo camera's frames, readings and the surveyed map (stereo.csv, stereo_truth.csv,
  /// landmarks.csv); the images are rendered when the run directory is written.
  std::optional<SimulatedStereo> stereo;
  /// The camera's calibration session (camera_pattern.csv): the lab's pattern read by the true
  /// head; run.yaml's camera carries its fit (as a tracker run carries the lab's table).
  std::optional<CameraPatternRecording> camera_pattern;
  SimulatorConfig config;  ///< what produced the run (the renderer needs the true scene)
};

/// Sensors the simulator and the estimator know.
std::vector<std::string> parseSensorList(const std::string& text, const char* option);

SimulatedRunFiles simulateScenario(const ScenarioSpec& spec, const SimulatorConfig& config);

/// The camera a simulated run's run.yaml describes: the true head's geometry, mount and delay,
/// with the lens maps and pixel variance that calibrateCamera fits to the run's pattern session
/// (the truth itself is under run.yaml's `truth:`).
StereoCamera runCamera(const StereoTruth& truth, const CameraPatternRecording& pattern);

/// Writes run.yaml, odometry.csv and groundtruth.csv into `run_dir` (created if needed).
void writeRunDirectory(const std::string& run_dir, const SimulatedRunFiles& files);

/// The kinematics used when none is asked for: averaging (the thesis's filter, whose
/// covariance is eq. 3.12) on the four-module rectangle, least squares on any other platform.
KinematicsMethod defaultKinematics(const Platform& platform);

struct EstimateOptions {
  std::optional<KinematicsMethod> kinematics;
  OdometryNoise odometry;
  Pose2 initial_pose;
  Eigen::Matrix3d initial_covariance = Eigen::Matrix3d::Zero();
  FusionSettings fusion = odometryOnly();
  /// Set: the run logs a twist (twist.csv) with this model, instead of wheel encoders.
  std::optional<TwistParameters> twist;
  /// The initial pose comes from the first landmark sightings (initial_pose is ignored).
  bool initial_pose_from_landmarks = false;

  static FusionSettings odometryOnly() {
    FusionSettings f;
    f.use_gyro = false;
    f.use_tracker = false;
    return f;
  }
};

struct EstimateResult {
  std::vector<EstimateRow> rows;  ///< the initial pose, then one per odometry step
  EstimatorCounters counters;
  KinematicsMethod kinematics = KinematicsMethod::kLeastSquares;
};

/// The recorded samples of a run, each stream in file order.
struct RunSamples {
  std::vector<OdometrySample> odometry;
  std::vector<GyroSample> gyro;
  std::vector<TrackerSample> tracker;
  std::vector<TwistSample> twist;  ///< instead of odometry, for a robot that logs its twist
  std::vector<LandmarkObservation> landmarks;
  std::vector<StereoReading> stereo;  ///< stereo.csv: a frame's readings consecutive
};

/// Replays a run through the Estimator in arrival order (streams merged by time; a sample
/// whose time is not finite, goes back, or jumps more than a second ahead of its own stream is
/// fed where it stands in the file, so the estimator sees it and rejects it). A row is written
/// for every odometry step as the estimate stood when the step was done: the causal, online
/// estimate. With options.twist the increments come from samples.twist (platform unused); with
/// initial_pose_from_landmarks the rows start where the landmarks fixed the pose.
EstimateResult estimateRun(const Platform& platform, const RunSamples& samples,
                           std::optional<TrackerCalibration> calibration,
                           const EstimateOptions& options);

/// The high-rate files a replay streams sample by sample (an empty path: not used).
struct RunFiles {
  std::string odometry;  ///< odometry.csv, of the platform's modules
  std::string twist;     ///< twist.csv, with EstimateOptions::twist
  std::string gyro;
  std::string tracker;
  io::SampleReaderOptions reading;
};

struct StreamedEstimate {
  std::size_t rows = 0;  ///< rows written
  EstimatorCounters counters;
  KinematicsMethod kinematics = KinematicsMethod::kLeastSquares;
};

/// estimateRun on files: the same replay and the same rows, each written to `out` as it is
/// produced (out is not committed here), so that memory stays bounded whatever the length of
/// the run. The low-rate landmark readings come whole. Throws io::InputError for a file error
/// met on the way (the estimate is then incomplete: do not commit it).
StreamedEstimate estimateRunFiles(const Platform& platform, const RunFiles& files,
                                  const std::vector<LandmarkObservation>& landmarks,
                                  const std::vector<StereoReading>& stereo,
                                  std::optional<TrackerCalibration> calibration,
                                  const EstimateOptions& options, io::EstimateWriter& out);

/// Odometry only (the fusion settings' sensors switched off).
EstimateResult estimateOdometry(const Platform& platform,
                                const std::vector<OdometrySample>& samples,
                                const EstimateOptions& options);

}  // namespace omniloc
