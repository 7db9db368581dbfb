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
#include "omniloc/io/yaml_file.hpp"
#include "omniloc/odometry/odometry_model.hpp"
#include "omniloc/odometry/twist_odometry_model.hpp"
#include "omniloc/sensors/range_bearing_model.hpp"
#include "omniloc/sim/simulator_config.hpp"

namespace omniloc::io {

/// `platform:` either {preset: thesis | rectangle | differential, ...} or {name, modules: [...]}.
Platform platformFromYaml(const YAML::Node& node, const std::string& source,
                          const std::string& key = "platform");
YAML::Node platformToYaml(const Platform& platform);

/// Simulator truth: keys platform, rate, substeps, odometry, steering, floor (all optional).
SimulatorConfig simulatorConfigFromYaml(const YAML::Node& root, const std::string& source,
                                        SimulatorConfig defaults = {});
YAML::Node simulatorConfigToYaml(const SimulatorConfig& config);

/// A number as the shortest text that reads back as the same double (yaml-cpp's own encoding
/// writes 17 digits: 0.1 becomes 0.10000000000000001); infinities as .inf / -.inf.
YAML::Node yamlNumber(double value);

/// `twist:` (docs/configuration.md): the twist odometry's systematic errors and noise. Only the
/// keys present in `node` replace the values of `into` (a null node changes nothing); the
/// result is validated. Unknown keys, wrong types and invalid values are a ConfigError naming
/// the key (`key` is the section's path in the file); `into` is left as it was on error.
void twistParametersFromYaml(const YAML::Node& node, const std::string& source,
                             TwistParameters& into, const std::string& key = "twist");
YAML::Node twistParametersToYaml(const TwistParameters& parameters);

/// `landmark_sensor:` (docs/configuration.md): the range-bearing sensor's mount, noise, delay,
/// robust weighting and gate. Same rules as twistParametersFromYaml; `huber_k` may be .inf.
void rangeBearingSensorFromYaml(const YAML::Node& node, const std::string& source,
                                RangeBearingSensor& into,
                                const std::string& key = "landmark_sensor");
YAML::Node rangeBearingSensorToYaml(const RangeBearingSensor& sensor);

/// A `stereo:` section over `into` (the camera's keys: mount, height, image_size, pixel_size,
/// focal_length, baseline, principal_point, left_correction, right_correction, pixel_variance,
/// delay, min_disparity, max_range, row_band, gate_probability, huber_k). With
/// `fusion` (an estimator config's section) also the StereoSettings keys landmarks, map_std,
/// initialise_from_landmarks, init_min_landmarks, association_gate_probability, max_landmarks,
/// max_missed_frames, augmented_map_entry; otherwise those are unknown keys.
void stereoCameraFromYaml(const YAML::Node& node, const std::string& source, StereoCamera& into,
                          StereoSettings* fusion = nullptr, const std::string& key = "stereo");
YAML::Node stereoCameraToYaml(const StereoCamera& camera);

/// Estimator settings (keys platform, kinematics, odometry, initial_pose, initial_covariance,
/// gyro, tracker, absolute, twist, landmark_sensor).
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
  /// twist: and landmark_sensor: as written (checked when the config was read; null when
  /// absent). They refine a run's own figures key by key, so they stay sections: apply them
  /// with applyTwistSection / applyLandmarkSensorSection.
  YAML::Node twist_section;
  YAML::Node landmark_sensor_section;
  /// stereo: as written (camera keys refine the run's own camera; see applyStereoSection); its
  /// fusion keys are read into fusion.stereo.
  YAML::Node stereo_section;
  std::string source;  ///< the config's file(s), for messages
};
EstimatorConfig estimatorConfigFromYaml(const YAML::Node& root, const std::string& source);

/// The config's twist: keys over `into` (a run's own figures, or the defaults); only the keys
/// it gives change. Nothing without the section.
void applyTwistSection(const EstimatorConfig& config, TwistParameters& into);
/// The same for landmark_sensor:.
void applyLandmarkSensorSection(const EstimatorConfig& config, RangeBearingSensor& into);
/// The config's stereo: camera keys over `into` (the run's camera, or the defaults).
void applyStereoSection(const EstimatorConfig& config, StereoCamera& into);

/// Applies one "--set a.b.c=VALUE" to a YAML tree (VALUE parsed as YAML: a number, a word, or
/// a flow sequence like [1, 2]). Throws ConfigError for a malformed assignment.
void applySet(YAML::Node& root, const std::string& assignment);

/// Recursively merges `overlay` into `base` (maps merged key by key, everything else replaced).
void mergeYaml(YAML::Node& base, const YAML::Node& overlay);

}  // namespace omniloc::io
