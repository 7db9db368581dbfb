#pragma once
// The run directory (docs/run-format.md): run.yaml, odometry.csv, groundtruth.csv, estimates.

#include <cstdint>
#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "omniloc/eval/trajectory_metrics.hpp"
#include "omniloc/kinematics/odometry_sample.hpp"

namespace omniloc::io {

/// What run.yaml records about a run. `extra` keeps everything else verbatim (scenario, seed,
/// simulator truth) so tools can show it.
struct RunInfo {
  Platform platform;
  Pose2 initial_pose;
  std::vector<std::string> sensors{"odometry"};
  YAML::Node extra;
};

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

enum class EstimateFormat { kCsv, kTum };
EstimateFormat parseEstimateFormat(const std::string& text);

std::vector<EstimateRow> readEstimate(const std::string& path);
void writeEstimate(const std::string& path, const std::vector<EstimateRow>& rows,
                   EstimateFormat format = EstimateFormat::kCsv);
/// TUM trajectory text ("t tx ty tz qx qy qz qw"), z = 0, yaw about z.
std::string tumTrajectory(const std::vector<TimedPose>& poses);

std::string odometryHeader(int module_count);

}  // namespace omniloc::io
