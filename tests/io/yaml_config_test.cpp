#include "omniloc/io/yaml_config.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "omniloc/io/input_error.hpp"
#include "omniloc/io/printable_text.hpp"
#include "omniloc/io/yaml_file.hpp"
#include "support/temp_path.hpp"
#include "support/thrown_errors.hpp"

namespace omniloc::io {

namespace {

/// Bytes that are no text YAML allows, and how messages show them: a control character, a byte
/// that is never UTF-8, a broken sequence (a lead byte, then no continuation), a byte-order
/// mark inside the file.
struct BadText {
  std::string bytes;
  std::string shown;
};
const BadText kBadTexts[] = {
    {"\x01", "\\x01"}, {"\xFF", "\\xFF"}, {"\xC3(", "\\xC3("}, {"\xEF\xBB\xBF", "\\xEF\\xBB\\xBF"}};

/// `message` names the file, line and key, shows the bytes escaped, and holds no raw byte.
void expectShownEscaped(const std::string& message, const std::string& located,
                        const BadText& bad) {
  EXPECT_NE(message.find(located), std::string::npos) << message;
  EXPECT_NE(message.find(bad.shown), std::string::npos) << message;
  EXPECT_FALSE(firstUnprintable(message)) << message;
}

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

// Issue 17, "every YAML error reported as file, line and key": the line is the key's.
TEST(YamlConfig, ErrorsInAFileNameItsLineAndTheKey) {
  const std::string path = testing::writeTempFile(
      "lines.yaml", "colour: red\n");  // the first key: at the file's first byte
  ConfigError e = testing::configError([&] { simulatorConfigFromYaml(loadYamlFile(path), path); });
  EXPECT_EQ(e.line(), 1);
  EXPECT_EQ(e.key(), "colour");
  EXPECT_NE(std::string(e.what()).find(path + ":1: key 'colour': unknown key"), std::string::npos)
      << e.what();
  const std::string est = testing::writeTempFile(
      "lines_est.yaml", "# estimator\ngyro:\n  scale: 1\n  scael: 2\ntracker:\n  rate: fast\n");
  e = testing::configError([&] { estimatorConfigFromYaml(loadYamlFile(est), est); });
  EXPECT_EQ(e.line(), 4);
  EXPECT_NE(std::string(e.what()).find(est + ":4: key 'gyro.scael'"), std::string::npos)
      << e.what();
  const std::string rate = testing::writeTempFile("lines_rate.yaml", "tracker:\n  rate: fast\n");
  e = testing::configError([&] { estimatorConfigFromYaml(loadYamlFile(rate), rate); });
  EXPECT_NE(std::string(e.what()).find(rate + ":2: key 'tracker.rate': expected a number, got "
                                              "'fast'"),
            std::string::npos)
      << e.what();
  const std::string list =
      testing::writeTempFile("lines_list.yaml", "initial_pose:\n  - 1\n  - two\n  - 3\n");
  e = testing::configError([&] { estimatorConfigFromYaml(loadYamlFile(list), list); });
  EXPECT_EQ(e.line(), 3);
  EXPECT_EQ(e.key(), "initial_pose[1]");
  // A copy (YAML::Clone, as merging files or --set makes) has no lines: none is claimed.
  e = testing::configError([&] { estimatorConfigFromYaml(YAML::Clone(loadYamlFile(est)), est); });
  EXPECT_EQ(e.line(), 0);
  EXPECT_NE(std::string(e.what()).find(est + ": key 'gyro.scael'"), std::string::npos) << e.what();
  // CRLF line ends and a byte-order mark at the start count no extra lines.
  const std::string crlf = testing::writeTempFile("lines_crlf.yaml",
                                                  "\xEF\xBB\xBFgyro:\r\n  scale: 1\r\n"
                                                  "  scael: 2\r\n");
  e = testing::configError([&] { estimatorConfigFromYaml(loadYamlFile(crlf), crlf); });
  EXPECT_EQ(e.line(), 3) << e.what();
}

// Issue 17, "binary or non-UTF-8 bytes shown escaped", and fuzz finding 10: YAML allows none of
// these in a key or value, and loadYamlFile refuses them, naming the file, line and key.
TEST(YamlText, BytesNoTextAreRefusedInAnEstimatorConfig) {
  for (const BadText& bad : kBadTexts) {
    const std::string key =
        testing::writeTempFile("bad_key.yaml", "gyro:\n  scale: 1\n  sc" + bad.bytes + "le: 2\n");
    InputError e = testing::inputError([&] { estimatorConfigFromYaml(loadYamlFile(key), key); });
    EXPECT_EQ(e.file(), key);
    EXPECT_EQ(e.line(), 3);
    EXPECT_EQ(e.field(), "gyro.sc" + bad.bytes + "le");
    expectShownEscaped(e.what(), key + ":3:3: field 'gyro.sc" + bad.shown + "le'", bad);
    const std::string value = testing::writeTempFile(
        "bad_value.yaml", "odometry: {variance_basis: 1e-4}\nkinematics: ls" + bad.bytes + "q\n");
    e = testing::inputError([&] { estimatorConfigFromYaml(loadYamlFile(value), value); });
    EXPECT_EQ(e.line(), 2);
    EXPECT_EQ(e.field(), "kinematics");
    expectShownEscaped(e.what(), value + ":2:13: field 'kinematics': value 'ls" + bad.shown + "q'",
                       bad);
  }
}

TEST(YamlText, BytesNoTextAreRefusedInASimulatorConfig) {
  for (const BadText& bad : kBadTexts) {
    const std::string path = testing::writeTempFile(
        "bad_sim.yaml", "platform:\n  preset: rectangle\n  name: [a, \"b" + bad.bytes + "\"]\n");
    const InputError e =
        testing::inputError([&] { simulatorConfigFromYaml(loadYamlFile(path), path); });
    EXPECT_EQ(e.line(), 3);
    EXPECT_EQ(e.field(), "platform.name[1]");
    expectShownEscaped(e.what(), path + ":3:", bad);
  }
}

TEST(YamlText, BytesNoTextAreRefusedInATrackerTable) {
  for (const BadText& bad : kBadTexts) {
    const std::string path = testing::writeTempFile(
        "bad_table.yaml", "xs: [0, 1]\nys: [0, 1]\ninterpolation: bi" + bad.bytes + "linear\n");
    const InputError e = testing::inputError([&] { readTrackerCalibration(path); });
    EXPECT_EQ(e.file(), path);
    EXPECT_EQ(e.line(), 3);
    EXPECT_EQ(e.field(), "interpolation");
    expectShownEscaped(e.what(), path + ":3:16: field 'interpolation'", bad);
  }
}

TEST(YamlText, KeysThatAreNoNamesOrTooLongAreRefused) {
  const std::string list = testing::writeTempFile("list_key.yaml", "gyro:\n  ? [a, b]\n  : 1\n");
  InputError e = testing::inputError([&] { loadYamlFile(list); });
  EXPECT_EQ(e.line(), 2);
  EXPECT_EQ(e.field(), "gyro");
  const std::string null_key = testing::writeTempFile("null_key.yaml", "a: 1\n~: 2\n");
  EXPECT_EQ(testing::inputError([&] { loadYamlFile(null_key); }).line(), 2);
  // Written back quoted, a key of '"' doubles; past 1024 characters YAML cannot read it.
  const std::string longest(kMaxYamlKeyBytes, '"');
  EXPECT_NO_THROW(loadYamlFile(testing::writeTempFile("long_key.yaml", "'" + longest + "': 1\n")));
  e = testing::inputError(
      [&] { loadYamlFile(testing::writeTempFile("long_key.yaml", "'" + longest + "\"': 1\n")); });
  EXPECT_EQ(e.line(), 1);
  EXPECT_NE(std::string(e.what()).find("257 bytes"), std::string::npos) << e.what();
  // Tab and line feed are text; an alias of a scalar is a name.
  const YAML::Node fine =
      loadYamlFile(testing::writeTempFile("fine.yaml", "a: \"x\\ty\\nz\"\nb: &k name\n*k : 3\n"));
  EXPECT_EQ(fine["a"].as<std::string>(), "x\ty\nz");
  EXPECT_EQ(fine["name"].as<int>(), 3);
  EXPECT_THROW(loadYamlFile(testing::writeTempFile("alias_key.yaml", "a: &m {x: 1}\n*m : 3\n")),
               InputError);
  EXPECT_THROW(loadYamlFile(omniloc::testing::processTempFolder().string()), InputError);
}

// Trees not from a file (YAML::Load, --set, Python's dicts) are not checked, but every
// message shows what they hold escaped.
TEST(YamlText, MessagesShowTheBytesOfATreeNotFromAFileEscaped) {
  for (const BadText& bad : kBadTexts) {
    ConfigError e = testing::configError([&] {
      estimatorConfigFromYaml(YAML::Load("gyro:\n  sc" + bad.bytes + "le: 1\n"), "e.yaml");
    });
    EXPECT_EQ(e.key(), "gyro.sc" + bad.bytes + "le");
    expectShownEscaped(e.what(), "e.yaml:2: key 'gyro.sc" + bad.shown + "le': unknown key", bad);
    e = testing::configError([&] {
      simulatorConfigFromYaml(YAML::Load("platform: {preset: \"hexa" + bad.bytes + "pod\"}"),
                              "s.yaml");
    });
    expectShownEscaped(e.what(),
                       "s.yaml:1: key 'platform.preset': unknown preset 'hexa" + bad.shown + "pod'",
                       bad);
    YAML::Node tree(YAML::NodeType::Map);
    applySet(tree, "odometry.variance_basis=lo" + bad.bytes + "ts");
    e = testing::configError([&] { simulatorConfigFromYaml(tree, "--set"); });
    expectShownEscaped(e.what(), "--set: key 'odometry.variance_basis'", bad);
    e = testing::configError([&] {
      estimatorConfigFromYaml(YAML::Load("kinematics: \"ma" + bad.bytes + "gic\""), "k.yaml");
    });
    expectShownEscaped(e.what(), "k.yaml:1: key 'kinematics'", bad);
  }
}

}  // namespace omniloc::io
