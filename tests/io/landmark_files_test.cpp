#include "omniloc/io/landmark_files.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>

#include "omniloc/io/input_error.hpp"
#include "omniloc/io/run_directory.hpp"
#include "omniloc/io/yaml_config.hpp"
#include "support/temp_path.hpp"

namespace omniloc::io {

namespace {

namespace fs = std::filesystem;

std::string writeText(const fs::path& path, const std::string& text) {
  std::ofstream(path) << text;
  return path.string();
}

/// Runs `read`, expects an InputError whose message names `where` ("FILE:LINE:COLUMN").
template <typename Read>
void expectInputError(Read read, const std::string& where, const std::string& what = "") {
  try {
    read();
    FAIL() << "expected an InputError at " << where;
  } catch (const InputError& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find(where), std::string::npos) << message;
    EXPECT_NE(message.find(what), std::string::npos) << message;
  }
}

template <typename Read>
void expectConfigError(Read read, const std::string& key) {
  try {
    read();
    FAIL() << "expected a ConfigError naming " << key;
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("key '" + key + "'"), std::string::npos) << e.what();
  }
}

}  // namespace

TEST(LandmarkFiles, TwistMapAndObservationsRoundTripExactly) {
  const fs::path dir = testing::freshTempFolder("roundtrip");
  const std::vector<TwistSample> twist{{0.0, 0.1, 0.0, -0.3}, {0.1, 1.0 / 3.0, 0.01, 0.2}};
  writeTwist((dir / "twist.csv").string(), twist);
  std::vector<int> lines;
  const std::vector<TwistSample> twist_back = readTwist((dir / "twist.csv").string(), &lines);
  ASSERT_EQ(twist_back.size(), 2u);
  EXPECT_EQ(twist_back[1].vx_mps, 1.0 / 3.0);
  EXPECT_EQ(twist_back[1].vy_mps, 0.01);
  EXPECT_EQ(twist_back[0].omega_radps, -0.3);
  EXPECT_EQ(lines, (std::vector<int>{2, 3}));

  const LandmarkMap map({{7, {1.5, -2.0}}, {12, {0.1, 3.25}}});
  writeLandmarkMap((dir / "landmarks.csv").string(), map);
  const LandmarkMap map_back = readLandmarkMap((dir / "landmarks.csv").string());
  ASSERT_EQ(map_back.size(), 2u);
  EXPECT_EQ(*map_back.find(12), Eigen::Vector2d(0.1, 3.25));

  // Two sightings at one time are allowed.
  const std::vector<LandmarkObservation> obs{{0.5, 7, 2.0, 0.25}, {0.5, 12, 3.5, -1.0}};
  writeLandmarkObservations((dir / "landmark_obs.csv").string(), obs);
  const auto obs_back = readLandmarkObservations((dir / "landmark_obs.csv").string());
  ASSERT_EQ(obs_back.size(), 2u);
  EXPECT_EQ(obs_back[1].id, 12);
  EXPECT_EQ(obs_back[1].bearing_rad, -1.0);
}

TEST(LandmarkFiles, NonFiniteReadingsAreKeptForTheEstimator) {
  const fs::path dir = testing::freshTempFolder("nonfinite");
  const auto twist =
      readTwist(writeText(dir / "twist.csv", "t,vx,vy,omega\n0,nan,0,0\n0.1,0,0,inf\n"));
  EXPECT_TRUE(std::isnan(twist[0].vx_mps));
  EXPECT_TRUE(std::isinf(twist[1].omega_radps));
  const auto obs = readLandmarkObservations(
      writeText(dir / "landmark_obs.csv", "t,id,range,bearing\nnan,3,1,0\n0.2,3,nan,0\n"));
  EXPECT_TRUE(std::isnan(obs[0].t_s));
  EXPECT_TRUE(std::isnan(obs[1].range_m));
}

