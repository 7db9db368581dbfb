#pragma once
// YAML configuration: platform, simulator truth and estimator settings, parsed in one place.
//
// Every reader rejects unknown keys and wrongly typed values with a ConfigError naming the key,
// so a typo never silently falls back to a default. Layouts are in docs/configuration.md.

#include <yaml-cpp/yaml.h>

#include <optional>
#include <string>

#include "omniloc/estimator/estimator.hpp"
#include "omniloc/io/tracker_calibration_file.hpp"
#include "omniloc/odometry/odometry_model.hpp"
#include "omniloc/sim/simulator_config.hpp"

namespace omniloc::io {

/// Loads a YAML file; throws InputError naming the file (and line) when missing or malformed.
YAML::Node loadYamlFile(const std::string& path);

/// `platform:` either {preset: thesis | rectangle | differential, ...} or {name, modules: [...]}.
Platform platformFromYaml(const YAML::Node& node, const std::string& source,
                          const std::string& key = "platform");
YAML::Node platformToYaml(const Platform& platform);

/// Simulator truth: keys platform, rate, substeps, odometry, steering, floor (all optional).
SimulatorConfig simulatorConfigFromYaml(const YAML::Node& root, const std::string& source,
                                        SimulatorConfig defaults = {});
YAML::Node simulatorConfigToYaml(const SimulatorConfig& config);

/// Estimator settings (keys platform, kinematics, odometry, initial_pose, initial_covariance,
/// gyro, tracker, absolute).
struct EstimatorConfig {
  std::optional<Platform> platform;            ///< none: the run's own platform
  std::optional<KinematicsMethod> kinematics;  ///< none: averaging on the rectangle, else lsq
  OdometryNoise odometry;
  std::optional<Pose2> initial_pose;
  Eigen::Matrix3d initial_covariance = Eigen::Matrix3d::Zero();
  FusionSettings fusion;  ///< keys gyro, tracker, absolute
  /// tracker.systematic_std: overrides the residual the calibration table states (if any);
  /// a table without one, and no key, gives the thesis's 3 cm.
  std::optional<double> tracker_systematic_std_m;
  /// tracker.residual_shape (interpolation | uniform); none: interpolation for a table's own
  /// residual_std (measured at the cell centres), uniform for systematic_std or the thesis's.
  std::optional<ResidualShape> tracker_residual_shape;
  /// tracker.calibration: a table (as in tracker_calibration.yaml) or the path of one; it
  /// replaces the run's own table.
  std::optional<TrackerCalibrationFile> tracker_calibration;
};
EstimatorConfig estimatorConfigFromYaml(const YAML::Node& root, const std::string& source);

/// Applies one "--set a.b.c=VALUE" to a YAML tree (VALUE parsed as YAML: a number, a word, or
/// a flow sequence like [1, 2]). Throws ConfigError for a malformed assignment.
void applySet(YAML::Node& root, const std::string& assignment);

/// Recursively merges `overlay` into `base` (maps merged key by key, everything else replaced).
void mergeYaml(YAML::Node& base, const YAML::Node& overlay);

}  // namespace omniloc::io
