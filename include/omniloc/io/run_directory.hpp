#pragma once
// The run directory (docs/run-format.md): run.yaml, odometry.csv, groundtruth.csv, estimates.

#include <yaml-cpp/yaml.h>

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "omniloc/eval/trajectory_metrics.hpp"
#include "omniloc/io/estimate_writer.hpp"
#include "omniloc/kinematics/odometry_sample.hpp"
#include "omniloc/odometry/twist_odometry_model.hpp"
#include "omniloc/camera/stereo_camera.hpp"
#include "omniloc/sensors/range_bearing_model.hpp"

namespace omniloc::io {

/// What run.yaml records about a run. `extra` keeps everything else verbatim (scenario, seed,
/// simulator truth, an import's record) so tools can show it.
struct RunInfo {
  /// Required for a wheels run. A twist run may omit it: then this is the default Platform and
  /// writeRunInfo writes none (unless `extra` holds the `platform:` it was read with).
  Platform platform;
  Pose2 initial_pose;
  /// run.yaml states the initial pose (false: a recording that does not know it, whose pose
  /// the estimator takes from the first landmark sightings, or --initial-pose).
  bool initial_pose_known = true;
  /// Default [odometry] for a wheels run; [twist] for a twist run ([twist, landmarks] when it has
  /// a landmark_sensor).
  std::vector<std::string> sensors{"odometry"};
  /// "wheels": odometry.csv of the platform's modules; "twist": twist.csv (robots that log v and
  /// omega, docs/run-format.md).
  std::string odometry = "wheels";
  std::optional<TwistParameters> twist;               ///< `twist:`, over the defaults
  std::optional<RangeBearingSensor> landmark_sensor;  ///< `landmark_sensor:`, over the defaults
  std::optional<StereoCamera> stereo_camera;          ///< `stereo:`, over the defaults
  YAML::Node extra;
};

/// Reads RUN_DIR/run.yaml. Throws InputError for a missing or malformed file and ConfigError
/// naming the key for a missing platform (wheels runs), an unknown `odometry` kind, a sensor a
/// twist run cannot have, or a bad key in `twist:` or `landmark_sensor:`.
RunInfo readRunInfo(const std::string& run_dir);
void writeRunInfo(const std::string& run_dir, const RunInfo& info);

/// Odometry samples of `module_count` modules. Header must be t,drive_1,steer_1,...; time must
/// increase (InputError otherwise). Non-finite values are kept: the estimator rejects them.
std::vector<OdometrySample> readOdometry(const std::string& path, int module_count);
/// Same, and also returns each sample's file line (for --strict errors).
std::vector<OdometrySample> readOdometry(const std::string& path, int module_count,
                                         std::vector<int>& line_numbers);
void writeOdometry(const std::string& path, const std::vector<OdometrySample>& samples);

std::vector<TimedPose> readGroundtruth(const std::string& path);
void writeGroundtruth(const std::string& path, const std::vector<TimedPose>& poses);

EstimateFormat parseEstimateFormat(const std::string& text);

std::vector<EstimateRow> readEstimate(const std::string& path);
void writeEstimate(const std::string& path, const std::vector<EstimateRow>& rows,
                   EstimateFormat format = EstimateFormat::kCsv);
/// Writes a TUM trajectory ("t tx ty tz qx qy qz qw"), z = 0, yaw about z.
void writeTumTrajectory(const std::string& path, const std::vector<TimedPose>& poses);

std::string odometryHeader(int module_count);

}  // namespace omniloc::io