TEST(LandmarkFiles, MalformedTextNamesFileLineAndColumn) {
  const fs::path dir = testing::freshTempFolder("malformed");
  const std::string twist = (dir / "twist.csv").string();
  expectInputError([&] { readTwist(writeText(twist, "t,vx,vy,omega\n0,1,2,3\n0,1,2,3\n")); },
                   twist + ":3:1", "does not increase");
  expectInputError([&] { readTwist(writeText(twist, "t,vx,vy,omega\n0,1,x,3\n")); }, twist + ":2:3",
                   "field 'vy'");
  expectInputError([&] { readTwist(writeText(twist, "t,v,omega\n")); }, twist + ":1:2");

  const std::string map = (dir / "landmarks.csv").string();
  expectInputError([&] { readLandmarkMap(writeText(map, "id,x,y\n1,0,0\n# c\n1,2,2\n")); },
                   map + ":4:1", "first on line 2");
  expectInputError([&] { readLandmarkMap(writeText(map, "id,x,y\n1.5,0,0\n")); }, map + ":2:1",
                   "integer");
  expectInputError([&] { readLandmarkMap(writeText(map, "id,x,y\n1,nan,0\n")); }, map + ":2:2",
                   "finite");

  const std::string obs = (dir / "landmark_obs.csv").string();
  expectInputError(
      [&] { readLandmarkObservations(writeText(obs, "t,id,range,bearing\n1,2,3,0\n0.5,2,3,0\n")); },
      obs + ":3:1", "backwards");
  expectInputError(
      [&] { readLandmarkObservations(writeText(obs, "t,id,range,bearing\n1,two,3,0\n")); },
      obs + ":2:2", "field 'id'");
  expectInputError(
      [&] { readLandmarkObservations(writeText(obs, "t,id,range,bearing\n1,2.5,3,0\n")); },
      obs + ":2:2", "integer id");
  expectInputError([&] { readLandmarkObservations(writeText(obs, "t,id,range,bearing\n1,2,3\n")); },
                   obs + ":2:4", "missing");
}

TEST(RunInfoTwist, TheContractsMinimalRunYamlReads) {
  const fs::path dir = testing::freshTempFolder("minimal");
  writeText(dir / "run.yaml",
            "odometry: twist\n"
            "sensors: [twist, landmarks]     # the files the run has\n"
            "landmark_sensor:\n"
            "  mount: [0.0, 0.0, 0.0]        # the sensor's pose on the platform [m, m, rad]\n");
  const RunInfo info = readRunInfo(dir.string());
  EXPECT_EQ(info.odometry, "twist");
  EXPECT_EQ(info.sensors, (std::vector<std::string>{"twist", "landmarks"}));
  EXPECT_FALSE(info.twist.has_value());
  ASSERT_TRUE(info.landmark_sensor.has_value());
  EXPECT_EQ(info.landmark_sensor->range_std_m, RangeBearingSensor{}.range_std_m);

  // Written back, a twist run without a platform gets none.
  writeRunInfo(dir.string(), info);
  const YAML::Node written = YAML::LoadFile((dir / "run.yaml").string());
  EXPECT_FALSE(written["platform"]);
  EXPECT_EQ(written["odometry"].as<std::string>(), "twist");
}

TEST(RunInfoTwist, SectionsRoundTripThroughRunYaml) {
  const fs::path dir = testing::freshTempFolder("sections");
  RunInfo info;
  info.odometry = "twist";
  info.sensors = {"twist", "landmarks", "gyro"};
  info.initial_pose = Pose2(1.0, -2.0, 0.5);
  TwistParameters twist;
  twist.scale_linear = 0.945;
  twist.scale_angular = 0.935;
  twist.latency_s = 0.22;
  twist.noise.variance_heading_per_rad = 6e-3;
  info.twist = twist;
  RangeBearingSensor sensor;
  sensor.T_platform_sensor = Pose2(0.219, 0.0, 0.1);
  sensor.range_std_m = std::sqrt(9.0036e-4);  // every digit must survive
  sensor.huber_k = std::numeric_limits<double>::infinity();
  sensor.delay_s = 0.05;
  info.landmark_sensor = sensor;
  info.extra["import"]["robot"] = 3;
  writeRunInfo(dir.string(), info);
  const RunInfo back = readRunInfo(dir.string());
  writeRunInfo(dir.string(), back);  // and again: nothing grows or is lost
  const RunInfo again = readRunInfo(dir.string());
  for (const RunInfo* r : {&back, &again}) {
    EXPECT_EQ(r->odometry, "twist");
    EXPECT_EQ(r->sensors, info.sensors);
    EXPECT_EQ(r->initial_pose.vector(), info.initial_pose.vector());
    ASSERT_TRUE(r->twist && r->landmark_sensor);
    EXPECT_EQ(r->twist->scale_linear, 0.945);
    EXPECT_EQ(r->twist->scale_angular, 0.935);
    EXPECT_EQ(r->twist->latency_s, 0.22);
    EXPECT_EQ(r->twist->noise.variance_heading_per_rad, 6e-3);
    EXPECT_EQ(r->landmark_sensor->T_platform_sensor.vector(), sensor.T_platform_sensor.vector());
    EXPECT_EQ(r->landmark_sensor->range_std_m, sensor.range_std_m);
    EXPECT_TRUE(std::isinf(r->landmark_sensor->huber_k));
    EXPECT_EQ(r->landmark_sensor->delay_s, 0.05);
    EXPECT_EQ(r->extra["import"]["robot"].as<int>(), 3);
  }
  // Flow style for the vectors, short numbers.
  std::ifstream in(dir / "run.yaml");
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("scale: [0.945, 0.935]"), std::string::npos) << text;
  EXPECT_NE(text.find("mount: [0.219, 0, 0.1]"), std::string::npos) << text;
  EXPECT_NE(text.find("huber_k: .inf"), std::string::npos) << text;
}

