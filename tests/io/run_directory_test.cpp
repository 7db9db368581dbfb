#include "omniloc/io/run_directory.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <tuple>

#include "omniloc/experiments/run_options.hpp"
#include "omniloc/experiments/run_pipeline.hpp"
#include "omniloc/io/csv.hpp"
#include "omniloc/io/input_error.hpp"
#include "omniloc/io/printable_text.hpp"
#include "omniloc/io/tracker_calibration_file.hpp"
#include "support/temp_path.hpp"

namespace omniloc::io {

TEST(RunDirectory, SimulatedRunRoundTripsThroughFiles) {
  const auto dir = omniloc::testing::tempPath("run_roundtrip");
  std::filesystem::remove_all(dir);
  ScenarioSpec spec;
  spec.kind = "straight";
  spec.length_m = 1.0;
  const SimulatedRunFiles files = simulateScenario(spec, SimulatorConfig{});
  writeRunDirectory(dir.string(), files);

  const RunInfo info = readRunInfo(dir.string());
  EXPECT_EQ(info.platform.moduleCount(), 4);
  EXPECT_DOUBLE_EQ(info.initial_pose.x(), files.info.initial_pose.x());
  const auto odometry = readOdometry((dir / "odometry.csv").string(), 4);
  ASSERT_EQ(odometry.size(), files.run.odometry.size());
  EXPECT_EQ(odometry.back().drive_rad, files.run.odometry.back().drive_rad);  // exact text
  const auto truth = readGroundtruth((dir / "groundtruth.csv").string());
  EXPECT_EQ(truth.back().T_world_platform.x(), files.run.groundtruth.back().T_world_platform.x());

  std::vector<EstimateRow> rows(1);
  rows[0].t_s = 0.5;
  rows[0].T_world_platform = Pose2(1, 2, 3);
  rows[0].covariance << 1, 0.1, 0.2, 0.1, 2, 0.3, 0.2, 0.3, 3;
  writeEstimate((dir / "est.csv").string(), rows);
  const auto back = readEstimate((dir / "est.csv").string());
  EXPECT_EQ(back[0].covariance, rows[0].covariance);
}

TEST(RunDirectory, EachSeedIsALabWithItsOwnFieldAndTable) {
  ScenarioSpec spec;
  spec.kind = "straight";
  spec.length_m = 1.0;
  SimulatorConfig config;
  config.simulate_tracker = true;
  const auto run = [&](std::uint64_t seed) {
    config.seed = seed;
    return simulateScenario(spec, config);
  };
  const SimulatedRunFiles a = run(1);
  const SimulatedRunFiles again = run(1);
  const SimulatedRunFiles b = run(2);
  const auto centre = [](const SimulatedRunFiles& f) {
    return f.info.extra["truth"]["tracker"]["distortion"]["sources"][0]["centre"][0].as<double>();
  };
  EXPECT_EQ(centre(a), centre(again));
  EXPECT_NE(centre(a), centre(b));
  EXPECT_EQ(a.tracker_calibration->grid.measured[10], again.tracker_calibration->grid.measured[10]);
  EXPECT_NE(a.tracker_calibration->grid.measured[10], b.tracker_calibration->grid.measured[10]);
  EXPECT_EQ(a.tracker_calibration->interpolation, TrackerInterpolation::kCurvatureCorrected);
  // The table file keeps how its residual was measured.
  const auto path = omniloc::testing::tempPath("each_seed_table.yaml");
  writeTrackerCalibration(path.string(), *a.tracker_calibration);
  EXPECT_EQ(readTrackerCalibration(path.string()).interpolation,
            TrackerInterpolation::kCurvatureCorrected);
  YAML::Node old = trackerCalibrationToYaml(*a.tracker_calibration);
  old.remove("interpolation");  // a table written before the key existed
  EXPECT_EQ(trackerCalibrationFromYaml(old, "old.yaml").interpolation,
            TrackerInterpolation::kBilinear);
}

TEST(RunDirectory, TumHasQuaternionOfTheHeading) {
  const auto path = omniloc::testing::tempPath("tum_" + std::to_string(::getpid()) + ".tum");
  writeTumTrajectory(path.string(), {{1.5, Pose2(1, 2, kPi / 2)}});
  std::ifstream in(path);
  const std::string tum((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(tum.rfind("# t tx ty tz qx qy qz qw\n1.5 1 2 0 0 0 0.7071067811865", 0), 0u) << tum;
  std::filesystem::remove(path);
}

TEST(RunDirectory, MissingRunYamlIsAClearError) {
  try {
    readRunInfo("/nonexistent/run");
    FAIL();
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/run/run.yaml"), std::string::npos);
  }
}

TEST(RunDirectory, NonFiniteInitialPoseIsAnErrorNamingTheKey) {
  const auto dir = omniloc::testing::tempPath("run_nan_pose");
  std::filesystem::remove_all(dir);
  ScenarioSpec spec;
  spec.kind = "straight";
  spec.length_m = 0.5;
  writeRunDirectory(dir.string(), simulateScenario(spec, SimulatorConfig{}));
  std::ifstream in(dir / "run.yaml");
  const std::string yaml((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::size_t at = yaml.find("initial_pose:");
  ASSERT_NE(at, std::string::npos);
  const std::size_t end = yaml.find('\n', at);
  writeFileAtomically((dir / "run.yaml").string(),
                      yaml.substr(0, at) + "initial_pose: [.nan, 0, 0]" + yaml.substr(end));
  try {
    readRunInfo(dir.string());
    FAIL() << "a NaN initial pose was accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("initial_pose"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("finite"), std::string::npos) << e.what();
  }
}

TEST(RunDirectory, OdometryForAnotherModuleCountNamesBothCounts) {
  const std::filesystem::path dir = omniloc::testing::tempPath("modules");
  std::filesystem::create_directories(dir);
  const std::string path = (dir / "odometry.csv").string();
  OdometrySample sample;
  sample.module_count = 4;
  writeOdometry(path, {sample});
  try {
    readOdometry(path, 3);
    FAIL() << "a 4-module file read for a 3-module platform";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("odometry.csv:1:"), std::string::npos) << what;
    EXPECT_NE(what.find("columns of 4 modules"), std::string::npos) << what;
    EXPECT_NE(what.find("run.yaml's, or the config's) has 3"), std::string::npos) << what;
  }
}

TEST(RunDirectory, TrackerTableKeepsTheSurveysPlacementStd) {
  // A survey with the probe misplaced: the run's table records the placement its calibration
  // estimated, and the estimator's table (loadTrackerCalibration) carries it.
  const auto dir = omniloc::testing::tempPath("placement_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  ScenarioSpec spec;
  spec.kind = "straight";
  spec.length_m = 1.0;
  SimulatorConfig config;
  config.simulate_tracker = true;
  config.tracker.survey_placement_std_m = 0.03;
  const SimulatedRunFiles files = simulateScenario(spec, config);
  ASSERT_TRUE(files.tracker_calibration.has_value());
  const double placement = files.tracker_calibration->placement_std_m;
  EXPECT_GT(placement, 0.01);
  writeRunDirectory(dir.string(), files);
  const TrackerCalibrationFile file =
      readTrackerCalibration((dir / "tracker_calibration.yaml").string());
  EXPECT_DOUBLE_EQ(file.placement_std_m, placement);
  const std::optional<TrackerCalibration> table =
      loadTrackerCalibration(dir.string(), EstimatorConfig{});
  ASSERT_TRUE(table.has_value());
  EXPECT_DOUBLE_EQ(table->options().placement_std_m, placement);
  YAML::Node node = trackerCalibrationToYaml(*files.tracker_calibration);
  node.remove("placement_std");  // a table written before the key existed: placed exactly
  EXPECT_EQ(trackerCalibrationFromYaml(node, "old.yaml").placement_std_m, 0.0);
  for (const char* bad : {"-0.01", ".nan", "lots"}) {
    node["placement_std"] = YAML::Load(bad);
    EXPECT_THROW(trackerCalibrationFromYaml(node, "bad.yaml"), ConfigError) << bad;
  }
  std::filesystem::remove_all(dir);
}

namespace {

/// A run folder whose run.yaml holds `yaml`.
std::string runWith(const std::string& name, const std::string& yaml) {
  const auto dir = omniloc::testing::tempPath(name);
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "run.yaml", std::ios::binary) << yaml;
  return dir.string();
}

}  // namespace

// Issue 17: run.yaml's errors name the file, the line and the key, and show bytes that are no
// text escaped: YAML allows none of them, and loadYamlFile refuses them (fuzz finding 10).
TEST(RunDirectory, BytesNoTextInRunYamlAreAnInputErrorNamingLineAndKey) {
  const std::string head = "format_version: 1\nodometry: wheels\nplatform: {preset: thesis}\n";
  for (const std::string bad : {"\x01", "\xFF", "\xC3(", "\xEF\xBB\xBF"}) {
    const std::string shown = printable(bad);
    const std::tuple<std::string, int, std::string> cases[] = {
        {"sensors: [odometry, gy" + bad + "ro]\n", 4, "sensors[1]"},  // a value
        {"note" + bad + ": x\n", 4, "note" + bad},                    // a key kept in extra
        {"scenario:\n  kind: cir" + bad + "cle\n", 5, "scenario.kind"}};
    for (const auto& [tail, line, key] : cases) {
      const std::string run = runWith("run_bad_text", head + tail);
      try {
        readRunInfo(run);
        ADD_FAILURE() << "accepted " << printable(tail);
      } catch (const InputError& e) {
        const std::string what = e.what();
        EXPECT_EQ(e.file(), run + "/run.yaml");
        EXPECT_EQ(e.line(), line) << what;
        EXPECT_EQ(e.field(), key) << what;
        EXPECT_NE(what.find("run.yaml:" + std::to_string(line) + ":"), std::string::npos) << what;
        EXPECT_NE(what.find(shown), std::string::npos) << what;
        EXPECT_FALSE(firstUnprintable(what)) << what;
      }
    }
  }
}

TEST(RunDirectory, ConfigErrorsInRunYamlNameTheLine) {
  const auto errorIn = [](const std::string& yaml) {
    try {
      readRunInfo(runWith("run_lines", yaml));
    } catch (const ConfigError& e) {
      return e;
    }
    ADD_FAILURE() << "accepted " << yaml;
    return ConfigError("", "", "");
  };
  ConfigError e = errorIn("odometry: twist\nsensors:\n  - twist\n  - sonar\n");
  EXPECT_EQ(e.line(), 4);
  EXPECT_EQ(e.key(), "sensors");
  EXPECT_NE(std::string(e.what()).find("run.yaml:4: key 'sensors': unknown sensor 'sonar'"),
            std::string::npos)
      << e.what();
  e = errorIn("format_version: 1\nodometry: bicycle\n");
  EXPECT_EQ(e.line(), 2);
  EXPECT_NE(std::string(e.what()).find("got 'bicycle'"), std::string::npos) << e.what();
  e = errorIn("odometry: wheels\nplatform:\n  preset: thesis\n  wheels: 3\n");
  EXPECT_EQ(e.line(), 4);
  EXPECT_EQ(e.key(), "platform.wheels");
  e = errorIn("odometry: wheels\nplatform: {preset: thesis}\ninitial_pose: [0, 0]\n");
  EXPECT_EQ(e.line(), 3);
}

}  // namespace omniloc::io
