#include "omniloc/io/yaml_config.hpp"

#include <gtest/gtest.h>

#include "omniloc/io/input_error.hpp"

namespace omniloc::io {

namespace {

void expectConfigError(const std::string& yaml, const std::string& key_in_message) {
  try {
    simulatorConfigFromYaml(YAML::Load(yaml), "test.yaml");
    FAIL() << "expected an error for " << yaml;
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("test.yaml"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(key_in_message), std::string::npos) << e.what();
  }
}

}  // namespace

TEST(YamlConfig, SimulatorRoundTripsThroughYaml) {
  SimulatorConfig config;
  config.odometry.variance_basis_m2_per_m = 2e-4;
  config.steering.deadband_rad = 0.01;
  const SimulatorConfig back = simulatorConfigFromYaml(simulatorConfigToYaml(config), "x");
  EXPECT_EQ(back.odometry.variance_basis_m2_per_m, 2e-4);
  EXPECT_EQ(back.steering.deadband_rad, 0.01);
  EXPECT_EQ(back.platform.moduleCount(), 4);
  EXPECT_EQ(back.odometry.radius_error, config.odometry.radius_error);
}

TEST(YamlConfig, UnknownKeysAndWrongTypesNameTheKey) {
  expectConfigError("odometry: {variance_basis: 1e-4, varianse: 2}", "odometry.varianse");
  expectConfigError("odometry: {variance_basis: lots}", "odometry.variance_basis");
  expectConfigError("steering: {deadband: [1, 2]}", "steering.deadband");
  expectConfigError("colour: red", "colour");
  expectConfigError("platform: {preset: hexapod}", "platform.preset");
  expectConfigError("platform: {modules: [{name: a, position: [0, 1]}]}", "platform");
}

TEST(YamlConfig, PlatformPresetsAndExplicitModules) {
  const Platform diff = platformFromYaml(
      YAML::Load("{preset: differential, half_track: 0.3, wheel_radius: 0.1}"), "x");
  EXPECT_EQ(diff.moduleCount(), 2);
  EXPECT_DOUBLE_EQ(diff.modules[1].p_contact_in_platform.y(), 0.3);
  const Platform custom = platformFromYaml(
      YAML::Load("modules: [{position: [0.3, 0]}, {position: [-0.2, 0.2], steerable: false}, "
                 "{position: [-0.2, -0.2], wheel_radius: 0.04}]"),
      "x");
  EXPECT_EQ(custom.moduleCount(), 3);
  EXPECT_FALSE(custom.modules[1].steerable);
  EXPECT_DOUBLE_EQ(custom.modules[2].wheel_radius_m, 0.04);
  EXPECT_EQ(platformFromYaml(platformToYaml(custom), "x").modules[2].wheel_radius_m, 0.04);
}

TEST(YamlConfig, SetOverridesNestedValues) {
  YAML::Node tree = simulatorConfigToYaml(SimulatorConfig{});
  applySet(tree, "odometry.variance_basis=3e-4");
  applySet(tree, "odometry.radius_error=[0, 0, 0, 0.01]");
  const SimulatorConfig c = simulatorConfigFromYaml(tree, "--set");
  EXPECT_EQ(c.odometry.variance_basis_m2_per_m, 3e-4);
  EXPECT_EQ(c.odometry.radius_error[3], 0.01);
  EXPECT_EQ(c.platform.moduleCount(), 4);  // siblings untouched
  YAML::Node bad = simulatorConfigToYaml(SimulatorConfig{});
  applySet(bad, "odometry.no_such_key=1");
  EXPECT_THROW(simulatorConfigFromYaml(bad, "--set"), ConfigError);
  EXPECT_THROW(applySet(bad, "novalue"), ConfigError);
}

TEST(YamlConfig, EstimatorConfig) {
  const EstimatorConfig c = estimatorConfigFromYaml(
      YAML::Load("kinematics: lsq\nodometry: {variance_basis: 2e-4, max_misalignment: 1e-3}\n"
                 "initial_pose: [1, 2, 0.5]\n"
                 "initial_covariance: [1e-4, 1e-4, 1e-3]"),
      "est.yaml");
  EXPECT_EQ(c.kinematics, KinematicsMethod::kLeastSquares);
  EXPECT_EQ(c.odometry.variance_basis_m2_per_m, 2e-4);
  EXPECT_EQ(c.fusion.max_wheel_misalignment_rad.value_or(0.0), 1e-3);
  EXPECT_DOUBLE_EQ(c.initial_pose->y(), 2.0);
  EXPECT_DOUBLE_EQ(c.initial_covariance(2, 2), 1e-3);
  EXPECT_THROW(estimatorConfigFromYaml(YAML::Load("kinematics: magic"), "e"), ConfigError);
  EXPECT_THROW(estimatorConfigFromYaml(YAML::Load("initial_pose: [1, 2]"), "e"), ConfigError);
  EXPECT_THROW(estimatorConfigFromYaml(YAML::Load("odometry: {max_misalignment: -1}"), "e"),
               ConfigError);
  EXPECT_EQ(estimatorConfigFromYaml(YAML::Load("gyro: {drift: 1e-3, drift_std: 2e-4}"), "e")
                .fusion.gyro.drift_std_radps,
            2e-4);
  EXPECT_THROW(estimatorConfigFromYaml(YAML::Load("gyro: {drift_std: -1e-4}"), "e"), ConfigError);
}

TEST(YamlConfig, DistortionSourcesFromSeedFixedOrListed) {
  EXPECT_TRUE(simulatorConfigFromYaml(YAML::Load("{}"), "x").tracker.distortion.sources_from_seed);
  const SimulatorConfig fixed =
      simulatorConfigFromYaml(YAML::Load("tracker: {distortion: {sources: fixed}}"), "x");
  EXPECT_FALSE(fixed.tracker.distortion.sources_from_seed);
  EXPECT_EQ(fixed.tracker.distortion.sources[1].centre_m, defaultDistortionSources()[1].centre_m);
  SimulatorConfig listed;
  listed.tracker.distortion.sources = randomDistortionSources(9);
  listed.tracker.distortion.sources_from_seed = false;
  listed.tracker.distortion.source_scale = 0.5;
  listed.simulate_tracker = true;  // the tracker keys are written only then
  const SimulatorConfig back = simulatorConfigFromYaml(simulatorConfigToYaml(listed), "x");
  EXPECT_FALSE(back.tracker.distortion.sources_from_seed);
  EXPECT_EQ(back.tracker.distortion.source_scale, 0.5);
  for (std::size_t k = 0; k < listed.tracker.distortion.sources.size(); ++k) {
    EXPECT_EQ(back.tracker.distortion.sources[k].amplitude_m,
              listed.tracker.distortion.sources[k].amplitude_m);
    EXPECT_EQ(back.tracker.distortion.sources[k].width_m,
              listed.tracker.distortion.sources[k].width_m);
  }
  expectConfigError("tracker: {distortion: {sources: random}}", "tracker.distortion.sources");
  expectConfigError("tracker: {distortion: {sources: [{centre: [0, 0], amplitude: [0, 0]}]}}",
                    "tracker.distortion.sources");
}

TEST(YamlConfig, TrackerResidualShape) {
  EXPECT_FALSE(estimatorConfigFromYaml(YAML::Load("{}"), "e").tracker_residual_shape);
  EXPECT_EQ(estimatorConfigFromYaml(YAML::Load("tracker: {residual_shape: uniform}"), "e")
                .tracker_residual_shape,
            ResidualShape::kUniform);
  EXPECT_THROW(estimatorConfigFromYaml(YAML::Load("tracker: {residual_shape: round}"), "e"),
               ConfigError);
}

TEST(YamlConfig, SurveyPlacementStd) {
  YAML::Node tree = simulatorConfigToYaml(SimulatorConfig{});
  applySet(tree, "tracker.survey_placement_std=0.03");
  const SimulatorConfig c = simulatorConfigFromYaml(tree, "--set");
  EXPECT_EQ(c.tracker.survey_placement_std_m, 0.03);
  SimulatorConfig with_tracker = c;
  with_tracker.simulate_tracker = true;  // the writer keeps the tracker's keys only then
  EXPECT_EQ(simulatorConfigFromYaml(simulatorConfigToYaml(with_tracker), "x")
                .tracker.survey_placement_std_m,
            0.03);
  expectConfigError("tracker: {survey_placement_std: -0.01}", "survey_placement_std");
  expectConfigError("tracker: {survey_placement_std: .inf}", "survey_placement_std");
}

}  // namespace omniloc::io