TEST(RunInfoTwist, WheelsRunsStillNeedTheirPlatformAndBadKeysNameTheKey) {
  const fs::path dir = testing::freshTempFolder("bad");
  const auto read = [&](const std::string& yaml) {
    writeText(dir / "run.yaml", yaml);
    return readRunInfo(dir.string());
  };
  expectConfigError([&] { read("sensors: [odometry]\n"); }, "platform");
  expectConfigError([&] { read("odometry: wheels\n"); }, "platform");
  expectConfigError([&] { read("odometry: tracks\n"); }, "odometry");
  expectConfigError([&] { read("odometry: twist\nsensors: [twist, odometry]\n"); }, "sensors");
  expectConfigError([&] { read("odometry: twist\ntwist: {scale: [1, 1], latncy: 0.1}\n"); },
                    "twist.latncy");
  expectConfigError([&] { read("odometry: twist\ntwist: {scale: 0.9}\n"); }, "twist.scale");
  expectConfigError([&] { read("odometry: twist\ntwist: {variance_lat: -1}\n"); }, "twist");
  expectConfigError([&] { read("odometry: twist\nlandmark_sensor: {mount: [0, 0]}\n"); },
                    "landmark_sensor.mount");
  expectConfigError([&] { read("odometry: twist\nlandmark_sensor: {range_sd: 0.1}\n"); },
                    "landmark_sensor.range_sd");
  expectConfigError([&] { read("odometry: twist\nlandmark_sensor: {huber_k: soft}\n"); },
                    "landmark_sensor.huber_k");
  expectConfigError([&] { read("odometry: twist\nlandmark_sensor: {gate_probability: 1}\n"); },
                    "landmark_sensor");
  // Without a sensors list a twist run has its twist, and its landmarks when it has the sensor.
  EXPECT_EQ(read("odometry: twist\nlandmark_sensor: {}\n").sensors,
            (std::vector<std::string>{"twist", "landmarks"}));
}

TEST(EstimatorConfigTwist, SectionsOverrideOnlyTheKeysGiven) {
  const EstimatorConfig config = estimatorConfigFromYaml(
      YAML::Load("twist: {latency: 0.1}\nlandmark_sensor: {bearing_std: 0.01, huber_k: .inf}\n"),
      "config.yaml");
  TwistParameters twist;
  applyTwistSection(config, twist);
  EXPECT_EQ(twist.latency_s, 0.1);
  EXPECT_EQ(twist.scale_linear, 1.0);
  RangeBearingSensor sensor;
  applyLandmarkSensorSection(config, sensor);
  EXPECT_EQ(sensor.bearing_std_rad, 0.01);
  EXPECT_EQ(sensor.range_std_m, RangeBearingSensor{}.range_std_m);
  EXPECT_TRUE(std::isinf(sensor.huber_k));
  EXPECT_FALSE(estimatorConfigFromYaml(YAML::Load("kinematics: lsq"), "c").twist_section.IsMap());

  // Over run.yaml's values, only the config's keys win.
  TwistParameters from_run;
  from_run.scale_angular = 0.95;
  twistParametersFromYaml(YAML::Load("{latency: 0.3}"), "config.yaml", from_run);
  EXPECT_EQ(from_run.scale_angular, 0.95);
  EXPECT_EQ(from_run.latency_s, 0.3);
  TwistParameters refined = from_run;
  applyTwistSection(config, refined);  // the config's latency over it, the scale kept
  EXPECT_EQ(refined.latency_s, 0.1);
  EXPECT_EQ(refined.scale_angular, 0.95);
  // An invalid value leaves the target as it was.
  EXPECT_THROW(twistParametersFromYaml(YAML::Load("{latency: 11}"), "c", from_run), ConfigError);
  EXPECT_EQ(from_run.latency_s, 0.3);
  try {
    estimatorConfigFromYaml(YAML::Load("landmark_sensor: {delay: -1}"), "config.yaml");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("config.yaml:1: key 'landmark_sensor'"), std::string::npos)
        << e.what();
  }
}

}  // namespace omniloc::io
